// Forward-Euler stability check (stability.hpp).
#include "nadir/sim/stability.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include <Eigen/Eigenvalues>

#include "nadir/sim/error.hpp"

namespace nadir::sim {

EulerStability euler_stability(const LureModel& model, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", dt);
    throw InputError(std::string("time step dt = ") + buf + " s: must be a positive number, e.g. 0.005");
  }
  EulerStability s;
  s.dt = dt;
  const Eigen::Index nx = model.A.rows();
  if (nx == 0) {
    s.stable = true;
    s.max_stable_dt = std::numeric_limits<double>::infinity();
    return s;
  }
  // Structural zero: v0 = 1 on the angle states (δ_G then δ_L), 0 on speeds and governors.
  // A·v0 vanishes exactly when every row of K sums to zero, i.e. no bus is tied to a fixed
  // (infinite) bus; SMIB, tied to its infinite bus, has no such eigenvalue.
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(nx);
  const Eigen::Index m = model.m, n = model.n;
  if (2 * m + n <= nx) {
    v0.head(m).setOnes();
    v0.segment(2 * m, n).setOnes();
  }
  const double scale = model.A.cwiseAbs().rowwise().sum().maxCoeff();
  const bool has_zero = (model.A * v0).lpNorm<Eigen::Infinity>() <= 1e-12 * std::max(scale, 1.0);

  const Eigen::EigenSolver<Eigen::MatrixXd> es(model.A, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success) throw std::runtime_error("eigenvalue computation of A failed");
  const Eigen::VectorXcd lambda = es.eigenvalues();
  Eigen::Index skip = -1;
  if (has_zero) {
    lambda.cwiseAbs().minCoeff(&skip);
    s.structural_zero_excluded = true;
    s.excluded_eigenvalue_abs = std::abs(lambda(skip));
  }
  s.max_stable_dt = std::numeric_limits<double>::infinity();
  s.continuous_abscissa = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    if (i == skip) continue;
    const std::complex<double> l = lambda(i);
    const double rho = std::abs(1.0 + dt * l);
    if (rho > s.spectral_radius) {
      s.spectral_radius = rho;
      s.radius_eigenvalue = l;
    }
    s.continuous_abscissa = std::max(s.continuous_abscissa, l.real());
    const double bound = l.real() < 0.0 ? -2.0 * l.real() / std::norm(l) : 0.0;
    if (bound < s.max_stable_dt) {
      s.max_stable_dt = bound;
      s.dt_eigenvalue = l;
    }
  }
  s.stable = s.spectral_radius < 1.0;

  // The slowest-decaying mode and how much of its decay Euler keeps.
  s.decay_fraction = std::numeric_limits<double>::quiet_NaN();
  s.dt_for_90_percent = std::numeric_limits<double>::quiet_NaN();
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    if (i == skip) continue;
    if (lambda(i).real() == s.continuous_abscissa) {
      s.slowest_eigenvalue = std::complex<double>(lambda(i).real(), std::abs(lambda(i).imag()));
      break;
    }
  }
  const std::complex<double> l = s.slowest_eigenvalue;
  if (l.real() < 0.0) {
    s.euler_step_decay = std::abs(1.0 + dt * l);
    s.exact_step_decay = std::exp(l.real() * dt);
    s.decay_fraction = euler_decay_fraction(l, dt);
    if (s.decay_fraction >= 0.9) {
      s.dt_for_90_percent = dt;
    } else {
      // For small Δt the fraction is 1 + (Im²λ − Re²λ)·Δt/(2 Re λ) + O(Δt²) → 1: bisect on
      // (0, dt] for the largest step that keeps 90 %.
      double lo = 0.0, hi = dt;
      while (hi - lo > 1e-3 * hi) {
        const double mid = 0.5 * (lo + hi);
        (euler_decay_fraction(l, mid) >= 0.9 ? lo : hi) = mid;
      }
      s.dt_for_90_percent = lo;
    }
  }
  return s;
}

double euler_decay_fraction(std::complex<double> lambda, double dt) {
  if (!(lambda.real() < 0.0) || !(dt > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  // ln|1 + λΔt| = ½·log1p(2 Re λ Δt + |λ|² Δt²), accurate also when λΔt is tiny.
  const double x = 2.0 * lambda.real() * dt + std::norm(lambda) * dt * dt;
  return 0.5 * std::log1p(x) / (lambda.real() * dt);
}

}  // namespace nadir::sim
