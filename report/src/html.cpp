// The four study pages (html.hpp). Each page is built from the JSON record of its run (the one
// `--json` writes), so the numbers on the page are that record's; the figures are plot/'s.
#include "nadir/report/html.hpp"

#include <set>

#include "html_page.hpp"
#include "nadir/plot/figures.hpp"
#include "nadir/report/bisect.hpp"
#include "nadir/report/compare.hpp"
#include "nadir/report/simulate.hpp"
#include "nadir/report/worst.hpp"

namespace nadir::report {

namespace {

using html::Cell;
using html::Page;

bool has(const Json& j, const std::string& pointer) { return j.contains(Json::json_pointer(pointer)); }
bool has_value(const Json& j, const std::string& pointer) {
  return has(j, pointer) && !j.at(Json::json_pointer(pointer)).is_null();
}
std::string str(const Json& j, const std::string& pointer) {
  if (!has_value(j, pointer)) return "";
  const auto& v = j.at(Json::json_pointer(pointer));
  return v.is_string() ? v.get<std::string>() : v.dump();
}

std::string disturbed_buses_text(const engine::Problem& pb) {
  const auto buses = pb.disturbed_buses();
  if (buses.size() == 1) return "bus " + std::to_string(buses[0]);
  if (pb.channels.empty()) return "all " + std::to_string(buses.size()) + " buses";
  std::string s = "buses ";
  for (std::size_t i = 0; i < buses.size(); ++i) s += (i ? "," : "") + std::to_string(buses[i]);
  return s;
}

std::string title_of(const std::string& command, const engine::Problem& pb) {
  return "nadir " + command + ": " + pb.kase.name + " under spec " + pb.spec_label;
}

std::string question_text(const engine::Problem& pb) {
  return "How large a disturbance can " + pb.kase.name + " take while every generator's frequency still meets spec " +
         pb.spec_label + "? Disturbances: " + distribution_text(pb) + ".";
}

// ----- bisect -------------------------------------------------------------------------------

void disturbance_paragraph(Page& p, const Json& j) {
  // The disturbance's size in MW and the frequency metrics come from the physical-units part of
  // the record ("disturbance", "metrics"); a build whose record lacks them says so.
  if (has_value(j, "/disturbance/max_net_imbalance_mw")) {
    p.paragraph_html("The critical disturbance at μ*: " + p.n("/disturbance/mw_per_bus", 7, "MW") +
                     " at most on any one bus; largest total |imbalance| " +
                     p.n("/disturbance/max_imbalance_mw", 7, "MW") + " (at t = " +
                     p.n("/disturbance/max_imbalance_time", 6, "s") + "), largest net imbalance " +
                     p.n("/disturbance/max_net_imbalance_mw", 7, "MW") + ".");
  } else {
    p.paragraph("The size of the net disturbance in MW is not in this build's JSON record (the "
                "disturbance object of the physical-units work); μ·w per bus is drawn in the figure below.",
                "note");
  }
}

void guarantee_paragraphs(Page& p, const engine::Problem& pb, const engine::BisectOptions& bo,
                          const engine::BisectSummary& s, const Json& j) {
  if (!has_value(j, "/risk")) {
    p.paragraph("No risk statement: " + (has_value(j, "/risk_note") ? str(j, "/risk_note") : std::string("none applies.")));
    return;
  }
  std::string g = "Guarantee: with confidence 1 − β = " + html_escape(confidence_text(bo.beta, html::number_text(1.0 - bo.beta, 6))) +
                  ", a disturbance drawn from " + html_escape(distribution_text(pb)) +
                  " and scaled by μ*_Q breaks the spec with probability at most ε = " + p.n("/risk/eps_nonconvex", 6) +
                  " (the paper's non-convex bound, support size s* = " + p.n("/support_size", 6) +
                  "; it holds whatever the shape of the feasible sets)";
  if (s.eps_convex)
    g += ", and at most ε = " + p.n("/risk/eps_convex", 6) + " by the one-variable convex bound, which " +
         html_escape(convex_assumption(s, "μ"));
  p.paragraph_html(g + ". Assumption: the disturbances the system meets are drawn independently from that distribution.");
  if (s.audit.ran)
    p.paragraph_html("Audit: " + p.n("/audit/points", 6) + " points in (0, μ*] on the critical scenario: " +
                     (s.audit.passed ? std::string("all feasible.")
                                     : html_escape(std::to_string(s.audit.infeasible_mu.size())) + " infeasible."));
  else
    p.paragraph("Audit: not run (nothing binds, --audit-points 0, or interrupted).", "note");
  if (s.validation.ran)
    p.paragraph_html("Validation: " + p.n("/validation/violations", 9) + " of " + p.n("/validation/scenarios", 9) +
                     " fresh scenarios violate the spec at μ* (rate " + p.n("/validation/rate", 6) +
                     ", Clopper–Pearson upper bound " + p.n("/validation/clopper_pearson_upper", 6) + ").");
  else
    p.paragraph("Validation: not asked (--validate M checks M fresh scenarios at μ*).", "note");
}

void curve_table(Page& p, const engine::BisectSummary& s) {
  if (s.curve.empty()) return;
  html::Table t;
  t.id = "curve";
  t.caption = "Trade-off: μ* and its risk after discarding the r worst scenarios";
  t.header = {"discarded r", "μ* (p.u.)", "ε non-convex", "ε discarding, convex"};
  for (std::size_t i = 0; i < s.curve.size(); ++i) {
    const std::string r = "/curve/" + std::to_string(i);
    t.rows.push_back({p.num(r + "/discarded", 6), p.num(r + "/mu_star"), p.num(r + "/eps_nonconvex", 6),
                      p.num(r + "/eps_discard", 6)});
  }
  p.table(t);
}

void answer_section(Page& p, const engine::Problem& pb, const engine::BisectOptions& bo,
                    const engine::BisectSummary& s, const Json& j) {
  p.open_section("answer", "The answer");
  switch (s.status) {
    case engine::BisectStatus::kInfeasibleAtZero:
      p.paragraph("The undisturbed system (μ = 0) already violates the spec: " + binding_text(pb, s.at_zero.decision) +
                      ". No disturbance is tolerated; check the spec's parameters.",
                  "answer");
      break;
    case engine::BisectStatus::kNotBinding:
      p.paragraph_html("μ*_Q ≥ μ_max = " + p.n("/mu_star", 7, "p.u.") + " (" + p.n("/mu_star_mw", 7, "MW") +
                           "): no scenario is violated below the search cap. Raise --mu-max to search further.",
                       "answer");
      break;
    default:
      p.paragraph_html(std::string(s.status == engine::BisectStatus::kInterrupted ? "Interrupted: μ̂ = " : "μ*_Q = ") +
                           p.n("/mu_star", 7, "p.u.") + " = " + p.n("/mu_star_mw", 7, "MW") +
                           " per disturbed bus (within " + p.n("/grid_step", 3, "p.u.") + ").",
                       "answer");
      if (s.status == engine::BisectStatus::kInterrupted)
        p.paragraph("An upper bound on μ*_Q over the scenarios checked before the interruption.", "warn");
      break;
  }
  if (s.status != engine::BisectStatus::kInfeasibleAtZero) {
    disturbance_paragraph(p, j);
    guarantee_paragraphs(p, pb, bo, s, j);
    curve_table(p, s);
  }
  p.paragraph_html("Work: " + p.n("/simulations", 12) + " simulations, " + p.n("/scenario_steps", 12) +
                       " scenario-steps, " + p.n("/refinements", 9) + " refinements, wall " + p.n("/wall_seconds", 3, "s") +
                       ".",
                   "note");
  p.close_section();
}

void metrics_table(Page& p, const Json& j) {
  if (!has_value(j, "/metrics/per_generator")) {
    p.paragraph("Per-generator frequency metrics (nadir, largest RoCoF, settling frequency) are not in this "
                "build's JSON record (the metrics object of the physical-units work); the figure shows the responses.",
                "note");
    return;
  }
  html::Table t;
  t.id = "metrics";
  t.caption = "Frequency metrics of the critical response at μ*, per generator";
  const std::string window = has_value(j, "/metrics/rocof_window_s")
                                 ? "over " + html::number_text(j.at(Json::json_pointer("/metrics/rocof_window_s")).get<double>(), 4) + " s"
                                 : "over a window";
  t.header = {"bus", "nadir (Hz)", "at t (s)", "zenith (Hz)", "max |RoCoF|, forward difference (Hz/s)",
              "max |RoCoF| " + window + " (Hz/s)", "f at the end (Hz)"};
  t.sortable = true;
  const std::size_t n = j.at(Json::json_pointer("/metrics/per_generator")).size();
  for (std::size_t g = 0; g < n; ++g) {
    const std::string r = "/metrics/per_generator/" + std::to_string(g);
    t.rows.push_back({p.num(r + "/bus", 6), p.num(r + "/nadir_hz", 8), p.num(r + "/t_nadir", 6), p.num(r + "/zenith_hz", 8),
                      p.num(r + "/max_abs_rocof", 6), p.num(r + "/max_abs_rocof_window", 6), p.num(r + "/f_end_hz", 8)});
  }
  p.table(t);
}

void binding_section(Page& p, const engine::Problem& pb, const engine::BisectOptions& bo,
                     const engine::BisectSummary& s, const BisectExtras& extras,
                     const engine::CriticalResponse& critical, const Json& j) {
  p.open_section("binding", "What binds");
  if (has_value(j, "/binding")) {
    p.paragraph_html("Binding requirement: <strong>" + html_escape(str(j, "/binding/subformula")) + "</strong>" +
                     (has_value(j, "/binding/generator_bus") ? " at generator bus " + p.n("/binding/generator_bus", 6) : "") +
                     (has_value(j, "/binding/time") ? ", t = " + p.n("/binding/time", 6, "s") : "") + " (ρ = " +
                     p.n("/binding/rho", 4) + ")" +
                     (s.critical_scenario >= 0 ? "; critical scenario " + p.n("/critical_scenario", 9) + " (0-based)" : "") +
                     ".");
  }
  if (s.status != engine::BisectStatus::kInterrupted)
    p.figure(bisect_svg(pb, bo, s, critical, extras.thresholds),
             "The critical response at μ*: every generator's frequency with the spec's bands, RoCoF, line angles, "
             "the disturbance, the tightest point; the distribution of the scenario thresholds.");
  metrics_table(p, j);
  p.close_section();
}

void bracket_table(Page& p, const std::string& w, bool with_q, const std::string& q_pointer) {
  html::Table t;
  t.id = "bracket";
  t.caption = "μ_cert ≤ robust μ ≤ μ_fals" + std::string(with_q ? " ≤ μ*_Q" : "") +
              " (worst case over every ‖w‖∞ ≤ 1, beside the sampled answer)";
  t.header = {"bound", "μ (p.u.)", "MW per bus", "what it is"};
  t.rows.push_back({Page::text("μ_cert, linear model"), p.num(w + "/mu_cert_linear/mu"), p.num(w + "/mu_cert_linear/mu_mw"),
                    Page::text("certified lower bound for the linearised Euler model (floating-point arithmetic with stated "
                               "margins, not interval arithmetic)")});
  t.rows.push_back({Page::text("μ_cert, Lur'e model"), p.num(w + "/mu_cert_lure/mu"), p.num(w + "/mu_cert_lure/mu_mw"),
                    Page::text("certified lower bound for the model nadir simulates (sector bound, small gain; floating-point "
                               "arithmetic with stated margins, not interval arithmetic)")});
  t.rows.push_back({Page::text("μ_fals"), p.num(w + "/mu_fals/mu"), Page::text(""),
                    Page::text("a witness disturbance breaks the spec here, as nadir's own simulator and monitor compute it "
                               "in floating point: an upper bound on the robust μ")});
  if (with_q)
    t.rows.push_back({Page::text("μ*_Q"), p.num(q_pointer), Page::text(""),
                      Page::text("the largest μ every sampled scenario withstands (not a worst case)")});
  p.table(t);
}

// ----- screen -------------------------------------------------------------------------------

bool shown_column(const std::string& c) {
  static const std::set<std::string> hidden = {"config", "points", "grid_step", "support_size", "refinements",
                                               "scenario_steps", "binding_rho", "critical_scenario"};
  return !hidden.count(c);
}

void screen_table(Page& p, const Json& j) {
  html::Table t;
  t.id = "points";
  t.caption = "Every operating point (click a header to sort)";
  t.sortable = true;
  std::vector<std::string> cols;
  for (const auto& c : j.at("columns"))
    if (shown_column(c.get<std::string>())) cols.push_back(c.get<std::string>());
  t.header = cols;
  const auto& rows = j.at("rows");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::vector<Cell> r;
    for (const auto& c : cols) {
      const std::string ptr = "/rows/" + std::to_string(i) + "/" + c;
      const auto& v = rows[i].contains(c) ? rows[i][c] : Json(nullptr);
      if (v.is_number()) r.push_back(p.num(ptr, 7));
      else r.push_back(Page::text(v.is_null() ? "" : v.is_string() ? v.get<std::string>() : v.dump()));
    }
    t.rows.push_back(std::move(r));
  }
  p.table(t);
}

// ----- compare ------------------------------------------------------------------------------

void compare_tables(Page& p, const engine::CompareSummary& s) {
  html::Table ref;
  ref.id = "reference";
  ref.caption = "CVODE reference: μ*_Q at each relative tolerance (the tightest is the reference)";
  ref.header = {"rtol", "μ*_Q (p.u.)", "median μ_i* (p.u.)", "relative change of μ*_Q"};
  for (std::size_t i = 0; i < s.reference.size(); ++i) {
    const std::string r = "/reference/tolerances/" + std::to_string(i);
    ref.rows.push_back({p.num(r + "/rtol", 3), p.num(r + "/mu_star"), p.num(r + "/median_mu_i"),
                        p.num(r + "/rel_change_mu_star", 3)});
  }
  p.table(ref);
  html::Table e;
  e.id = "euler";
  e.caption = "Forward Euler at each step Δt against the reference";
  e.header = {"Δt (s)", "ρ(I+ΔtA)", "μ*_Q Euler (p.u.)", "error of μ*_Q", "error of median μ_i*", "max |Δf| (Hz)",
              "local order"};
  e.sortable = true;
  for (std::size_t i = 0; i < s.rows.size(); ++i) {
    const std::string r = "/rows/" + std::to_string(i);
    e.rows.push_back({p.num(r + "/dt", 6), p.num(r + "/spectral_radius", 5), p.num(r + "/euler/mu_star"),
                      p.num(r + "/rel_err_mu_star", 3), p.num(r + "/rel_err_median", 3), p.num(r + "/err_f", 3),
                      p.num(r + "/local_order", 3)});
  }
  p.table(e);
}

}  // namespace

