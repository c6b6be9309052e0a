#pragma once
// `nadir case` (engine/case_summary.hpp): the case, its Lur'e model, the equilibrium and the
// Euler stability of the step, as text and as JSON (every matrix).
#include <string>

#include "nadir/engine/case_summary.hpp"
#include "nadir/report/common.hpp"

namespace nadir::report {

/// The summary lines: buses, generators, states, power flow, equilibrium, Euler stability.
std::string case_text(const engine::CaseSummary& c);
/// The whole model (sim::to_json of the build), the step's stability and the case itself.
Json case_json(const engine::CaseSummary& c);
/// The warning when forward Euler is unstable at the step, or stable but keeping under half of the
/// slowest mode's decay per step (with the Δt that keeps 90 %); "" otherwise.
std::string case_stability_warning(const engine::CaseSummary& c);

}  // namespace nadir::report
