#pragma once
// Pieces of the human and JSON reports shared by the commands.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "nadir/engine/check.hpp"
#include "nadir/engine/problem.hpp"

namespace nadir::app {

/// External bus id of generator `index` (0-based model order), or nullopt when a binding names no
/// generator (index −1, or out of range).
std::optional<int> generator_bus(const engine::Problem& pb, int index);
/// The same for JSON: the bus id, or null.
nlohmann::ordered_json generator_bus_json(const engine::Problem& pb, int index);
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
