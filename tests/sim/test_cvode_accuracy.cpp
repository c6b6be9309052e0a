// CVODE reference against independent oracles:
//  - the linear part (v ≡ 0) against the exact zero-order-hold solution by the matrix
//    exponential, for constant and piecewise-constant w, on SMIB, a random 6-state system and
//    a stiff random 6-state system, with the dense and the band linear solver;
//  - the nonlinear SMIB: error against a much tighter CVODE run falls with rtol at the rate
//    BDF theory predicts; without damping the energy is conserved; the nonlinear−linear gap
//    scales as μ²;
//  - the analytic Jacobian against central finite differences of the right-hand side.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "nadir/sim/cvode.hpp"
#include "sim/test_cvode_models.hpp"

namespace nadir::sim {
namespace {

using testing::random_stable;
using testing::smib;
using testing::held_uniform;
using testing::stability_constant;
using testing::ZohPropagator;

constexpr double kEps = std::numeric_limits<double>::epsilon();

struct Trajectory {
  CvodeResult result;
  Eigen::MatrixXd X;  // nx × (N + 1), column k = x(t_k)
};

Trajectory integrate(const LureModel& model, const CvodeOptions& options, double dt, long N,
                     double mu, const std::vector<double>& w, long hold) {
  CvodeIntegrator integrator(model, options);
  Trajectory out;
  out.X = Eigen::MatrixXd::Constant(model.nx, N + 1, std::nan(""));
  out.result = integrator.run(dt, N, mu, w, hold, [&](long k, std::span<const double> x) {
    for (int i = 0; i < model.nx; ++i) out.X(i, k) = x[i];
    return true;
  });
  return out;
}

/// Exact samples of ẋ = A x + B_u μ w(t), x(0) = 0, w piecewise constant on the grid.
Eigen::MatrixXd exact_linear(const LureModel& model, double dt, long N, double mu,
                             const std::vector<double>& w) {
  const ZohPropagator zoh(model, dt);
  const int ch = model.channels();
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(model.nx, N + 1);
  for (long k = 0; k < N; ++k) {
    const Eigen::Map<const Eigen::VectorXd> wk(w.data() + k * ch, ch);
    X.col(k + 1) = zoh.Phi * X.col(k) + zoh.Gamma * (mu * wk);
  }
  return X;
}


/// Decay rate α = −max Re λ(A) > 0 of a stable A.
double decay_rate(const LureModel& model) {
  return -model.A.eigenvalues().real().maxCoeff();
}

// Error bound of the linear tests, from rtol and atol.
//
// CVODE accepts a step only when its estimate of the local error has weighted RMS norm ≤ 1
// with weights 1/(rtol|x_i| + atol), hence |le_i| ≤ √nx·(rtol·X + atol) per step, X = max|x|.
// For a linear ODE the global error is exactly the sum of the local errors carried forward by
// the flow, e(t) = Σ_j e^{A(t − t_j)} le_j, with ‖e^{As}‖∞ ≤ K and decaying like e^{−α s}:
// errors older than a few decay times 1/α are forgotten. With the steps spread over [0, T] at
// density steps/T, Σ_j e^{−α(t − t_j)} ≈ (steps/T)/α, and never more than steps, so
//     |e|∞ ≤ K·√nx·(rtol·X + atol)·(1 + steps / max(1, αT)),
// the "1 +" for the interpolation that produces the sample (CVODE's interpolant on a step is
// as accurate as the step's local error). Factor 2 for the local error estimate being only
// asymptotically exact. The controller actually aims at 1/6 of the accepted limit (BIAS2 = 6
// in CVODE), which is further headroom that we do not count. The oracle itself adds rounding:
// N products with Φ, each ≤ 4·eps·‖Φ‖·|x|, carried forward by K: 4·K·N·eps·X.
double linear_error_bound(const LureModel& model, const CvodeOptions& options,
                          const CvodeResult& result, double dt, long N, double X) {
  const double K = stability_constant(model, dt, N);
  const double T = dt * static_cast<double>(N);
  const double alpha = decay_rate(model);
  const double tol = options.rtol * X + options.atol;
  const double steps_in_memory = static_cast<double>(result.steps) / std::max(1.0, alpha * T);
  return 2.0 * K * std::sqrt(double(model.nx)) * tol * (1.0 + steps_in_memory) +
         4.0 * K * static_cast<double>(N) * kEps * X;
}

struct LinearCase {
  const char* label;
  LureModel model;
  CvodeLinearSolver solver;
  long hold;  // steps between changes of w; N means constant w
};

void expect_matches_exponential(const LinearCase& c, double rtol) {
  const double dt = 0.01, mu = 0.5;
  const long N = 2000;  // 20 s: several decay times of every test system
  const auto w = held_uniform(c.model.channels(), N, c.hold, 7);
  CvodeOptions options;
  options.rtol = rtol;
  options.atol = rtol * 1e-2;
  options.linear_only = true;
  options.linear_solver = c.solver;
  const Trajectory got = integrate(c.model, options, dt, N, mu, w, c.hold);
  ASSERT_EQ(got.result.status, CvodeStatus::kOk) << got.result.message;
  ASSERT_EQ(got.result.samples, N + 1);
  EXPECT_EQ(got.result.segments, (N + c.hold - 1) / c.hold);
  const Eigen::MatrixXd exact = exact_linear(c.model, dt, N, mu, w);
  const double X = exact.cwiseAbs().maxCoeff();
  const double error = (got.X - exact).cwiseAbs().maxCoeff();
  const double bound = linear_error_bound(c.model, options, got.result, dt, N, X);
  std::printf("  [%s, %s, hold %ld, rtol %.0e] max|x| = %.3g, error = %.3g = %.2f·tol, "
              "bound = %.3g, steps = %ld, segments = %ld\n",
              c.label, std::string(to_string(c.solver)).c_str(), c.hold, rtol, X, error,
              error / (rtol * X + options.atol), bound, got.result.steps, got.result.segments);
  EXPECT_GT(X, 0.05) << "the test input must move the state";
  EXPECT_LE(error, bound);
}

TEST(CvodeLinearPart, MatchesMatrixExponentialForConstantW) {
  const LinearCase cases[] = {
      {"smib", smib(), CvodeLinearSolver::kDense, 2000},
      {"random6", random_stable(6, 3, 3, 42), CvodeLinearSolver::kDense, 2000},
      {"stiff6", random_stable(6, 3, 3, 43, true), CvodeLinearSolver::kDense, 2000},
      {"smib", smib(), CvodeLinearSolver::kSparse, 2000},
      {"random6", random_stable(6, 3, 3, 42), CvodeLinearSolver::kSparse, 2000},
      {"stiff6", random_stable(6, 3, 3, 43, true), CvodeLinearSolver::kSparse, 2000},
  };
  for (const auto& c : cases)
    for (double rtol : {1e-6, 1e-10}) expect_matches_exponential(c, rtol);
}

TEST(CvodeLinearPart, MatchesExactPiecewiseSolutionAcrossManyChangesOfW) {
  // Holds of 2 s, 0.2 s and one step (the docs/method.md §4 default h = Δt: a restart every step).
  for (long hold : {200L, 20L, 1L}) {
    const LinearCase cases[] = {
        {"smib", smib(), CvodeLinearSolver::kDense, hold},
        {"random6", random_stable(6, 3, 3, 42), CvodeLinearSolver::kDense, hold},
        {"stiff6", random_stable(6, 3, 3, 43, true), CvodeLinearSolver::kDense, hold},
        {"ring15", testing::generator_ring(5), CvodeLinearSolver::kSparse, hold},
        {"stiff6", random_stable(6, 3, 3, 43, true), CvodeLinearSolver::kSparse, hold},
    };
    for (const auto& c : cases) expect_matches_exponential(c, 1e-10);
  }
}

TEST(CvodeLinearPart, BandSolverMatchesMatrixExponential) {
  // A chain: tridiagonal A (bandwidths 1, 1), so the band Jacobian and LU are really narrow.
  LureModel chain;
  const int nx = 8;
  chain.name = "chain8";
  chain.nx = nx;
  chain.m = 2;
  chain.lines = nx - 1;
  chain.A = Eigen::MatrixXd::Zero(nx, nx);
  for (int i = 0; i < nx; ++i) {
    chain.A(i, i) = -2.0 - 0.1 * i;
    if (i > 0) chain.A(i, i - 1) = 0.9;
    if (i + 1 < nx) chain.A(i, i + 1) = 1.1;
  }
  chain.B_v = Eigen::MatrixXd::Zero(nx, nx - 1);
  chain.C_z = Eigen::MatrixXd::Zero(nx - 1, nx);
  for (int l = 0; l < nx - 1; ++l) {  // line l between states l and l+1
    chain.C_z(l, l) = 1.0;
    chain.C_z(l, l + 1) = -1.0;
    chain.B_v(l, l) = -0.5;
    chain.B_v(l + 1, l) = 0.5;
  }
  chain.B_u = Eigen::MatrixXd::Zero(nx, 2);
  chain.B_u(0, 0) = 1.0;
  chain.B_u(nx - 1, 1) = 1.0;
  chain.C_y = Eigen::MatrixXd::Identity(2, nx);
  chain.phi_star = Eigen::VectorXd::Constant(nx - 1, 0.3);
  {
    CvodeOptions options;
    options.linear_solver = CvodeLinearSolver::kBand;
    const CvodeIntegrator integrator(chain, options);
    EXPECT_EQ(integrator.upper_bandwidth(), 1);
    EXPECT_EQ(integrator.lower_bandwidth(), 1);
  }
  for (long hold : {2000L, 50L}) {
    expect_matches_exponential({"chain8", chain, CvodeLinearSolver::kBand, hold}, 1e-10);
    expect_matches_exponential({"smib", smib(), CvodeLinearSolver::kBand, hold}, 1e-10);
  }
}

TEST(CvodeLinearPart, WrongHoldHintStillStopsAtEveryChangeOfW) {
  // w changes every 7 steps and sometimes repeats a value, while the caller claims hold = 50:
  // the integrator must find the changes itself (and need no restart when a value repeats).
  const LureModel model = smib();
  const double dt = 0.01, mu = 0.8;
  const long N = 700;
  std::vector<double> w(N);
  long changes = 0;
  for (long k = 0; k < N; ++k) {
    const long block = k / 7;
    w[k] = (block % 3 == 2) ? w[k - 1] : std::sin(1.3 * static_cast<double>(block));
    if (k > 0 && w[k] != w[k - 1]) ++changes;
  }
  CvodeOptions options;
  options.linear_only = true;
  const Trajectory got = integrate(model, options, dt, N, mu, w, 50);
  ASSERT_EQ(got.result.status, CvodeStatus::kOk) << got.result.message;
  EXPECT_EQ(got.result.segments, changes + 1);
  const Eigen::MatrixXd exact = exact_linear(model, dt, N, mu, w);
  const double X = exact.cwiseAbs().maxCoeff();
  EXPECT_LE((got.X - exact).cwiseAbs().maxCoeff(),
            linear_error_bound(model, options, got.result, dt, N, X));
}

TEST(CvodeLinearPart, DenseAndSparseAgreeOnNonlinearGeneratorRing) {
  // KLU and the dense LU solve the same Newton systems on the same Jacobian (bit for bit, test
  // CvodeJacobian.SparseEqualsDenseBitForBit), so as for band below the trajectories differ only
  // through rounding amplified by step-size decisions, and both lie within the steps-based bound.
  const LureModel ring = testing::generator_ring(5);
  const double dt = 0.005, mu = 0.3;
  const long N = 2000;
  for (long hold : {100L, 1L}) {
    const auto w = held_uniform(ring.channels(), N, hold, 11);
    CvodeOptions dense;
    dense.linear_solver = CvodeLinearSolver::kDense;
    CvodeOptions sparse;
    sparse.linear_solver = CvodeLinearSolver::kSparse;
    const Trajectory a = integrate(ring, dense, dt, N, mu, w, hold);
    const Trajectory b = integrate(ring, sparse, dt, N, mu, w, hold);
    ASSERT_EQ(a.result.status, CvodeStatus::kOk) << a.result.message;
    ASSERT_EQ(b.result.status, CvodeStatus::kOk) << b.result.message;
    const double X = a.X.cwiseAbs().maxCoeff();
    const double diff = (a.X - b.X).cwiseAbs().maxCoeff();
    std::printf("  ring5 hold %ld dense vs sparse: max|x| = %.3g, max difference = %.3g "
                "(steps %ld / %ld)\n", hold, X, diff, a.result.steps, b.result.steps);
    const double tol = dense.rtol * X + dense.atol;
    EXPECT_LE(diff, 2.0 * 2.0 * std::sqrt(double(ring.nx)) * tol *
                        (1.0 + static_cast<double>(std::max(a.result.steps, b.result.steps))));
  }
}

TEST(CvodeLinearPart, DenseAndBandAgreeOnNonlinearGeneratorRing) {
  // Dense and band solve the same Newton systems (to rounding), so the trajectories differ only
  // through rounding-level differences amplified by step-size decisions: within tolerance.
  const LureModel ring = testing::generator_ring(5);
  const double dt = 0.005, mu = 0.3;
  const long N = 2000;
  const auto w = held_uniform(ring.channels(), N, 100, 11);
  CvodeOptions dense;
  dense.linear_solver = CvodeLinearSolver::kDense;
  CvodeOptions band;
  band.linear_solver = CvodeLinearSolver::kBand;
  const Trajectory a = integrate(ring, dense, dt, N, mu, w, 100);
  const Trajectory b = integrate(ring, band, dt, N, mu, w, 100);
  ASSERT_EQ(a.result.status, CvodeStatus::kOk) << a.result.message;
  ASSERT_EQ(b.result.status, CvodeStatus::kOk) << b.result.message;
  const double X = a.X.cwiseAbs().maxCoeff();
  const double diff = (a.X - b.X).cwiseAbs().maxCoeff();
  std::printf("  ring5 dense vs band: max|x| = %.3g, max difference = %.3g (steps %ld / %ld)\n",
              X, diff, a.result.steps, b.result.steps);
  // Both are within the steps-based bound of the truth (the ring has the structural zero mode,
  // so no decay is credited: αT := 1), hence within twice that of each other.
  const double tol = dense.rtol * X + dense.atol;
  EXPECT_LE(diff, 2.0 * 2.0 * std::sqrt(double(ring.nx)) * tol *
                      (1.0 + static_cast<double>(std::max(a.result.steps, b.result.steps))));
}

// ---- Nonlinear model ----

TEST(CvodeNonlinear, SmibErrorAgainstTighterRunFallsWithRtol) {
  // With error-per-step control and order q, steps scale as h ∝ tol^{1/(q+1)} and the global
  // error as (T/h)·tol ∝ tol^{q/(q+1)}: the fitted slope of log error vs log rtol must lie
  // between 1/2 (q = 1) and about 1 (q = 5 gives 5/6; tolerance proportionality can push it a
  // little above). Each 100× tighter rtol must then cut the error at least 100^{1/2} = 10×.
  const LureModel model = smib();
  const double dt = 0.01, mu = 0.5;
  const long N = 2000;
  const auto w = held_uniform(1, N, 100, 3);
  CvodeOptions reference;
  reference.rtol = 1e-13;
  reference.atol = 1e-15;
  const Trajectory ref = integrate(model, reference, dt, N, mu, w, 100);
  ASSERT_EQ(ref.result.status, CvodeStatus::kOk) << ref.result.message;
  const double rtols[] = {1e-4, 1e-6, 1e-8, 1e-10};
  std::vector<double> errors;
  for (double rtol : rtols) {
    CvodeOptions options;
    options.rtol = rtol;
    options.atol = rtol * 1e-2;
    const Trajectory got = integrate(model, options, dt, N, mu, w, 100);
    ASSERT_EQ(got.result.status, CvodeStatus::kOk) << got.result.message;
    errors.push_back((got.X - ref.X).cwiseAbs().maxCoeff());
    std::printf("  nonlinear smib rtol %.0e: error %.3g (steps %ld)\n", rtol, errors.back(),
                got.result.steps);
  }
  for (std::size_t i = 1; i < errors.size(); ++i) EXPECT_LE(errors[i], errors[i - 1] / 10.0);
  // Least-squares slope of log(error) against log(rtol).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(errors.size());
  for (std::size_t i = 0; i < errors.size(); ++i) {
    const double lx = std::log(rtols[i]), ly = std::log(errors[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  std::printf("  fitted order of error in rtol: %.3f\n", slope);
  EXPECT_GE(slope, 0.5);
  EXPECT_LE(slope, 1.3);
}

TEST(CvodeNonlinear, UndampedSmibConservesEnergyUnderConstantW) {
  // With D = 0 and constant input u = μw, H(x) = ½ M x₁² − (p + u)·x₀ − φ cos(δ* + x₀) is a
  // first integral of the original swing equation M δ̈ = p + u − φ sin δ, so any drift of H
  // along the Lur'e trajectory measures the integration error only (it would also expose a
  // wrong v(z)). Bound: |ΔH| ≤ |∇H|₁·|e|∞, and for a conservative system no local error decays,
  // so |e|∞ ≤ 2·√nx·steps·(rtol·X + atol) (all accepted local errors adding up, factor 2 as in
  // the linear bound).
  const testing::SmibConstants c;
  const LureModel model = smib(0.0);
  const double dt = 0.01, mu = 0.3, w0 = 0.7, u = mu * w0;
  const long N = 2000;
  const std::vector<double> w(N, w0);
  for (double rtol : {1e-6, 1e-10}) {
    CvodeOptions options;
    options.rtol = rtol;
    options.atol = rtol * 1e-2;
    const Trajectory got = integrate(model, options, dt, N, mu, w, N);
    ASSERT_EQ(got.result.status, CvodeStatus::kOk) << got.result.message;
    const double ds = c.delta_star();
    auto H = [&](double x0, double x1) {
      return 0.5 * c.M * x1 * x1 - (c.p + u) * x0 - c.phi * std::cos(ds + x0);
    };
    const double H0 = H(0.0, 0.0);
    double drift = 0.0, X = 0.0, grad = 0.0;
    for (long k = 0; k <= N; ++k) {
      const double x0 = got.X(0, k), x1 = got.X(1, k);
      drift = std::max(drift, std::abs(H(x0, x1) - H0));
      X = std::max({X, std::abs(x0), std::abs(x1)});
      grad = std::max(grad, std::abs(c.phi * std::sin(ds + x0) - c.p - u) + c.M * std::abs(x1));
    }
    const double bound = grad * 2.0 * std::sqrt(2.0) * static_cast<double>(got.result.steps) *
                         (rtol * X + options.atol);
    std::printf("  undamped smib rtol %.0e: swing max|x| = %.3g, energy drift %.3g, bound %.3g\n",
                rtol, X, drift, bound);
    EXPECT_GT(X, 0.3) << "the swing must be large enough to be nonlinear";
    EXPECT_LE(drift, bound);
  }
}

TEST(CvodeNonlinear, GapToLinearModelScalesAsMuSquared) {
  // v(z) = −½ sin φ*·z² + O(z³) and z = O(μ), so x_nonlinear − x_linear = μ²·d₂ + O(μ³): the
  // ratio of the gaps at 2μ and μ is 4 + O(μ), and its distance from 4 halves with μ. The
  // CVODE errors (≤ 1e-10·|x| ~ 1e-12) are far below the gaps (≥ 1e-6), see the other tests.
  const LureModel model = smib();
  const double dt = 0.01;
  const long N = 2000;
  const auto w = held_uniform(1, N, 100, 5);
  auto gap = [&](double mu) {
    CvodeOptions options;
    const Trajectory nonlinear = integrate(model, options, dt, N, mu, w, 100);
    options.linear_only = true;
    const Trajectory linear = integrate(model, options, dt, N, mu, w, 100);
    EXPECT_EQ(nonlinear.result.status, CvodeStatus::kOk);
    EXPECT_EQ(linear.result.status, CvodeStatus::kOk);
    return (nonlinear.X - linear.X).cwiseAbs().maxCoeff();
  };
  const double g1 = gap(0.005), g2 = gap(0.01), g4 = gap(0.02);
  const double r_small = g2 / g1, r_large = g4 / g2;
  std::printf("  gap ratios: %.4f (μ 0.005→0.01), %.4f (μ 0.01→0.02)\n", r_small, r_large);
  EXPECT_GT(g1, 1e-7);
  EXPECT_NEAR(r_small, 4.0, 0.1);
  EXPECT_NEAR(r_large, 4.0, 0.2);
  EXPECT_LT(std::abs(r_small - 4.0), 0.75 * std::abs(r_large - 4.0));
}

TEST(CvodeNonlinear, ZeroDisturbanceStaysAtEquilibrium) {
  // x = 0 is an equilibrium of the Lur'e form (v(0) = 0): with μ = 0 every sample is exactly 0.
  const LureModel model = smib();
  const long N = 100;
  const std::vector<double> w = held_uniform(1, N, 10, 1);
  const Trajectory got = integrate(model, CvodeOptions{}, 0.05, N, 0.0, w, 10);
  ASSERT_EQ(got.result.status, CvodeStatus::kOk) << got.result.message;
  EXPECT_EQ(got.X.cwiseAbs().maxCoeff(), 0.0);
}

// ---- Jacobian ----

// Central differences J_fd(:, j) = (f(x + h e_j) − f(x − h e_j)) / 2h. Error per entry:
// truncation (h²/6)·|∂³f_i/∂x_j³| ≤ (h²/6)·Σ_ℓ |B_v(i,ℓ)|·|C_z(ℓ,j)|³ (|v'''| = |cos(φ*+z)| ≤ 1),
// plus rounding: each f_i carries an error ≤ γ·eps·F_i, F_i = Σ_j|A_ij x_j| + Σ_ℓ|B_v(iℓ)||v_ℓ|
// + |b_i| + (line-angle terms), γ ≈ 4·(nx + lines) (the length of the sums), divided by h.
// h = eps^{1/3} balances the two. Safety factor 4 on the sum.
void expect_jacobian_matches_finite_differences(const LureModel& model, unsigned seed,
                                                CvodeLinearSolver solver) {
  CvodeOptions options;
  options.linear_solver = solver;
  const CvodeIntegrator integrator(model, options);
  const int nx = model.nx;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<double> b(nx), x(nx), xp(nx), xm(nx), fp(nx), fm(nx);
  for (double& v : b) v = uniform(rng);
  const double h = std::cbrt(kEps);
  const Eigen::MatrixXd absBv = model.B_v.cwiseAbs();
  const Eigen::MatrixXd absCz3 = model.C_z.cwiseAbs().array().cube().matrix();
  const Eigen::MatrixXd third = absBv * absCz3;  // nx × nx bound on |∂³f_i/∂x_j³|
  const double gamma = 4.0 * (nx + model.lines);
  for (int trial = 0; trial < 5; ++trial) {
    for (double& v : x) v = 1.5 * uniform(rng);
    Eigen::MatrixXd J(nx, nx);
    integrator.evaluate_jacobian(x, J);
    const Eigen::Map<const Eigen::VectorXd> xv(x.data(), nx);
    const Eigen::VectorXd z = model.C_z * xv;
    const Eigen::VectorXd F = model.A.cwiseAbs() * xv.cwiseAbs() +
                              absBv * (z.cwiseAbs() + Eigen::VectorXd::Ones(model.lines)) +
                              Eigen::Map<const Eigen::VectorXd>(b.data(), nx).cwiseAbs();
    for (int j = 0; j < nx; ++j) {
      xp = x;
      xm = x;
      xp[j] += h;
      xm[j] -= h;
      const double step = xp[j] - xm[j];  // the exactly representable 2h
      integrator.evaluate_rhs(xp, b, fp);
      integrator.evaluate_rhs(xm, b, fm);
      for (int i = 0; i < nx; ++i) {
        const double fd = (fp[i] - fm[i]) / step;
        const double tol = 4.0 * (h * h / 6.0 * third(i, j) + gamma * kEps * F(i) / h);
        EXPECT_NEAR(J(i, j), fd, tol) << model.name << " entry (" << i << ", " << j << ")";
      }
    }
  }
}

TEST(CvodeJacobian, EqualsFiniteDifferenceJacobianOfRhs) {
  for (auto solver : {CvodeLinearSolver::kDense, CvodeLinearSolver::kSparse}) {
    expect_jacobian_matches_finite_differences(smib(), 1, solver);
    expect_jacobian_matches_finite_differences(random_stable(6, 3, 3, 42), 2, solver);
    expect_jacobian_matches_finite_differences(testing::generator_ring(5), 3, solver);
  }
}

TEST(CvodeJacobian, SparseEqualsDenseBitForBit) {
  // The CSC callback adds the same products in the same order (line by line) as the dense one,
  // so J agrees exactly; off the pattern of A + B_v C_z + I the dense J is exactly zero.
  for (const LureModel& model : {testing::generator_ring(5), random_stable(6, 3, 3, 42)}) {
    CvodeOptions dense;
    dense.linear_solver = CvodeLinearSolver::kDense;
    const CvodeIntegrator d(model, dense);
    const CvodeIntegrator s(model, CvodeOptions{});
    ASSERT_EQ(s.options().linear_solver, CvodeLinearSolver::kSparse);
    const Eigen::MatrixXd pattern =
        model.A.cwiseAbs() + model.B_v.cwiseAbs() * model.C_z.cwiseAbs() +
        Eigen::MatrixXd::Identity(model.nx, model.nx);
    EXPECT_EQ(s.jacobian_nonzeros(), (pattern.array() != 0.0).count()) << model.name;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    std::vector<double> x(model.nx);
    Eigen::MatrixXd Jd(model.nx, model.nx), Js(model.nx, model.nx);
    for (int trial = 0; trial < 3; ++trial) {
      for (double& v : x) v = 1.5 * uniform(rng);
      d.evaluate_jacobian(x, Jd);
      s.evaluate_jacobian(x, Js);
      EXPECT_EQ((Jd - Js).cwiseAbs().maxCoeff(), 0.0) << model.name;
    }
  }
}

TEST(CvodeJacobian, IsAAtEquilibriumAndInLinearMode) {
  // At x = 0 the gains cos(φ*+0) − cos φ* vanish exactly; in linear mode J ≡ A for every x.
  const LureModel model = random_stable(6, 3, 3, 9);
  std::vector<double> x(6, 0.0);
  Eigen::MatrixXd J(6, 6);
  const CvodeIntegrator nonlinear(model, CvodeOptions{});
  nonlinear.evaluate_jacobian(x, J);
  EXPECT_EQ((J - model.A).cwiseAbs().maxCoeff(), 0.0);
  CvodeOptions linear;
  linear.linear_only = true;
  const CvodeIntegrator lin(model, linear);
  for (int i = 0; i < 6; ++i) x[i] = 0.3 * (i + 1);
  lin.evaluate_jacobian(x, J);
  EXPECT_EQ((J - model.A).cwiseAbs().maxCoeff(), 0.0);
}

TEST(CvodeRhs, MatchesTheSwingEquationOnSmib) {
  // The Lur'e right-hand side must be the original SMIB swing equation in deviation variables:
  // ẋ₀ = x₁, M ẋ₁ = p + u − φ sin(δ* + x₀) − D x₁ (here b = B_u u = [0, u/M]).
  const testing::SmibConstants c;
  const LureModel model = smib();
  const CvodeIntegrator integrator(model, CvodeOptions{});
  const double D = 1.2, u = 0.37;
  const std::vector<double> b = {0.0, u / c.M};
  std::vector<double> f(2);
  for (double x0 : {-1.2, -0.3, 1e-7, 0.4, 1.4}) {
    for (double x1 : {-0.5, 0.0, 0.8}) {
      const std::vector<double> x = {x0, x1};
      integrator.evaluate_rhs(x, b, f);
      const double f1 = (c.p + u - c.phi * std::sin(c.delta_star() + x0) - D * x1) / c.M;
      EXPECT_EQ(f[0], x1);
      // Both sides are O(1) sums of a few O(1) terms: a few ulps.
      EXPECT_NEAR(f[1], f1, 8.0 * kEps);
    }
  }
}

}  // namespace
}  // namespace nadir::sim
