// CVODE reference: options, statuses, sampling, early stop, failures as statuses, determinism.
// Accuracy against independent oracles is in test_cvode_accuracy.cpp.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "nadir/sim/cvode.hpp"
#include "nadir/sim/error.hpp"
#include "sim/test_cvode_models.hpp"

namespace nadir::sim {
namespace {

using testing::smib;

std::vector<double> square_wave(long N, long half_period) {
  std::vector<double> w(N);
  for (long k = 0; k < N; ++k) w[k] = ((k / half_period) % 2 == 0) ? 1.0 : -0.5;
  return w;
}

std::string thrown_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CvodeOptions, DefaultsAreValidAndTight) {
  const CvodeOptions options;
  EXPECT_NO_THROW(options.validate());
  EXPECT_LE(options.rtol, 1e-10);
  EXPECT_EQ(options.linear_solver, CvodeLinearSolver::kSparse);
  EXPECT_FALSE(options.linear_only);
}

TEST(CvodeOptions, ValidateNamesFieldValueAndRule) {
  CvodeOptions o;
  o.rtol = 0.0;
  std::string m = thrown_message([&] { o.validate(); });
  EXPECT_NE(m.find("rtol"), std::string::npos) << m;
  EXPECT_NE(m.find("1e-14"), std::string::npos) << m;
  o = CvodeOptions{};
  o.rtol = std::nan("");
  EXPECT_THROW(o.validate(), InputError);
  o = CvodeOptions{};
  o.atol = 0.0;
  m = thrown_message([&] { o.validate(); });
  EXPECT_NE(m.find("atol = 0"), std::string::npos) << m;
  o = CvodeOptions{};
  o.max_num_steps = 0;
  m = thrown_message([&] { o.validate(); });
  EXPECT_NE(m.find("max_num_steps"), std::string::npos) << m;
  // The constructor validates too.
  o = CvodeOptions{};
  o.atol = -1.0;
  const LureModel model = smib();
  EXPECT_THROW(CvodeIntegrator(model, o), InputError);
}

TEST(CvodeOptions, LinearSolverNamesRoundTrip) {
  for (auto s : {CvodeLinearSolver::kDense, CvodeLinearSolver::kBand, CvodeLinearSolver::kSparse})
    EXPECT_EQ(cvode_linear_solver_from_string(to_string(s)), s);
  const std::string m = thrown_message([] { cvode_linear_solver_from_string("klu"); });
  EXPECT_NE(m.find("klu"), std::string::npos);
  EXPECT_NE(m.find("dense, band, sparse"), std::string::npos);
  EXPECT_EQ(to_string(CvodeStatus::kOk), "ok");
  EXPECT_EQ(to_string(CvodeStatus::kStoppedBySink), "stopped-by-sink");
  EXPECT_EQ(to_string(CvodeStatus::kFailed), "failed");
}

TEST(CvodeIntegrator, RejectsModelWithInconsistentDimensions) {
  LureModel model = smib();
  model.B_u.resize(2, 3);  // m + n = 1
  const std::string m = thrown_message([&] { CvodeIntegrator(model, CvodeOptions{}); });
  EXPECT_NE(m.find("B_u is 2×3, expected 2×1"), std::string::npos) << m;
  model = smib();
  model.phi_star.resize(2);
  EXPECT_THROW(CvodeIntegrator(model, CvodeOptions{}), InputError);
}

TEST(CvodeIntegrator, RejectsBadRunArguments) {
  const LureModel model = smib();
  CvodeIntegrator integrator(model, CvodeOptions{});
  const auto sink = [](long, std::span<const double>) { return true; };
  const std::vector<double> w(10, 0.5);
  EXPECT_THROW(integrator.run(0.0, 10, 1.0, w, 1, sink), InputError);
  EXPECT_THROW(integrator.run(-0.1, 10, 1.0, w, 1, sink), InputError);
  EXPECT_THROW(integrator.run(0.1, -1, 1.0, w, 1, sink), InputError);
  EXPECT_THROW(integrator.run(0.1, 10, 1.0, w, 0, sink), InputError);
  EXPECT_THROW(integrator.run(0.1, 9, 1.0, w, 1, sink), InputError);  // w has N+1 rows
  EXPECT_THROW(integrator.run(0.1, 10, 1.0, w, 1, CvodeIntegrator::Sink{}), InputError);
}

TEST(CvodeIntegrator, CallsSinkAtEveryGridPointInOrderStartingFromZero) {
  const LureModel model = smib();
  CvodeIntegrator integrator(model, CvodeOptions{});
  const long N = 250;
  const auto w = square_wave(N, 40);
  std::vector<long> ks;
  std::vector<double> x0;
  const CvodeResult r = integrator.run(0.02, N, 0.7, w, 40, [&](long k, std::span<const double> x) {
    EXPECT_EQ(x.size(), 2u);
    ks.push_back(k);
    x0.push_back(x[0]);
    return true;
  });
  ASSERT_EQ(r.status, CvodeStatus::kOk) << r.message;
  EXPECT_TRUE(r.message.empty());
  EXPECT_EQ(r.samples, N + 1);
  ASSERT_EQ(ks.size(), static_cast<std::size_t>(N + 1));
  for (long k = 0; k <= N; ++k) EXPECT_EQ(ks[k], k);
  EXPECT_EQ(x0[0], 0.0);
  EXPECT_NE(x0[N], 0.0);
  EXPECT_EQ(r.segments, (N + 39) / 40);  // a change every 40 steps
  EXPECT_GT(r.steps, 0);
  EXPECT_GE(r.rhs_evals, r.steps);  // at least one evaluation per step
  EXPECT_GT(r.jac_evals, 0);
  // Every step solves its Newton system (≥ 1 iteration); every segment starts with a setup.
  EXPECT_GE(r.newton_iters, r.steps);
  EXPECT_GE(r.lsetups, r.segments);
  EXPECT_LE(r.lsetups, r.newton_iters);
  EXPECT_GE(r.error_test_failures, 0);
  EXPECT_GE(r.newton_failures, 0);
}

TEST(CvodeIntegrator, ZeroStepsDeliversOnlyTheInitialSample) {
  const LureModel model = smib();
  CvodeIntegrator integrator(model, CvodeOptions{});
  long calls = 0;
  const CvodeResult r = integrator.run(0.01, 0, 1.0, {}, 1, [&](long k, std::span<const double>) {
    EXPECT_EQ(k, 0);
    ++calls;
    return true;
  });
  EXPECT_EQ(r.status, CvodeStatus::kOk);
  EXPECT_EQ(r.samples, 1);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(r.segments, 0);
}

TEST(CvodeIntegrator, SinkReturningFalseStopsAtThatSample) {
  const LureModel model = smib();
  CvodeIntegrator integrator(model, CvodeOptions{});
  const long N = 200;
  const auto w = square_wave(N, 10);
  for (long stop_at : {0L, 1L, 37L, 40L, 200L}) {
    long last = -1;
    const CvodeResult r = integrator.run(0.01, N, 1.0, w, 10, [&](long k, std::span<const double>) {
      last = k;
      return k < stop_at;
    });
    EXPECT_EQ(last, stop_at);
    EXPECT_EQ(r.samples, stop_at + 1);
    EXPECT_EQ(r.status, CvodeStatus::kStoppedBySink);
    EXPECT_NE(r.message.find("sample " + std::to_string(stop_at)), std::string::npos) << r.message;
  }
}

TEST(CvodeIntegrator, TooFewStepsIsAFailedStatusWithCvodeMessageNotAnException) {
  const LureModel model = smib();
  CvodeOptions options;
  options.max_num_steps = 5;  // far too few for rtol 1e-10 over a 1 s sample interval
  CvodeIntegrator integrator(model, options);
  const std::vector<double> w(20, 1.0);
  long samples = 0;
  CvodeResult r;
  EXPECT_NO_THROW(r = integrator.run(1.0, 20, 1.0, w, 20, [&](long, std::span<const double>) {
    ++samples;
    return true;
  }));
  EXPECT_EQ(r.status, CvodeStatus::kFailed);
  EXPECT_NE(r.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("mxstep"), std::string::npos) << r.message;  // CVODE's own text
  EXPECT_EQ(r.samples, samples);
  EXPECT_EQ(r.samples, 1);  // only x(0) was delivered
  EXPECT_GT(r.steps, 0);
}

TEST(CvodeIntegrator, NaNInModelIsAFailedStatusNotAnException) {
  LureModel model = smib();
  model.A(1, 0) = std::numeric_limits<double>::quiet_NaN();
  CvodeIntegrator integrator(model, CvodeOptions{});
  const std::vector<double> w(10, 1.0);
  CvodeResult r;
  EXPECT_NO_THROW(r = integrator.run(0.1, 10, 1.0, w, 10,
                                     [](long, std::span<const double>) { return true; }));
  EXPECT_EQ(r.status, CvodeStatus::kFailed);
  EXPECT_NE(r.message.find("RHSFUNC"), std::string::npos) << r.message;
}

TEST(CvodeIntegrator, DivergingSystemIsAFailedStatusNotAnException) {
  // An unstable A: x grows like e^{40 t} and overflows well before t = 100 s.
  LureModel model = smib();
  model.A << 0.0, 1.0, 400.0, 0.0;
  CvodeIntegrator integrator(model, CvodeOptions{});
  const std::vector<double> w(100, 1.0);
  CvodeResult r;
  EXPECT_NO_THROW(r = integrator.run(1.0, 100, 1.0, w, 100,
                                     [](long, std::span<const double>) { return true; }));
  EXPECT_EQ(r.status, CvodeStatus::kFailed);
  EXPECT_FALSE(r.message.empty());
  EXPECT_LT(r.samples, 101);
}

TEST(CvodeIntegrator, NonFiniteDisturbanceIsAFailedStatusAndIntegratorStaysUsable) {
  const LureModel model = smib();
  CvodeIntegrator integrator(model, CvodeOptions{});
  const auto sink = [](long, std::span<const double>) { return true; };
  std::vector<double> w = square_wave(50, 5);
  w[17] = std::numeric_limits<double>::infinity();
  CvodeResult r = integrator.run(0.01, 50, 1.0, w, 5, sink);
  EXPECT_EQ(r.status, CvodeStatus::kFailed);
  EXPECT_NE(r.message.find("w[step 17][channel 0]"), std::string::npos) << r.message;
  r = integrator.run(0.01, 50, std::nan(""), square_wave(50, 5), 5, sink);
  EXPECT_EQ(r.status, CvodeStatus::kFailed);
  EXPECT_NE(r.message.find("mu"), std::string::npos) << r.message;
  // After failures the same integrator gives the same answer as a fresh one.
  std::vector<double> a, b;
  const auto w_ok = square_wave(50, 5);
  integrator.run(0.01, 50, 1.0, w_ok, 5, [&](long, std::span<const double> x) {
    a.push_back(x[1]);
    return true;
  });
  CvodeIntegrator fresh(model, CvodeOptions{});
  fresh.run(0.01, 50, 1.0, w_ok, 5, [&](long, std::span<const double> x) {
    b.push_back(x[1]);
    return true;
  });
  EXPECT_EQ(a, b);
}

TEST(CvodeIntegrator, ExceptionFromSinkPropagatesAndIntegratorStaysUsable) {
  // The sink runs between CVode calls (no C frame on the stack), so its exception can pass.
  const LureModel model = smib();
  CvodeIntegrator integrator(model, CvodeOptions{});
  const auto w = square_wave(40, 4);
  EXPECT_THROW(integrator.run(0.01, 40, 1.0, w, 4,
                              [](long k, std::span<const double>) -> bool {
                                if (k == 9) throw std::runtime_error("monitor failed");
                                return true;
                              }),
               std::runtime_error);
  std::vector<double> a, b;
  integrator.run(0.01, 40, 1.0, w, 4, [&](long, std::span<const double> x) {
    a.push_back(x[0]);
    return true;
  });
  CvodeIntegrator fresh(model, CvodeOptions{});
  fresh.run(0.01, 40, 1.0, w, 4, [&](long, std::span<const double> x) {
    b.push_back(x[0]);
    return true;
  });
  EXPECT_EQ(a.size(), 41u);
  EXPECT_EQ(a, b);
}

TEST(CvodeIntegrator, FailureInOneRunDoesNotAffectTheNext) {
  CvodeOptions options;
  options.max_num_steps = 5;
  const LureModel model = smib();
  CvodeIntegrator integrator(model, options);
  const auto sink = [](long, std::span<const double>) { return true; };
  EXPECT_EQ(integrator.run(1.0, 5, 1.0, std::vector<double>(5, 1.0), 5, sink).status,
            CvodeStatus::kFailed);
  // μ = 0: the state stays at 0 (f ≡ 0), which CVODE covers in a few steps per sample.
  const CvodeResult r = integrator.run(1.0, 5, 0.0, std::vector<double>(5, 1.0), 5, sink);
  EXPECT_EQ(r.status, CvodeStatus::kOk) << r.message;
  EXPECT_TRUE(r.message.empty()) << "no stale error text: " << r.message;
}

std::vector<double> trajectory(CvodeIntegrator& integrator, const std::vector<double>& w,
                               int channels = 1) {
  std::vector<double> out;
  integrator.run(0.01, static_cast<long>(w.size()) / channels, 0.9, w, 7,
                 [&](long, std::span<const double> x) {
                   out.insert(out.end(), x.begin(), x.end());
                   return true;
                 });
  return out;
}

TEST(CvodeIntegrator, RunsAreDeterministicAcrossReuseInstancesAndThreads) {
  const LureModel model = testing::generator_ring(5);
  std::vector<double> w(300 * 5);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = std::sin(0.1 * static_cast<double>(i / 35));
  CvodeIntegrator first(model, CvodeOptions{});
  const auto reference = trajectory(first, w, 5);
  ASSERT_EQ(reference.size(), 301u * 15u);
  EXPECT_EQ(trajectory(first, w, 5), reference);  // reuse
  std::vector<double> in_thread_a, in_thread_b;
  std::thread ta([&] {
    CvodeIntegrator own(model, CvodeOptions{});
    in_thread_a = trajectory(own, w, 5);
  });
  std::thread tb([&] {
    CvodeIntegrator own(model, CvodeOptions{});
    in_thread_b = trajectory(own, w, 5);
  });
  ta.join();
  tb.join();
  EXPECT_EQ(in_thread_a, reference);
  EXPECT_EQ(in_thread_b, reference);
}

TEST(CvodeIntegrator, IsMovable) {
  const LureModel model = smib();
  CvodeIntegrator a(model, CvodeOptions{});
  const std::vector<double> w = square_wave(30, 3);
  const auto before = trajectory(a, w);
  CvodeIntegrator b(std::move(a));
  EXPECT_EQ(trajectory(b, w), before);
  std::vector<CvodeIntegrator> pool;
  pool.push_back(std::move(b));
  EXPECT_EQ(trajectory(pool[0], w), before);
}

}  // namespace
}  // namespace nadir::sim
