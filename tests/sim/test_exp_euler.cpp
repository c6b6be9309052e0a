// Exponential Euler (exp_euler.hpp) against independent oracles:
//  - Φ = e^{AΔt} and Γ = ∫₀^Δt e^{As} ds against a long-double Taylor series and against an
//    eigendecomposition, on a random system, a stiff symmetric one, the stiff ieee9 at f_s = 50 Hz
//    and singular matrices (a nilpotent chain, the structural zero of a network);
//  - the simulator's step against the dense formula Φ x + Γ_v v + Γ_u μ w to rounding;
//  - the linear model against the exact zero-order-hold solution (to rounding) and against CVODE
//    (to CVODE's own error), at a step where forward Euler is unstable;
//  - first-order convergence of the Lur'e model against CVODE;
//  - determinism across thread counts and batch sizes, early stop;
//  - refusals: bad Δt, too many states, an overflowing exponential.
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <map>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "nadir/sim/case_io.hpp"
#include "nadir/sim/cvode.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/sim/euler.hpp"
#include "nadir/sim/exp_euler.hpp"
#include "nadir/sim/model.hpp"
#include "nadir/sim/scenarios.hpp"
#include "sim/lane_recorder.hpp"
#include "sim/test_cvode_models.hpp"

namespace nadir::sim {
namespace {

using testing::bit_equal;
using testing::random_source;
using testing::Record;

constexpr double kEps = std::numeric_limits<double>::epsilon();  // 2^-52

std::map<long, Record> run_all(const LureModel& md, const EulerOptions& opt, const ScenarioSource& src,
                               const std::vector<LaneJob>& jobs, std::function<long(long)> stop_at = {}) {
  return testing::run_all(ExpEulerSimulator(md, opt), src, jobs, std::move(stop_at));
}

LureModel ieee9(double f_s) {
  Case c = builtin_case("ieee9");
  apply_setting(c, "f_s", f_s);
  return build_model(c).model;
}

double inf_norm(const Eigen::MatrixXd& a) { return a.cwiseAbs().rowwise().sum().maxCoeff(); }

// Φ and Γ by their Taylor series in long double (64-bit mantissa): Φ = Σ (AΔt)^k / k!,
// Γ = Δt Σ (AΔt)^k / (k+1)!, summed until the terms fall below 1e-40 of the sum. Only for
// ‖AΔt‖ ≲ 1, where the series does not cancel.
void series_reference(const Eigen::MatrixXd& A, double dt, Eigen::MatrixXd& Phi, Eigen::MatrixXd& Gamma) {
  using ML = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const long n = A.rows();
  const ML Adt = A.cast<long double>() * static_cast<long double>(dt);
  ML term = ML::Identity(n, n);  // (AΔt)^k / k!
  ML phi = ML::Identity(n, n);
  ML gam = ML::Identity(n, n);   // Σ (AΔt)^k / (k+1)!
  for (int k = 1; k < 200; ++k) {
    term = (term * Adt) / static_cast<long double>(k);
    phi += term;
    const ML g = term / static_cast<long double>(k + 1);
    gam += g;
    if (term.cwiseAbs().maxCoeff() < 1e-40L) break;
  }
  Phi = phi.cast<double>();
  Gamma = (gam * static_cast<long double>(dt)).cast<double>();
}

// φ₁(λ)·Δt = (e^{λΔt} − 1)/λ. For |λΔt| < 1/2 by its Taylor series Δt·Σ z^k/(k+1)! (30 terms:
// the remainder is below 2^-30/31!), where e^z − 1 would lose digits to cancellation; beyond,
// the closed form loses at most a few ulps.
std::complex<double> phi1_dt(std::complex<double> l, double dt) {
  const std::complex<double> z = l * dt;
  if (std::abs(z) >= 0.5) return (std::exp(z) - 1.0) / l;
  std::complex<double> term = 1.0, sum = 1.0;
  for (int k = 1; k < 30; ++k) {
    term *= z / static_cast<double>(k + 1);
    sum += term;
  }
  return dt * sum;
}

// Φ and Γ by the eigendecomposition A = V Λ V⁻¹ (A diagonalisable); cond = ‖V‖·‖V⁻¹‖.
double eig_reference(const Eigen::MatrixXd& A, double dt, Eigen::MatrixXd& Phi, Eigen::MatrixXd& Gamma) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A);
  const Eigen::MatrixXcd V = es.eigenvectors();
  const Eigen::MatrixXcd Vi = V.inverse();
  const Eigen::VectorXcd l = es.eigenvalues();
  Eigen::VectorXcd e(l.size()), g(l.size());
  for (Eigen::Index i = 0; i < l.size(); ++i) {
    e[i] = std::exp(l[i] * dt);
    g[i] = phi1_dt(l[i], dt);
  }
  Phi = (V * e.asDiagonal() * Vi).real();
  Gamma = (V * g.asDiagonal() * Vi).real();
  return V.cwiseAbs().rowwise().sum().maxCoeff() * Vi.cwiseAbs().rowwise().sum().maxCoeff();
}

