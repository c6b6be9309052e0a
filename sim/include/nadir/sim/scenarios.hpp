#pragma once
// Disturbance scenarios w^i_k ∈ [−1, 1]^(m+n) (docs/method.md §4): where they come from.
//
// A scenario is a sequence w_0 … w_{N−1} of m + n channel values (channel order [G; L], the
// order of LureModel::gen_buses then LureModel::load_buses); w_k is applied on [t_k, t_{k+1}),
// t_k = k·Δt, and scaled by μ (per unit of the case base) by the simulator. Three kinds:
//   (a) counter-based random generation (make_random_scenarios): i.i.d. uniform on [−1, 1) per
//       hold interval on the active channels, a pure function of (seed, i, hold interval, channel)
//       computed with Philox4x32-10; the exact recipe is in docs/scenarios.md;
//   (b) files (read_scenarios_file, write_scenarios_npy, write_scenarios_csv): `.npy` float64 of
//       shape (Q, N, m+n) or CSV rows `scenario,step,w_0,…`;
//   (c) named deterministic profiles (make_profile): `step`, and the paper's `scenario1` and
//       `scenario2` with their stage times as parameters.
// Sources are immutable after construction; fill() is thread-safe and never allocates.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace nadir::sim {

/// Shape of a scenario set: channels = m + n, steps = N (values w_k for k = 0 … N−1).
struct ScenarioSpec {
  int channels = 0;
  long steps = 0;
};

/// A read-only set of scenarios i = 0 … count()−1, each N = steps() steps of channels() values.
class ScenarioSource {
 public:
  virtual ~ScenarioSource() = default;
  /// Number of scenarios Q (random generators: the count they were made with).
  virtual long count() const = 0;
  /// Channels m + n per step.
  virtual int channels() const = 0;
  /// Steps N per scenario.
  virtual long steps() const = 0;
  /// Writes w_k for k in [k0, k0 + len) of scenario i into out[(k − k0)·channels() + c].
  /// Requires 0 ≤ i < count(), 0 ≤ k0, k0 + len ≤ steps(), out.size() ≥ len·channels()
  /// (std::out_of_range otherwise: a programming error, not bad input). Thread-safe, no
  /// allocation; for a random source the values never depend on k0/len/count (prefix property).
  virtual void fill(long i, long k0, long len, std::span<double> out) const = 0;
  /// Lane-major fill for a simulator block: writes w_k[c] of scenario scenarios[l], k in
  /// [k0, k0 + len), into out[((k − k0)·channels() + c)·stride + l], the same values fill()
  /// gives. Returns false, writing nothing, when the source has no such path (the caller then
  /// uses fill() per scenario); the random source has one, which saves the caller a transpose.
  /// Requires stride ≥ scenarios.size() and out to hold len·channels()·stride values;
  /// std::out_of_range as for fill(). Thread-safe, no allocation.
  virtual bool fill_lanes(std::span<const long> scenarios, long k0, long len, double* out,
                          long stride) const {
    (void)scenarios, (void)k0, (void)len, (void)out, (void)stride;
    return false;
  }
};

/// Streams: disjoint parts of the generator's counter space (docs/scenarios.md).
inline constexpr std::uint32_t kStreamScenarios = 0;   ///< the Q scenarios of a run
inline constexpr std::uint32_t kStreamProfile2 = 1;    ///< the draws of the `scenario2` profile
inline constexpr std::uint32_t kStreamValidation = 2;  ///< `--validate`'s fresh scenarios

/// Options of the counter-based random generator (docs/method.md §4).
struct RandomScenarioOptions {
  std::uint64_t seed = 1;           ///< Philox key (low, high 32 bits); any value
  long hold_steps = 1;              ///< h/Δt ≥ 1: w is constant over hold_steps steps
  std::vector<int> active_channels; ///< channel indices in [0, channels) that get values; empty = all
  int channels = 0;                 ///< m + n ≥ 1
  long steps = 0;                   ///< N ≥ 1
  std::uint32_t stream = kStreamScenarios;  ///< counter-space part (< 256): 0 run, 2 validation
  /// Throws InputError naming the field, value, rule and a hint.
  void validate() const;
};

