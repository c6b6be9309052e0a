#pragma once
// Batched exponential Euler (exponential time differencing, ETD1) on the Lur'e form
// (docs/method.md §3, the decision for stiff physical cases):
//
//   x_{k+1} = Φ x_k + Γ_v v(z_k) + Γ_u μ w_k,   Φ = e^{AΔt},   Γ = ∫₀^Δt e^{As} ds,
//   Γ_v = Γ B_v,   Γ_u = Γ B_u,   x_0 = 0.
//
// The linear part is integrated exactly, w is exact over its hold (it is constant on
// [t_k, t_{k+1})), and only the nonlinearity v, held at its value at t_k over the step, carries
// an error: O(Δt) globally, and it vanishes with v (the linearised model is exact at any Δt).
// The scheme is stable wherever the continuous system is, whatever the step: the stiff load-bus
// modes of physical cases (eigenvalues of −10⁴/s) that force forward Euler below a millisecond
// simply decay in Φ. Φ and Γ come from one block matrix exponential (Van Loan 1978),
//
//   exp([[A, I], [0, 0]]·Δt) = [[Φ, Γ], [0, I]],
//
// which needs no inverse of A (A is always singular for a network: the uniform angle shift),
// computed once per (model, Δt) with Eigen's MatrixFunctions (Padé approximant with scaling and
// squaring, Higham 2005).
//
// The step is evaluated as x_{k+1} = x_k + Γ ẋ_k with ẋ_k = A x_k + B_v v_k + B_u μ w_k, the
// forward-Euler right-hand side (a sparse product, as euler.hpp), because Φ = I + Γ A exactly:
// the dense part is then one nx × nx product per lane-step (nx² multiply-adds) instead of
// nx × (nx + lines + channels) for [Φ | Γ_v | Γ_u]. Rounding is of the order of 2⁻⁵³·‖ΓA‖ ≤
// 2⁻⁵³·(1 + ‖Φ‖) relative to x, as for Φ x itself. Cost per scenario-step: nnz(A) + 2·lines +
// channels + nx² multiply-adds, against nnz(I + ΔtA) + 2·lines + channels for forward Euler (see
// docs/model.md, "Which integrator").
//
// Everything else (lanes, signals, observer, early stop, determinism for any thread count and
// batch size, no allocation in the step loop) is lanes.hpp's, shared with forward Euler.
#include <memory>

#include <Eigen/Dense>

#include "nadir/sim/lanes.hpp"
#include "nadir/sim/lure.hpp"

namespace nadir::sim {

namespace detail {
struct SparseRows;
struct DenseRows;
}  // namespace detail

/// Options of the exponential-Euler discretisation (the step and horizon are EulerOptions').
struct ExpEulerOptions {
  /// Largest state count accepted, in 1 … 20000: the scheme stores dense nx × nx matrices
  /// (8·nx² bytes each) and computes a matrix exponential of order 2·nx (O(nx³) flops, ~1 s at
  /// nx = 1000 on one core). Larger models are refused with a hint (forward Euler or CVODE).
  int max_states = 2000;
  void validate() const;  ///< throws InputError naming the field, value, rule and a hint
};

/// Φ, Γ and the input matrices of the exponential-Euler step for one (model, Δt).
struct ExpEulerMatrices {
  double dt = 0.0;          ///< Δt (s)
  Eigen::MatrixXd Phi;      ///< e^{AΔt}, nx × nx
  Eigen::MatrixXd Gamma;    ///< ∫₀^Δt e^{As} ds, nx × nx (s·units of x per unit of ẋ)
  Eigen::MatrixXd Gamma_v;  ///< Γ B_v, nx × lines
  Eigen::MatrixXd Gamma_u;  ///< Γ B_u, nx × (m + n)
};

/// Φ and Γ by the block exponential above. InputError when Δt is not a positive finite number
/// of seconds, when the model has more than options.max_states states, or when Φ or Γ is not
/// finite (an unstable A with so large a Δt that e^{AΔt} overflows).
ExpEulerMatrices exp_euler_matrices(const LureModel& model, double dt, const ExpEulerOptions& options = {});

/// The exponential-Euler simulator: immutable after construction, shareable by threads.
class ExpEulerSimulator final : public LaneSimulator {
 public:
  /// Computes Φ and Γ (exp_euler_matrices) and the sparse right-hand side; InputError as there.
  /// options.allow_unstable has no meaning here (the scheme has no step-size stability limit).
  ExpEulerSimulator(const LureModel& model, const EulerOptions& options,
                    const ExpEulerOptions& exp_options = {});
  ~ExpEulerSimulator() override;
  ExpEulerSimulator(ExpEulerSimulator&&) noexcept;
  ExpEulerSimulator& operator=(ExpEulerSimulator&&) noexcept;

  const char* scheme() const override { return "exp-euler"; }
  const ExpEulerMatrices& matrices() const { return matrices_; }

 private:
  void advance(const double* cur, double* next, EulerWorkspace& ws, int lanes) const override;
  long step_scratch_rows() const override;
  ExpEulerMatrices matrices_;
  std::unique_ptr<detail::SparseRows> rhs_;   // [A | B_v | B_u] acting on rows [x; v; μw]
  std::unique_ptr<detail::DenseRows> gamma_;  // x_{k+1} = x_k + Γ ẋ_k
};

}  // namespace nadir::sim