std::string bisect_html(const engine::Problem& pb, const engine::BisectOptions& bo, const engine::BisectSummary& s,
                        const BisectExtras& extras, const engine::CriticalResponse& critical, const Invocation& how) {
  const Json j = bisect_json(pb, bo, s, extras);
  Page p(title_of("bisect", pb), j);
  html::question(p, question_text(pb) + " Answered over Q = " + std::to_string(pb.Q) +
                        " sampled disturbances with the scenario-theory risk bound at confidence 1 − β = " +
                        html_escape(confidence_text(bo.beta, html::number_text(1.0 - bo.beta, 6))) + ".");
  answer_section(p, pb, bo, s, j);
  binding_section(p, pb, bo, s, extras, critical, j);
  if (extras.worst) {
    p.open_section("worst", "Worst case beside the sampled answer");
    bracket_table(p, "/worst", true, "/mu_star");
    p.close_section();
  }
  html::case_section(p, pb, "/problem");
  html::spec_section(p, pb);
  html::warnings_section(p, pb.warnings);
  html::reproduce_section(p, how);
  return p.finish();
}

std::string screen_html(const ScreenRun& run, const engine::ScreenSummary& s, const engine::Table& table,
                        const std::vector<std::string>& warnings, const Invocation& how) {
  const Json j = screen_json(run, s, table);
  const engine::Problem pb = engine::make_problem(*run.base);
  Page p("nadir screen: " + pb.kase.name + " over " + point_names_text(*run.points), j);
  html::question(p, "How does the largest disturbance scale μ*_Q of " + pb.kase.name + " change over " +
                        point_names_text(*run.points) + "? Every point uses the same " + distribution_text(pb) + ".");
  p.open_section("answer", "The answer at every point");
  p.paragraph_html(p.n("/computed", 9) + " point(s) computed of " + p.n("/points_in_shard", 9) + " in this shard (" +
                   p.n("/points_total", 9) + " in the screen), wall " + p.n("/wall_seconds", 3, "s") + ".");
  screen_table(p, j);
  const std::string svg = screen_svg(run, table, run.axes.size() == 2);
  if (!svg.empty())
    p.figure(svg, run.axes.size() == 2 ? "μ* over both axes as a heat map (points without a μ* are left blank)."
                                       : "μ* against the screened parameter.");
  else
    p.paragraph("No figure: it needs one or two numeric --vary axes (not a points file or a spec axis).", "note");
  p.close_section();
  html::case_section(p, pb, "");
  bool spec_axis = false;
  for (const auto& a : run.axes) spec_axis = spec_axis || !a.levels.empty();
  if (spec_axis) {
    p.open_section("spec", "The requirements");
    p.paragraph("The spec is one of the screen's axes: each row names its spec; `nadir stl --list` describes the presets.");
    p.close_section();
  } else {
    html::spec_section(p, pb);
  }
  html::warnings_section(p, warnings);
  html::reproduce_section(p, how);
  return p.finish();
}

