#include "nadir/report/compare.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "nadir/plot/figures.hpp"

namespace nadir::report {

namespace {

// Fixed-width numbers for the table ("—" for a missing value).
std::string g(std::optional<double> x, int prec = 4) {
  if (!x) return "—";
  if (std::isinf(*x)) return *x > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s << std::setprecision(prec) << *x;
  return s.str();
}
std::string pct(std::optional<double> x) {
  if (!x) return "—";
  std::ostringstream s;
  s << std::showpos << std::setprecision(3) << 100.0 * *x << "%";
  return s.str();
}
std::string cell(const std::string& s, int w) {
  // Pads by code points (the table has a few non-ASCII symbols).
  int cps = 0;
  for (unsigned char c : s) cps += (c & 0xC0) != 0x80;
  return std::string(static_cast<std::size_t>(std::max(0, w - cps)), ' ') + s;
}

std::string run_mu(const engine::ThresholdRun& r) {
  if (r.status == engine::RunStatus::kOk) return g(r.mu_star, 7);
  if (r.status == engine::RunStatus::kNotBinding) return "≥" + g(r.mu_star, 4);
  return engine::to_string(r.status);
}

Json opt_json(std::optional<double> x) {
  return x ? json_number(*x) : Json(nullptr);
}

Json run_json(const engine::ThresholdRun& r) {
  Json j;
  j["status"] = engine::to_string(r.status);
  j["dt"] = r.dt;
  if (r.rtol > 0) {
    j["rtol"] = r.rtol;
    j["atol"] = r.atol;
  }
  const bool ok = r.has_mu_star();
  j["mu_star"] = ok ? Json(r.mu_star) : Json(nullptr);
  j["critical_scenario"] = r.critical >= 0 ? Json(r.critical) : Json(nullptr);
  j["median_mu_i"] = ok ? Json(r.median) : Json(nullptr);
  Json b;
  b["subformula"] = r.binding_subformula.empty() ? Json(nullptr) : Json(r.binding_subformula);
  b["generator_bus"] = r.binding_generator_bus >= 0 ? Json(r.binding_generator_bus) : Json(nullptr);
  b["time"] = r.binding_time >= 0 ? Json(r.binding_time) : Json(nullptr);
  j["binding"] = b;
  j["mu_i"] = r.mu_i;
  j["simulations"] = r.simulations;
  j["scenario_steps"] = r.scenario_steps;
  j["wall_seconds"] = r.wall_seconds;
  return j;
}

}  // namespace

std::string compare_csv(const engine::CompareSummary& s) {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "dt,steps,hold_steps,spectral_radius,max_stable_dt,stable,euler_status,mu_star_euler,critical_euler,"
       "median_mu_i_euler,cvode_status,mu_star_cvode_same_dt,rel_err_mu_star,rel_err_median,"
       "rel_err_mu_star_same_dt,process_effect,err_f_hz,err_rocof_hz_per_s,err_zmax_rad,local_order,"
       "wall_seconds,exp_euler_status,mu_star_exp_euler,critical_exp_euler,median_mu_i_exp_euler,"
       "rel_err_mu_star_exp_euler,rel_err_median_exp_euler,rel_err_mu_star_same_dt_exp_euler,err_f_hz_exp_euler,"
       "err_rocof_hz_per_s_exp_euler,err_zmax_rad_exp_euler,local_order_exp_euler\n";
  auto opt = [&](std::optional<double> x) {
    if (x) o << *x;
  };
  for (const auto& r : s.rows) {
    o << r.dt << "," << r.steps << "," << r.hold_steps << "," << r.stability.spectral_radius << ","
      << r.stability.max_stable_dt << "," << (r.stability.stable ? 1 : 0) << "," << engine::to_string(r.euler.status) << ",";
    if (r.euler.has_mu_star()) o << r.euler.mu_star;
    o << ",";
    if (r.euler.critical >= 0) o << r.euler.critical;
    o << ",";
    if (r.euler.has_mu_star()) o << r.euler.median;
    o << ",";
    if (r.cvode) o << engine::to_string(r.cvode->status);
    o << ",";
    if (r.cvode && r.cvode->has_mu_star()) o << r.cvode->mu_star;
    o << ",";
    opt(r.rel_err_mu_star);
    o << ",";
    opt(r.rel_err_median);
    o << ",";
    opt(r.rel_err_mu_star_same_dt);
    o << ",";
    opt(r.process_effect);
    o << ",";
    opt(r.err_f);
    o << ",";
    opt(r.err_rocof);
    o << ",";
    opt(r.err_zmax);
    o << ",";
    opt(r.local_order);
    o << "," << r.wall_seconds << ",";
    if (r.exp_euler) {
      const engine::SchemeRow& x = *r.exp_euler;
      o << engine::to_string(x.run.status) << ",";
      if (x.run.has_mu_star()) o << x.run.mu_star;
      o << ",";
      if (x.run.critical >= 0) o << x.run.critical;
      o << ",";
      if (x.run.has_mu_star()) o << x.run.median;
      for (const auto& v : {x.rel_err_mu_star, x.rel_err_median, x.rel_err_mu_star_same_dt, x.err_f, x.err_rocof,
                            x.err_zmax, x.local_order}) {
        o << ",";
        opt(v);
      }
    } else {
      o << ",,,,,,,,,,";
    }
    o << "\n";
  }
  return o.str();
}

std::string compare_text(const engine::Problem& probe, const engine::CompareOptions& co, const engine::CompareSummary& s) {
  std::ostringstream out;
  const bool fixed = s.mode == engine::HoldMode::kFixed;
  const auto& md = probe.build.model;
  out << "case " << probe.kase.name << ": " << md.m << " generator bus(es), " << md.n << " other bus(es), "
            << md.lines << " line(s), " << md.nx << " states; spec " << probe.spec_label << " (ε = " << probe.options.eps
            << "), horizon " << s.horizon << " s\n";
  out << "scenarios: Q = " << s.Q
            << (probe.options.scenario_kind == engine::ScenarioKind::kFile
                    ? " from " + probe.options.scenarios_file
                    : " random (seed " + std::to_string(probe.options.seed) + ")")
            << "\n";
  if (fixed)
    out << "disturbance process held FIXED: w piecewise constant with hold h = " << s.hold
              << " s, the same scenarios w(t) at every Δt, so rows differ by the step alone\n";
  else
    out << "disturbance process FOLLOWS Δt (the paper's set-up): w redrawn every step (h = Δt), so the "
                 "scenarios themselves change from row to row\n";
  out << "threshold grid step " << std::setprecision(4) << s.grid_step << " p.u.\n\n";

  out << "CVODE reference (BDF), sampled at Δt = " << s.reference_dt << " s"
            << (fixed ? "" : " with h = Δt") << ":\n";
  out << cell("rtol", 8) << cell("atol", 8) << cell("μ*_Q", 12) << cell("crit", 6) << cell("median μ_i*", 13)
            << cell("Δμ*_Q vs prev", 15) << cell("max Δμ_i*", 11) << cell("wall s", 8) << "\n";
  for (const auto& p : s.reference) {
    out << cell(g(p.run.rtol, 2), 8) << cell(g(p.run.atol, 2), 8) << cell(run_mu(p.run), 12)
              << cell(p.run.critical >= 0 ? std::to_string(p.run.critical) : "—", 6)
              << cell(p.run.has_mu_star() ? g(p.run.median, 7) : "—", 13) << cell(pct(p.rel_change_mu_star), 15)
              << cell(p.max_rel_change_mu_i ? g(100.0 * *p.max_rel_change_mu_i, 3) + "%" : "—", 11)
              << cell(g(p.run.wall_seconds, 3), 8) << "\n";
  }
  out << "(the last rtol is the reference; the changes between successive rtol show it has converged)\n\n";

  out << cell("Δt s", 8) << cell("ρ(I+ΔtA)", 10) << cell("μ*_Q Euler", 12) << cell("crit", 6);
  if (!fixed) out << cell("μ*_Q CVODE", 12) << cell("process", 10);
  else if (co.cvode_each_dt) out << cell("μ*_Q CVODE", 12) << cell("err same Δt", 12);
  out << cell("err μ*_Q", 10) << cell("err med", 10) << cell("max|Δf| Hz", 11) << cell("|Δrocof|", 10)
            << cell("|Δzmax| rad", 12) << cell("order", 7) << cell("wall s", 9) << "\n";
  for (const auto& r : s.rows) {
    out << cell(g(r.dt, 4), 8) << cell(g(r.stability.spectral_radius, 6), 10);
    if (r.euler.status == engine::RunStatus::kUnstable)
      out << cell("unstable", 12) << cell("—", 6);
    else
      out << cell(run_mu(r.euler), 12) << cell(r.euler.critical >= 0 ? std::to_string(r.euler.critical) : "—", 6);
    if (!fixed || co.cvode_each_dt) {
      out << cell(r.cvode ? run_mu(*r.cvode) : "—", 12)
                << cell(fixed ? pct(r.rel_err_mu_star_same_dt) : pct(r.process_effect), fixed ? 12 : 10);
    }
    out << cell(pct(r.rel_err_mu_star), 10) << cell(pct(r.rel_err_median), 10) << cell(g(r.err_f, 3), 11)
              << cell(g(r.err_rocof, 3), 10) << cell(g(r.err_zmax, 3), 12) << cell(g(r.local_order, 3), 7)
              << cell(g(r.wall_seconds, 3), 9) << "\n";
  }
  out << "\n";
  for (const auto& r : s.rows)
    if (r.euler.status == engine::RunStatus::kUnstable)
      out << "Δt = " << r.dt << " s: forward Euler unstable (spectral radius " << r.stability.spectral_radius
                << " ≥ 1; stable below " << r.stability.max_stable_dt << " s), skipped"
                << (r.cvode && r.cvode->has_mu_star() ? "; CVODE at this Δt: μ*_Q = " + g(r.cvode->mu_star, 7) : "") << "\n";
  out << "fitted order of the trajectory error (least squares of log max|Δf| on log Δt): " << g(s.fitted_order, 3)
            << "\n";
  out << "largest Δt with Euler's μ*_Q within " << 100.0 * co.within << " % of CVODE's"
            << " (and every finer Δt of the list too): "
            << (s.largest_dt_within ? g(s.largest_dt_within, 6) + " s" : std::string("none")) << "\n\n";
  const bool any_exp =
      std::any_of(s.rows.begin(), s.rows.end(), [](const engine::CompareRow& r) { return r.exp_euler.has_value(); });
  if (any_exp) {
    out << "exponential Euler (exact linear part, stable at every Δt), same scenarios:\n";
    out << cell("Δt s", 8) << cell("μ*_Q exp", 12) << cell("crit", 6);
    if (fixed && co.cvode_each_dt) out << cell("err same Δt", 12);
    out << cell("err μ*_Q", 10) << cell("err med", 10) << cell("max|Δf| Hz", 11) << cell("|Δrocof|", 10)
        << cell("|Δzmax| rad", 12) << cell("order", 7) << "\n";
    for (const auto& r : s.rows) {
      if (!r.exp_euler) continue;
      const engine::SchemeRow& x = *r.exp_euler;
      out << cell(g(r.dt, 4), 8) << cell(run_mu(x.run), 12)
          << cell(x.run.critical >= 0 ? std::to_string(x.run.critical) : "—", 6);
      if (fixed && co.cvode_each_dt) out << cell(pct(x.rel_err_mu_star_same_dt), 12);
      out << cell(pct(x.rel_err_mu_star), 10) << cell(pct(x.rel_err_median), 10) << cell(g(x.err_f, 3), 11)
          << cell(g(x.err_rocof, 3), 10) << cell(g(x.err_zmax, 3), 12) << cell(g(x.local_order, 3), 7) << "\n";
    }
    out << "fitted order of exp-euler's trajectory error: " << g(s.exp_euler_fitted_order, 3) << "\n";
    out << "largest Δt with exp-euler's μ*_Q within " << 100.0 * co.within << " % of CVODE's"
        << " (and every finer Δt of the list too): "
        << (s.exp_euler_largest_dt_within ? g(s.exp_euler_largest_dt_within, 6) + " s" : std::string("none"))
        << "\n\n";
  }
  out << "what the columns measure:\n";
  if (fixed) {
    out << "  err μ*_Q, err med: (Euler − CVODE reference)/reference for μ*_Q and the median μ_i*; the same\n"
                 "    scenarios everywhere, so this is the whole effect of the step: Euler's integration error plus\n"
                 "    the spec being sampled at Δt (the reference samples at Δt = "
              << s.reference_dt << " s)\n";
    if (co.cvode_each_dt)
      out << "  err same Δt: Euler against CVODE sampled at the same Δt: integration error alone\n";
  } else {
    out << "  err μ*_Q, err med: Euler against CVODE on the same scenarios and grid: the discretisation effect\n"
                 "  process: CVODE μ*_Q at this Δt against CVODE at the largest Δt: how μ* moves because the\n"
                 "    disturbance process itself changes with Δt (no integration error in it)\n";
  }
  out << "  max|Δf|, |Δrocof|, |Δzmax|: max over samples of |Euler − CVODE| at μ = " << std::setprecision(7)
            << s.trajectory_mu << " p.u. on scenarios";
  for (long i : s.trajectory_scenarios) out << " " << i;
  out << ", both sampled at Δt: integration error alone; order: local slope against the previous row\n";
  if (any_exp)
    out << "  exponential Euler: the same columns for exp-euler (its linear part is exact, only the held\n"
           "    line nonlinearity errs), on the same scenarios and against the same reference\n";
  out << "wall " << std::setprecision(3) << s.wall_seconds << " s\n";
  return out.str();
}

// The --plot figure: μ*_Q and the trajectory error against Δt (log axes), with the CVODE
// reference line (fixed hold only: in --hold-follows-dt every row has its own reference).
std::string compare_svg(const engine::Problem& probe, const engine::CompareSummary& s) {
  plot::CompareData d;
  d.title = "Euler against CVODE: " + probe.options.case_name + ", spec " + probe.spec_label;
  std::ostringstream sub;
  if (s.mode == engine::HoldMode::kFixed) {
    sub << "disturbance held " << s.hold << " s, the same " << s.Q << " scenarios on every row";
  } else {
    sub << "w redrawn every step (h = Δt): each row has its own " << s.Q << " scenarios";
  }
  d.subtitle = {sub.str()};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& r : s.rows) {
    const bool has = r.euler.has_mu_star();
    d.dt.push_back(r.dt);
    d.mu_star.push_back(has ? r.euler.mu_star : nan);
    d.error.push_back(r.err_f ? *r.err_f : nan);
  }
  if (s.mode == engine::HoldMode::kFixed && !s.reference.empty() &&
      s.reference.back().run.status == engine::RunStatus::kOk) {
    std::ostringstream lab;
    lab << "CVODE (rtol " << s.reference.back().run.rtol << ", sampled at " << s.reference_dt << " s)";
    d.mu_star_reference = s.reference.back().run.mu_star;
    d.reference_label = lab.str();
  }
  std::ostringstream cap;
  cap << "trajectory error at μ = " << s.trajectory_mu << " p.u. on the critical scenarios; unstable Δt are left out";
  d.caption = {cap.str()};
  return plot::compare_figure(d).svg();
}

