// `nadir bisect`: the largest disturbance scale μ*_Q that every one of Q sampled disturbances
// withstands, with the critical scenario, the binding requirement, risk bounds, audit and counts.
// Across a cluster: --shard I/N (or a Slurm job array) writes one shard's result; --merge (or
// `nadir merge` on the shard files) gives the whole answer, exactly (docs/scale.md).
#include <unistd.h>

#include <filesystem>

#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "interrupt.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/bisect_shard.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/engine/disturbance.hpp"
#include "nadir/engine/per_bus.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/worst.hpp"
#include "nadir/report/bisect.hpp"
#include "nadir/report/html.hpp"
#include "nadir/report/bisect_shard.hpp"
#include "nadir/version.hpp"
#include "output.hpp"
#include "problem_flags.hpp"
#include "screen_flags.hpp"

namespace nadir::app {

namespace {

struct BisectFlags {
  ProblemFlags problem;
  engine::BisectOptions bisect;
  double risk = 0.0;
  bool all = false;
  bool quiet = false;
  std::string json;
  std::string write_scenarios;
  bool with_worst = false;
  std::string plot;
  std::string report;
  std::string shard;                 // --shard I/N ("" = Slurm job array or whole)
  std::vector<std::string> merge;    // --merge SHARD FILES
  std::string shared_bound;          // --shared-bound FILE (shards only)
  std::string profile;
  bool per_bus = false;
};

// The arguments that rebuild this bisection's problem in the merge: the command line without the
// flags whose values the answer does not depend on (threads, outputs, progress) and the shard.
std::vector<std::string> reproducible_arguments() {
  static const std::vector<std::string> dropped_with_value = {"--shard", "--json", "--plot", "--report", "--threads",
                                                              "--write-scenarios", "--shared-bound"};
  static const std::vector<std::string> dropped = {"--quiet"};
  const auto& all = raw_arguments();
  std::vector<std::string> out;
  bool after_bisect = false;
  for (std::size_t k = 0; k < all.size(); ++k) {
    const std::string& a = all[k];
    if (!after_bisect) {
      after_bisect = a == "bisect";
      continue;
    }
    const auto eq = a.find('=');
    const std::string name = a.rfind("--", 0) == 0 ? a.substr(0, eq) : a;
    if (std::find(dropped.begin(), dropped.end(), name) != dropped.end()) continue;
    if (std::find(dropped_with_value.begin(), dropped_with_value.end(), name) != dropped_with_value.end()) {
      if (eq == std::string::npos) ++k;  // "--json PATH": skip PATH too
      continue;
    }
    out.push_back(a);
  }
  return out;
}

// One shard of a sharded bisection: its file, and a few lines unless --quiet.
int run_shard(BisectFlags& f, const engine::Problem& pb, const engine::BisectOptions& bo,
              const engine::ShardChoice& choice, const std::string& hash) {
  if (f.json.empty() || f.json == "-")
    throw CLI::ValidationError("--json", "a bisect shard needs --json PATH (each shard writes PATH.shard-I-of-N.json, "
                                         "or {shard} in PATH); merge them with nadir merge");
  if (!f.plot.empty()) throw CLI::ValidationError("--plot", "a shard has no figure; draw it in the merge");
  if (!f.report.empty()) throw CLI::ValidationError("--report", "a shard has no report page; write it in the merge");
  std::string path = engine::shard_path(f.json, choice.shard);
  if (const auto brace = path.find("{shard}"); brace != std::string::npos)  // one shard: shard_path keeps it
    path.replace(brace, 7, std::to_string(choice.shard.index));
  std::optional<report::SharedBoundFile> bound;
  engine::SharedBound exchange;
  if (!f.shared_bound.empty()) {
    std::error_code ec;
    if (std::filesystem::weakly_canonical(f.shared_bound, ec) == std::filesystem::weakly_canonical(path, ec))
      throw CLI::ValidationError("--shared-bound", "the bound file must not be the shard's own result file '" + path + "'");
    bound.emplace(f.shared_bound, hash, choice.shard);
    exchange = bound->exchange();
  }
  report::BisectShardFile file;
  {
    const StopOnSignal stop;
    ProgressLine bar(!f.quiet && ::isatty(STDERR_FILENO) && ::isatty(STDOUT_FILENO), 70);
    file.result = engine::bisect_shard(
        pb, bo, choice.shard, stop.flag(),
        [&](long done, long total, double mu_hat) { bar.show(bisect_bar(done, total, mu_hat)); },
        bound ? &exchange : nullptr);
  }
  file.version = report::version_string();
  file.config_hash = hash;
  file.command = reproducible_arguments();
  file.cwd = std::filesystem::current_path().string();
  write_text_atomic(path, report::json_text(with_logged_warnings(report::bisect_shard_json(file))));
  if (!f.quiet) std::cout << "(" << choice.origin << ")\n" << report::bisect_shard_text(file, path);
  return file.result.status == engine::BisectStatus::kInterrupted ? kExitInterrupted : kExitOk;
}

// The merge: the shards' files checked against this run's configuration, then the whole answer.
engine::BisectSummary merge_shards(const BisectFlags& f, const engine::Problem& pb, const engine::BisectOptions& bo,
                                   const std::string& hash) {
  std::vector<report::BisectShardFile> files;
  std::vector<engine::BisectShardResult> shards;
  for (const auto& path : f.merge) {
    files.push_back(report::read_bisect_shard(path));
    shards.push_back(files.back().result);
  }
  engine::check_shards(shards, f.merge, bo, pb.Q);  // a missing or repeated shard first: the likelier mistake
  for (std::size_t k = 0; k < files.size(); ++k)
    if (files[k].config_hash != hash)
      throw engine::InputError("'" + f.merge[k] + "' is a shard of another configuration (config " +
                               files[k].config_hash + ", this run " + hash +
                               "): the same nadir build, problem and bisection flags are needed");
  const StopOnSignal stop;
  return engine::merge_bisect_shards(pb, bo, shards, stop.flag());
}

// `--per-bus`: the planner's table, the largest sustained loss of infeed bus by bus.
int run_per_bus(const BisectFlags& f, const engine::ProblemOptions& o) {
  engine::PerBusSummary t;
  {
    const StopOnSignal stop;
    t = engine::per_bus(o, o.buses, f.bisect, stop.flag());
  }
  if (t.first) print_warnings(t.first->warnings);
  if (!f.quiet && f.json != "-") std::cout << report::per_bus_text(t);
  if (!f.json.empty()) write_text_atomic(f.json, report::json_text(with_logged_warnings(report::per_bus_json(t))));
  return t.interrupted ? kExitInterrupted : kExitOk;
}

int run_bisect(BisectFlags& f, CLI::App* cmd) {
  engine::ProblemOptions o = resolve(f.problem, cmd);
  std::vector<std::pair<std::string, std::string>> merged;  // shard files read by --merge
  for (const auto& path : f.merge) merged.emplace_back("--merge", path);
  check_outputs_first({{"--json", f.json}, {"--plot", f.plot}, {"--report", f.report},
                       {"--write-scenarios", f.write_scenarios}},
                      &o, merged);
  const auto threads = limit_threads(f.problem.threads);
  auto& bo = f.bisect;
  if (f.per_bus) {
    if (!f.profile.empty() && f.profile != "step")
      throw CLI::ValidationError("--per-bus", "asks the step question bus by bus; drop --profile " + f.profile);
    if (o.scenario_kind == engine::ScenarioKind::kFile)
      throw CLI::ValidationError("--per-bus", "uses the step profile; drop --scenarios-file");
    if (!f.shard.empty() || !f.merge.empty() || !f.shared_bound.empty())
      throw CLI::ValidationError("--per-bus", "runs one small bisection per bus, which is not sharded: drop "
                                              "--shard/--merge/--shared-bound");
    if (!f.plot.empty() || !f.report.empty() || f.with_worst || !f.write_scenarios.empty())
      throw CLI::ValidationError("--per-bus", "writes the per-bus table only (text and --json): drop --plot, "
                                              "--report, --with-worst and --write-scenarios, or run one bus with "
                                              "--profile step --buses K");
    return run_per_bus(f, o);
  }
  if (!f.profile.empty()) {
    if (o.scenario_kind == engine::ScenarioKind::kFile)
      throw CLI::ValidationError("--profile", "give either --profile or --scenarios-file, not both");
    o.scenario_kind = engine::ScenarioKind::kProfile;
    o.profile = f.profile;
  }
  apply_bisect_flags(o, bo, f.risk);
  bo.naive = f.all;
  const engine::Problem pb = engine::make_problem(o);
  print_warnings(pb.warnings);
  if (engine::is_deterministic(pb) && (bo.validate > 0 || bo.curve >= 0 || bo.discard > 0 || f.risk != 0.0))
    throw CLI::ValidationError("--profile " + o.profile,
                               "a deterministic profile has no distribution: --validate, --curve, "
                               "--discard and --risk need random scenarios or --profile scenario2");
  bo.validate_options(pb.Q);
  // The exact scenarios of this run, for another tool or a later --scenarios-file replay.
  if (!f.write_scenarios.empty()) sim::write_scenarios(f.write_scenarios, *pb.scenarios, 0, pb.Q);

  // A merge is one run over every shard (a final array task included: its Slurm variables are not
  // a shard of the merge).
  const engine::ShardChoice choice = f.merge.empty() || !f.shard.empty() ? resolve_shard_flag(f.shard)
                                                                         : engine::ShardChoice{};
  const std::string hash = report::bisect_config_hash(o, bo, std::string(nadir::kVersion) + " " + nadir::kGitCommit);
  const bool sharded = !choice.origin.empty();  // --shard (0/1 too) or a Slurm job array
  if (sharded && !f.merge.empty())
    throw CLI::ValidationError("--merge", "--merge with --shard: the merge is one run over all the shards' files");
  if (!f.shared_bound.empty() && !sharded)
    throw CLI::ValidationError("--shared-bound", "a shared bound is exchanged between the shards of one bisection: "
                                                 "give --shard I/N (or run in a Slurm job array)");
  if (sharded) return run_shard(f, pb, bo, choice, hash);

  engine::BisectSummary s;
  if (!f.merge.empty()) {
    s = merge_shards(f, pb, bo, hash);
  } else {
    const StopOnSignal stop;
    ProgressLine bar(!f.quiet && ::isatty(STDERR_FILENO) && ::isatty(STDOUT_FILENO), 70);
    s = engine::bisect(pb, bo, stop.flag(),
                       [&](long done, long total, double mu_hat) { bar.show(bisect_bar(done, total, mu_hat)); });
  }
  std::optional<engine::WorstSummary> worst;  // --with-worst: the robust-μ bracket beside μ*_Q
  if (f.with_worst) {
    engine::WorstOptions wo;
    wo.falsifier.seed = o.seed;
    if (s.status == engine::BisectStatus::kOk) wo.falsifier.target_mu = s.mu_star;
    worst = engine::run_worst(pb, wo);
  }

  const report::BisectExtras extras{worst ? &*worst : nullptr, f.all};
  if (!f.quiet && f.json != "-") std::cout << report::bisect_text(pb, bo, s, extras);
  if (!f.json.empty()) write_text_atomic(f.json, report::json_text(with_logged_warnings(report::bisect_json(pb, bo, s, extras))));
  if ((!f.plot.empty() || !f.report.empty()) && s.status != engine::BisectStatus::kInterrupted) {
    const engine::CriticalResponse critical = engine::critical_response(pb, s, bo);
    if (!f.plot.empty()) write_text_atomic(f.plot, report::bisect_svg(pb, bo, s, critical, f.all));
    if (!f.report.empty())
      write_text_atomic(f.report, report::bisect_html(pb, bo, s, extras, critical, invocation(o)));
  }
  return s.status == engine::BisectStatus::kInterrupted ? kExitInterrupted : kExitOk;
}

}  // namespace

Runner add_bisect_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand(
      "bisect", "Largest disturbance scale μ*_Q every sampled scenario withstands, with its risk");
  auto f = std::make_shared<BisectFlags>();
  add_problem_flags(cmd, f->problem, true);
  add_bisect_flags(cmd, f->bisect, f->risk, "Report (μ*, ε) for every r = 0 … R discarded",
                   "Check M fresh scenarios at μ* and report the violation rate");
  cmd->add_flag("--all", f->all, "Compute every scenario's threshold μ_i (naive; slower) and report mu_i");
  cmd->add_flag("--quiet", f->quiet, "No human summary, no progress bar");
  cmd->add_option("--json", f->json, "Write the result as JSON to PATH, or - for stdout");
  cmd->add_option("--plot", f->plot,
                  "Write a figure (SVG): critical response at μ*, distribution of the thresholds, --curve trade-off");
  cmd->add_option("--report", f->report,
                  "Write the study report as one self-contained HTML page: answer, guarantee, figures, case, spec, "
                  "reproduce (docs/report.md)");
  cmd->add_flag("--with-worst", f->with_worst,
                "Also bracket the robust μ: certified lower bounds and a falsifier witness (nadir worst)");
  cmd->add_option("--profile", f->profile,
                  "A deterministic disturbance instead of random scenarios: step (the largest loss "
                  "of infeed), scenario1, a profile FILE.csv (no risk statement), or the random "
                  "staged family scenario2 (with --scenarios Q; carries the risk bound)");
  cmd->add_flag("--per-bus", f->per_bus,
                "The largest sustained loss (step) at each bus of --buses (default: every bus), one "
                "bisection per bus: bus, MW, binding requirement, time");
  cmd->add_option("--write-scenarios", f->write_scenarios,
                  "Write the Q scenarios used (.npy float64 (Q,N,m+n), otherwise CSV)");
  cmd->add_option("--shard", f->shard,
                  "Run shard I of N (0-based, I/N; default: the Slurm job array) and write its result to "
                  "--json PATH.shard-I-of-N.json, for nadir merge");
  cmd->add_option("--merge", f->merge,
                  "Merge the shard files of this same bisection into the whole answer (or: nadir merge FILES)")
      ->expected(1, -1);
  cmd->add_option("--shared-bound", f->shared_bound,
                  "With --shard: a bound file the shards share (on a shared file system) to prune earlier; the "
                  "answer is the same, only the cost drops (docs/scale.md)");
  return [f, cmd] { return with_json_on_error("bisect", f->json, [&] { return run_bisect(*f, cmd); }); };
}

}  // namespace nadir::app