std::string compare_html(const engine::Problem& probe, const engine::ProblemOptions& base,
                         const engine::CompareOptions& co, const engine::CompareSummary& s, const Invocation& how) {
  const Json j = compare_json(probe, base, co, s);
  Page p(title_of("compare", probe), j);
  html::question(p, "How does forward Euler's step Δt change the answer μ*_Q for " + probe.kase.name + " under spec " +
                        probe.spec_label + ", against the CVODE reference? " +
                        (s.mode == engine::HoldMode::kFixed ? "The disturbance process is held fixed (hold " +
                                                                  html::number_text(s.hold, 6) + " s) for every Δt."
                                                            : "The disturbance is redrawn every step (h = Δt)."));
  p.open_section("answer", "The answer");
  if (s.largest_dt_within)
    p.paragraph_html("Largest Δt within " + p.n("/within", 3) + " (relative) of the reference, with every finer row: " +
                         p.n("/largest_dt_within", 6, "s") + ".",
                     "answer");
  else
    p.paragraph("No Δt of the list is within the tolerance of the reference (with every finer row).", "answer");
  p.paragraph_html("Fitted order of the trajectory error: " + p.n("/fitted_order", 3) + " (forward Euler is order 1).");
  compare_tables(p, s);
  if (s.status != engine::CompareStatus::kInterrupted)
    p.figure(compare_svg(probe, s), "μ*_Q and the trajectory error against Δt (log axes), with the CVODE reference.");
  p.close_section();
  html::case_section(p, probe, "");
  html::spec_section(p, probe);
  std::vector<std::string> warnings = s.problem_warnings;
  warnings.insert(warnings.end(), s.warnings.begin(), s.warnings.end());
  html::warnings_section(p, warnings);
  html::reproduce_section(p, how);
  return p.finish();
}

