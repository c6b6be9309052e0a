// `nadir simulate`: one scenario at one disturbance scale μ; the trajectory, every named
// sub-formula's robustness, the verdict and where the spec is tightest.
#include <cmath>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "interrupt.hpp"
#include "nadir/engine/check.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/report/simulate.hpp"
#include "output.hpp"
#include "problem_flags.hpp"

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

int run_simulate(SimulateFlags& f, CLI::App* cmd) {
  engine::ProblemOptions o = resolve(f.problem, cmd);
  check_outputs_first({{"--csv", f.csv}, {"--json", f.json}, {"--plot", f.plot},
                       {"--write-scenarios", f.write_scenarios}},
                      &o, {{"--profile", f.profile}});
  const auto threads = limit_threads(f.problem.threads);
  if (!f.profile.empty()) {
    o.scenario_kind = engine::ScenarioKind::kProfile;
    o.profile = f.profile;
    o.scenarios = f.scenario + 1;  // member i of the scenario2 family
  } else if (o.scenario_kind == engine::ScenarioKind::kRandom) {
    o.scenarios = f.scenario + 1;  // scenario i of the counter-based generator
  }
  if (!(f.mu >= 0.0) || !std::isfinite(f.mu))
    throw CLI::ValidationError("--mu", "must be a finite scale ≥ 0 (p.u.)");
  if (f.scenario < 0) throw CLI::ValidationError("--scenario", "must be ≥ 0");
  // SIGINT/SIGTERM from here on: the integrator probes, the simulation and the scenario file
  // poll the flag; the command then ends with exit 130 and writes no output but the --json report.
  const StopOnSignal stop_on_signal;
  const std::atomic<bool>* stop = stop_on_signal.flag();
  o.stop = stop;
  const engine::Problem pb = engine::make_problem(o);
  print_warnings(pb.warnings);
  check_free_space("--csv", f.csv, report::trajectory_csv_max_bytes(pb));
  const engine::TrajectoryResult tr = engine::simulate(pb, f.scenario, f.mu, stop);
  if (!f.write_scenarios.empty()) sim::write_scenarios(f.write_scenarios, *pb.scenarios, f.scenario, 1, stop);
  if (!f.csv.empty()) write_text_atomic(f.csv, report::trajectory_csv(pb, tr.trajectory));
  if (!f.plot.empty()) write_text_atomic(f.plot, report::simulate_svg(pb, f.scenario, f.mu, tr));
  if (!f.quiet && f.json != "-") std::cout << report::simulate_text(pb, f.scenario, f.mu, tr);
  if (!f.json.empty()) write_text_atomic(f.json, report::json_text(with_logged_warnings(report::simulate_json(pb, f.scenario, f.mu, tr))));
  return kExitOk;
}

}  // namespace

Runner add_simulate_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand("simulate", "Simulate one scenario at one μ and evaluate the spec");
  auto f = std::make_shared<SimulateFlags>();
  add_problem_flags(cmd, f->problem, true);
  cmd->add_option("--mu", f->mu, "Disturbance scale μ in p.u. of the case base")->required();
  cmd->add_option("--scenario", f->scenario, "Scenario index i (0-based) of the random set or file")
      ->capture_default_str()
      ->check(count_at_most(kMaxScenarioCount - 1, "2^53 − 1"));
  cmd->add_option("--profile", f->profile, "A named deterministic profile: step, scenario1, scenario2");
  cmd->add_option("--csv", f->csv, "Write the trajectory (t, f_<bus>, rocof_<bus>, zmax, w_<bus>) as CSV");
  cmd->add_option("--json", f->json, "Write the result as JSON to PATH, or - for stdout");
  cmd->add_option("--plot", f->plot, "Write a figure (SVG): frequency with the spec's bands, RoCoF, zmax, w");
  cmd->add_option("--write-scenarios", f->write_scenarios, "Write the scenario used (.npy or .csv)");
  cmd->add_flag("--quiet", f->quiet, "No human summary");
  return [f, cmd] { return with_json_on_error("simulate", f->json, [&] { return run_simulate(*f, cmd); }); };
}

}  // namespace nadir::app
