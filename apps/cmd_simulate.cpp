// `nadir simulate`: one scenario at one disturbance scale μ; the trajectory, every named
// sub-formula's robustness, the verdict and where the spec is tightest.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "nadir/engine/check.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/sim/error.hpp"
#include "output.hpp"
#include "plot_output.hpp"
#include "problem_flags.hpp"
#include "report.hpp"

namespace nadir::app {

namespace {

struct SimulateFlags {
  ProblemFlags problem;
  double mu = 0.0;
  long scenario = 0;
  std::string profile;
  std::string csv, json, write_scenarios, plot;
  bool quiet = false;
};

std::string trajectory_csv(const engine::Problem& pb, const engine::Trajectory& t) {
  const auto& md = pb.build.model;
  const std::vector<int> chans = pb.active_channels();
  const std::vector<int> buses = pb.disturbed_buses();
  std::ostringstream s;
  s << std::setprecision(17);
  s << "t";
  for (int g = 0; g < md.m; ++g) s << ",f_" << md.gen_buses[g];
  for (int g = 0; g < md.m; ++g) s << ",rocof_" << md.gen_buses[g];
  s << ",zmax";
  for (int bus : buses) s << ",w_" << bus;
  s << "\n";
  const long n = t.samples();
  const int nc = md.channels();
  for (long k = 0; k < n; ++k) {
    s << static_cast<double>(k) * pb.dt;
    for (int g = 0; g < md.m; ++g) s << "," << t.f[k * md.m + g];
    for (int g = 0; g < md.m; ++g) s << "," << t.rocof[k * md.m + g];
    s << "," << t.zmax[k];
    // w_k is applied on [t_k, t_{k+1}); the last sample N has none (empty cells).
    const bool has_w = (k + 1) * nc <= static_cast<long>(t.w.size());
    for (int c : chans) {
      s << ",";
      if (has_w) s << t.w[k * nc + c];
    }
    s << "\n";
  }
  return s.str();
}

int run_simulate(SimulateFlags& f, CLI::App* cmd) {
  engine::ProblemOptions o = resolve(f.problem, cmd);
  const auto threads = limit_threads(f.problem.threads);
  if (!f.profile.empty()) {
    o.scenario_kind = engine::ScenarioKind::kProfile;
    o.profile = f.profile;
  } else if (o.scenario_kind == engine::ScenarioKind::kRandom) {
    o.scenarios = f.scenario + 1;  // scenario i of the counter-based generator
  }
  if (!(f.mu >= 0.0) || !std::isfinite(f.mu))
    throw CLI::ValidationError("--mu", "must be a finite scale ≥ 0 (p.u.)");
  if (f.scenario < 0) throw CLI::ValidationError("--scenario", "must be ≥ 0");
  const engine::Problem pb = engine::make_problem(o);
  print_warnings(pb);
  if (f.scenario >= pb.Q)
    throw sim::InputError("--scenario " + std::to_string(f.scenario) + ": the scenario set has only " +
                          std::to_string(pb.Q) + " scenarios (0 … " + std::to_string(pb.Q - 1) + ")");
  if (!f.write_scenarios.empty()) {
    sim::write_scenarios(f.write_scenarios, *pb.scenarios, f.scenario, 1);
  }
  const auto checker = pb.make_checker();
  const sim::LaneJob job{f.scenario, f.mu};
  const engine::TrajectoryResult tr = engine::simulate_trajectory(*checker, job);
  const engine::CheckResult& v = tr.verdict;
  const double rho = v.rho_lower;

  if (!f.csv.empty()) write_text_atomic(f.csv, trajectory_csv(pb, tr.trajectory));
  if (!f.plot.empty()) {
    std::string what = "random scenario " + std::to_string(f.scenario) + " (seed " + std::to_string(o.seed) + ")";
    if (o.scenario_kind == engine::ScenarioKind::kProfile) what = "profile " + o.profile;
    else if (o.scenario_kind == engine::ScenarioKind::kFile) what = "scenario " + std::to_string(f.scenario) + " of " + o.scenarios_file;
    write_text_atomic(f.plot, plot::simulate_figure(response_data(pb, tr, f.mu, what)).svg());
  }

  const auto& names = pb.program->subformula_names();
  if (!f.quiet && f.json != "-") {
    std::cout << problem_text(pb) << "\n";
    std::cout << "disturbance: ";
    if (o.scenario_kind == engine::ScenarioKind::kProfile) std::cout << "profile " << o.profile;
    else if (o.scenario_kind == engine::ScenarioKind::kFile) std::cout << "scenario " << f.scenario << " of " << o.scenarios_file;
    else std::cout << "random scenario " << f.scenario << " (seed " << o.seed << ")";
    std::cout << ", μ = " << f.mu << " p.u. (" << f.mu * pb.build.model.base_mva << " MW per disturbed bus)\n";
    if (v.status != "ok") {
      std::cout << "simulation: " << v.status << " after " << v.samples << " samples: the spec is violated\n";
    } else {
      std::cout << "robustness ρ = " << rho << " → " << (v.feasible ? "feasible" : "VIOLATED")
                << " (ρ ≥ ε = " << o.eps << " required)\n";
      for (std::size_t i = 0; i < names.size() && i < tr.subformula_rho.size(); ++i)
        std::cout << "  " << std::left << std::setw(12) << names[i] << " ρ = " << tr.subformula_rho[i] << "\n";
      std::cout << "tightest: " << binding_text(pb, v.decision) << "\n";
    }
  }
  if (!f.json.empty()) {
    nlohmann::ordered_json j;
    j["command"] = "simulate";
    j["status"] = v.status;
    j["problem"] = problem_json(pb);
    j["mu"] = f.mu;
    j["mu_mw"] = f.mu * pb.build.model.base_mva;
    j["scenario"] = f.scenario;
    j["rho"] = json_number(rho);
    j["feasible"] = v.feasible;
    nlohmann::ordered_json subs = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < names.size() && i < tr.subformula_rho.size(); ++i) subs[names[i]] = json_number(tr.subformula_rho[i]);
    j["subformulas"] = subs;
    j["tightest"] = binding_json(pb, v.decision);
    j["samples"] = v.samples;
    write_text_atomic(f.json, json_text(j));
  }
  return kExitOk;
}

}  // namespace

Runner add_simulate_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand("simulate", "Simulate one scenario at one μ and evaluate the spec");
  auto f = std::make_shared<SimulateFlags>();
  add_problem_flags(cmd, f->problem, true);
  cmd->add_option("--mu", f->mu, "Disturbance scale μ in p.u. of the case base")->required();
  cmd->add_option("--scenario", f->scenario, "Scenario index i (0-based) of the random set or file")
      ->capture_default_str();
  cmd->add_option("--profile", f->profile, "A named deterministic profile: step, scenario1, scenario2");
  cmd->add_option("--csv", f->csv, "Write the trajectory (t, f_<bus>, rocof_<bus>, zmax, w_<bus>) as CSV");
  cmd->add_option("--json", f->json, "Write the result as JSON to PATH, or - for stdout");
  cmd->add_option("--plot", f->plot, "Write a figure (SVG): frequency with the spec's bands, RoCoF, zmax, w");
  cmd->add_option("--write-scenarios", f->write_scenarios, "Write the scenario used (.npy or .csv)");
  cmd->add_flag("--quiet", f->quiet, "No human summary");
  return [f, cmd] { return with_json_on_error("simulate", f->json, [&] { return run_simulate(*f, cmd); }); };
}

}  // namespace nadir::app
