#pragma once
// Forward-Euler stability of the Lur'e model's linear part (docs/method.md §3): x_{k+1} = (I + ΔtA)x_k
// is stable when |1 + Δtλ| < 1 for every eigenvalue λ of A except the structural zero of network
// models (eigenvector [1; 0; 1; 0]: a uniform angle shift, invisible in z and y).
// For λ with Re λ < 0, |1 + Δtλ| < 1 ⇔ Δt < −2 Re λ / |λ|², so the largest stable step is the
// minimum of that bound over the eigenvalues (and 0 when some Re λ ≥ 0).
#include <complex>

#include "nadir/sim/lure.hpp"

namespace nadir::sim {

struct EulerStability {
  double dt = 0.0;                      ///< the step checked, s
  double spectral_radius = 0.0;         ///< max |1 + Δtλ| over λ ≠ structural zero
  double max_stable_dt = 0.0;           ///< sup of stable steps, s (stable iff Δt < this); 0 if
                                        ///< A itself has an eigenvalue with Re λ ≥ 0
  bool stable = false;                  ///< spectral_radius < 1
  std::complex<double> radius_eigenvalue;  ///< λ attaining spectral_radius
  std::complex<double> dt_eigenvalue;      ///< λ attaining max_stable_dt
  bool structural_zero_excluded = false;   ///< A·[1;0;1;0] = 0 was detected and one λ ≈ 0 dropped
  double excluded_eigenvalue_abs = 0.0;    ///< |λ| of the dropped eigenvalue (rounding level)
  double continuous_abscissa = 0.0;        ///< max Re λ over the kept eigenvalues (< 0: A stable)

  // How well Euler reproduces the slowest-decaying mode (the λ attaining continuous_abscissa):
  // per step the exact solution decays by e^{Re λ·Δt}, Euler by |1 + λΔt|. decay_fraction is
  // ln|1 + λΔt| / (Re λ·Δt), the share of the true decay rate Euler keeps: 1 exact, < 1 too little
  // damping (Euler's error on an oscillatory mode), ≤ 0 no decay at all, > 1 over-damped (a real
  // mode). NaN when A has no mode with Re λ < 0.
  std::complex<double> slowest_eigenvalue;
  double euler_step_decay = 0.0;   ///< |1 + λΔt| of that mode
  double exact_step_decay = 0.0;   ///< e^{Re λ·Δt}
  double decay_fraction = 0.0;
  /// The largest Δt ≤ dt at which decay_fraction ≥ 0.9 (dt itself when it already is; found by
  /// bisection on the closed form above, to 1e-3 relative).
  double dt_for_90_percent = 0.0;
};

/// decay_fraction of one eigenvalue at step dt (see EulerStability).
double euler_decay_fraction(std::complex<double> lambda, double dt);

/// Eigenvalues of A (dense), structural zero detected from the model's layout and excluded.
/// InputError if dt is not a positive finite number.
EulerStability euler_stability(const LureModel& model, double dt);

}  // namespace nadir::sim
