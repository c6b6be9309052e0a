// `nadir bisect`: the largest disturbance scale μ*_Q that every one of Q sampled disturbances
// withstands, with the critical scenario, the binding requirement, risk bounds, audit and counts.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/risk.hpp"
#include "output.hpp"
#include "plot_output.hpp"
#include "problem_flags.hpp"
#include "report.hpp"
#include "worst_report.hpp"

namespace nadir::app {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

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
};

std::string distribution_text(const engine::Problem& pb) {
  const auto& md = pb.build.model;
  std::ostringstream s;
  if (pb.options.scenario_kind == engine::ScenarioKind::kFile)
    return "the empirical distribution of the scenarios in " + pb.options.scenarios_file;
  s << "w i.i.d. uniform on [−1, 1] per hold interval of " << static_cast<double>(pb.hold_steps) * pb.dt
    << " s on ";
  if (pb.channels.empty()) {
    if (md.channels() == 1) {
      s << "its only bus, " << pb.disturbed_buses().front();
    } else {
      s << "all " << md.channels() << " buses";
    }
  } else {
    s << "buses ";
    const std::vector<int> buses = pb.disturbed_buses();
    for (std::size_t i = 0; i < buses.size(); ++i) s << (i ? "," : "") << buses[i];
  }
  return s.str();
}

