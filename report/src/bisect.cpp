#include "nadir/report/bisect.hpp"

#include "nadir/engine/disturbance.hpp"

#include <iomanip>
#include <sstream>

#include "nadir/core/format.hpp"
#include "nadir/plot/figures.hpp"
#include "nadir/plot/svg.hpp"
#include "nadir/report/simulate.hpp"
#include "nadir/report/worst.hpp"

namespace nadir::report {

std::string risk_assumption(const engine::Problem& pb, const engine::BisectOptions& bo) {
  return "with confidence " + confidence_text(bo.beta, std::to_string(1.0 - bo.beta).substr(0, 6), "-") +
         ", a disturbance drawn from " +
         distribution_text(pb) + ", scaled by mu*, breaks the spec with probability at most eps";
}

// Why the convex bound is given or withheld, in the order bisect() decides it (a break found by
// the refinement, then the audit's verdict, then an interruption after a passed audit); one text
// for the terminal (mu = "μ") and the JSON (mu = "mu"), so that they cannot disagree.
std::string convex_assumption(const engine::BisectSummary& s, const std::string& mu) {
  if (s.eps_convex)
    return "assumes the feasible sets are intervals [0, " + mu + "_i*] (exact for the linearised model); "
           "the audit found no break on the critical scenario";
  if (!s.breaks.empty()) return "withheld: the refinement found a feasible set that is not an interval";
  if (s.audit.ran && !s.audit.passed)
    return "withheld: the audit found a break on the critical scenario (an infeasible " + mu + " below " + mu +
           "*), so the feasible sets are not all intervals";
  if (s.audit.ran) return "withheld: the run was interrupted after the audit (no bound on trust)";
  return "withheld: no audit ran (nothing binds, --audit-points 0, or interrupted)";
}

namespace {

void answer_text(std::ostream& out, const engine::Problem& pb, const engine::BisectOptions& bo,
                 const engine::BisectSummary& s) {
  const double base = pb.build.model.base_mva;
  switch (s.status) {
    case engine::BisectStatus::kInfeasibleAtZero:
      out << "The undisturbed system (μ = 0) already violates the spec: " << binding_text(pb, s.at_zero.decision)
          << ".\nNo disturbance is tolerated; "
          << "check the spec's parameters (e.g. ε = " << pb.options.eps << ").\n";
      break;
    case engine::BisectStatus::kNotBinding:
      out << "μ*_Q ≥ μ_max = " << bo.mu_max << " p.u.: no scenario is violated below the search cap "
          << "(s* = 0). Raise --mu-max to search further.\n";
      break;
    default: {
      const bool deterministic = engine::is_deterministic(pb);
      if (s.status == engine::BisectStatus::kInterrupted && s.checked == pb.Q) {
        // Every round completed: μ̂ is μ*_Q itself; the stop came in a run after the search.
        out << "INTERRUPTED after the search: " << (deterministic ? "μ* = " : "μ*_Q = ") << s.mu_star << " p.u. ("
            << s.mu_star * base << " MW per disturbed bus), within " << s.grid_step << " p.u.\n"
            << "  (all " << pb.Q << " scenarios checked; a run after the search was cut short)\n";
      } else if (s.status == engine::BisectStatus::kInterrupted) {
        out << "INTERRUPTED after " << s.checked << " of " << pb.Q << " scenarios: μ̂ = " << s.mu_star << " p.u. ("
            << s.mu_star * base << " MW per disturbed bus), within " << s.grid_step << " p.u.\n"
            << "  (μ*_N of the N = " << s.checked << " scenarios of the rounds that completed: an upper bound "
            << "on μ*_Q over all " << pb.Q << ")\n";
        if (s.critical_scenario < 0) break;
      } else {
        out << (deterministic ? "μ* = " : "μ*_Q = ") << s.mu_star << " p.u. (" << s.mu_star * base
            << " MW per disturbed bus), within " << s.grid_step << " p.u.\n";
      }
      if (s.disturbance) out << disturbance_text(pb, *s.disturbance) << "\n";
      if (!deterministic) {
        out << "critical scenario: " << s.critical_scenario << " (0-based)";
        if (bo.discard > 0) out << " after discarding " << bo.discard;
        out << "\n";
      }
      if (s.critical_at_mu_star.interrupted())
        out << "binding requirement: not known (interrupted)\n";
      else
        out << "binding requirement: " << binding_text(pb, s.critical_at_mu_star.decision) << "\n";
      if (s.metrics)
        out << "frequency of the " << (deterministic ? "response" : "critical scenario") << " at μ*:\n"
            << metrics_text(*s.metrics);
      else if (s.metrics_interrupted)
        out << "frequency of the " << (deterministic ? "response" : "critical scenario")
            << " at μ*: not known (interrupted)\n";
      break;
    }
  }
}

// A deterministic disturbance: why there is no risk bound, and the audit of the one scenario.
void no_risk_text(std::ostream& out, const engine::Problem& pb, const engine::BisectSummary& s) {
  out << "\nno risk statement: " << engine::no_risk_reason(pb) << "\n";
  if (s.audit.ran)
    out << "audit: " << s.audit.points << " points in (0, μ*]: "
        << (s.audit.passed ? "all feasible" : std::to_string(s.audit.infeasible_mu.size()) + " infeasible") << "\n";
}

void risk_text(std::ostream& out, const engine::Problem& pb, const engine::BisectOptions& bo,
               const engine::BisectSummary& s) {
  const bool interrupted = s.status == engine::BisectStatus::kInterrupted;
  if (interrupted && s.risk_Q < 1) {
    out << "\nrisk: no statement (no round of scenarios completed before the interruption)\n";
    return;
  }
  out << "\nrisk, confidence 1 − β = " << confidence_text(bo.beta, core::significant(1.0 - bo.beta));
  if (interrupted && s.risk_Q < pb.Q) out << ", for the " << s.risk_Q << " scenarios checked (not Q = " << pb.Q << ")";
  out << ":\n";
  out << "  ε = " << s.eps_nonconvex << "  non-convex bound of the paper (support size s* = " << s.support_size
      << "): holds whatever the shape of the feasible sets\n";
  if (s.eps_convex)
    out << "  ε = " << *s.eps_convex << "  one-variable convex bound: " << convex_assumption(s, "μ") << "\n";
  else
    out << "  convex bound " << convex_assumption(s, "μ") << "\n";
  out << "  i.e. " << risk_assumption(pb, bo) << "\n";
  if (s.audit.ran) {
    out << "audit: " << s.audit.points << " points in (0, μ*] on the critical scenario: "
        << (s.audit.passed ? "all feasible" : std::to_string(s.audit.infeasible_mu.size()) + " infeasible") << "\n";
  }
  if (!s.breaks.empty()) {
    const engine::RefinementBreak& b = s.breaks.front();
    out << "refinement: " << s.breaks.size() << " scenario(s) with a feasible set that is not an interval"
        << " (first: scenario " << b.scenario << " infeasible at μ = " << b.infeasible_mu
        << " p.u., feasible at μ = " << b.feasible_mu << " p.u.); their thresholds depend on the search\n";
  }
  if (s.validation.ran) {
    out << "validation: " << s.validation.violations << " of " << s.validation.scenarios;
    if (pb.options.scenario_kind == engine::ScenarioKind::kFile)
      out << " scenarios of " << pb.options.validation_file;
    else
      out << " fresh scenarios";
    out << " violate the spec at μ* (rate " << s.validation.rate << ", Clopper–Pearson upper bound "
        << s.validation.clopper_pearson_upper << " at confidence " << confidence_text(bo.beta, core::significant(1.0 - bo.beta)) << ")";
    if (s.validation.interrupted) out << " — interrupted: only the batches that completed";
    out << "\n";
  }
  for (const auto& p : s.curve)
    out << "  curve r = " << p.discarded << ": μ* = " << p.mu_star << ", ε(non-convex) = " << p.eps_nonconvex
        << ", ε(discarding, convex) = " << p.eps_discard << "\n";
}

// Simulations counted as violations for want of a trajectory (diverged, or CVODE failed); what
// that may do to μ* is solver_failure_warning's, logged by the command.
void solver_text(std::ostream& out, const engine::BisectSummary& s) {
  if (s.diverged == 0 && s.solver_failures == 0) return;
  out << "solver: " << s.diverged << " simulation(s) diverged (NaN/Inf state) and " << s.solver_failures
      << " CVODE run(s) failed; each was counted as a violation\n";
}

}  // namespace

std::optional<std::string> solver_failure_warning(const engine::BisectSummary& s) {
  if (s.diverged == 0 && s.solver_failures == 0) return std::nullopt;
  return "μ* may be lowered by " + std::to_string(s.diverged) + " diverged simulation(s) and " +
         std::to_string(s.solver_failures) +
         " failed CVODE run(s), each counted as a violation: a failure below a scenario's true "
         "threshold makes it look infeasible there (tighten or loosen --rtol/--atol, or use a "
         "smaller Δt)";
}

std::string bisect_text(const engine::Problem& pb, const engine::BisectOptions& bo, const engine::BisectSummary& s,
                        const BisectExtras& extras) {
  std::ostringstream out;
  out << problem_text(pb) << "\n";
  const bool deterministic = engine::is_deterministic(pb);
  if (deterministic)
    out << "disturbance: " << distribution_text(pb) << " (deterministic, one scenario)\n\n";
  else
    out << "scenarios: Q = " << pb.Q << ", " << distribution_text(pb) << " (seed " << pb.options.seed << ")\n\n";
  out << std::setprecision(7);
  answer_text(out, pb, bo, s);
  if (s.status != engine::BisectStatus::kInfeasibleAtZero) {
    if (deterministic) no_risk_text(out, pb, s);
    else risk_text(out, pb, bo, s);
  }
  solver_text(out, s);
  out << "counts: " << s.simulations << " simulations, " << s.scenario_steps << " scenario-steps ("
      << std::setprecision(3) << static_cast<double>(s.scenario_steps) / static_cast<double>(s.full_pass_steps)
      << " × one full pass), " << s.refinements << " refinements, wall " << s.wall_seconds << " s\n";
  if (extras.worst) out << worst_text(pb, *extras.worst, s.mu_star, pb.Q);
  return out.str();
}

Json bisect_json(const engine::Problem& pb, const engine::BisectOptions& bo, const engine::BisectSummary& s,
                 const BisectExtras& extras) {
  const double base = pb.build.model.base_mva;
  Json j;
  j["command"] = "bisect";
  j["status"] = engine::to_string(s.status);
  j["mu_star"] = s.mu_star;
  j["mu_star_mw"] = s.mu_star * base;
  j["mu_star_is_lower_bound"] = s.status == engine::BisectStatus::kNotBinding;
  j["grid_step"] = s.grid_step;
  j["critical_scenario"] = s.critical_scenario >= 0 ? Json(s.critical_scenario) : Json(nullptr);
  j["support_size"] = s.support_size;
  Json risk;
  risk["beta"] = bo.beta;
  risk["eps_nonconvex"] = s.eps_nonconvex;
  risk["eps_convex"] = s.eps_convex ? Json(*s.eps_convex) : Json(nullptr);
  risk["assumption"] = risk_assumption(pb, bo) + "; eps_nonconvex holds whatever the shape of the feasible "
                       "sets; eps_convex " + convex_assumption(s);
  risk["convex_assumption"] = convex_assumption(s);
  risk["Q"] = s.risk_Q;  // the scenarios the bounds are for (fewer than Q after an interruption)
  if (engine::is_deterministic(pb)) {
    j["risk"] = nullptr;
    j["risk_note"] = engine::no_risk_reason(pb);
  } else {
    j["risk"] = risk;
  }
  j["checked"] = s.checked;
  j["disturbance"] = s.disturbance ? disturbance_json(pb, *s.disturbance) : Json(nullptr);
  // null where there is no critical scenario; {"status": "interrupted"} where the stop flag cut its
  // run short (as `worst` after an interrupted --with-worst).
  j["metrics"] = s.metrics              ? metrics_json(*s.metrics)
                 : s.metrics_interrupted ? Json{{"status", "interrupted"}}
                                         : Json(nullptr);
  j["binding"] = s.critical_scenario >= 0 ? binding_json(pb, s.critical_at_mu_star.decision)
                                          : (s.status == engine::BisectStatus::kInfeasibleAtZero
                                                 ? binding_json(pb, s.at_zero.decision)
                                                 : Json(nullptr));
  j["Q"] = pb.Q;
  j["seed"] = pb.options.seed;
  j["dt"] = pb.dt;
  j["horizon"] = pb.horizon;
  j["spec"] = pb.spec_label;
  j["eps"] = pb.options.eps;
  j["discard"] = bo.discard;
  Json audit;
  audit["ran"] = s.audit.ran;
  audit["passed"] = s.audit.passed;
  audit["points"] = s.audit.points;
  audit["infeasible_mu"] = s.audit.infeasible_mu;
  j["audit"] = audit;
  Json breaks = Json::array();  // the refinement's breaks: scenarios whose feasible set is not an interval
  for (const auto& b : s.breaks)
    breaks.push_back({{"scenario", b.scenario}, {"infeasible_mu", b.infeasible_mu}, {"feasible_mu", b.feasible_mu}});
  j["refinement_breaks"] = breaks;
  Json val;
  val["ran"] = s.validation.ran;
  val["scenarios"] = s.validation.scenarios;
  val["violations"] = s.validation.violations;
  val["rate"] = s.validation.rate;
  val["clopper_pearson_upper"] = s.validation.clopper_pearson_upper;
  val["interrupted"] = s.validation.interrupted;
  if (pb.options.scenario_kind == engine::ScenarioKind::kFile)
    val["file"] = pb.options.validation_file.empty() ? Json(nullptr) : Json(pb.options.validation_file);
  j["validation"] = val;
  j["diverged"] = s.diverged;
  j["solver_failures"] = s.solver_failures;
  Json opts;  // every option of the search, so that the JSON alone reproduces the run
  opts["tol"] = bo.tol;
  opts["mu_max"] = bo.mu_max;
  opts["beta"] = bo.beta;
  opts["discard"] = bo.discard;
  opts["curve"] = bo.curve;
  opts["audit_points"] = bo.audit_points;
  opts["round_size"] = bo.round_size;
  opts["validate"] = bo.validation_scenarios;
  opts["all"] = bo.naive;
  opts["refinement"] = engine::to_string(bo.refinement);
  opts["refine_lanes"] = bo.refine_lanes;
  j["bisect_options"] = opts;
  if (!s.curve.empty()) {
    Json c = Json::array();
    for (const auto& p : s.curve)
      c.push_back({{"discarded", p.discarded}, {"mu_star", p.mu_star}, {"scenario", p.scenario},
                   {"eps_nonconvex", p.eps_nonconvex}, {"eps_discard", p.eps_discard}});
    j["curve"] = c;
  }
  if (extras.thresholds) j["mu_i"] = s.mu_i;
  j["refinements"] = s.refinements;
  j["refinement"] = engine::to_string(bo.refinement);
  j["refinement_levels"] = s.refinement_levels;
  j["simulations"] = s.simulations;
  j["scenario_steps"] = s.scenario_steps;
  j["full_pass_steps"] = s.full_pass_steps;
  j["wall_seconds"] = s.wall_seconds;
  j["problem"] = problem_json(pb);
  j["version"] = j["problem"]["version"];
  j["warnings"] = pb.warnings;
  if (extras.worst) j["worst"] = worst_json(pb, *extras.worst);
  return j;
}

std::string per_bus_text(const engine::PerBusSummary& t) {
  std::ostringstream out;
  if (t.first) out << problem_text(*t.first) << "\n";
  out << "largest sustained loss of infeed (profile step: w = −1 from t = 0 on one bus at a time); "
         "deterministic: no risk statement\n\n";
  out << std::left << std::setw(6) << "bus" << std::setw(18) << "largest loss (MW)" << "binding requirement, time\n";
  for (const auto& r : t.rows) {
    std::ostringstream mw;
    mw << std::setprecision(7);
    if (r.status == engine::BisectStatus::kInfeasibleAtZero) mw << "infeasible at 0";
    else mw << (r.status == engine::BisectStatus::kNotBinding ? "≥ " : "") << r.mw;
    const std::string binding = r.status == engine::BisectStatus::kNotBinding
                                    ? std::string("none below --mu-max")
                                    : binding_text(*t.first, r.binding.decision);
    // setw counts bytes: pad "≥ " (4 bytes, 2 columns) by hand.
    const int pad = r.status == engine::BisectStatus::kNotBinding ? 20 : 18;
    out << std::left << std::setw(6) << r.bus << std::setw(pad) << mw.str() << binding << "\n";
  }
  if (t.interrupted) out << "INTERRUPTED after " << t.rows.size() << " bus(es)\n";
  out << "wall " << std::setprecision(3) << t.wall_seconds << " s\n";
  return out.str();
}

Json per_bus_json(const engine::PerBusSummary& t) {
  Json j;
  j["command"] = "bisect";
  j["mode"] = "per_bus";
  j["status"] = t.interrupted ? "interrupted" : "ok";
  Json arr = Json::array();
  for (const auto& r : t.rows) {
    Json row;
    row["bus"] = r.bus;
    row["status"] = engine::to_string(r.status);
    row["mu_star"] = r.mu_star;
    row["largest_loss_mw"] = r.mw;
    row["binding"] = r.status == engine::BisectStatus::kNotBinding ? Json(nullptr)
                                                                   : binding_json(*t.first, r.binding.decision);
    row["simulations"] = r.simulations;
    arr.push_back(std::move(row));
  }
  j["rows"] = arr;
  j["risk"] = nullptr;
  j["risk_note"] = "deterministic disturbances (one step per bus): no risk statement applies";
  j["wall_seconds"] = t.wall_seconds;
  if (t.first) {
    j["base_mva"] = t.first->build.model.base_mva;
    j["problem"] = problem_json(*t.first);
    j["version"] = j["problem"]["version"];
    j["warnings"] = t.first->warnings;
  } else {
    j["version"] = version_string();
  }
  return j;
}

std::string bisect_svg(const engine::Problem& pb, const engine::BisectOptions& bo, const engine::BisectSummary& s,
                       const engine::CriticalResponse& critical, bool all_thresholds) {
  plot::BisectData b;
  const bool deterministic = engine::is_deterministic(pb);
  const std::string what = deterministic ? distribution_text(pb)
                           : s.critical_scenario >= 0
                               ? "critical scenario " + std::to_string(critical.scenario) + " of Q = " + std::to_string(pb.Q)
                               : "scenario 0 (" + std::string(engine::to_string(s.status)) + ")";
  b.critical = response_data(pb, critical.response, critical.mu, what);
  std::ostringstream sub;
  if (deterministic) {
    sub << "μ* = " << plot::format_number(s.mu_star, 7) << " p.u.; one deterministic disturbance: no risk statement";
  } else {
    sub << "μ*_Q = " << plot::format_number(s.mu_star, 7) << " p.u.; risk ε ≤ "
        << plot::format_number(s.eps_nonconvex, 4) << " (non-convex)";
    if (s.eps_convex)
      sub << ", ≤ " << plot::format_number(*s.eps_convex, 4) << " (convex: assumes interval feasible sets; audit found no break)";
    sub << " with confidence " << confidence_text(bo.beta, plot::format_number(1.0 - bo.beta, 4));
  }
  b.critical.subtitle.insert(b.critical.subtitle.begin(), sub.str());
  b.mu_star = s.mu_star;
  b.Q = pb.Q;
  b.critical_scenario = s.critical_scenario;
  b.mu_max = bo.mu_max;
  b.all_thresholds = all_thresholds && !s.mu_i.empty();
  if (b.all_thresholds) {
    b.thresholds = s.mu_i;
  } else {
    for (const auto& [i, t] : s.refined) b.thresholds.push_back(t);
  }
  for (const auto& c : s.curve) b.curve.push_back({c.discarded, c.mu_star, c.eps_nonconvex, c.eps_discard});
  b.convex_valid = s.eps_convex.has_value();
  return plot::bisect_figure(b).svg();
}

}  // namespace nadir::report
