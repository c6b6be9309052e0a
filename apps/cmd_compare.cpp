// `nadir compare`: the discretisation study. Euler μ*_Q, μ_i* and trajectory errors at every Δt of a
// list against the CVODE reference (itself shown converged over a list of tolerances), with the
// disturbance process held fixed (default) or redrawn every step (`--hold-follows-dt`).
#include <unistd.h>

#include <atomic>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "nadir/engine/compare.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/plot/figures.hpp"
#include "output.hpp"
#include "problem_flags.hpp"
#include "report.hpp"

namespace nadir::app {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_compare_signal(int) { g_stop.store(true); }

struct CompareFlags {
  ProblemFlags problem;
  engine::CompareOptions compare;
  std::string dt_list;
  std::string rtol_list = "1e-6,1e-8,1e-10";
  bool follows = false;
  bool quiet = false;
  std::string json;
  std::string csv;
  std::string plot;
};

std::vector<double> parse_list(const std::string& text, const std::string& flag) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double v = 0.0;
    auto [p, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || p != item.data() + item.size())
      throw CLI::ValidationError(flag, "'" + item + "' is not a number (a comma-separated list, e.g. 0.5,0.1,0.05)");
    out.push_back(v);
  }
  if (out.empty()) throw CLI::ValidationError(flag, "the list is empty");
  return out;
}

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

bool usable(const engine::ThresholdRun& r) {
  return r.status == engine::RunStatus::kOk || r.status == engine::RunStatus::kNotBinding;
}

std::string run_mu(const engine::ThresholdRun& r) {
  if (r.status == engine::RunStatus::kOk) return g(r.mu_star, 7);
  if (r.status == engine::RunStatus::kNotBinding) return "≥" + g(r.mu_star, 4);
  return engine::to_string(r.status);
}

nlohmann::ordered_json opt_json(std::optional<double> x) {
  return x ? json_number(*x) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json run_json(const engine::ThresholdRun& r) {
  nlohmann::ordered_json j;
  j["status"] = engine::to_string(r.status);
  j["dt"] = r.dt;
  if (r.rtol > 0) {
    j["rtol"] = r.rtol;
    j["atol"] = r.atol;
  }
  const bool ok = usable(r);
  j["mu_star"] = ok ? nlohmann::ordered_json(r.mu_star) : nlohmann::ordered_json(nullptr);
  j["critical_scenario"] = r.critical >= 0 ? nlohmann::ordered_json(r.critical) : nlohmann::ordered_json(nullptr);
  j["median_mu_i"] = ok ? nlohmann::ordered_json(r.median) : nlohmann::ordered_json(nullptr);
  nlohmann::ordered_json b;
  b["subformula"] = r.binding_subformula.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.binding_subformula);
  b["generator_bus"] = r.binding_generator_bus >= 0 ? nlohmann::ordered_json(r.binding_generator_bus) : nlohmann::ordered_json(nullptr);
  b["time"] = r.binding_time >= 0 ? nlohmann::ordered_json(r.binding_time) : nlohmann::ordered_json(nullptr);
  j["binding"] = b;
  j["mu_i"] = r.mu_i;
  j["simulations"] = r.simulations;
  j["scenario_steps"] = r.scenario_steps;
  j["wall_seconds"] = r.wall_seconds;
  return j;
}

std::string csv_text(const engine::CompareSummary& s) {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "dt,steps,hold_steps,spectral_radius,max_stable_dt,stable,euler_status,mu_star_euler,critical_euler,"
       "median_mu_i_euler,cvode_status,mu_star_cvode_same_dt,rel_err_mu_star,rel_err_median,"
       "rel_err_mu_star_same_dt,process_effect,err_f_hz,err_rocof_hz_per_s,err_zmax_rad,local_order,"
       "wall_seconds\n";
  auto opt = [&](std::optional<double> x) {
    if (x) o << *x;
  };
  for (const auto& r : s.rows) {
    o << r.dt << "," << r.steps << "," << r.hold_steps << "," << r.stability.spectral_radius << ","
      << r.stability.max_stable_dt << "," << (r.stability.stable ? 1 : 0) << "," << engine::to_string(r.euler.status) << ",";
    if (usable(r.euler)) o << r.euler.mu_star;
    o << ",";
    if (r.euler.critical >= 0) o << r.euler.critical;
    o << ",";
    if (usable(r.euler)) o << r.euler.median;
    o << ",";
    if (r.cvode) o << engine::to_string(r.cvode->status);
    o << ",";
    if (r.cvode && usable(*r.cvode)) o << r.cvode->mu_star;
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
    o << "," << r.wall_seconds << "\n";
  }
  return o.str();
}

