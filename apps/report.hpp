#pragma once
// Pieces of the human and JSON reports shared by the commands.
#include <string>

#include <nlohmann/json.hpp>

#include "nadir/engine/check.hpp"
#include "nadir/engine/problem.hpp"

namespace nadir::app {

/// {subformula, generator_bus, time, sample, rho} of a monitor decision.
nlohmann::ordered_json binding_json(const engine::Problem& pb, const stl::Decision& d);
/// "sub-formula nadir at generator bus 2, t = 3.215 s (ρ = …)".
std::string binding_text(const engine::Problem& pb, const stl::Decision& d);
/// Case, step, horizon, spec and scenario set, for the JSON of every command.
nlohmann::ordered_json problem_json(const engine::Problem& pb);
/// One paragraph: case, Δt (and Euler stability), horizon, spec, scenarios.
std::string problem_text(const engine::Problem& pb);
/// Prints the warnings to stderr, one "nadir: warning: …" line each.
void print_warnings(const engine::Problem& pb);

}  // namespace nadir::app
