#pragma once
// `--integrator auto`: the one rule that picks an integrator for a model at a step (docs/model.md
// "Which integrator"). It serves the flag, the cases that state no integrator (MATPOWER and PSS/E
// imports: recommended_integrator "auto"), `nadir case`'s recommendation and every report's note.
#include <string>

#include "nadir/engine/check.hpp"
#include "nadir/sim/lure.hpp"
#include "nadir/sim/stability.hpp"
#include "nadir/sim/step_advice.hpp"

namespace nadir::engine {

struct IntegratorChoice {
  Integrator integrator = Integrator::kEuler;  ///< never kAuto
  std::string reason;  ///< one sentence, "forward Euler is …": why this integrator at this step
  /// For euler and exp-euler, stability.dt; for CVODE, the step (1, 2 or 5 times a power of ten)
  /// at which exp-euler would be accurate (0 when there is none; the reason names it too).
  double suggested_dt = 0.0;
};

/// The options of the step-advice probes for a step dt: probed at max(dt, sim::kStiffEulerStep),
/// since a first-order scheme accurate at a step is accurate at every smaller one, and a probe at a
/// microsecond step over the probes' 20 s would cost 10⁷ steps per run.
sim::StepAdviceOptions advice_options(double dt, const std::atomic<bool>* stop = nullptr);

/// The rule, at the step stability.dt:
///   euler      forward Euler is stable, its largest stable step is at least sim::kStiffEulerStep
///              (1 ms), and it keeps at least half of the slowest mode's decay per step
///              (stability.decay_fraction ≥ 0.5): the paper's scheme wherever it is usable;
///   exp-euler  otherwise, when the model has at most sim::ExpEulerOptions::max_states states and
///              exp-euler's measured step for 1 % accuracy (sim::step_advice) is at least dt;
///   cvode      otherwise: neither fixed-step scheme is usable at dt.
/// `advice` (step_advice with advice_options(stability.dt)) is computed here when null and the rule
/// needs it (only when Euler is not usable: a few CVODE probe runs, about a second for ieee39).
/// `stop` (may be null) is polled by those probes: core::Interrupted once set.
IntegratorChoice choose_integrator(const sim::LureModel& model, const sim::EulerStability& stability,
                                   const sim::StepAdvice* advice = nullptr, const std::atomic<bool>* stop = nullptr);

}  // namespace nadir::engine