// Tolerance of the block exponential. Eigen's Padé-13 (Higham 2005) is designed for a backward
// error ≤ 2^-53 after scaling by 2^-s; evaluating it (6 products and one LU solve of order 2nx)
// and undoing the scaling (s squarings, each at most doubling the relative error so far and
// adding 2nx·u of its own) gives a forward error of about (8 + s)·2nx·u·2^s·‖·‖ in the worst case
// for a normal matrix, s = max(0, ⌈log₂(‖M‖₁/5.37)⌉). A factor 4 covers the norms' mismatch.
double exp_tolerance(const LureModel& md, double dt) {
  const double norm1 = (md.A * dt).cwiseAbs().colwise().sum().maxCoeff() + dt;
  const int s = std::max(0, static_cast<int>(std::ceil(std::log2(norm1 / 5.37))));
  return 4.0 * (8 + s) * 2.0 * md.nx * 0.5 * kEps * std::ldexp(1.0, s);
}

void expect_matrices_near(const LureModel& md, double dt, const Eigen::MatrixXd& Phi_ref,
                          const Eigen::MatrixXd& Gamma_ref, double tol, const char* label) {
  const ExpEulerMatrices m = exp_euler_matrices(md, dt);
  const double ePhi = inf_norm(m.Phi - Phi_ref) / std::max(1.0, inf_norm(Phi_ref));
  const double eGam = inf_norm(m.Gamma - Gamma_ref) / inf_norm(Gamma_ref);
  std::printf("  [%s, dt %g] ‖Φ − ref‖/‖Φ‖ = %.2e, ‖Γ − ref‖/‖Γ‖ = %.2e, tolerance %.2e\n", label, dt, ePhi,
              eGam, tol);
  EXPECT_LE(ePhi, tol) << label;
  EXPECT_LE(eGam, tol) << label;
  // Γ_v, Γ_u are Γ times B (one product each).
  EXPECT_LE(inf_norm(m.Gamma_v - m.Gamma * md.B_v), 4 * md.nx * kEps * inf_norm(m.Gamma) * inf_norm(md.B_v));
  EXPECT_LE(inf_norm(m.Gamma_u - m.Gamma * md.B_u), 4 * md.nx * kEps * inf_norm(m.Gamma) * inf_norm(md.B_u));
}

TEST(ExpEulerMatrices, MatchTheTaylorSeriesOnARandomSystem) {
  const LureModel md = testing::random_stable(6, 2, 3, 11);
  for (double dt : {0.01, 0.1, 0.5}) {
    Eigen::MatrixXd Phi, Gamma;
    series_reference(md.A, dt, Phi, Gamma);
    expect_matrices_near(md, dt, Phi, Gamma, exp_tolerance(md, dt), "random 6-state, series");
  }
}