Json compare_json(const engine::Problem& probe, const engine::ProblemOptions& o, const engine::CompareOptions& co,
                const engine::CompareSummary& s) {
  Json j;
  j["command"] = "compare";
  j["status"] = engine::to_string(s.status);
  j["mode"] = engine::to_string(s.mode);
  j["hold"] = s.mode == engine::HoldMode::kFixed ? Json(s.hold) : Json(nullptr);
  j["Q"] = s.Q;
  j["horizon"] = s.horizon;
  j["grid_step"] = s.grid_step;
  j["within"] = co.within;
  Json ref = Json::object();
  ref["dt"] = s.reference_dt;
  Json pts = Json::array();
  for (const auto& p : s.reference) {
    Json pj = run_json(p.run);
    pj["rel_change_mu_star"] = opt_json(p.rel_change_mu_star);
    pj["max_rel_change_mu_i"] = opt_json(p.max_rel_change_mu_i);
    pts.push_back(pj);
  }
  ref["tolerances"] = pts;
  j["reference"] = ref;
  Json rows = Json::array();
  for (const auto& r : s.rows) {
    Json rj;
    rj["dt"] = r.dt;
    rj["steps"] = r.steps;
    rj["hold_steps"] = r.hold_steps;
    rj["stable"] = r.stability.stable;
    rj["spectral_radius"] = r.stability.spectral_radius;
    rj["max_stable_dt"] = r.stability.max_stable_dt;
    rj["euler"] = run_json(r.euler);
    rj["cvode"] = r.cvode ? run_json(*r.cvode) : Json(nullptr);
    rj["rel_err_mu_star"] = opt_json(r.rel_err_mu_star);
    rj["rel_err_median"] = opt_json(r.rel_err_median);
    rj["rel_err_mu_star_same_dt"] = opt_json(r.rel_err_mu_star_same_dt);
    rj["process_effect"] = opt_json(r.process_effect);
    rj["err_f"] = opt_json(r.err_f);
    rj["err_rocof"] = opt_json(r.err_rocof);
    rj["err_zmax"] = opt_json(r.err_zmax);
    rj["local_order"] = opt_json(r.local_order);
    if (r.exp_euler) {
      const engine::SchemeRow& x = *r.exp_euler;
      Json xj = run_json(x.run);
      xj["rel_err_mu_star"] = opt_json(x.rel_err_mu_star);
      xj["rel_err_median"] = opt_json(x.rel_err_median);
      xj["rel_err_mu_star_same_dt"] = opt_json(x.rel_err_mu_star_same_dt);
      xj["err_f"] = opt_json(x.err_f);
      xj["err_rocof"] = opt_json(x.err_rocof);
      xj["err_zmax"] = opt_json(x.err_zmax);
      xj["local_order"] = opt_json(x.local_order);
      rj["exp_euler"] = xj;
    } else {
      rj["exp_euler"] = nullptr;
    }
    rj["scenario_digest"] = r.scenario_digest;
    rj["wall_seconds"] = r.wall_seconds;
    rows.push_back(rj);
  }
  j["rows"] = rows;
  j["trajectory"] = {{"mu", s.trajectory_mu}, {"scenarios", s.trajectory_scenarios}};
  j["fitted_order"] = opt_json(s.fitted_order);
  j["largest_dt_within"] = opt_json(s.largest_dt_within);
  j["exp_euler_fitted_order"] = opt_json(s.exp_euler_fitted_order);
  j["exp_euler_largest_dt_within"] = opt_json(s.exp_euler_largest_dt_within);
  j["wall_seconds"] = s.wall_seconds;
  Json pj = problem_json(probe);
  pj.erase("dt");
  pj.erase("steps");
  pj.erase("euler_spectral_radius");
  pj.erase("max_stable_dt");
  pj.erase("integrator");
  pj.erase("integrator_reason");
  pj["horizon"] = s.horizon;
  pj["scenarios"]["kind"] = o.scenario_kind == engine::ScenarioKind::kFile ? "file" : "random";
  if (o.scenario_kind == engine::ScenarioKind::kFile) pj["scenarios"]["file"] = o.scenarios_file;
  pj["scenarios"]["hold"] = s.mode == engine::HoldMode::kFixed ? Json(s.hold) : Json("dt");
  pj["scenarios"]["Q"] = s.Q;
  j["problem"] = pj;
  j["version"] = pj["version"];
  std::vector<std::string> warnings = s.problem_warnings;
  warnings.insert(warnings.end(), s.warnings.begin(), s.warnings.end());
  j["warnings"] = warnings;
  return j;
}

}  // namespace nadir::report
