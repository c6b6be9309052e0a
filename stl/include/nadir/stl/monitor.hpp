#pragma once
// Incremental robustness monitor, vectorised across `lanes` independent runs that advance in
// lock-step (the simulator's block of scenarios) and across `instances` (generators: the spec must
// hold for every instance, ρ = min over instances).
//
// Samples are pushed one step at a time. After each push the monitor holds, per lane, an interval
// [lower, upper] that provably contains ρ(Ψ, 0) for every continuation of the prefix seen so far
// (under EndMode::kTruncate "stopping now" is a continuation too), so the caller can stop a lane as
// soon as ρ ≥ ε or ρ < ε is certain. Memory is bounded by the window lengths, never by the signal
// length, and sized by what the data needs: a window needed on a range of times keeps its pending
// extremes (a handful for a noisy signal, one entry per run of equal values, at most one per
// sample of the window for a signal monotone over a whole window) in a buffer that doubles when
// full; no buffer is zero-filled. push() allocates only when such a buffer grows (at most
// log2(window) times in a monitor's life), so a monitor reused across blocks (reset) settles at
// the size its data needs and then never allocates.
//
// How: ρ(Ψ, 0) needs each node of the (negation-normal-form) DAG only on a fixed range of sample
// times. A temporal node needed at a single time is a running min/max accumulator per lane (every
// operator of the `uk` preset); nodes needed on a range are streamed through sliding-window
// min/max deques (always/eventually) or a block decomposition (until). Bounds: all operators are
// monotone in the predicate values, so `lower` is ρ with every unseen predicate value at −∞ and
// `upper` with +∞, evaluated exactly for single-time nodes (a node on a range is (−∞, +∞) until
// final). A NaN predicate value (e.g. a diverged simulation) counts as −∞: a violation.
#include <memory>
#include <vector>

#include "nadir/stl/program.hpp"

namespace nadir::stl {

/// Where the spec is tightest in one lane: traced from the root through and/or and single-time
/// operators along the bound that decides (upper if it is finite, else lower).
struct Decision {
  int subformula = -1;  ///< index into Program::subformula_names(); −1 = the root / unnamed
  int instance = -1;    ///< the instance (generator) whose value is the minimum; −1 = unknown
  long sample = -1;     ///< sample of the predicate value that binds; −1 = unknown (unseen data)
  double rho = 0;       ///< the bound traced (the final ρ once lower == upper)
};

class BatchMonitor {
 public:
  /// Allocates the state for `instances` × `lanes` runs of `program` (copied, shared). Throws
  /// InputError when the worst case of the windows' state would exceed 16 GiB.
  BatchMonitor(const Program& program, int instances, int lanes);
  BatchMonitor(BatchMonitor&&) noexcept;
  BatchMonitor& operator=(BatchMonitor&&) noexcept;
  ~BatchMonitor();

  /// Starts lanes [0, active_lanes) at sample 0 (lanes beyond are left undefined).
  void reset(int active_lanes);
  /// Pushes the next sample (the same index k = samples_pushed() for every lane). The value of
  /// signal s, instance g, lane l is data[(s * instances + g) * lane_stride + l]; lane_stride ≥
  /// active_lanes. Allocates only when a window buffer grows (see above).
  void push(const double* data, long lane_stride, int active_lanes);
  /// End of the signals. kStrict: throws InputError when fewer than horizon()+1 samples were
  /// pushed; kTruncate: clips the open windows at the last sample (docs/method.md §5). Afterwards
  /// lower == upper == ρ(Ψ, 0) and the sub-formula values are final. At least one sample needed.
  void finish(int active_lanes);
  bool finished() const { return finished_; }

  long samples_pushed() const { return pushed_; }
  int instances() const { return instances_; }
  int lanes() const { return lanes_; }
  const Program& program() const { return program_; }

  /// ρ(Ψ, 0) ≥ lower(lane) for every continuation.
  double lower(int lane) const { return lower_[static_cast<std::size_t>(lane)]; }
  /// ρ(Ψ, 0) ≤ upper(lane) for every continuation.
  double upper(int lane) const { return upper_[static_cast<std::size_t>(lane)]; }
  /// lower ≥ eps (satisfied with margin eps) or upper < eps (violated): the verdict is certain.
  bool decided(int lane, double eps) const { return lower(lane) >= eps || upper(lane) < eps; }
  /// The binding named sub-formula, instance and sample (where the spec is tightest / what decided).
  Decision decision(int lane) const;
  /// Per named sub-formula (Program::subformula_names()): min over instances of its ρ at 0, final
  /// once known, otherwise its current upper bound.
  std::vector<double> subformula_values(int lane) const;
  /// Per named sub-formula: [lower, upper] of its ρ at 0 (min over instances).
  std::vector<std::pair<double, double>> subformula_bounds(int lane) const;
  /// Copies lane src's state to lane dst (the simulator compacts finished lanes).
  void move_lane(int src, int dst);
  /// Bytes of state allocated now (all lanes and instances).
  std::size_t state_bytes() const;

  struct Impl;

 private:
  Program program_;
  int instances_ = 0;
  int lanes_ = 0;
  long pushed_ = 0;
  bool finished_ = false;
  std::vector<double> lower_, upper_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nadir::stl