TEST(ExpEulerMatrices, MatchTheEigendecompositionOfAStiffSymmetricSystem) {
  // λ ∈ [−1000, −0.1]: at Δt = 0.05 the fastest mode is e^{−50} in Φ (forward Euler would need
  // Δt < 2 ms). A symmetric: orthogonal eigenvectors, so the reference is accurate to ~nx·u.
  const LureModel md = testing::random_stable(6, 2, 3, 5, /*stiff=*/true);
  for (double dt : {0.001, 0.05, 1.0}) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(md.A);
    const Eigen::MatrixXd& V = es.eigenvectors();
    Eigen::VectorXd e(md.nx), g(md.nx);
    for (int i = 0; i < md.nx; ++i) {
      e[i] = std::exp(es.eigenvalues()[i] * dt);
      g[i] = phi1_dt(es.eigenvalues()[i], dt).real();
    }
    const Eigen::MatrixXd Phi = V * e.asDiagonal() * V.transpose();
    const Eigen::MatrixXd Gamma = V * g.asDiagonal() * V.transpose();
    expect_matrices_near(md, dt, Phi, Gamma, exp_tolerance(md, dt) + 16 * md.nx * kEps, "stiff symmetric, eig");
  }
}

TEST(ExpEulerMatrices, MatchTheEigendecompositionOfStiffIeee9) {
  // ieee9 at f_s = 50 Hz: load-bus eigenvalues down to −539/s (forward Euler needs Δt < 3.7 ms),
  // the structural zero, lightly damped electromechanical pairs. Not symmetric: the reference's
  // own error scales with cond(V), added to the tolerance.
  const LureModel md = ieee9(50.0);
  for (double dt : {0.001, 0.005, 0.02}) {
    Eigen::MatrixXd Phi, Gamma;
    const double cond = eig_reference(md.A, dt, Phi, Gamma);
    expect_matrices_near(md, dt, Phi, Gamma, exp_tolerance(md, dt) + 16 * md.nx * cond * kEps, "ieee9 f_s=50, eig");
  }
}

TEST(ExpEulerMatrices, ExactForASingularNilpotentChain) {
  // ẋ₁ = x₂, ẋ₂ = x₃, ẋ₃ = u: A is nilpotent (A³ = 0, every eigenvalue 0, not diagonalisable),
  // so Φ = I + AΔt + A²Δt²/2 and Γ = IΔt + AΔt²/2 + A²Δt³/6 exactly. No A⁻¹ exists.
  LureModel md;
  md.name = "chain";
  md.nx = 3;
  md.m = 1;
  md.lines = 0;
  md.A = Eigen::MatrixXd::Zero(3, 3);
  md.A(0, 1) = 1.0;
  md.A(1, 2) = 1.0;
  md.B_v = Eigen::MatrixXd::Zero(3, 0);
  md.B_u = Eigen::MatrixXd::Zero(3, 1);
  md.B_u(2, 0) = 1.0;
  for (double dt : {0.005, 0.5, 3.0}) {
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(3, 3), A2 = md.A * md.A;
    const Eigen::MatrixXd Phi = I + md.A * dt + A2 * (dt * dt / 2);
    const Eigen::MatrixXd Gamma = I * dt + md.A * (dt * dt / 2) + A2 * (dt * dt * dt / 6);
    const ExpEulerMatrices m = exp_euler_matrices(md, dt);
    EXPECT_LE(inf_norm(m.Phi - Phi), 8 * kEps * inf_norm(Phi)) << dt;
    EXPECT_LE(inf_norm(m.Gamma - Gamma), 8 * kEps * inf_norm(Gamma)) << dt;
    // Γ_u: the held input's exact effect, [Δt³/6, Δt²/2, Δt].
    EXPECT_NEAR(m.Gamma_u(0, 0), dt * dt * dt / 6, 8 * kEps * dt * dt * dt);
    EXPECT_NEAR(m.Gamma_u(2, 0), dt, 8 * kEps * dt);
  }
}