/// Random scenarios 0 … count−1: w^i_k[c] = U(seed, i, ⌊k / hold_steps⌋, c, stream) on the active channels,
/// 0 on the others, where U is the Philox4x32-10 value documented in docs/scenarios.md
/// (uniform on the grid {−1, −1 + 2⁻⁵², …, 1 − 2⁻⁵²}). Scenario i depends only on (seed, i, c,
/// hold_steps), never on count, the thread count or the block sizes passed to fill(); a shorter
/// horizon is a prefix of a longer one. Throws InputError when the options or count < 1 are bad.
std::unique_ptr<ScenarioSource> make_random_scenarios(const RandomScenarioOptions& options,
                                                      long count);

/// The raw generator value U(seed, i, j, c) ∈ [−1, 1) for scenario i, hold interval j and channel c
/// (docs/scenarios.md gives the recipe bit-exactly). Exposed for tests and for documentation.
/// Requires j < 2^32, c < 2^25 and stream < 256 (std::out_of_range otherwise).
double scenario_uniform(std::uint64_t seed, std::uint64_t i, std::uint64_t j, std::uint64_t c,
                        std::uint64_t stream = 0);

/// Philox4x32-10 (Salmon, Moraes, Dror, Shaw, SC'11; the Random123 library): a bijection of the
/// 4-word (32-bit) counter keyed by 2 words, 10 rounds. Matches Random123's known-answer vectors.
std::array<std::uint32_t, 4> philox4x32_10(std::array<std::uint32_t, 4> counter,
                                           std::array<std::uint32_t, 2> key);

/// Reads a scenario file: `.npy` (float64, C order, shape (Q, N, channels)) or anything else as
/// CSV with rows `scenario,step,w_0,…,w_{channels−1}` (optional header line starting with
/// `scenario`; every (scenario, step) pair 0…Q−1 × 0…N−1 exactly once, in any order). N must equal
/// `steps` and the row width `channels`. Throws InputError naming the file and the place (line, or
/// scenario/step/channel) for a shape mismatch, a malformed number, a NaN/Inf, or |w| > 1 (the
/// last is accepted when allow_unbounded). The data are held in memory (8·Q·N·channels bytes).
std::unique_ptr<ScenarioSource> read_scenarios_file(const std::string& path, int channels,
                                                    long steps, bool allow_unbounded = false);

/// Scenarios already in memory, laid out like a `.npy` scenario file: float64, C order, shape
/// (count, steps, channels), value [i][k][c] at data[(i·steps + k)·channels + c]. `owner` keeps the
/// memory alive (the Python module holds its numpy array there); `name` names the array in
/// messages and reports, e.g. "<numpy array (1000, 12000, 9)>".
struct ScenarioArray {
  std::shared_ptr<const void> owner;
  const double* data = nullptr;
  long count = 0;
  long steps = 0;
  int channels = 0;
  std::string name;
};

/// A source reading `array` in place (no copy: fill() copies straight from it). Checks, with the
/// messages of read_scenarios_file: the shape against (Q ≥ 1, steps, channels), then every value
/// once (NaN/Inf never accepted; |w| > 1 only with allow_unbounded). InputError naming
/// array.name and the place (scenario, step, channel). The memory must not change while the
/// source exists.
std::unique_ptr<ScenarioSource> scenarios_from_array(const ScenarioArray& array, int channels,
                                                     long steps, bool allow_unbounded = false);

/// Writes scenarios first … first+count−1 of `source` as `.npy` float64 (Q = count, N, channels).
/// Throws InputError when the range is outside the source or the file cannot be written.
/// `stop` (may be null) is polled between chunks of 1 MiB: once set, the temporary file is removed,
/// nothing is left at `path`, and core::Interrupted is thrown.
void write_scenarios_npy(const std::string& path, const ScenarioSource& source, long first,
                         long count, const std::atomic<bool>* stop = nullptr);

