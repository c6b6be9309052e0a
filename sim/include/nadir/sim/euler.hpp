#pragma once
// Batched forward-Euler simulation of the Lur'e model (docs/method.md §3), the paper's discrete model:
//
//   x_{k+1} = (I + Δt A) x_k + Δt B_v v_k + Δt B_u μ w_k,   x_0 = 0,   k = 0 … N−1,
//
// for a block of B scenarios at once (lanes.hpp: the layout, the signals, the observer, early
// stopping and determinism are shared with the exponential Euler scheme, exp_euler.hpp). The
// matrices are applied as small sparse matrices (the network is sparse: each line touches two
// buses), which keeps the structure for large cases too: nnz([I + ΔtA | ΔtB_v | ΔtB_u])
// multiply-adds per scenario-step.
#include <memory>

#include "nadir/sim/lanes.hpp"
#include "nadir/sim/lure.hpp"

namespace nadir::sim {

namespace detail {
struct SparseRows;
}

/// The forward-Euler simulator: immutable after construction, shareable by threads.
class EulerSimulator final : public LaneSimulator {
 public:
  /// Builds the sparse step matrices; throws InputError when I + ΔtA is unstable (with the largest
  /// stable Δt in the message) unless options.allow_unstable.
  EulerSimulator(const LureModel& model, const EulerOptions& options);
  ~EulerSimulator() override;
  EulerSimulator(EulerSimulator&&) noexcept;
  EulerSimulator& operator=(EulerSimulator&&) noexcept;

  const char* scheme() const override { return "euler"; }

 private:
  void advance(const double* cur, double* next, EulerWorkspace& ws, int lanes) const override;
  std::unique_ptr<detail::SparseRows> step_;  // [I + ΔtA | ΔtB_v | ΔtB_u] acting on rows [x; v; w]
};

}  // namespace nadir::sim