TEST(ExpEulerMatrices, KeepTheStructuralZeroOfANetwork) {
  // A uniform angle shift v0 = [1; 0; 1; 0] is an equilibrium direction: A v0 = 0, hence
  // Φ v0 = v0 and Γ v0 = Δt v0 exactly (in exact arithmetic), whatever the stiffness.
  const LureModel md = ieee9(50.0);
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(md.nx);
  v0.head(md.m).setOnes();
  v0.segment(2 * md.m, md.n).setOnes();
  ASSERT_LE((md.A * v0).lpNorm<Eigen::Infinity>(), 1e-9);
  for (double dt : {0.005, 0.1}) {
    const ExpEulerMatrices m = exp_euler_matrices(md, dt);
    const double tol = exp_tolerance(md, dt);
    EXPECT_LE((m.Phi * v0 - v0).lpNorm<Eigen::Infinity>(), tol * inf_norm(m.Phi)) << dt;
    EXPECT_LE((m.Gamma * v0 - dt * v0).lpNorm<Eigen::Infinity>(), tol * inf_norm(m.Gamma)) << dt;
  }
}

TEST(ExpEulerMatrices, SatisfyPhiEqualsIdentityPlusGammaA) {
  // The simulator steps with x + Γ(Ax + …), i.e. with I + ΓA in place of Φ: the identity
  // e^{AΔt} = I + ∫₀^Δt e^{As} ds·A must hold for the computed pair to the exponential's accuracy
  // (times ‖Γ‖‖A‖, which the product's rounding adds).
  for (const LureModel& md : {ieee9(50.0), ieee9(10.0), testing::random_stable(6, 2, 3, 5, true)}) {
    for (double dt : {0.001, 0.005, 0.05}) {
      const ExpEulerMatrices m = exp_euler_matrices(md, dt);
      const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(md.nx, md.nx);
      const double scale = 1.0 + inf_norm(m.Gamma) * inf_norm(md.A);
      EXPECT_LE(inf_norm(m.Phi - (I + m.Gamma * md.A)), exp_tolerance(md, dt) * scale) << md.name << " dt " << dt;
    }
  }
}

TEST(ExpEulerSimulator, StepEqualsDenseFormulaToRounding) {
  // A 5-generator ring at 10 ms, ten times forward Euler's stability limit (0.98 ms), and a μ
  // large enough for the sine to matter.
  const LureModel md = testing::generator_ring(5);
  EulerOptions opt;
  opt.dt = 0.01;
  opt.steps = 400;
  opt.batch_size = 8;
  const auto src = random_source(md, opt.steps, 8, 5);
  std::vector<LaneJob> jobs;
  for (long i = 0; i < 8; ++i) jobs.push_back({i, 2.0 + i});
  const auto rec = run_all(md, opt, *src, jobs);
  const ExpEulerMatrices mx = exp_euler_matrices(md, opt.dt);
  const int nx = md.nx, nc = md.channels();
  double worst = 0.0;
  for (const auto& [job, r] : rec) {
    ASSERT_EQ(r.samples, opt.steps + 1);
    for (long k = 0; k < opt.steps; ++k) {
      Eigen::Map<const Eigen::VectorXd> x(r.x.data() + k * nx, nx);
      Eigen::Map<const Eigen::VectorXd> xn(r.x.data() + (k + 1) * nx, nx);
      Eigen::Map<const Eigen::VectorXd> w(r.w.data() + k * nc, nc);
      const Eigen::VectorXd z = md.C_z * x;
      Eigen::VectorXd v(md.lines);
      for (int l = 0; l < md.lines; ++l)
        v[l] = std::sin(md.phi_star[l] + z[l]) - std::sin(md.phi_star[l]) - std::cos(md.phi_star[l]) * z[l];
      const double mu = jobs[job].mu;
      const Eigen::VectorXd dense = mx.Phi * x + mx.Gamma_v * v + mx.Gamma_u * (mu * w);
      // The simulator forms x + Γ(Ax + B_v v + B_u μw): the two differ by (Φ − I − ΓA)x (the
      // exponential's accuracy, times |x|: the test above) and by the rounding of two sums of
      // ≤ 2nx + lines + channels products each, ≤ (2nx + lines + channels)·u times the sum of
      // the magnitudes of the terms; the sine kernel and std::sin differ by ≤ 4 ulp of |v| ≤ 2
      // per line, times |Γ_v|. All of it below 64·u times the magnitudes.
      const Eigen::VectorXd xdot_mag = md.A.cwiseAbs() * x.cwiseAbs() + md.B_v.cwiseAbs() * v.cwiseAbs() +
                                       md.B_u.cwiseAbs() * (mu * w).cwiseAbs();
      const Eigen::VectorXd mag = x.cwiseAbs() + mx.Gamma.cwiseAbs() * xdot_mag + mx.Phi.cwiseAbs() * x.cwiseAbs() +
                                  mx.Gamma_v.cwiseAbs() * Eigen::VectorXd::Constant(md.lines, 2.0) +
                                  mx.Gamma_u.cwiseAbs() * (mu * w).cwiseAbs();
      const double tol_exp = exp_tolerance(md, opt.dt) * (1.0 + inf_norm(mx.Gamma) * inf_norm(md.A));
      for (int i = 0; i < nx; ++i) {
        const double bound = 64 * 0.5 * kEps * mag[i] + tol_exp * x.lpNorm<Eigen::Infinity>();
        worst = std::max(worst, std::fabs(xn[i] - dense[i]) / bound);
        ASSERT_LE(std::fabs(xn[i] - dense[i]), bound) << "job " << job << " step " << k << " state " << i;
      }
    }
  }
  std::printf("  largest |step − dense formula| / bound = %.3f\n", worst);
}

