#pragma once
// The batched fixed-step simulators of the Lur'e model (docs/method.md §3): what forward Euler
// (euler.hpp) and exponential Euler (exp_euler.hpp) share.
//
// Both advance a block of B scenarios at once in a structure-of-arrays layout (each state row
// holds B lanes contiguously), from x_0 = 0, by one explicit step
//
//   x_{k+1} = step(x_k, v_k, μ w_k),   v_k = v(z_k),   z_k = C_z x_k,   k = 0 … N−1,
//
// where only the step differs between the schemes; everything around it (the disturbance chunks,
// the sine kernel, the signals handed to the observer, early stopping with block compaction, the
// divergence check, the parallel loop over blocks) is this one implementation (sim/src/lanes.cpp).
//
// Per sample k = 0 … N the simulator hands an observer (the STL monitor, in the engine) the
// signals f_g (Hz) = f_nominal + y_g/(2π), rocof_g (Hz/s) = (f_g(k+1) − f_g(k))/Δt and zmax (rad) =
// max_ℓ |z_ℓ(k)|. rocof at the last sample N, where f(N+1) does not exist, repeats the backward
// difference (f(N) − f(N−1))/Δt (a documented decision; no preset looks at rocof there).
// The observer may declare a lane decided; the lane then stops and the block is compacted.
//
// Results are bit-identical for any thread count and batch size: lanes never interact, every lane
// goes through the same sequence of IEEE operations wherever it sits in the block (no FMA
// contraction, see CMakeLists.txt), and scenario values depend only on (seed, scenario index).
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "nadir/sim/lure.hpp"
#include "nadir/sim/scenarios.hpp"

namespace nadir::sim {

/// Options of the fixed-step simulators (forward and exponential Euler; the name is historical).
/// Defaults in the declaration; validate() explains violations.
struct EulerOptions {
  double dt = 0.0;           ///< step Δt (s); must be > 0
  long steps = 0;            ///< N: steps simulated, samples 0 … N are observed; must be ≥ 1
  int batch_size = 64;       ///< lanes per block (scenarios advanced in lock-step); 1 … 4096
  int check_interval = 8;    ///< samples between checks for decided/diverged lanes; ≥ 1
  long chunk_steps = 32;     ///< disturbance steps fetched from the scenario source at a time
  bool allow_unstable = false;  ///< forward Euler only: simulate although I + ΔtA is not Schur stable
  bool linear_only = false;  ///< v ≡ 0: the linearised model (tests, certificates)

  void validate() const;  ///< throws InputError naming the field, value, rule and a hint
};

/// One simulation request: scenario index in the source and its disturbance scale μ (p.u.).
struct LaneJob {
  long scenario = 0;
  double mu = 0.0;
};

/// How a lane left the simulation.
enum class LaneEnd {
  kDecided,    ///< the observer declared the verdict certain before the last sample
  kCompleted,  ///< all N + 1 samples were observed (observer.finish() was called)
  kDiverged    ///< a state became NaN or ±∞; the lane stopped (its verdict is "violated")
};
const char* to_string(LaneEnd end);

/// Names of the per-generator signals, in the order of SampleBlock::signals rows.
inline constexpr const char* kSignalNames[] = {"f", "rocof", "zmax"};
inline constexpr int kNumSignals = 3;

/// The simulator computes whole vectors of kLaneVector lanes: a block's active lanes are padded
/// to padded_lanes(active) ≤ the workspace stride (itself padded_lanes(batch_size)).
inline constexpr int kLaneVector = 8;
inline constexpr int padded_lanes(int n) { return (n + kLaneVector - 1) / kLaneVector * kLaneVector; }

/// What the observer sees at sample k for the active lanes [0, active).
/// Row r of a buffer starts at ptr + r * stride; lane l is entry l of each row.
struct SampleBlock {
  long k = 0;
  int active = 0;
  long stride = 0;
  int m = 0;                        ///< generators (signal instances)
  const double* signals = nullptr;  ///< kNumSignals·m rows: row s·m + g = signal s of generator g
  const double* x = nullptr;        ///< nx rows: the state x_k
  const double* z = nullptr;        ///< lines rows: z_k = C_z x_k (rad)
  const double* w = nullptr;        ///< channels rows: normalised w_k (null at k = N)
  /// padded_lanes(active) ≤ stride: the signals of lanes [active, lanes) are computed too (padding
  /// held at the equilibrium, or a lane's leftovers after it ended: finite or NaN, never a
  /// scenario). An observer may process them to keep its loops whole-vector; none may report them.
  int lanes = 0;
};

/// Receives the samples of one block of lanes. One observer per worker thread.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  /// A new block starts: lane l runs jobs[l] (job index first_job + l in the caller's list).
  virtual void begin_block(long first_job, std::span<const LaneJob> jobs) = 0;
  virtual void on_sample(const SampleBlock& block) = 0;
  /// True when lane's verdict can no longer change (the simulator then stops it).
  virtual bool lane_decided(int lane) const = 0;
  /// Lane leaves the block (decided, completed after finish(), or diverged at sample `samples`).
  virtual void end_lane(int lane, long job, LaneEnd how, long samples) = 0;
  /// Lane state moves from src to dst (block compaction after dst ended).
  virtual void move_lane(int src, int dst) = 0;
  /// All N + 1 samples have been pushed for lanes [0, active); end_lane(kCompleted) follows.
  virtual void finish(int active) = 0;
};

