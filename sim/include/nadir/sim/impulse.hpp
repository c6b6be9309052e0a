#pragma once
// Worst-case (ℓ1) gains of linear outputs of the fixed-step models, by a recursive impulse response
// (docs/worst-case.md). The forward-Euler model of docs/method.md §3 with x_0 = 0,
//
//   x_{k+1} = Ā x_k + B̄_v v_k + B̄_u μ w_k,   Ā = I + ΔtA, B̄_v = ΔtB_v, B̄_u = ΔtB_u,
//
// or the exponential-Euler model (exp_euler.hpp), the same recursion with Ā = Φ = e^{AΔt},
// B̄_v = Γ_v and B̄_u = Γ_u (ImpulseOptions::exponential),
// is linear in the two inputs (μw, v). A linear output o(k) = r0·x_k + r1·x_{k+1} (f_g and z_ℓ
// need only r0; rocof_g, a forward difference, needs r1) is therefore
//
//   o(k) = Σ_{i=0..k} p_i (B̄_u μ w_{k−i} + B̄_v v_{k−i}),   p_0 = r1, p_1 = r0 + r1Ā, p_{i+1} = p_i Ā,
//
// and its worst case over a box of inputs is the ℓ1 norm of the impulse-response row p_i B̄,
// attained by the sign pattern. With a hold of H steps, w is constant on the blocks
// [bH, bH+H) of absolute time, so the coefficients of one block add up before the absolute value.
// Cost: O(K·nx²) for the recursion plus O(K·channels) for the sums, for all samples k ≤ K at once
// (never an N × N matrix); with H > 1 the prefix sums of p_i B̄_u are kept (K × channels).
#include <atomic>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Dense>

#include "nadir/sim/exp_euler.hpp"
#include "nadir/sim/lure.hpp"

namespace nadir::sim {

/// o(k) = r0·x_k + r1·x_{k+1}; both of length nx (r1 may be empty: zero). With r1 ≠ 0 the output
/// reads the input of step k, so it exists for k ≤ N − 1 only.
struct OutputFunctional {
  Eigen::VectorXd r0;
  Eigen::VectorXd r1;
};

struct ImpulseOptions {
  double dt = 0.0;               ///< step Δt (s) > 0
  long hold_steps = 1;           ///< H ≥ 1: w constant over [bH, bH + H)
  std::vector<int> channels;     ///< disturbed channels of w (the others are 0); empty = all m + n
  int max_checkpoints = 2048;    ///< samples at which the v gains are kept (see ImpulseBounds)
  /// Null: forward Euler. Otherwise exp-euler's Φ, Γ_v, Γ_u at the same dt (computed once by the
  /// caller with exp_euler_matrices and shared by every output's bounds).
  std::shared_ptr<const ExpEulerMatrices> exponential;
  /// Polled every 4096 impulse samples: once set, l1_bounds and worst_sign_pattern throw
  /// core::Interrupted (nadir/core/error.hpp). Null: never stopped.
  const std::atomic<bool>* stop = nullptr;
  void validate(const LureModel& model) const;  ///< throws InputError naming the field
};

/// Gains of one output over the samples k_lo … k_hi.
struct ImpulseBounds {
  long k_lo = 0, k_hi = -1;
  /// gamma_u[k − k_lo] = max over held w with |w| ≤ 1 on the channels of |Σ_i p_i B̄_u w_{k−i}|:
  /// the exact worst case of the w part of o(k) per unit μ, attained by worst_sign_pattern().
  std::vector<double> gamma_u;
  double gamma_u_max = 0.0;      ///< max of gamma_u
  /// Samples c_0 < c_1 < … = k_hi; gamma_v[j·lines + ℓ] = Σ_{i ≤ c_j} |(p_i B̄_v)_ℓ|, the gain of
  /// the v_ℓ part of o(c_j) over |v_ℓ| ≤ 1 (v is not held). Non-decreasing in the sample, so the
  /// value at the first checkpoint ≥ k bounds the gain at k (checkpoint_of(k)).
  std::vector<long> checkpoints;
  std::vector<double> gamma_v;
  int lines = 0;
  /// Index j of the first checkpoint c_j ≥ k (k in [k_lo, k_hi]).
  std::size_t checkpoint_of(long k) const;
};

/// The gains of `out` for k in [k_lo, k_hi] (0 ≤ k_lo ≤ k_hi).
ImpulseBounds l1_bounds(const LureModel& model, const ImpulseOptions& options,
                        const OutputFunctional& out, long k_lo, long k_hi);

/// The disturbance w (steps × channels, row-major, values in {−1, 0, 1}, held, 0 on inactive
/// channels and after sample k) that minimises the w part of o(k): it equals −gamma_u(k) per unit
/// μ for the linear model. Requires 0 ≤ k < steps (k ≤ steps − 1; with r1 ≠ 0, k ≤ steps − 1 too).
std::vector<double> worst_sign_pattern(const LureModel& model, const ImpulseOptions& options,
                                       const OutputFunctional& out, long k, long steps);

/// c(z̄) = max over |z| ≤ z̄ of |sin(φ + z) − sin φ − cos φ · z|, the bound on one entry of the
/// Lur'e nonlinearity v when the line-angle deviation stays within z̄. Closed form: v(0) = 0 and
/// v'(z) = cos(φ + z) − cos φ vanishes only at z = 0 and z = −2φ + 2πn, so the maximum of |v| is
/// at ±z̄ or at such a critical point inside [−z̄, z̄]. Returned with a relative margin of 1e-12
/// and an absolute one of 1e-14 (the simulator's own sine and subtractions round at ~1e-16).
double sine_residual_bound(double phi, double zbar);

}  // namespace nadir::sim
