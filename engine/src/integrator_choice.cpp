#include "nadir/engine/integrator_choice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "nadir/sim/error.hpp"
#include "nadir/sim/exp_euler.hpp"

namespace nadir::engine {

namespace {

std::string ms(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g ms", 1e3 * s);
  return buf;
}

// Why forward Euler is not usable at dt (the first reason that holds), or empty when it is.
std::string euler_unusable(const sim::EulerStability& st) {
  if (!st.stable) return "forward Euler is unstable at dt = " + ms(st.dt) + " (stable below " + ms(st.max_stable_dt) + ")";
  if (st.max_stable_dt < sim::kStiffEulerStep)
    return "forward Euler is stable only below " + ms(st.max_stable_dt) + " (stiff: below " +
           ms(sim::kStiffEulerStep) + ")";
  if (!(std::isfinite(st.decay_fraction) && st.decay_fraction >= 0.5)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g %%", 100.0 * st.decay_fraction);
    return "forward Euler at dt = " + ms(st.dt) + " keeps only " +
           (std::isfinite(st.decay_fraction) ? std::string(buf) : std::string("none")) +
           " of its slowest mode's decay per step (at least 50 % needed)";
  }
  return {};
}

}  // namespace

sim::StepAdviceOptions advice_options(double dt, const std::atomic<bool>* stop) {
  sim::StepAdviceOptions ao;
  ao.dt = std::max(dt, sim::kStiffEulerStep);
  ao.stop = stop;
  return ao;
}

IntegratorChoice choose_integrator(const sim::LureModel& model, const sim::EulerStability& st,
                                   const sim::StepAdvice* advice, const std::atomic<bool>* stop) {
  IntegratorChoice c;
  const std::string why_not_euler = euler_unusable(st);
  if (why_not_euler.empty()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g %%", 100.0 * st.decay_fraction);
    c.integrator = Integrator::kEuler;
    c.reason = "forward Euler is stable up to " + ms(st.max_stable_dt) + " and keeps " + buf +
               " of its slowest mode's decay per step at dt = " + ms(st.dt);
    c.suggested_dt = st.dt;
    return c;
  }
  const sim::ExpEulerOptions xo;
  if (model.nx > xo.max_states) {
    c.integrator = Integrator::kCvode;
    c.reason = why_not_euler + ", and exp-euler refuses " + std::to_string(model.nx) + " states (more than " +
               std::to_string(xo.max_states) + ")";
    return c;
  }
  std::optional<sim::StepAdvice> own;
  if (!advice) {
    try {
      own = sim::step_advice(model, advice_options(st.dt, stop));
      advice = &*own;
    } catch (const sim::InputError& e) {
      c.integrator = Integrator::kCvode;
      c.reason = why_not_euler + ", and exp-euler's accuracy cannot be assessed (" + e.what() + ")";
      return c;
    }
  }
  const sim::SchemeStep& x = advice->exp_euler;
  if (x.needed_dt >= st.dt) {
    c.integrator = Integrator::kExpEuler;
    c.reason = why_not_euler + "; exp-euler meets 1 % accuracy up to " +
               (x.accurate_capped ? "at least " : "") + ms(x.needed_dt);
    c.suggested_dt = st.dt;
    return c;
  }
  c.integrator = Integrator::kCvode;
  c.reason = why_not_euler + ", and exp-euler needs dt < " + ms(x.needed_dt) + " for 1 % accuracy";
  c.suggested_dt = x.needed_dt > 0.0 ? sim::nice_step_below(x.needed_dt) : 0.0;
  if (c.suggested_dt > 0.0) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%g", c.suggested_dt);
    c.reason += std::string(" (it meets it at --dt ") + buf + ")";
  }
  return c;
}

}  // namespace nadir::engine