// Samples of the exp-euler simulator for one job: column k = x_k.
Eigen::MatrixXd simulate_x(const LureModel& md, const EulerOptions& opt, const ScenarioSource& src, long scenario,
                           double mu) {
  const auto rec = run_all(md, opt, src, {{scenario, mu}});
  const Record& r = rec.at(0);
  EXPECT_EQ(r.samples, opt.steps + 1);
  return Eigen::Map<const Eigen::MatrixXd>(r.x.data(), md.nx, r.samples);
}

Eigen::MatrixXd cvode_x(const LureModel& md, const CvodeOptions& co, double dt, long N, double mu,
                        const std::vector<double>& w, long hold) {
  CvodeIntegrator cv(md, co);
  Eigen::MatrixXd X = Eigen::MatrixXd::Constant(md.nx, N + 1, std::nan(""));
  const CvodeResult res = cv.run(dt, N, mu, w, hold, [&](long k, std::span<const double> x) {
    for (int i = 0; i < md.nx; ++i) X(i, k) = x[i];
    return true;
  });
  EXPECT_EQ(res.status, CvodeStatus::kOk) << res.message;
  return X;
}

std::vector<double> fill_all(const ScenarioSource& src, long i) {
  std::vector<double> w(static_cast<std::size_t>(src.steps() * src.channels()));
  src.fill(i, 0, src.steps(), w);
  return w;
}

