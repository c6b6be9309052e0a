#pragma once
// `nadir bisect`: μ*_Q, the critical scenario, the binding requirement, the risk bounds, the audit,
// the validation, the counts and (with --with-worst) the worst-case bracket.
#include <optional>
#include <string>

#include "nadir/engine/bisect.hpp"
#include "nadir/engine/per_bus.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/worst.hpp"
#include "nadir/report/common.hpp"

namespace nadir::report {

/// What a bisection report shows besides the problem, the options and the summary.
struct BisectExtras {
  const engine::WorstSummary* worst = nullptr;  ///< --with-worst: the bracket beside μ*_Q
  bool thresholds = false;                      ///< --all: every μ_i in the JSON (`mu_i`)
};

/// "with confidence 0.9500, a disturbance drawn from …, scaled by mu*, breaks the spec with
/// probability at most eps": what the risk bound states.
std::string risk_assumption(const engine::Problem& pb, const engine::BisectOptions& options);
/// What the convex bound assumes, or why it is withheld (docs/method.md §6): "assumes the feasible
/// sets are intervals [0, mu_i*] (exact for the linearised model); the audit found no break on the
/// critical scenario", or "withheld: " and the reason. `mu` spells μ ("mu" for the JSON, "μ" for
/// the terminal).
std::string convex_assumption(const engine::BisectSummary& s, const std::string& mu = "mu");
/// The warning a run with diverged or failed simulations needs (each counted as a violation, so
/// μ* may be lowered), or nothing when every simulation ran; the commands log it, so that it is
/// on standard error and in the JSON `warnings` like every other warning.
std::optional<std::string> solver_failure_warning(const engine::BisectSummary& s);
/// The human report: problem, scenarios, μ*_Q (or why there is none), the disturbance in MW and
/// the frequency metrics at μ*, risk (or, for a deterministic profile, why there is none), audit,
/// validation, curve, counts, and the worst-case table.
std::string bisect_text(const engine::Problem& pb, const engine::BisectOptions& options,
                        const engine::BisectSummary& s, const BisectExtras& extras = {});
/// The JSON record (README "The main job"): mu_star, critical_scenario, risk (null with a
/// risk_note for a deterministic profile), disturbance, metrics, binding, …, problem.
Json bisect_json(const engine::Problem& pb, const engine::BisectOptions& options, const engine::BisectSummary& s,
                 const BisectExtras& extras = {});
/// `bisect --per-bus`: the problem of the first row, then one line per bus: bus, largest loss (MW),
/// binding requirement and time.
std::string per_bus_text(const engine::PerBusSummary& table);
/// {command, mode: "per_bus", status, rows[] {bus, status, mu_star, largest_loss_mw, binding,
/// simulations}, risk: null, risk_note, wall_seconds, base_mva, problem, version, warnings}.
Json per_bus_json(const engine::PerBusSummary& table);
/// The figure (SVG): the response of engine::critical_response, the thresholds the summary holds
/// (every μ_i with `all_thresholds`, else the refined ones) and the --curve trade-off.
std::string bisect_svg(const engine::Problem& pb, const engine::BisectOptions& options, const engine::BisectSummary& s,
                       const engine::CriticalResponse& critical, bool all_thresholds);

}  // namespace nadir::report