std::string worst_html(const engine::Problem& pb, const engine::WorstSummary& w, const engine::TrajectoryResult* witness,
                       const std::string& witness_file, const Invocation& how) {
  const Json j = worst_command_json(pb, w, witness_file);
  Page p(title_of("worst", pb), j);
  html::question(p, "What is the smallest disturbance scale μ at which some disturbance with ‖w‖∞ ≤ 1 on " +
                        disturbed_buses_text(pb) + " breaks spec " + pb.spec_label + " for " + pb.kase.name + "?");
  p.open_section("answer", "The bracket");
  bracket_table(p, "/worst", w.mu_star_q.has_value(), "/mu_star_q");
  p.paragraph("No disturbance with ‖w‖∞ ≤ 1 breaks the spec below μ_cert (proved for nadir's Euler model under the "
              "assumptions of docs/worst-case.md); the witness breaks it at μ_fals (shown below). The robust μ lies between.");
  p.close_section();
  p.open_section("witness", "The witness");
  if (witness && w.falsifier.found) {
    p.paragraph_html("Found by " + html_escape(w.falsifier.origin) + " after " + p.n("/worst/mu_fals/simulations", 9) +
                     " simulations; it breaks <strong>" + html_escape(str(j, "/worst/mu_fals/binding/subformula")) +
                     "</strong>" +
                     (has_value(j, "/worst/mu_fals/binding/time") ? " at t = " + p.n("/worst/mu_fals/binding/time", 6, "s") : "") +
                     " (ρ = " + p.n("/worst/mu_fals/rho", 4) + ").");
    p.figure(plot::simulate_figure(response_data(pb, *witness, w.falsifier.mu, "the falsifier's witness")).svg(),
             "The witness's response at μ_fals: every generator's frequency with the spec's bands, RoCoF, line angles, "
             "the disturbance, the tightest point.");
  } else {
    p.paragraph(w.falsifier_ran ? "The falsifier found no witness within its budget." : "The falsifier did not run (--no-falsify).",
                "note");
  }
  p.close_section();
  html::case_section(p, pb, "/problem");
  html::spec_section(p, pb);
  html::warnings_section(p, pb.warnings);
  html::reproduce_section(p, how);
  return p.finish();
}

}  // namespace nadir::report
