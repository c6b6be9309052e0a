// The one rule of `--integrator auto` (engine::choose_integrator, docs/model.md "Which
// integrator"): forward Euler where it is stable above 1 ms and keeps half of the slowest mode's
// decay; else exp-euler where its measured 1 % step is at least Δt; else CVODE. Each branch on a
// case that reaches it, and the reason each report prints.
#include <string>

#include <gtest/gtest.h>

#include "nadir/engine/integrator_choice.hpp"
#include "nadir/sim/case_io.hpp"
#include "nadir/sim/model.hpp"
#include "nadir/sim/network.hpp"

namespace nadir::engine {
namespace {

sim::LureModel model_of(const std::string& name, const std::string& setting = "") {
  sim::Case c = sim::load_case(name);
  if (!setting.empty()) sim::apply_setting(c, setting);
  return sim::build_model(c).model;
}

// The paper's ieee9 (f_s = 10 Hz) at its 5 ms: Euler is stable well above 1 ms and keeps most of
// the slowest mode's decay, so the paper's scheme stays (its μ* reproduces the paper).
TEST(IntegratorChoice, ThePapersIeee9KeepsForwardEuler) {
  const sim::LureModel md = model_of("ieee9");
  const sim::EulerStability st = sim::euler_stability(md, 0.005);
  ASSERT_TRUE(st.stable);
  ASSERT_GE(st.max_stable_dt, sim::kStiffEulerStep);
  const IntegratorChoice ch = choose_integrator(md, st);
  EXPECT_EQ(ch.integrator, Integrator::kEuler);
  EXPECT_NE(ch.reason.find("forward Euler is stable up to"), std::string::npos) << ch.reason;
  EXPECT_EQ(ch.suggested_dt, 0.005);
}

// ieee9 with f_s = 50 Hz: Euler is unstable at 5 ms (stable below ≈ 3.7 ms, docs/method.md §2);
// exp-euler's measured 1 % step is longer than 5 ms, so it is chosen.
TEST(IntegratorChoice, AnUnstableEulerStepGetsExpEulerWhereItIsAccurate) {
  const sim::LureModel md = model_of("ieee9", "f_s=50");
  const sim::EulerStability st = sim::euler_stability(md, 0.005);
  ASSERT_FALSE(st.stable);
  const sim::StepAdvice ad = sim::step_advice(md, advice_options(0.005));
  ASSERT_GE(ad.exp_euler.needed_dt, 0.005);
  const IntegratorChoice ch = choose_integrator(md, st, &ad);
  EXPECT_EQ(ch.integrator, Integrator::kExpEuler);
  EXPECT_NE(ch.reason.find("forward Euler is unstable at dt = 5 ms"), std::string::npos) << ch.reason;
  EXPECT_NE(ch.reason.find("exp-euler meets 1 % accuracy"), std::string::npos) << ch.reason;
  // The advice computed inside gives the same choice.
  EXPECT_EQ(choose_integrator(md, st).integrator, Integrator::kExpEuler);
}

// The built-in physical ieee39: Euler is stable only below 0.1 µs. exp-euler's probes measure
// 1.8 % at 5 ms and ask for a step below 2.7 ms, so the rule (1 % of the frequency deviation)
// takes CVODE at 5 ms and names 2 ms, where it takes exp-euler. (ieee39 itself names exp-euler at
// 5 ms, where its μ* is within 0.04 % of CVODE's: docs/model.md "Which integrator".)
TEST(IntegratorChoice, PhysicalIeee39GetsExpEulerAtTheStepItsProbesAskFor) {
  const sim::LureModel md = model_of("ieee39");
  const sim::EulerStability st5 = sim::euler_stability(md, 0.005);
  ASSERT_LT(st5.max_stable_dt, sim::kStiffEulerStep);
  const IntegratorChoice at5 = choose_integrator(md, st5);
  EXPECT_EQ(at5.integrator, Integrator::kCvode) << at5.reason;
  EXPECT_EQ(at5.suggested_dt, 0.002) << at5.reason;
  const IntegratorChoice at2 = choose_integrator(md, sim::euler_stability(md, 0.002));
  EXPECT_EQ(at2.integrator, Integrator::kExpEuler) << at2.reason;
}

// A stable but stiff Euler step (below its 1 µs-scale limit) is not the paper's regime either:
// the rule still takes exp-euler, probing at 1 ms (advice_options), not at the tiny step.
TEST(IntegratorChoice, AStableStepOfAStiffCaseStillGetsExpEuler) {
  const sim::LureModel md = model_of("ieee39");
  const double dt = 0.5 * sim::euler_stability(md, 0.005).max_stable_dt;
  const sim::EulerStability st = sim::euler_stability(md, dt);
  ASSERT_TRUE(st.stable);
  EXPECT_EQ(advice_options(dt).dt, sim::kStiffEulerStep);
  const IntegratorChoice ch = choose_integrator(md, st);
  EXPECT_EQ(ch.integrator, Integrator::kExpEuler) << ch.reason;
  EXPECT_NE(ch.reason.find("stable only below"), std::string::npos) << ch.reason;
}

// At 0.5 s neither fixed-step scheme is usable on ieee9 at 50 Hz (Euler unstable, exp-euler's
// held nonlinearity far off over a step a tenth of a swing period): CVODE, and the step at which
// exp-euler would do is suggested.
TEST(IntegratorChoice, CvodeOnlyWhereNeitherFixedStepSchemeIsUsable) {
  const sim::LureModel md = model_of("ieee9", "f_s=50");
  const double dt = 0.5;
  const sim::EulerStability st = sim::euler_stability(md, dt);
  ASSERT_FALSE(st.stable);
  const sim::StepAdvice ad = sim::step_advice(md, advice_options(dt));
  ASSERT_LT(ad.exp_euler.needed_dt, dt);
  const IntegratorChoice ch = choose_integrator(md, st, &ad);
  EXPECT_EQ(ch.integrator, Integrator::kCvode);
  EXPECT_NE(ch.reason.find("exp-euler needs dt <"), std::string::npos) << ch.reason;
  EXPECT_GT(ch.suggested_dt, 0.0);
  EXPECT_LE(ch.suggested_dt, ad.exp_euler.needed_dt);
}

}  // namespace
}  // namespace nadir::engine
