#pragma once
// `nadir case`: a case with its settings applied, its Lur'e model (equilibrium, power flow) and
// the forward-Euler stability of a step.
#include <string>
#include <vector>

#include "nadir/sim/model.hpp"
#include "nadir/sim/network.hpp"
#include "nadir/sim/stability.hpp"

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
  /// The integrator the case recommends ("euler" or "cvode"): its recommended_integrator, with
  /// "auto" (an import that states none) resolved at dt by auto_integrator_name.
  std::string recommended_integrator;
};

/// The recommendation of a case whose recommended_integrator is "auto" (MATPOWER and PSS/E
/// imports without one): "euler" where forward Euler at the step is stable and keeps at least
/// half of the slowest mode's decay per step (stability.decay_fraction ≥ 0.5), else "cvode".
std::string auto_integrator_name(const sim::EulerStability& stability);

/// Builds the model of `kase` (from load_case(options)) and checks the step. When there is no
/// equilibrium after load_scale settings, the error also names the largest load_scale of the case
/// as loaded.
CaseSummary summarise_case(sim::Case kase, const CaseOptions& options);

}  // namespace nadir::engine