int run_bisect(BisectFlags& f, CLI::App* cmd) {
  engine::ProblemOptions o = resolve(f.problem, cmd);
  const auto threads = limit_threads(f.problem.threads);
  auto& bo = f.bisect;
  if (!(bo.beta > 0.0 && bo.beta < 1.0))
    throw CLI::ValidationError("--beta", "must lie in (0, 1), e.g. 0.05 for 95 % confidence");
  if (f.risk != 0.0) {
    if (!(f.risk > 0.0 && f.risk < 1.0))
      throw CLI::ValidationError("--risk", "the target risk ε must lie in (0, 1), e.g. 0.01");
    // The paper's bound with support size r + 1 holds whatever the feasible sets look like.
    o.scenarios = engine::min_scenarios_nonconvex(bo.discard + 1, bo.beta, f.risk);
  }
  if (o.scenarios < 1) throw CLI::ValidationError("--scenarios", "Q must be at least 1");
  if (o.eps < 0.0 || o.eps >= 1.0)
    throw CLI::ValidationError("--eps", "the robustness margin ε must lie in [0, 1) (default 0)");
  bo.naive = f.all;
  const engine::Problem pb = engine::make_problem(o);
  print_warnings(pb);
  bo.validate_options(pb.Q);
  if (!f.write_scenarios.empty()) {
    // The exact scenarios of this run, for another tool or a later --scenarios-file replay.
    sim::write_scenarios(f.write_scenarios, *pb.scenarios, 0, pb.Q);
  }
  const auto checker = pb.make_checker();
  std::unique_ptr<sim::ScenarioSource> vsrc;
  std::unique_ptr<engine::Checker> vchecker;
  if (bo.validate > 0) {
    vsrc = engine::make_validation_scenarios(pb, bo.validate);
    vchecker = std::make_unique<engine::Checker>(pb.build.model, *pb.program, *vsrc, pb.check);
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const bool bar = !f.quiet && ::isatty(STDERR_FILENO) && ::isatty(STDOUT_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  auto progress = [&](long done, long total, double mu_hat) {
    if (!bar) return;
    const int width = 30;
    const int fill = static_cast<int>(width * static_cast<double>(done) / static_cast<double>(total));
    std::cerr << "\r[" << std::string(fill, '#') << std::string(width - fill, ' ') << "] " << done << "/"
              << total << "  μ̂ = " << std::setprecision(7) << mu_hat << "   " << std::flush;
  };
  const engine::BisectSummary s = engine::bisect(*checker, pb.Q, bo, vchecker.get(), &g_stop, progress);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (bar) std::cerr << "\r" << std::string(70, ' ') << "\r";
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  std::optional<engine::WorstSummary> worst;  // --with-worst: the robust-μ bracket beside μ*_Q
  if (f.with_worst) {
    WorstRun wr;
    wr.falsifier.seed = o.seed;
    if (s.status == engine::BisectStatus::kOk) wr.falsifier.target_mu = s.mu_star;
    worst = run_worst(pb, wr);
  }

  const double base = pb.build.model.base_mva;
  const std::string assumption =
      "with confidence " + std::to_string(1.0 - bo.beta).substr(0, 6) + ", a disturbance drawn from " +
      distribution_text(pb) + ", scaled by mu*, breaks the spec with probability at most eps";
  if (!f.quiet && f.json != "-") {
    std::cout << problem_text(pb) << "\n";
    std::cout << "scenarios: Q = " << pb.Q << ", " << distribution_text(pb) << " (seed " << o.seed << ")\n\n";
    std::cout << std::setprecision(7);
    switch (s.status) {
      case engine::BisectStatus::kInfeasibleAtZero:
        std::cout << "The undisturbed system (μ = 0) already violates the spec: "
                  << binding_text(pb, s.at_zero.decision) << ".\nNo disturbance is tolerated; "
                  << "check the spec's parameters (e.g. ε = " << o.eps << ").\n";
        break;
      case engine::BisectStatus::kNotBinding:
        std::cout << "μ*_Q ≥ μ_max = " << bo.mu_max << " p.u.: no scenario is violated below the search cap "
                  << "(s* = 0). Raise --mu-max to search further.\n";
        break;
      default:
        std::cout << (s.status == engine::BisectStatus::kInterrupted ? "INTERRUPTED: μ̂ = " : "μ*_Q = ")
                  << s.mu_star << " p.u. (" << s.mu_star * base << " MW per disturbed bus), within "
                  << s.grid_step << " p.u.\n";
        if (s.status == engine::BisectStatus::kInterrupted)
          std::cout << "  (an upper bound on μ*_Q over the scenarios checked before the interruption)\n";
        std::cout << "critical scenario: " << s.critical_scenario << " (0-based)";
        if (bo.discard > 0) std::cout << " after discarding " << bo.discard;
        std::cout << "\nbinding requirement: " << binding_text(pb, s.critical_at_mu_star.decision) << "\n";
        break;
    }
    if (s.status != engine::BisectStatus::kInfeasibleAtZero) {
      std::cout << "\nrisk, confidence 1 − β = " << 1.0 - bo.beta << ":\n";
      std::cout << "  ε = " << s.eps_nonconvex << "  non-convex bound of the paper (support size s* = "
                << s.support_size << "): holds whatever the shape of the feasible sets\n";
      if (s.eps_convex)
        std::cout << "  ε = " << *s.eps_convex << "  one-variable convex bound: holds because the audit found "
                  << "the critical feasible set an interval [0, μ*]\n";
      else if (s.audit.ran)
        std::cout << "  convex bound withheld: the audit found a feasible set that is not an interval\n";
      else
        std::cout << "  convex bound withheld: no audit ran (nothing binds, --audit-points 0, or interrupted)\n";
      std::cout << "  i.e. " << assumption << "\n";
      if (s.audit.ran) {
        std::cout << "audit: " << s.audit.points << " points in (0, μ*] on the critical scenario: "
                  << (s.audit.passed ? "all feasible" : std::to_string(s.audit.infeasible_mu.size()) + " infeasible") << "\n";
      }
      if (s.validation.ran)
        std::cout << "validation: " << s.validation.violations << " of " << s.validation.scenarios
                  << " fresh scenarios violate the spec at μ* (rate " << s.validation.rate
                  << ", Clopper–Pearson upper bound " << s.validation.clopper_pearson_upper << ")\n";
      for (const auto& p : s.curve)
        std::cout << "  curve r = " << p.discarded << ": μ* = " << p.mu_star << ", ε(non-convex) = "
                  << p.eps_nonconvex << ", ε(discarding, convex) = " << p.eps_discard << "\n";
    }
    std::cout << "counts: " << s.simulations << " simulations, " << s.scenario_steps << " scenario-steps ("
              << std::setprecision(3) << static_cast<double>(s.scenario_steps) / static_cast<double>(s.full_pass_steps)
              << " × one full pass), " << s.refinements << " refinements, wall " << wall << " s\n";
    if (worst) std::cout << worst_text(pb, *worst, s.mu_star, pb.Q, true);
  }
  if (!f.json.empty()) {
    nlohmann::ordered_json j;
    j["command"] = "bisect";
    j["status"] = engine::to_string(s.status);
    j["mu_star"] = s.mu_star;
    j["mu_star_mw"] = s.mu_star * base;
    j["mu_star_is_lower_bound"] = s.status == engine::BisectStatus::kNotBinding;
    j["grid_step"] = s.grid_step;
    j["critical_scenario"] = s.critical_scenario >= 0 ? nlohmann::ordered_json(s.critical_scenario) : nlohmann::ordered_json(nullptr);
    j["support_size"] = s.support_size;
    nlohmann::ordered_json risk;
    risk["beta"] = bo.beta;
    risk["eps_nonconvex"] = s.eps_nonconvex;
    risk["eps_convex"] = s.eps_convex ? nlohmann::ordered_json(*s.eps_convex) : nlohmann::ordered_json(nullptr);
    risk["assumption"] = assumption;
    j["risk"] = risk;
    j["binding"] = s.critical_scenario >= 0 ? binding_json(pb, s.critical_at_mu_star.decision)
                                            : (s.status == engine::BisectStatus::kInfeasibleAtZero
                                                   ? binding_json(pb, s.at_zero.decision)
                                                   : nlohmann::ordered_json(nullptr));
    j["Q"] = pb.Q;
    j["seed"] = o.seed;
    j["dt"] = pb.dt;
    j["horizon"] = pb.horizon;
    j["spec"] = pb.spec_label;
    j["eps"] = o.eps;
    j["discard"] = bo.discard;
    nlohmann::ordered_json audit;
    audit["ran"] = s.audit.ran;
    audit["passed"] = s.audit.passed;
    audit["points"] = s.audit.points;
    audit["infeasible_mu"] = s.audit.infeasible_mu;
    j["audit"] = audit;
    nlohmann::ordered_json val;
    val["ran"] = s.validation.ran;
    val["scenarios"] = s.validation.scenarios;
    val["violations"] = s.validation.violations;
    val["rate"] = s.validation.rate;
    val["clopper_pearson_upper"] = s.validation.clopper_pearson_upper;
    j["validation"] = val;
    if (!s.curve.empty()) {
      nlohmann::ordered_json c = nlohmann::ordered_json::array();
      for (const auto& p : s.curve)
        c.push_back({{"discarded", p.discarded}, {"mu_star", p.mu_star}, {"scenario", p.scenario},
                     {"eps_nonconvex", p.eps_nonconvex}, {"eps_discard", p.eps_discard}});
      j["curve"] = c;
    }
    if (f.all) j["mu_i"] = s.mu_i;
    j["refinements"] = s.refinements;
    j["simulations"] = s.simulations;
    j["scenario_steps"] = s.scenario_steps;
    j["full_pass_steps"] = s.full_pass_steps;
    j["wall_seconds"] = wall;
    j["problem"] = problem_json(pb);
    j["version"] = j["problem"]["version"];
    j["warnings"] = pb.warnings;
    if (worst) j["worst"] = worst_json(pb, *worst, true);
    write_text_atomic(f.json, json_text(j));
  }
  if (!f.plot.empty() && s.status != engine::BisectStatus::kInterrupted)
    write_text_atomic(f.plot, bisect_plot(pb, *checker, s, bo, f.all));
  return s.status == engine::BisectStatus::kInterrupted ? kExitInterrupted : kExitOk;
}

}  // namespace

Runner add_bisect_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand(
      "bisect", "Largest disturbance scale μ*_Q every sampled scenario withstands, with its risk");
  auto f = std::make_shared<BisectFlags>();
  add_problem_flags(cmd, f->problem, true);
  auto& b = f->bisect;
  cmd->add_option("--beta", b.beta, "Confidence parameter β (statements hold with confidence 1 − β)")
      ->capture_default_str();
  cmd->add_option("--tol", b.tol, "Absolute tolerance on μ (p.u.)")->capture_default_str();
  cmd->add_option("--mu-max", b.mu_max, "Search cap for μ (p.u.)")->capture_default_str();
  cmd->add_option("--discard", b.discard, "Discard the R worst scenarios: μ* = (R+1)-th smallest threshold")
      ->capture_default_str();
  cmd->add_option("--curve", b.curve, "Report (μ*, ε) for every r = 0 … R discarded");
  cmd->add_option("--validate", b.validate, "Check M fresh scenarios at μ* and report the violation rate");
  cmd->add_option("--audit-points", b.audit_points, "Grid points of the monotonicity audit")->capture_default_str();
  cmd->add_option("--round-size", b.round_size, "Largest round of the falsification pass")->capture_default_str();
  cmd->add_option("--risk", f->risk, "Target risk ε: choose the smallest Q that meets it (non-convex bound)");
  cmd->add_flag("--all", f->all, "Compute every scenario's threshold μ_i (naive; slower) and report mu_i");
  cmd->add_flag("--quiet", f->quiet, "No human summary, no progress bar");
  cmd->add_option("--json", f->json, "Write the result as JSON to PATH, or - for stdout");
  cmd->add_option("--plot", f->plot,
                  "Write a figure (SVG): critical response at μ*, distribution of the thresholds, --curve trade-off");
  cmd->add_flag("--with-worst", f->with_worst,
                "Also bracket the robust μ: certified lower bounds and a falsifier witness (nadir worst)");
  cmd->add_option("--write-scenarios", f->write_scenarios,
                  "Write the Q scenarios used (.npy float64 (Q,N,m+n), otherwise CSV)");
  return [f, cmd] { return with_json_on_error("bisect", f->json, [&] { return run_bisect(*f, cmd); }); };
}

}  // namespace nadir::app
