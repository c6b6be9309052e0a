#pragma once
// `nadir case`: a case with its settings applied, its Lur'e model (equilibrium, power flow), the
// forward-Euler stability of a step and the step each fixed-step integrator needs
// (sim/step_advice.hpp).
#include <optional>
#include <string>
#include <vector>

#include "nadir/engine/integrator_choice.hpp"
#include "nadir/sim/model.hpp"
#include "nadir/sim/network.hpp"
#include "nadir/sim/stability.hpp"
#include "nadir/sim/step_advice.hpp"

namespace nadir::engine {

struct CaseOptions {
  std::string case_name = "ieee9";    ///< smib | ieee9 | FILE.json | FILE.m
  std::string sidecar;                ///< dynamic data for a MATPOWER file
  std::vector<std::string> settings;  ///< "NAME=VALUE", applied in order (sim::apply_setting)
  double dt = 0.0;                    ///< s; 0 = the case's recommended step
};

/// The case with its settings applied (its remarks in kase.warnings). sim::InputError for a bad
/// file or setting.
sim::Case load_case(const CaseOptions& options);

struct CaseSummary {
  sim::Case kase;
  sim::ModelBuild build;              ///< the model's remarks in build.warnings
  double dt = 0.0;                    ///< the step checked, s
  sim::EulerStability stability;      ///< of I + Δt·A at dt
  /// The step Euler and exp-euler need for 1 % accuracy (probes against CVODE at max(dt, 1 ms),
  /// advice_options); empty when
  /// it could not be assessed (advice_error says why: an unstable linear part, a CVODE failure).
  std::optional<sim::StepAdvice> advice;
  std::string advice_error;
  /// The integrator the case recommends ("euler", "exp-euler" or "cvode"): its
  /// recommended_integrator, with "auto" (an import that states none) resolved at dt by
  /// choose_integrator; integrator_reason is the rule's reason then (empty otherwise).
  std::string recommended_integrator;
  std::string integrator_reason;
};


/// Builds the model of `kase` (from load_case(options)) and checks the step. When there is no
/// equilibrium after load_scale settings, the error also names the largest load_scale of the case
/// as loaded.
CaseSummary summarise_case(sim::Case kase, const CaseOptions& options);

}  // namespace nadir::engine
