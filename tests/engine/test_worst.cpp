// Worst case: ℓ1 gains against brute force, the sine residual bound against sampling, the
// certificates against closed forms on the SMIB, μ_cert ≤ μ_fals, linear certificate ==
// falsifier on the linearised model, witnesses that really violate, and the structural spec
// evaluator against the STL library's own offline evaluator.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "../../engine/src/worst_internal.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/worst.hpp"
#include "nadir/sim/impulse.hpp"
#include "nadir/stl/evaluate.hpp"
#include "nadir/stl/program_view.hpp"
#include "nadir/stl/spec.hpp"

namespace nadir::engine {
namespace {

std::string write_spec(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "nadir_worst_" + name + ".stl";
  std::ofstream(path) << text;
  return path;
}

Problem make(const std::string& kase, double horizon, const std::string& spec = "uk", double zbar = 0.0,
             double hold = 0.0, std::vector<int> buses = {}) {
  ProblemOptions o;
  o.case_name = kase;
  o.horizon = horizon;
  o.scenarios = 1;
  o.spec = spec;
  if (zbar > 0) o.zbar = zbar;
  o.hold = hold;
  o.buses = std::move(buses);
  return make_problem(o);
}

// Forward (state-propagating) impulse response of z_ℓ or y_g to an input of channel c at step 0:
// an independent way to get the same coefficients as the row recursion of l1_bounds.
std::vector<double> forward_response(const sim::LureModel& md, double dt, const Eigen::RowVectorXd& out,
                                     const Eigen::VectorXd& b, long n) {
  const Eigen::MatrixXd Ab = Eigen::MatrixXd::Identity(md.nx, md.nx) + dt * md.A;
  std::vector<double> r;  // r[i] = out·x_{i+1} after x_1 = dt·b
  Eigen::VectorXd x = dt * b;
  for (long i = 0; i < n; ++i) {
    r.push_back(out.dot(x));
    x = Ab * x;
  }
  return r;
}

TEST(Impulse, GainsEqualBruteForceMaximumOverEverySignSequence) {
  // N = 10 steps of the SMIB, one channel: the worst case of o(k) over all 2^10 sequences in
  // {−1, 1} (the vertices of the box, where a linear function attains its maximum) must equal
  // γ(k) up to rounding (10 terms of size ≤ 1: 1e-14 relative), with hold 1 and hold 3.
  const Problem pb = make("smib", 5.0, "uk", 1.0);
  const auto& md = pb.build.model;
  for (long H : {1L, 3L}) {
    sim::ImpulseOptions io;
    io.dt = pb.dt;
    io.hold_steps = H;
    const long N = 10;
    for (int which = 0; which < 2; ++which) {
      sim::OutputFunctional f;
      f.r0 = which == 0 ? Eigen::VectorXd(md.C_z.row(0).transpose()) : Eigen::VectorXd(md.C_y.row(0).transpose());
      f.r1 = which == 0 ? Eigen::VectorXd::Zero(md.nx) : Eigen::VectorXd(0.7 * md.C_y.row(0).transpose());
      const sim::ImpulseBounds b = sim::l1_bounds(md, io, f, 0, N - 1);
      const Eigen::MatrixXd Ab = Eigen::MatrixXd::Identity(md.nx, md.nx) + pb.dt * md.A;
      for (long k = 0; k < N; ++k) {
        double worst = 0.0;
        for (int mask = 0; mask < (1 << N); ++mask) {
          Eigen::VectorXd x = Eigen::VectorXd::Zero(md.nx), x1;
          double wk = 0.0;
          for (long j = 0; j <= k; ++j) {
            const double w = ((mask >> (j / H)) & 1) ? 1.0 : -1.0;
            if (j == k) wk = w;
            x1 = Ab * x + pb.dt * md.B_u.col(0) * w;
            if (j < k) x = x1;
          }
          const double o = f.r0.dot(x) + f.r1.dot(x1);
          (void)wk;
          worst = std::max(worst, std::fabs(o));
        }
        EXPECT_NEAR(b.gamma_u[static_cast<std::size_t>(k)], worst, 1e-13 * std::max(1.0, worst))
            << "hold " << H << " output " << which << " k " << k;
      }
      // The sign pattern attains −γ(k) exactly (it is one of the vertices).
      const long k = N - 2;
      const std::vector<double> w = sim::worst_sign_pattern(md, io, f, k, N);
      Eigen::VectorXd x = Eigen::VectorXd::Zero(md.nx), x1 = x;
      for (long j = 0; j <= k; ++j) {
        x1 = Ab * x + pb.dt * md.B_u.col(0) * w[static_cast<std::size_t>(j)];
        if (j < k) x = x1;
      }
      EXPECT_NEAR(f.r0.dot(x) + f.r1.dot(x1), -b.gamma_u[static_cast<std::size_t>(k)], 1e-13);
      for (long j = 0; j < N; ++j) EXPECT_LE(std::fabs(w[static_cast<std::size_t>(j)]), 1.0);
    }
  }
}

TEST(Impulse, HeldGainsMatchForwardResponseOnIeee9) {
  // ieee9, hold 4, two channels: γ(k) from the row recursion against block sums of the forward
  // impulse responses (one per channel), every k of 60 steps. Tolerance: sums of 60 terms, 1e-12.
  const Problem pb = make("ieee9", 0.3);
  const auto& md = pb.build.model;
  sim::ImpulseOptions io;
  io.dt = pb.dt;
  io.hold_steps = 4;
  io.channels = {1, 5};
  sim::OutputFunctional f;
  f.r0 = md.C_y.row(2).transpose();
  const long N = 60;
  const auto b = sim::l1_bounds(md, io, f, 10, N - 1);
  std::vector<std::vector<double>> resp;
  for (int c : io.channels) resp.push_back(forward_response(md, pb.dt, f.r0.transpose(), md.B_u.col(c), N));
  for (long k = 10; k < N; ++k) {
    double g = 0.0;
    for (const auto& r : resp)
      for (long blk = 0; blk * 4 < k; ++blk) {
        double s = 0.0;
        for (long j = blk * 4; j < std::min(k, blk * 4 + 4); ++j) s += r[static_cast<std::size_t>(k - 1 - j)];
        g += std::fabs(s);
      }
    EXPECT_NEAR(b.gamma_u[static_cast<std::size_t>(k - 10)], g, 1e-12 * std::max(1.0, g)) << k;
  }
}

TEST(Impulse, SignPatternAttainsTheGainInTheEngineSimulator) {
  // The engine's own Euler simulator (linearised) driven by the sign pattern of f_g at sample k
  // reaches f_g(k) − 50 = −γ(k) (per unit μ): the certificate's worst case is attained. The sum
  // has k terms of size ≤ γ, so rounding stays below 1e-12 relative.
  for (const char* kase : {"smib", "ieee9"}) {
    Problem pb = make(kase, std::string(kase) == "smib" ? 100.0 : 15.0);
    pb.check.euler.linear_only = true;
    const auto& md = pb.build.model;
    const int g = md.m - 1;
    const long k = pb.steps * 2 / 3;
    sim::ImpulseOptions io;
    io.dt = pb.dt;
    sim::OutputFunctional f;
    f.r0 = md.C_y.row(g).transpose() / (2 * std::numbers::pi);
    const auto b = sim::l1_bounds(md, io, f, k, k);
    const auto w = sim::worst_sign_pattern(md, io, f, k, pb.steps);
    VectorScenarios src(md.channels(), pb.steps, w);
    Checker checker(md, *pb.program, src, pb.check);
    const TrajectoryResult tr = simulate_trajectory(checker, {0, 1.0});
    EXPECT_NEAR(tr.trajectory.f[static_cast<std::size_t>(k * md.m + g)] - 50.0, -b.gamma_u[0], 1e-12 * b.gamma_u[0] + 1e-12) << kase;
  }
}

TEST(Impulse, SineResidualBoundIsTheMaximumOfTheResidual) {
  // Dense sampling (h = z̄/2e5) finds the maximum to within max|v'|·h ≤ 2h; the bound must be ≥
  // every sample and within 2h (+ its margin) of the sampled maximum.
  for (double phi : {0.0, 0.25, -0.7, 1.3}) {
    for (double zb : {0.1, 1.0, 1.5707963, 3.0}) {
      const double c = sim::sine_residual_bound(phi, zb);
      double mx = 0.0;
      const int n = 200000;
      for (int i = -n; i <= n; ++i) {
        const double z = zb * i / n;
        mx = std::max(mx, std::fabs(std::sin(phi + z) - std::sin(phi) - std::cos(phi) * z));
      }
      EXPECT_GE(c, mx) << phi << " " << zb;
      EXPECT_LE(c, mx + 2.0 * zb / n + 1e-12) << phi << " " << zb;
    }
  }
}

// The SMIB under an angle-only spec: closed forms from forward impulse responses.
struct SmibForms {
  double gamma_z = 0.0;  // max over k of Σ_i |z response to u|
  double gamma_v = 0.0;  // Σ_i |z response to v| at the last sample
};
SmibForms smib_forms(const Problem& pb) {
  const auto& md = pb.build.model;
  const long N = pb.steps;
  const auto ru = forward_response(md, pb.dt, md.C_z.row(0), md.B_u.col(0), N);
  const auto rv = forward_response(md, pb.dt, md.C_z.row(0), md.B_v.col(0), N);
  SmibForms s;
  double a = 0.0, b = 0.0;
  for (long i = 0; i < N; ++i) {
    a += std::fabs(ru[static_cast<std::size_t>(i)]);
    b += std::fabs(rv[static_cast<std::size_t>(i)]);
    s.gamma_z = std::max(s.gamma_z, a);
  }
  s.gamma_v = b;
  return s;
}

TEST(Certificate, SmibAngleSpecMatchesClosedForms) {
  // spec: always (zmax <= 1). Linear: μ = 1/γ_z exactly. Lur'e: μ = max over z̄' ≤ 1 of
  // min((z̄' − c(z̄')Γ_v)/γ_z, (1 − c(z̄')Γ_v)/γ_z) = max (z̄' − c Γ_v)/γ_z (z̄' ≤ 1), found here on a
  // grid of 20000 points: the certificate's search must come within 1e-4 relative of it and
  // never above the true maximum (grid max + slope bound·h).
  const std::string spec = write_spec("angle", "param zbar = 1\nangle := always[0s, 200s] (zmax <= zbar)\nspec := angle\n");
  const Problem pb = make("smib", 200.0, spec);
  const SmibForms s = smib_forms(pb);
  CertificateOptions co;
  co.model = CertificateModel::kLinear;
  const auto lin = certify(pb, co);
  EXPECT_TRUE(lin.exact);
  EXPECT_NEAR(lin.mu, 1.0 / s.gamma_z, 1e-8 / s.gamma_z);
  EXPECT_EQ(lin.binding.subformula, "angle");
  co.model = CertificateModel::kLure;
  const auto nl = certify(pb, co);
  const double phi = pb.build.model.phi_star[0];
  double best = 0.0;
  const int n = 20000;
  for (int i = 1; i <= n; ++i) {
    const double zb = 1.0 * i / n;
    best = std::max(best, (zb - sim::sine_residual_bound(phi, zb) * s.gamma_v) / s.gamma_z);
  }
  // d/dz̄' of (z̄' − cΓ)/γ is at most 1/γ: the grid misses at most h/γ.
  EXPECT_LE(nl.mu, best + (1.0 / n) / s.gamma_z);
  EXPECT_GE(nl.mu, best * (1 - 1e-4));
  EXPECT_LE(nl.mu, lin.mu);
  EXPECT_GT(nl.zbar, 0.0);
  EXPECT_LE(nl.zbar, 1.0);
}

TEST(Certificate, LinearCertificateEqualsFalsifierOnTheLinearisedModel) {
  // Both exact for the linear model: the certificate's min ratio and the threshold of the sign
  // pattern of its binding term (bracketed to 1e-7 relative). Tolerance 1e-6 relative.
  struct Case {
    const char* kase;
    double horizon;
    double zbar;
  };
  for (const Case& c : {Case{"smib", 300.0, 1.0}, Case{"ieee9", 15.0, 0.0}}) {
    const Problem pb = make(c.kase, c.horizon, "uk", c.zbar);
    CertificateOptions co;
    co.model = CertificateModel::kLinear;
    const auto cert = certify(pb, co);
    ASSERT_EQ(cert.status, CertificateStatus::kOk) << c.kase;
    EXPECT_TRUE(cert.exact);
    FalsifierOptions fo;
    fo.linear_only = true;
    fo.budget = 150;
    fo.adjoint_iterations = 1;
    const auto f = falsify(pb, fo);
    ASSERT_TRUE(f.found) << c.kase;
    EXPECT_NEAR(f.mu, cert.mu, 1e-6 * cert.mu) << c.kase << " binding " << cert.binding.subformula << " k " << cert.binding.sample
                                               << " line " << cert.binding.line << " g " << cert.binding.generator << " lo " << f.mu_feasible
                                               << " origin " << f.origin << " sims " << f.simulations << " falsified " << f.binding.subformula << " k " << f.binding.sample;
    EXPECT_FALSE(f.verdict.feasible);
    EXPECT_LE(f.simulations, fo.budget + 2);
  }
}

TEST(Certificate, LureBoundNeverExceedsFalsifierAndWitnessesReallyViolate) {
  struct Case {
    const char* kase;
    double horizon;
    std::string spec;
    double zbar;
    double hold;
    std::vector<int> buses;
  };
  const std::string angle_or =
      write_spec("or", "param zbar = 1\nband := always[0s, 20s] (f >= 49.5 and f <= 50.5)\n"
                       "late := eventually[10s, 20s] (abs(f - 50) <= 0.05)\n"
                       "spec := (band or always[0s, 5s] (zmax <= 0.2)) and late and always[0s, 30s] (zmax <= zbar)\n");
  const std::vector<Case> cases = {
      {"smib", 400.0, "uk", 1.0, 0.0, {}},
      {"smib", 200.0, "uk", 0.6, 1.0, {}},
      {"smib", 30.0, angle_or, 0.0, 0.0, {}},
      {"ieee9", 12.0, "uk", 0.0, 0.0, {}},
      {"ieee9", 12.0, "uk", 0.0, 0.05, {2, 5, 7}},
  };
  for (const Case& c : cases) {
    const Problem pb = make(c.kase, c.horizon, c.spec, c.zbar, c.hold, c.buses);
    CertificateOptions co;
    co.model = CertificateModel::kLinear;
    const auto lin = certify(pb, co);
    co.model = CertificateModel::kLure;
    co.zbar_grid = 16;
    co.zbar_refine = 10;
    const auto nl = certify(pb, co);
    FalsifierOptions fo;
    fo.budget = 120;
    fo.seed = 3;
    const auto f = falsify(pb, fo);
    ASSERT_TRUE(f.found) << c.kase << " " << c.spec;
    EXPECT_LE(nl.mu, f.mu) << c.kase << " " << c.spec;
    EXPECT_LE(nl.mu, lin.mu) << c.kase << " " << c.spec;
    EXPECT_GT(nl.mu, 0.0) << c.kase << " " << c.spec;
    if (c.spec == angle_or) {
      EXPECT_FALSE(nl.strengthened.empty());
    }
    // Replay the witness with a fresh Checker: violated at μ_fals, feasible where it was seen so.
    VectorScenarios src(pb.build.model.channels(), pb.steps, f.witness);
    for (double w : f.witness) ASSERT_LE(std::fabs(w), 1.0);
    Checker checker(pb.build.model, *pb.program, src, pb.check);
    std::vector<sim::LaneJob> jobs{{0, f.mu}, {0, f.mu_feasible}, {0, nl.mu}};
    std::vector<CheckResult> res(jobs.size());
    checker.check(jobs, res);
    EXPECT_FALSE(res[0].feasible) << c.kase;
    EXPECT_TRUE(res[1].feasible) << c.kase;
    EXPECT_TRUE(res[2].feasible) << c.kase;  // the certificate covers the witness too
  }
}

TEST(Certificate, FalsifierIsDeterministicForASeed) {
  const Problem pb = make("smib", 200.0, "uk", 1.0);
  FalsifierOptions fo;
  fo.budget = 90;
  fo.seed = 9;
  const auto a = falsify(pb, fo), b = falsify(pb, fo);
  EXPECT_EQ(a.mu, b.mu);
  EXPECT_EQ(a.simulations, b.simulations);
  EXPECT_EQ(a.witness, b.witness);
}

TEST(Certificate, UndisturbedViolationIsReported) {
  const std::string spec = write_spec("bad", "spec := always[0s, 5s] (f >= 50.1)\n");
  const Problem pb = make("smib", 10.0, spec);
  const auto c = certify(pb, CertificateOptions{});
  EXPECT_EQ(c.status, CertificateStatus::kInfeasibleAtZero);
  EXPECT_EQ(c.mu, 0.0);
  FalsifierOptions fo;
  fo.budget = 70;
  const auto f = falsify(pb, fo);
  EXPECT_TRUE(f.found);
  EXPECT_EQ(f.mu, 0.0);
}

TEST(Certificate, BadOptionsNameTheField) {
  CertificateOptions co;
  co.zbar_grid = 0;
  try {
    co.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("zbar_grid"), std::string::npos);
  }
  FalsifierOptions fo;
  fo.budget = 3;
  EXPECT_THROW(fo.validate(), InputError);
}

TEST(WorstDag, StructuralEvaluatorAgreesWithOfflineEvaluator) {
  // Random signals (f, rocof, zmax) through specs with every operator; ρ from the DAG evaluator
  // fed exact predicate values must equal stl::evaluate bit for bit (same operations: min, max,
  // and the same affine sums), strict and truncated.
  const std::vector<std::string> specs = {
      "spec := always[0,5] (f >= 49.9) and eventually[2,6] (rocof <= 0.1)",
      "spec := (f >= 50 until[1,4] zmax <= 0.3) or not (eventually[0,3] always[1,2] (abs(rocof) <= 0.2))",
      "spec := not (f <= 50.05 until[0,3] (zmax >= 0.5 or f - rocof >= 49.95)) and always[0,2] (zmax <= 1)",
      "spec := eventually[0,8] (f >= 50.02) implies (zmax <= 0.4 until[2,2] f <= 50.1)",
  };
  const std::vector<std::string> names = {"f", "rocof", "zmax"};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (const auto& text : specs) {
    for (stl::EndMode end : {stl::EndMode::kStrict, stl::EndMode::kTruncate}) {
      stl::CompileOptions co;
      co.end = end;
      const stl::Spec sp = stl::parse_spec(text);
      const stl::Program prog = stl::Program::compile(sp, names, co);
      const long n = end == stl::EndMode::kStrict ? prog.horizon() + 1 : std::max(2L, prog.horizon() / 2);
      const stl::ProgramView v = stl::view(prog);
      for (int trial = 0; trial < 50; ++trial) {
        std::vector<double> sig(static_cast<std::size_t>(n) * 3);
        for (long k = 0; k < n; ++k) {
          sig[static_cast<std::size_t>(k * 3)] = 50 + 0.1 * U(rng);
          sig[static_cast<std::size_t>(k * 3 + 1)] = 0.3 * U(rng);
          sig[static_cast<std::size_t>(k * 3 + 2)] = 0.6 * std::fabs(U(rng));
        }
        const double ref = stl::evaluate(prog, sig, n, false).rho0;
        detail::DagEval dag(v, n - 1);
        const auto r = dag.run([&](int node, long lo, long hi, detail::Tagged* out) {
          const auto& p = v.preds[static_cast<std::size_t>(v.nodes[static_cast<std::size_t>(node)].pred)];
          for (long k = lo; k <= hi; ++k) {
            double val = p.c;
            for (std::size_t i = 0; i < p.signals.size(); ++i)
              val = val + p.weights[i] * sig[static_cast<std::size_t>(k * 3 + p.signals[i])];
            out[k - lo] = detail::Tagged{val, 0};
          }
        });
        EXPECT_EQ(r.v, ref) << text << " end " << static_cast<int>(end) << " trial " << trial;
      }
    }
  }
}

}  // namespace
}  // namespace nadir::engine