TEST(ExpEulerSimulator, LinearModelIsExactToRoundingAndMatchesCvodeWhereEulerIsUnstable) {
  // ieee9 at f_s = 50 Hz and Δt = 5 ms: forward Euler is unstable (spectral radius 1.697).
  // Linear model (v ≡ 0), w held 0.5 s, 20 s.
  const LureModel md = ieee9(50.0);
  EulerOptions opt;
  opt.dt = 0.005;
  opt.steps = 4000;
  opt.linear_only = true;
  EXPECT_THROW(EulerSimulator(md, opt), InputError);
  const long hold = 100;
  const auto src = random_source(md, opt.steps, 2, hold);
  const double mu = 0.5;
  const Eigen::MatrixXd X = simulate_x(md, opt, *src, 1, mu);
  const std::vector<double> w = fill_all(*src, 1);
  // (1) The exact zero-order-hold solution from an independent block exponential
  // exp([[A, B_u], [0, 0]]Δt) (tests/sim/test_cvode_models.hpp), stepped in double.
  const testing::ZohPropagator zoh(md, opt.dt);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(md.nx);
  double err_exact = 0.0, xmax = 0.0;
  for (long k = 0; k < opt.steps; ++k) {
    const Eigen::Map<const Eigen::VectorXd> wk(w.data() + k * md.channels(), md.channels());
    x = zoh.Phi * x + zoh.Gamma * (mu * wk);
    err_exact = std::max(err_exact, (X.col(k + 1) - x).lpNorm<Eigen::Infinity>());
    xmax = std::max(xmax, x.lpNorm<Eigen::Infinity>());
  }
  // The simulator's recursion is x ← (I + ΓA)x + Γ_u μw in effect, the oracle's x ← Φ'x + Γ'μw.
  // Per step they differ by dΦ·|x| + dΓ·μ (the two exponentials' computed difference) plus the
  // rounding of both, ≤ (2nx + channels)·u times the terms' magnitudes ≤ 64u·(1 + ‖|Γ||A|‖)·max|x|
  // + 64u·‖Γ_u‖μ. A difference made at one step is carried by Φ^j, ‖Φ^j‖ ≤ K
  // (stability_constant), so over N steps the error is at most N·K times the per-step one.
  const ExpEulerMatrices mx = exp_euler_matrices(md, opt.dt);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(md.nx, md.nx);
  const double dPhi = inf_norm(I + mx.Gamma * md.A - zoh.Phi), dGam = inf_norm(mx.Gamma_u - zoh.Gamma);
  const double K = testing::stability_constant(md, opt.dt, opt.steps);
  const double per_step = dPhi * xmax + dGam * mu +
                          64 * 0.5 * kEps * ((1.0 + inf_norm(mx.Gamma.cwiseAbs() * md.A.cwiseAbs())) * xmax +
                                             inf_norm(mx.Gamma_u) * mu);
  const double tol = static_cast<double>(opt.steps) * K * per_step;
  std::printf("  exact ZOH: max|x| = %.3g, max error = %.3g (%.0f u·max|x|), bound %.3g (propagators differ by "
              "%.2e in Φ, %.2e in Γ_u; K = %.3g)\n", xmax, err_exact, err_exact / (kEps * xmax), tol, dPhi, dGam, K);
  EXPECT_GT(xmax, 0.01);
  EXPECT_LE(err_exact, tol);
  // (2) CVODE at rtol 1e-10: docs/cvode.md measured its global error on exactly this model and
  // hold at 350·(rtol·max|x| + atol); exp-euler must agree with it to that level, i.e. it adds
  // nothing measurable to the reference's own error.
  CvodeOptions co;
  co.linear_only = true;
  const Eigen::MatrixXd C = cvode_x(md, co, opt.dt, opt.steps, mu, w, hold);
  const double err_cvode = (X - C).cwiseAbs().maxCoeff();
  std::printf("  CVODE rtol 1e-10: max|exp-euler − CVODE| = %.3g = %.1f·(rtol·max|x| + atol)\n", err_cvode,
              err_cvode / (co.rtol * xmax + co.atol));
  EXPECT_LE(err_cvode, 1000.0 * (co.rtol * xmax + co.atol));
}

// max over samples k·ratio (the grid of the coarsest step) of |f − f_ref| on the speeds C_y x.
double speed_error(const LureModel& md, const Eigen::MatrixXd& X, const Eigen::MatrixXd& Ref, long ratio_x,
                   long ratio_ref, long samples) {
  double e = 0.0;
  for (long j = 0; j < samples; ++j)
    e = std::max(e, (md.C_y * (X.col(j * ratio_x) - Ref.col(j * ratio_ref))).lpNorm<Eigen::Infinity>());
  return e;
}

