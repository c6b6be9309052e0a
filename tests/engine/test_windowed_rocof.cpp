// The windowed RoCoF of a spec is computed by the STL monitor from the frequency the integrator
// delivers, so it is the same quantity whatever integrates the model: for Euler and for CVODE,
// the robustness the engine reports for `abs(rocof_window(f, 500ms)) <= 1` equals the value
// computed here from the trajectory's f alone, with the pre-event value f(0) before the start.
//
// Exact equality is the right test: the monitor evaluates the predicate as the affine form
// (1 + w0·f(k)) + w1·f(k − N) with w0 = ∓2, w1 = ±2 (1/W for W = 0.5 s), in this order and without
// FMA contraction (docs/stl.md, "Numerics"), and this test does the same arithmetic.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "nadir/engine/check.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/stl/spec.hpp"

namespace nadir::engine {
namespace {

// ρ of always[0, end](abs(rocof_window(f, W)) <= 1) from f ((N+1) × m row-major), min over
// generators and samples, windows of N = W/Δt samples reaching back to f(0) before the start.
double windowed_rho_by_hand(const Trajectory& t, int m, long N) {
  const long n = t.samples();
  const double w = 1.0 / (static_cast<double>(N) * t.dt);
  double rho = std::numeric_limits<double>::infinity();
  for (int g = 0; g < m; ++g)
    for (long k = 0; k < n; ++k) {
      const double now = t.f[static_cast<std::size_t>(k * m + g)];
      const double before = t.f[static_cast<std::size_t>(std::max(k - N, 0L) * m + g)];
      const double upper = (1.0 + -w * now) + w * before;  // 1 − rocof_window
      const double lower = (1.0 + w * now) + -w * before;  // 1 + rocof_window
      rho = std::min(rho, std::min(upper, lower));
    }
  return rho;
}

class WindowedRocof : public ::testing::TestWithParam<Integrator> {};

TEST_P(WindowedRocof, MonitorValueEqualsTheWindowedChangeOfTheIntegratorsFrequency) {
  // One file per parameter: ctest runs the two instances as parallel processes.
  const std::string path = ::testing::TempDir() + "windowed_rocof_" + to_string(GetParam()) + ".stl";
  std::ofstream(path) << "param T = 500ms\nrocof := always[0s, 20s] (abs(rocof_window(f, T)) <= 1)\n"
                         "spec := rocof\n";
  ProblemOptions o;
  o.case_name = "ieee9";
  o.spec = path;
  o.horizon = 20;
  o.scenarios = 3;
  o.seed = 5;
  o.hold = 0.1;  // a disturbance CVODE integrates in smooth pieces
  o.integrator = GetParam();
  const Problem pb = make_problem(o);
  const auto checker = pb.make_checker();
  const int m = pb.build.model.m;
  const long N = std::lround(0.5 / pb.dt);
  for (long s = 0; s < 3; ++s) {
    const TrajectoryResult tr = simulate_trajectory(*checker, {s, 2.0});
    ASSERT_EQ(tr.subformula_rho.size(), 1u);
    const double by_hand = windowed_rho_by_hand(tr.trajectory, m, N);
    EXPECT_EQ(tr.subformula_rho[0], by_hand) << "scenario " << s << ", " << to_string(GetParam());
    EXPECT_EQ(tr.verdict.rho_upper, by_hand);
    // Not a vacuous check: the disturbance moves the frequency at this μ.
    EXPECT_LT(by_hand, 1.0 - 1e-3);
  }
}

INSTANTIATE_TEST_SUITE_P(BothIntegrators, WindowedRocof,
                         // A new integrator (exponential Euler) joins the list: nothing else changes.
                         ::testing::Values(Integrator::kEuler, Integrator::kCvode),
                         [](const auto& info) { return std::string(to_string(info.param)); });

}  // namespace
}  // namespace nadir::engine
