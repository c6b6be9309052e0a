// `nadir worst`: the worst case over every disturbance ‖w‖∞ ≤ 1, bracketed by certified lower
// bounds (linearised and Lur'e model) and a falsifier's witness, beside the scenario answer μ*_Q.
#include <iostream>
#include <memory>

#include <optional>

#include "commands.hpp"
#include "interrupt.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/worst.hpp"
#include "nadir/report/html.hpp"
#include "nadir/report/worst.hpp"
#include "output.hpp"
#include "problem_flags.hpp"

namespace nadir::app {

namespace {

struct WorstFlags {
  ProblemFlags problem;
  engine::WorstOptions worst;
  engine::BisectOptions bisect;
  bool no_falsify = false;
  std::string json, write_witness, report;
  bool quiet = false;
};

int run_worst_cmd(WorstFlags& f, CLI::App* cmd) {
  engine::ProblemOptions o = resolve(f.problem, cmd);
  check_outputs_first({{"--json", f.json}, {"--write-witness", f.write_witness}, {"--report", f.report}}, &o);
  const auto threads = limit_threads(f.problem.threads);
  // SIGINT/SIGTERM from here on: every long loop polls the flag (integrator probes, bisection,
  // certificates, falsifier, the witness's file and response); exit 130.
  const StopOnSignal stop_on_signal;
  const std::atomic<bool>* stop = stop_on_signal.flag();
  o.stop = stop;
  const bool with_q = cmd->count("--scenarios") > 0 || o.scenario_kind == engine::ScenarioKind::kFile;
  if (!with_q) o.scenarios = 1;  // the scenario set is not used
  const engine::Problem pb = engine::make_problem(o);
  print_warnings(pb.warnings);
  engine::WorstOptions wo = f.worst;
  wo.falsify = !f.no_falsify;
  wo.falsifier.seed = o.seed;
  if (with_q) wo.scenario_solution = f.bisect;
  wo.stop = stop;
  const engine::WorstSummary w = engine::run_worst(pb, wo);

  if (!f.write_witness.empty() && w.falsifier.found) {
    engine::VectorScenarios src(pb.build.model.channels(), pb.steps, w.falsifier.witness);
    sim::write_scenarios(f.write_witness, src, 0, 1, stop);
  }
  if (!f.quiet && f.json != "-") std::cout << report::worst_command_text(pb, w, f.write_witness);
  if (!f.json.empty())
    write_text_atomic(f.json, report::json_text(with_logged_warnings(report::worst_command_json(pb, w, f.write_witness))));
  if (!f.report.empty() && !w.interrupted) {
    std::optional<engine::TrajectoryResult> witness;
    if (w.falsifier.found) witness = engine::witness_response(pb, w.falsifier, stop);
    write_text_atomic(f.report, report::worst_html(pb, w, witness ? &*witness : nullptr, f.write_witness, invocation(o)));
  }
  return w.interrupted ? kExitInterrupted : kExitOk;
}

}  // namespace

Runner add_worst_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand(
      "worst", "Worst case over every disturbance: certified lower bounds, a falsifier's witness, and μ*_Q");
  auto f = std::make_shared<WorstFlags>();
  add_problem_flags(cmd, f->problem, true);
  auto& fo = f->worst.falsifier;
  auto& co = f->worst.certificate;
  cmd->add_option("--budget", fo.budget, "Simulations the falsifier may use")->capture_default_str();
  cmd->add_option("--starts", fo.starts, "Sign-pattern starts of the falsifier")->capture_default_str();
  cmd->add_option("--zbar-max", co.zbar_max, "Largest z̄' of the certificate search (rad; default the spec's zbar)");
  cmd->add_option("--mu-max", fo.mu_max, "Search cap for μ (p.u.)")->capture_default_str();
  cmd->add_flag("--no-falsify", f->no_falsify, "Certificates only");
  cmd->add_option("--tol", f->bisect.tol, "Tolerance of μ*_Q with --scenarios (p.u.)")->capture_default_str();
  cmd->add_option("--json", f->json, "Write the result as JSON to PATH, or - for stdout");
  cmd->add_option("--write-witness", f->write_witness,
                  "Write the falsifier's witness as a one-scenario file (.npy or CSV) for nadir simulate --scenarios-file");
  cmd->add_flag("--quiet", f->quiet, "No human summary");
  cmd->add_option("--report", f->report,
                  "Write the study report as one self-contained HTML page: the bracket, the witness's response, case, "
                  "spec, reproduce (docs/report.md)");
  return [f, cmd] {
    f->worst.certificate.mu_max = f->worst.falsifier.mu_max;
    f->bisect.mu_max = f->worst.falsifier.mu_max;
    return with_json_on_error("worst", f->json, [&] { return run_worst_cmd(*f, cmd); });
  };
}

}  // namespace nadir::app
