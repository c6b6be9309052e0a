// `nadir bisect`: the largest disturbance scale μ*_Q that every one of Q sampled disturbances
// withstands, with the critical scenario, the binding requirement, risk bounds, audit and counts.
// Across a cluster: --shard I/N (or a Slurm job array) writes one shard's result; --merge (or
// `nadir merge` on the shard files) gives the whole answer, exactly (docs/scale.md). The flags and
// their combinations are in bisect_flags.cpp; the shard runs and the merge in report/bisect_runs.
#include <unistd.h>

#include <iostream>
#include <memory>
#include <optional>

#include "bisect_flags.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/per_bus.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/worst.hpp"
#include "nadir/report/bisect.hpp"
#include "nadir/report/bisect_runs.hpp"
#include "nadir/report/html.hpp"
#include "nadir/version.hpp"
#include "output.hpp"
#include "screen_flags.hpp"

namespace nadir::app {

namespace {

bool progress_wanted(const BisectFlags& f) { return !f.quiet && ::isatty(STDERR_FILENO) && ::isatty(STDOUT_FILENO); }

// One shard of a sharded bisection: its file, and a few lines unless --quiet.
int run_shard(const BisectFlags& f, const engine::Problem& pb, const engine::BisectOptions& bo,
              const engine::ShardChoice& choice, const std::string& hash, const std::atomic<bool>* stop) {
  const std::string path = report::bisect_shard_result_path(f.json, choice.shard);
  // The file this shard writes (--json with {shard} filled in), checked as --json was.
  check_outputs_first({{"--json", path}}, &pb.options, {{"--profile", f.profile}});
  report::BisectShardFile file;
  {
    ProgressLine bar(progress_wanted(f), 70);
    file = report::run_bisect_shard(pb, bo, choice.shard, {hash, reproducible_arguments(), f.shared_bound}, path,
                                    stop, [&](long done, long total, double mu_hat) {
                                      bar.show(bisect_bar(done, total, mu_hat));
                                    });
  }
  write_text_atomic(path, report::json_text(with_logged_warnings(report::bisect_shard_json(file))));
  if (!f.quiet) std::cout << "(" << choice.origin << ")\n" << report::bisect_shard_text(file, path);
  return file.result.status == engine::BisectStatus::kInterrupted ? kExitInterrupted : kExitOk;
}

// `--per-bus`: the planner's table, the largest sustained loss of infeed bus by bus.
int run_per_bus(const BisectFlags& f, const engine::ProblemOptions& o, const std::atomic<bool>* stop) {
  const engine::PerBusSummary t = engine::per_bus(o, o.buses, f.bisect, stop);
  if (t.first) print_warnings(t.first->warnings);
  if (!f.quiet && f.json != "-") std::cout << report::per_bus_text(t);
  if (!f.json.empty()) write_text_atomic(f.json, report::json_text(with_logged_warnings(report::per_bus_json(t))));
  return t.interrupted ? kExitInterrupted : kExitOk;
}

int run_bisect(BisectFlags& f, CLI::App* cmd) {
  engine::ProblemOptions o = resolve(f.problem, cmd);
  std::vector<std::pair<std::string, std::string>> merged;  // shard files read by --merge, a --profile file
  for (const auto& path : f.merge) merged.emplace_back("--merge", path);
  merged.emplace_back("--profile", f.profile);  // on `o` only after apply_profile_flag below
  check_outputs_first({{"--json", f.json}, {"--plot", f.plot}, {"--report", f.report},
                       {"--write-scenarios", f.write_scenarios}},
                      &o, merged);
  const auto threads = limit_threads(f.problem.threads);
  // From here on SIGINT/SIGTERM set the flag every long loop polls (the problem's integrator
  // probes, writing the scenarios, the bisection, --with-worst, the figure's simulation).
  const StopOnSignal stop_on_signal;
  const std::atomic<bool>* stop = stop_on_signal.flag();
  o.stop = stop;
  auto& bo = f.bisect;
  if (f.per_bus) {
    check_per_bus_flags(f, o);
    return run_per_bus(f, o, stop);
  }
  apply_profile_flag(f, o);
  apply_search_flags(f, o);
  const engine::Problem pb = engine::make_problem(o);
  print_warnings(pb.warnings);
  check_deterministic_flags(f, pb, bo);
  bo.validate(pb.Q);
  // The exact scenarios of this run, for another tool or a later --scenarios-file replay.
  if (!f.write_scenarios.empty()) sim::write_scenarios(f.write_scenarios, *pb.scenarios, 0, pb.Q, stop);

  // A merge is one run over every shard (a final array task included: its Slurm variables are not
  // a shard of the merge).
  const engine::ShardChoice choice = f.merge.empty() || !f.shard.empty() ? resolve_shard_flag(f.shard)
                                                                         : engine::ShardChoice{};
  const std::string hash = report::bisect_config_hash(o, bo, std::string(nadir::kVersion) + " " + nadir::kGitCommit);
  const bool sharded = !choice.origin.empty();  // --shard (0/1 too) or a Slurm job array
  check_shard_flags(f, sharded);
  if (sharded) return run_shard(f, pb, bo, choice, hash, stop);

  engine::BisectSummary s;
  {
    ProgressLine bar(f.merge.empty() && progress_wanted(f), 70);
    s = !f.merge.empty() ? report::merge_bisect_shard_files(pb, bo, f.merge, hash, stop)
                         : engine::bisect(pb, bo, stop, [&](long done, long total, double mu_hat) {
                             bar.show(bisect_bar(done, total, mu_hat));
                           });
  }
  // --with-worst: the robust-μ bracket beside μ*_Q (not after an interrupted bisection)
  std::optional<engine::WorstSummary> worst;
  if (f.with_worst && s.status != engine::BisectStatus::kInterrupted) {
    log_debug("the bisection is done; --with-worst: the worst case runs now");
    worst = engine::worst_beside(pb, s, stop);
  }
  const bool interrupted = s.status == engine::BisectStatus::kInterrupted || (worst && worst->interrupted);
  if (const auto w = report::solver_failure_warning(s)) log_warning(*w);

  const report::BisectExtras extras{worst ? &*worst : nullptr, f.all};
  if (!f.quiet && f.json != "-") std::cout << report::bisect_text(pb, bo, s, extras);
  if (!f.json.empty())
    write_text_atomic(f.json, report::json_text(with_logged_warnings(report::bisect_json(pb, bo, s, extras))));
  if ((!f.plot.empty() || !f.report.empty()) && !interrupted) {
    const engine::CriticalResponse critical = engine::critical_response(pb, s, bo, stop);
    if (!f.plot.empty()) write_text_atomic(f.plot, report::bisect_svg(pb, bo, s, critical, f.all));
    if (!f.report.empty())
      write_text_atomic(f.report, report::bisect_html(pb, bo, s, extras, critical, invocation(o)));
  }
  return interrupted ? kExitInterrupted : kExitOk;
}

}  // namespace

Runner add_bisect_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand(
      "bisect", "Largest disturbance scale μ*_Q every sampled scenario withstands, with its risk");
  auto f = std::make_shared<BisectFlags>();
  add_bisect_command_flags(cmd, *f);
  return [f, cmd] { return with_json_on_error("bisect", f->json, [&] { return run_bisect(*f, cmd); }); };
}

}  // namespace nadir::app