void print_text(const engine::CompareSummary& s, const engine::Problem& probe, const engine::CompareOptions& co) {
  const bool fixed = s.mode == engine::HoldMode::kFixed;
  const auto& md = probe.build.model;
  std::cout << "case " << probe.kase.name << ": " << md.m << " generator bus(es), " << md.n << " other bus(es), "
            << md.lines << " line(s), " << md.nx << " states; spec " << probe.spec_label << " (ε = " << probe.options.eps
            << "), horizon " << s.horizon << " s\n";
  std::cout << "scenarios: Q = " << s.Q
            << (probe.options.scenario_kind == engine::ScenarioKind::kFile
                    ? " from " + probe.options.scenarios_file
                    : " random (seed " + std::to_string(probe.options.seed) + ")")
            << "\n";
  if (fixed)
    std::cout << "disturbance process held FIXED: w piecewise constant with hold h = " << s.hold
              << " s, the same scenarios w(t) at every Δt, so rows differ by the step alone\n";
  else
    std::cout << "disturbance process FOLLOWS Δt (the paper's set-up): w redrawn every step (h = Δt), so the "
                 "scenarios themselves change from row to row\n";
  std::cout << "threshold grid step " << std::setprecision(4) << s.grid_step << " p.u.\n\n";

  std::cout << "CVODE reference (BDF), sampled at Δt = " << s.reference_dt << " s"
            << (fixed ? "" : " with h = Δt") << ":\n";
  std::cout << cell("rtol", 8) << cell("atol", 8) << cell("μ*_Q", 12) << cell("crit", 6) << cell("median μ_i*", 13)
            << cell("Δμ*_Q vs prev", 15) << cell("max Δμ_i*", 11) << cell("wall s", 8) << "\n";
  for (const auto& p : s.reference) {
    std::cout << cell(g(p.run.rtol, 2), 8) << cell(g(p.run.atol, 2), 8) << cell(run_mu(p.run), 12)
              << cell(p.run.critical >= 0 ? std::to_string(p.run.critical) : "—", 6)
              << cell(usable(p.run) ? g(p.run.median, 7) : "—", 13) << cell(pct(p.rel_change_mu_star), 15)
              << cell(p.max_rel_change_mu_i ? g(100.0 * *p.max_rel_change_mu_i, 3) + "%" : "—", 11)
              << cell(g(p.run.wall_seconds, 3), 8) << "\n";
  }
  std::cout << "(the last rtol is the reference; the changes between successive rtol show it has converged)\n\n";

  std::cout << cell("Δt s", 8) << cell("ρ(I+ΔtA)", 10) << cell("μ*_Q Euler", 12) << cell("crit", 6);
  if (!fixed) std::cout << cell("μ*_Q CVODE", 12) << cell("process", 10);
  else if (co.cvode_each_dt) std::cout << cell("μ*_Q CVODE", 12) << cell("err same Δt", 12);
  std::cout << cell("err μ*_Q", 10) << cell("err med", 10) << cell("max|Δf| Hz", 11) << cell("|Δrocof|", 10)
            << cell("|Δzmax| rad", 12) << cell("order", 7) << cell("wall s", 9) << "\n";
  for (const auto& r : s.rows) {
    std::cout << cell(g(r.dt, 4), 8) << cell(g(r.stability.spectral_radius, 6), 10);
    if (r.euler.status == engine::RunStatus::kUnstable)
      std::cout << cell("unstable", 12) << cell("—", 6);
    else
      std::cout << cell(run_mu(r.euler), 12) << cell(r.euler.critical >= 0 ? std::to_string(r.euler.critical) : "—", 6);
    if (!fixed || co.cvode_each_dt) {
      std::cout << cell(r.cvode ? run_mu(*r.cvode) : "—", 12)
                << cell(fixed ? pct(r.rel_err_mu_star_same_dt) : pct(r.process_effect), fixed ? 12 : 10);
    }
    std::cout << cell(pct(r.rel_err_mu_star), 10) << cell(pct(r.rel_err_median), 10) << cell(g(r.err_f, 3), 11)
              << cell(g(r.err_rocof, 3), 10) << cell(g(r.err_zmax, 3), 12) << cell(g(r.local_order, 3), 7)
              << cell(g(r.wall_seconds, 3), 9) << "\n";
  }
  std::cout << "\n";
  for (const auto& r : s.rows)
    if (r.euler.status == engine::RunStatus::kUnstable)
      std::cout << "Δt = " << r.dt << " s: forward Euler unstable (spectral radius " << r.stability.spectral_radius
                << " ≥ 1; stable below " << r.stability.max_stable_dt << " s), skipped"
                << (r.cvode && usable(*r.cvode) ? "; CVODE at this Δt: μ*_Q = " + g(r.cvode->mu_star, 7) : "") << "\n";
  std::cout << "fitted order of the trajectory error (least squares of log max|Δf| on log Δt): " << g(s.fitted_order, 3)
            << "\n";
  std::cout << "largest Δt with Euler's μ*_Q within " << 100.0 * co.within << " % of CVODE's"
            << " (and every finer Δt of the list too): "
            << (s.largest_dt_within ? g(s.largest_dt_within, 6) + " s" : std::string("none")) << "\n\n";
  std::cout << "what the columns measure:\n";
  if (fixed) {
    std::cout << "  err μ*_Q, err med: (Euler − CVODE reference)/reference for μ*_Q and the median μ_i*; the same\n"
                 "    scenarios everywhere, so this is the whole effect of the step: Euler's integration error plus\n"
                 "    the spec being sampled at Δt (the reference samples at Δt = "
              << s.reference_dt << " s)\n";
    if (co.cvode_each_dt)
      std::cout << "  err same Δt: Euler against CVODE sampled at the same Δt: integration error alone\n";
  } else {
    std::cout << "  err μ*_Q, err med: Euler against CVODE on the same scenarios and grid: the discretisation effect\n"
                 "  process: CVODE μ*_Q at this Δt against CVODE at the largest Δt: how μ* moves because the\n"
                 "    disturbance process itself changes with Δt (no integration error in it)\n";
  }
  std::cout << "  max|Δf|, |Δrocof|, |Δzmax|: max over samples of |Euler − CVODE| at μ = " << std::setprecision(7)
            << s.trajectory_mu << " p.u. on scenarios";
  for (long i : s.trajectory_scenarios) std::cout << " " << i;
  std::cout << ", both sampled at Δt: integration error alone; order: local slope against the previous row\n";
  std::cout << "wall " << std::setprecision(3) << s.wall_seconds << " s\n";
}