/// Writes the same as CSV: header `scenario,step,w_0,…`, one row per (scenario, step), values
/// with 17 significant digits (so that reading back gives identical doubles). Scenario numbers
/// in the file start at 0 (file scenario s = source scenario first + s).
void write_scenarios_csv(const std::string& path, const ScenarioSource& source, long first,
                         long count, const std::atomic<bool>* stop = nullptr);

/// Largest scenario file the writers produce (16 GiB): a larger one, or one larger than the free
/// space of the target's file system, is refused before a byte is written. Devices and pipes
/// (/dev/null, `>(…)`) have no limit. Files are written through a temporary file and renamed
/// (output_file.hpp), so an interrupted or failed write never leaves a corrupt file in place.
inline constexpr long long kMaxScenarioFileBytes = 16LL << 30;

/// Bytes write_scenarios would write for `path` (.npy: exactly; CSV: an upper bound).
long long scenario_file_bytes(const std::string& path, const ScenarioSource& source, long first,
                              long count);

/// Writes .npy when path ends in ".npy", CSV otherwise (what `--write-scenarios` does).
void write_scenarios(const std::string& path, const ScenarioSource& source, long first, long count,
                     const std::atomic<bool>* stop = nullptr);

/// Options of the named deterministic profiles. Times in seconds; a change at time T takes effect
/// from the first step k with k·Δt ≥ T (1e-9 relative guard), as docs/method.md §5's windows.
struct ProfileOptions {
  double dt = 0.0;                  ///< Δt (s) > 0
  long steps = 0;                   ///< N ≥ 1
  int channels = 0;                 ///< m + n ≥ 1
  std::vector<int> active_channels; ///< disturbed channels; empty = all

  // `scenario1` (paper, Scenario 1): generation loss w = −1 from t = 0, recovering in two stages:
  // w = −1 on [0, stage1_s), −stage1_level on [stage1_s, stage2_s), 0 from stage2_s on.
  double stage1_s = 10.0;           ///< end of the first stage (s), default T_inertia
  double stage1_level = 0.5;        ///< fraction of the loss left after stage 1, in [0, 1]
  double stage2_s = 30.0;           ///< w = 0 from here (s), default T_PFC

  // `scenario2` (paper, Scenario 2): w = −a (a ~ U[0, 1] per channel) from t = 0, recovering by
  // a/S at each of the S = recovery_s.size() times (so 0 after the last), followed by a
  // compensating injection w = +b (b ~ U[0, 1] per channel) on [compensation_s, compensation_end_s),
  // 0 afterwards. The draws of scenario i are Philox values (docs/scenarios.md, stream 1).
  std::vector<double> recovery_s = {10.0, 20.0, 30.0};  ///< increasing, > 0
  double compensation_s = 30.0;      ///< ≥ recovery_s.back()
  double compensation_end_s = 60.0;  ///< > compensation_s (default T_STD)
  std::uint64_t seed = 1;            ///< seed of scenario2's draws

  /// Throws InputError naming the field, value, rule and a hint.
  void validate() const;
};

/// Names accepted by make_profile: "step", "scenario1", "scenario2".
std::vector<std::string> profile_names();

/// A named profile. `step`: w = −1 on the active channels for every k (count 1). `scenario1`:
/// see ProfileOptions (count 1). `scenario2`: see ProfileOptions; scenario i uses draw i (count
/// 2^62, so a family of random staged profiles). Unknown name -> InputError listing the names.
std::unique_ptr<ScenarioSource> make_profile(std::string_view name, const ProfileOptions& options);

/// hold_s / dt as a whole number of steps ≥ 1. Throws InputError unless hold_s > 0 and
/// |hold_s/dt − round(hold_s/dt)| ≤ 1e-9·hold_s/dt (a whole multiple of Δt up to rounding).
long hold_steps_from_seconds(double hold_s, double dt);

/// Channel indices for external bus ids (`--buses 1,3,7,9`), in [G; L] order: bus gen_buses[g] is
/// channel g, bus load_buses[l] is channel m + l. Returns them sorted ascending. An unknown or
/// repeated bus -> InputError listing the valid buses.
std::vector<int> channels_from_buses(std::span<const int> buses, std::span<const int> gen_buses,
                                     std::span<const int> load_buses);

}  // namespace nadir::sim