/// Counters of a run (summed over workers).
struct EulerCounters {
  long long lane_steps = 0;  ///< scenario-steps simulated
  long long lanes = 0;       ///< scenarios simulated
  /// run(): seconds the workers spent inside blocks, summed over workers (steady clock). With
  /// the wall time w of a run on t threads, 1 − busy_seconds / (t·w) is the share of the
  /// threads' time spent outside the simulation: waiting for the last block, in the scheduler.
  double busy_seconds = 0.0;
};

/// Per-worker scratch space: sized for batch_size lanes by make_workspace() (w_lane by the first
/// block that needs it, before its step loop), never reallocated in the step loop.
// Row blocks of B lanes each (row r of a buffer starts at r·B). S holds [x; v; μw] (the step's
// input), from which the scheme's step writes x_{k+1} into the other copy; the two are swapped
// every step.
struct EulerWorkspace {
  long stride = 0;  // lanes capacity B
  std::vector<double> s_cur, s_nxt;  // (nx + lines + channels) × B
  std::vector<double> z;             // lines × B
  std::vector<double> f_prev;        // m × B, f at sample k
  std::vector<double> f_next;        // m × B, f at sample k + 1
  std::vector<double> signals;       // kNumSignals·m × B
  std::vector<double> w_chunk;       // chunk × channels × B, normalised w, [step][channel][lane]
  std::vector<double> w_lane;        // B × chunk × channels, [lane][step][channel]: fill() targets;
                                     // empty until a source without fill_lanes() needs it
  std::vector<double> step_scratch;  // the scheme's own rows × B (exponential Euler: ẋ_k, nx rows)
  std::vector<double> mu;            // B
  std::vector<long> job;             // B, index into the caller's job list
  std::vector<long> scenario;        // B
};

/// The fixed-step simulators' common part: immutable after construction, shareable by threads.
/// A derived scheme supplies the step (advance()); the block loop and the parallel run are here.
class LaneSimulator {
 public:
  virtual ~LaneSimulator();
  LaneSimulator(const LaneSimulator&) = delete;
  LaneSimulator& operator=(const LaneSimulator&) = delete;

  const LureModel& model() const { return *model_; }
  const EulerOptions& options() const { return options_; }
  /// "euler" or "exp-euler" (the engine's integrator names).
  virtual const char* scheme() const = 0;

  std::unique_ptr<EulerWorkspace> make_workspace() const;

  /// Simulates jobs (at most batch_size of them) as one block on the calling thread.
  EulerCounters run_block(EulerWorkspace& ws, const ScenarioSource& source, long first_job,
                          std::span<const LaneJob> jobs, StepObserver& observer) const;

  /// Simulates all jobs in blocks of batch_size, in parallel over blocks with oneTBB. make_observer
  /// is called once per worker thread (from that thread) for its observer.
  EulerCounters run(const ScenarioSource& source, std::span<const LaneJob> jobs,
                    const std::function<std::unique_ptr<StepObserver>()>& make_observer) const;

 protected:
  /// Validates the options and the model's dimensions (InputError naming `who`).
  LaneSimulator(const LureModel& model, const EulerOptions& options, const char* who);
  LaneSimulator(LaneSimulator&&) noexcept;
  LaneSimulator& operator=(LaneSimulator&&) noexcept;

  /// One step for lanes [0, lanes) (a whole number of vectors): reads the rows [x_k; v_k; μ w_k]
  /// of `cur` (v rows are zero when linear_only) and writes x_{k+1} into the first nx rows of
  /// `next`. Both have the workspace stride; ws.step_scratch holds step_scratch_rows() rows.
  /// Must treat every lane with the same operations in the same order (bit-identical lanes).
  virtual void advance(const double* cur, double* next, EulerWorkspace& ws, int lanes) const = 0;
  /// Rows of ws.step_scratch the step needs (× the stride).
  virtual long step_scratch_rows() const { return 0; }

 private:
  struct Outputs;  // C_z and C_y products, sin φ*, cos φ*
  const LureModel* model_;
  EulerOptions options_;
  std::unique_ptr<Outputs> out_;
};

}  // namespace nadir::sim