// The --plot figure: μ*_Q and the trajectory error against Δt (log axes), with the CVODE
// reference line (fixed hold only: in --hold-follows-dt every row has its own reference).
std::string compare_plot(const engine::CompareSummary& s, const engine::Problem& probe) {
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
    const bool has = r.euler.status == engine::RunStatus::kOk || r.euler.status == engine::RunStatus::kNotBinding;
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

int run_compare(CompareFlags& f, CLI::App* cmd) {
  engine::ProblemOptions o = resolve(f.problem, cmd);
  const auto threads = limit_threads(f.problem.threads);
  auto& co = f.compare;
  if (!f.dt_list.empty()) co.dt_list = parse_list(f.dt_list, "--dt-list");
  co.rtol_list = parse_list(f.rtol_list, "--rtol-list");
  co.hold_mode = f.follows ? engine::HoldMode::kFollowsDt : engine::HoldMode::kFixed;
  co.hold = o.hold;
  if (f.follows && o.hold > 0.0)
    throw CLI::ValidationError("--hold", "cannot be combined with --hold-follows-dt (there h = Δt for every row)");
  o.hold = 0.0;
  if (o.scenarios < 1) throw CLI::ValidationError("--scenarios", "Q must be at least 1");
  co.validate();

  // A probe at the case's defaults, for the header and the JSON's problem record.
  engine::ProblemOptions po = o;
  po.scenario_kind = engine::ScenarioKind::kRandom;
  po.scenarios = 1;
  po.dt = co.dt_list.empty() ? 0.0 : *std::max_element(co.dt_list.begin(), co.dt_list.end());
  const engine::Problem probe = engine::make_problem(po);

  std::signal(SIGINT, on_compare_signal);
  std::signal(SIGTERM, on_compare_signal);
  const bool bar = !f.quiet && ::isatty(STDERR_FILENO);
  auto progress = [&](const std::string& stage) {
    if (bar) std::cerr << "\r" << std::string(60, ' ') << "\rcompare: " << stage << std::flush;
  };
  const engine::CompareSummary s = engine::compare(o, co, &g_stop, progress);
  if (bar) std::cerr << "\r" << std::string(60, ' ') << "\r";
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  for (const auto& w : s.problem_warnings) std::cerr << "nadir: warning: " << w << "\n";
  for (const auto& w : s.warnings) std::cerr << "nadir: warning: " << w << "\n";

  if (!f.quiet && f.json != "-" && f.csv != "-") print_text(s, probe, co);
  if (!f.csv.empty()) write_text_atomic(f.csv, csv_text(s));
  if (!f.plot.empty() && s.status != engine::CompareStatus::kInterrupted)
    write_text_atomic(f.plot, compare_plot(s, probe));
  if (!f.json.empty()) {
    nlohmann::ordered_json j;
    j["command"] = "compare";
    j["status"] = engine::to_string(s.status);
    j["mode"] = engine::to_string(s.mode);
    j["hold"] = s.mode == engine::HoldMode::kFixed ? nlohmann::ordered_json(s.hold) : nlohmann::ordered_json(nullptr);
    j["Q"] = s.Q;
    j["horizon"] = s.horizon;
    j["grid_step"] = s.grid_step;
    j["within"] = co.within;
    nlohmann::ordered_json ref = nlohmann::ordered_json::object();
    ref["dt"] = s.reference_dt;
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    for (const auto& p : s.reference) {
      nlohmann::ordered_json pj = run_json(p.run);
      pj["rel_change_mu_star"] = opt_json(p.rel_change_mu_star);
      pj["max_rel_change_mu_i"] = opt_json(p.max_rel_change_mu_i);
      pts.push_back(pj);
    }
    ref["tolerances"] = pts;
    j["reference"] = ref;
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (const auto& r : s.rows) {
      nlohmann::ordered_json rj;
      rj["dt"] = r.dt;
      rj["steps"] = r.steps;
      rj["hold_steps"] = r.hold_steps;
      rj["stable"] = r.stability.stable;
      rj["spectral_radius"] = r.stability.spectral_radius;
      rj["max_stable_dt"] = r.stability.max_stable_dt;
      rj["euler"] = run_json(r.euler);
      rj["cvode"] = r.cvode ? run_json(*r.cvode) : nlohmann::ordered_json(nullptr);
      rj["rel_err_mu_star"] = opt_json(r.rel_err_mu_star);
      rj["rel_err_median"] = opt_json(r.rel_err_median);
      rj["rel_err_mu_star_same_dt"] = opt_json(r.rel_err_mu_star_same_dt);
      rj["process_effect"] = opt_json(r.process_effect);
      rj["err_f"] = opt_json(r.err_f);
      rj["err_rocof"] = opt_json(r.err_rocof);
      rj["err_zmax"] = opt_json(r.err_zmax);
      rj["local_order"] = opt_json(r.local_order);
      rj["scenario_digest"] = r.scenario_digest;
      rj["wall_seconds"] = r.wall_seconds;
      rows.push_back(rj);
    }
    j["rows"] = rows;
    j["trajectory"] = {{"mu", s.trajectory_mu}, {"scenarios", s.trajectory_scenarios}};
    j["fitted_order"] = opt_json(s.fitted_order);
    j["largest_dt_within"] = opt_json(s.largest_dt_within);
    j["wall_seconds"] = s.wall_seconds;
    nlohmann::ordered_json pj = problem_json(probe);
    pj.erase("dt");
    pj.erase("steps");
    pj.erase("euler_spectral_radius");
    pj.erase("max_stable_dt");
    pj.erase("integrator");
    pj["horizon"] = s.horizon;
    pj["scenarios"]["kind"] = o.scenario_kind == engine::ScenarioKind::kFile ? "file" : "random";
    if (o.scenario_kind == engine::ScenarioKind::kFile) pj["scenarios"]["file"] = o.scenarios_file;
    pj["scenarios"]["hold"] = s.mode == engine::HoldMode::kFixed ? nlohmann::ordered_json(s.hold) : nlohmann::ordered_json("dt");
    pj["scenarios"]["Q"] = s.Q;
    j["problem"] = pj;
    j["version"] = pj["version"];
    std::vector<std::string> warnings = s.problem_warnings;
    warnings.insert(warnings.end(), s.warnings.begin(), s.warnings.end());
    j["warnings"] = warnings;
    write_text_atomic(f.json, json_text(j));
  }
  return s.status == engine::CompareStatus::kInterrupted ? kExitInterrupted : kExitOk;
}

}  // namespace