TEST(ExpEulerSimulator, LureModelConvergesAtFirstOrderToCvode) {
  // ieee9 (f_s = 10 Hz) with the nonlinearity, at a μ that swings the line angles by ~0.4 rad,
  // w held 0.2 s in absolute time (the same process for every Δt), 10 s. Only the held v(z_k)
  // carries an error, O(Δt): the errors of the speeds at the common samples (every 40 ms) must
  // halve with Δt.
  const LureModel md = ieee9(10.0);
  const double T = 10.0, mu = 2.0, h = 0.2;
  const std::vector<double> dts = {0.04, 0.02, 0.01, 0.005, 0.0025};
  const double dt_ref = dts.back();
  const long N_ref = std::lround(T / dt_ref);
  RandomScenarioOptions ro;
  ro.seed = 3;
  ro.channels = md.channels();
  ro.steps = N_ref;
  ro.hold_steps = std::lround(h / dt_ref);
  const auto src_ref = make_random_scenarios(ro, 1);
  const std::vector<double> w_ref = fill_all(*src_ref, 0);
  CvodeOptions co;
  co.rtol = 1e-11;
  co.atol = 1e-13;
  const Eigen::MatrixXd C = cvode_x(md, co, dt_ref, N_ref, mu, w_ref, ro.hold_steps);
  const double zmax = (md.C_z * C).cwiseAbs().maxCoeff();
  std::printf("  max |z| on the CVODE trajectory: %.3f rad\n", zmax);
  EXPECT_GT(zmax, 0.2) << "the test must exercise the nonlinearity";
  std::vector<double> errs;
  for (double dt : dts) {
    EulerOptions opt;
    opt.dt = dt;
    opt.steps = std::lround(T / dt);
    ro.steps = opt.steps;
    ro.hold_steps = std::lround(h / dt);
    const auto src = make_random_scenarios(ro, 1);
    const Eigen::MatrixXd X = simulate_x(md, opt, *src, 0, mu);
    const long every = std::lround(dts.front() / dt), every_ref = std::lround(dts.front() / dt_ref);
    errs.push_back(speed_error(md, X, C, every, every_ref, std::lround(T / dts.front()) + 1));
  }
  // Least-squares slope of log err on log Δt.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < dts.size(); ++i) {
    const double a = std::log(dts[i]), b = std::log(errs[i]);
    sx += a, sy += b, sxx += a * a, sxy += a * b;
    std::printf("  dt %.4f: max speed error %.3e rad/s%s\n", dts[i], errs[i],
                i ? (" (ratio " + std::to_string(errs[i - 1] / errs[i]) + ")").c_str() : "");
  }
  const double n = static_cast<double>(dts.size());
  const double order = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  std::printf("  fitted order %.3f\n", order);
  // First order: the leading error term is C·Δt, the next O(Δt²) relative to it is at most a few
  // per cent over this range (ratios 2 ± 0.1 per halving).
  EXPECT_NEAR(order, 1.0, 0.1);
  for (std::size_t i = 1; i < errs.size(); ++i) EXPECT_LT(errs[i], errs[i - 1]);
}

TEST(ExpEulerSimulator, BitIdenticalForAnyThreadCountAndBatchSize) {
  const LureModel md = ieee9(50.0);  // 15 states: 2 full row panels of 6 and one of 3
  const long Q = 130;
  EulerOptions opt;
  opt.dt = 0.005;
  opt.steps = 300;
  const auto src = random_source(md, opt.steps, Q, 10);
  std::vector<LaneJob> jobs;
  for (long i = 0; i < Q; ++i) jobs.push_back({i, 0.5 + 0.01 * i});
  std::map<long, Record> reference;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    opt.batch_size = 1;
    reference = run_all(md, opt, *src, jobs);
  }
  for (int threads : {1, 2}) {
    // The dense product has one tile shape, but the sparse right-hand side's tiles differ: 16, 40
    // and 56 reach its narrower ones (2, 4 + 1 and 4 + 2 + 1 vectors), 64 and 128 its wide ones.
    for (int batch : {7, 64, 16, 40, 56, 128}) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
      opt.batch_size = batch;
      const auto rec = run_all(md, opt, *src, jobs);
      ASSERT_EQ(rec.size(), reference.size());
      for (const auto& [job, r] : rec) {
        EXPECT_TRUE(bit_equal(r.signals, reference.at(job).signals))
            << "threads " << threads << " batch " << batch << " job " << job;
        EXPECT_TRUE(bit_equal(r.x, reference.at(job).x));
      }
    }
  }
}