Runner add_compare_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand(
      "compare", "Discretisation study: Euler μ*_Q and trajectories at several Δt against the CVODE reference");
  auto f = std::make_shared<CompareFlags>();
  f->problem.options.scenarios = 10;  // a study runs many threshold searches: a small default Q
  add_problem_flags(cmd, f->problem, true);
  // Flags of the shared set that a study sets itself, per run.
  for (const char* name : {"--dt", "--integrator", "--rtol", "--atol", "--allow-unstable"})
    cmd->remove_option(cmd->get_option(name));
  auto& c = f->compare;
  cmd->add_option("--dt-list", f->dt_list,
                  "Steps Δt in s, comma-separated (default: the case's Δt and 1/2, 1/5, 1/10 of it); with the "
                  "fixed hold every Δt must divide the hold");
  cmd->add_option("--rtol-list", f->rtol_list, "CVODE relative tolerances; the smallest is the reference")
      ->capture_default_str();
  cmd->add_option("--atol", c.atol_at_tightest,
                  "CVODE absolute tolerance at the smallest rtol (the others scale with rtol)")
      ->capture_default_str();
  cmd->add_flag("--hold-follows-dt", f->follows,
                "The paper's set-up: w redrawn every step (h = Δt), so the disturbance process changes with Δt");
  cmd->add_flag("--cvode-each-dt", c.cvode_each_dt,
                "Fixed hold: also CVODE sampled at every Δt (separates integration error from sampling)");
  cmd->add_option("--mu", c.mu, "μ (p.u.) of the trajectory errors (default: the CVODE μ*_Q)");
  cmd->add_option("--within", c.within, "Relative error that counts as 'within'")->capture_default_str();
  cmd->add_option("--tol", c.tol, "Absolute tolerance on μ (p.u.)")->capture_default_str();
  cmd->add_option("--mu-max", c.mu_max, "Search cap for μ (p.u.)")->capture_default_str();
  cmd->add_flag("--quiet", f->quiet, "No table on stdout, no progress");
  cmd->add_option("--json", f->json, "Write the study as JSON to PATH, or - for stdout");
  cmd->add_option("--csv", f->csv, "Write the summary table as CSV to PATH, or - for stdout");
  cmd->add_option("--plot", f->plot, "Write μ*_Q and the trajectory error against Δt as an SVG figure (docs/plots.md)");
  return [f, cmd] { return with_json_on_error("compare", f->json, [&] { return run_compare(*f, cmd); }); };
}

}  // namespace nadir::app