TEST(ExpEulerSimulator, EarlyStopCompactsWithoutChangingOtherLanes) {
  const LureModel md = testing::generator_ring(3);
  EulerOptions opt;
  opt.dt = 0.01;
  opt.steps = 200;
  opt.batch_size = 16;
  opt.check_interval = 3;
  const long Q = 40;
  const auto src = random_source(md, opt.steps, Q);
  std::vector<LaneJob> jobs;
  for (long i = 0; i < Q; ++i) jobs.push_back({i, 1.5});
  const auto full = run_all(md, opt, *src, jobs);
  auto stop_at = [](long job) { return job % 3 == 0 ? 1000L : 5 + 7 * (job % 11); };
  const auto part = run_all(md, opt, *src, jobs, stop_at);
  for (const auto& [job, r] : part) {
    const Record& f = full.at(job);
    if (stop_at(job) > opt.steps) {
      EXPECT_EQ(r.end, LaneEnd::kCompleted);
      EXPECT_TRUE(bit_equal(r.signals, f.signals)) << job;
    } else {
      EXPECT_EQ(r.end, LaneEnd::kDecided) << job;
      EXPECT_EQ(r.samples, ((stop_at(job) + 2) / 3) * 3) << job;
      const std::vector<double> prefix(f.signals.begin(), f.signals.begin() + r.signals.size());
      EXPECT_TRUE(bit_equal(r.signals, prefix)) << job;
    }
  }
}

TEST(ExpEulerSimulator, ZeroDisturbanceStaysExactlyAtTheEquilibrium) {
  const LureModel md = ieee9(50.0);
  EulerOptions opt;
  opt.dt = 0.02;
  opt.steps = 500;
  const auto src = random_source(md, opt.steps, 1);
  const auto rec = run_all(md, opt, *src, {{0, 0.0}});
  for (double x : rec.at(0).x) ASSERT_EQ(x, 0.0);
}

void expect_input_error(const std::function<void()>& f, std::initializer_list<const char*> fragments) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const char* frag : fragments) EXPECT_NE(msg.find(frag), std::string::npos) << msg;
  }
}

TEST(ExpEulerSimulator, RefusesBadStepsWithTheFieldAndAHint) {
  const LureModel md = testing::generator_ring(3);
  for (double dt : {0.0, -0.005, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EulerOptions opt;
    opt.dt = dt;
    opt.steps = 10;
    expect_input_error([&] { ExpEulerSimulator sim(md, opt); }, {"dt", "positive"});
    expect_input_error([&] { (void)exp_euler_matrices(md, dt); }, {"dt", "positive", "--dt"});
  }
}

TEST(ExpEulerSimulator, RefusesTooManyStatesBeforeAnyDenseWork) {
  // nx = 2001 > the default limit: refused from the dimensions alone (A is all zeros here; the
  // exponential of order 4002 is never attempted).
  LureModel big;
  big.name = "big";
  big.nx = 2001;
  big.A = Eigen::MatrixXd::Zero(big.nx, big.nx);
  expect_input_error([&] { (void)exp_euler_matrices(big, 0.005); },
                     {"2001 states", "limit of 2000", "--integrator euler", "cvode"});
  // The limit is an option (with a range).
  ExpEulerOptions small;
  small.max_states = 10;
  expect_input_error([&] { (void)exp_euler_matrices(testing::generator_ring(5), 0.005, small); },
                     {"15 states", "limit of 10"});
  small.max_states = 0;
  expect_input_error([&] { (void)exp_euler_matrices(testing::generator_ring(5), 0.005, small); },
                     {"max_states", "1 … 20000"});
}

TEST(ExpEulerSimulator, RefusesAStepWhoseExponentialOverflows) {
  // An unstable mode λ = +50/s over Δt = 100 s: e^{5000} overflows.
  LureModel md = testing::random_stable(3, 1, 1, 2);
  md.A += (50.0 - md.A.eigenvalues().real().maxCoeff()) * Eigen::MatrixXd::Identity(3, 3);
  expect_input_error([&] { (void)exp_euler_matrices(md, 100.0); }, {"not finite", "--dt"});
}

}  // namespace
}  // namespace nadir::sim
