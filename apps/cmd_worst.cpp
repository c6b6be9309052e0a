// `nadir worst`: the worst case over every disturbance ‖w‖∞ ≤ 1, bracketed by certified lower
// bounds (linearised and Lur'e model) and a falsifier's witness, beside the scenario answer μ*_Q.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/worst.hpp"
#include "output.hpp"
#include "problem_flags.hpp"
#include "report.hpp"
#include "worst_report.hpp"

namespace nadir::app {

namespace {

std::string fmt(double x) {
  std::ostringstream s;
  s << std::setprecision(7) << x;
  return s.str();
}
std::string exact17(double x) {
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

std::string binding_line(const engine::Problem& pb, const engine::WorstBinding& b) {
  std::ostringstream s;
  if (b.kind.empty()) return "none";
  if (b.kind == "consistency") {
    s << "small-gain consistency |z| ≤ z̄' on line " << b.line << " by t = " << b.time << " s";
    return s.str();
  }
  s << "'" << b.subformula << "'";
  if (!b.predicate.empty()) s << " (" << b.predicate << ")";
  if (const auto bus = generator_bus(pb, b.generator)) s << " at generator bus " << *bus;
  if (b.line >= 0) s << ", line " << b.line;
  if (b.sample >= 0) s << ", t = " << b.time << " s";
  return s.str();
}

nlohmann::ordered_json binding_json_w(const engine::Problem& pb, const engine::WorstBinding& b) {
  if (b.kind.empty()) return nullptr;
  nlohmann::ordered_json j;
  j["kind"] = b.kind;
  j["subformula"] = b.subformula;
  j["predicate"] = b.predicate;
  j["generator_bus"] = generator_bus_json(pb, b.generator);
  j["line"] = b.line >= 0 ? nlohmann::ordered_json(b.line) : nlohmann::ordered_json(nullptr);
  j["sample"] = b.sample >= 0 ? nlohmann::ordered_json(b.sample) : nlohmann::ordered_json(nullptr);
  j["time"] = b.sample >= 0 ? nlohmann::ordered_json(b.time) : nlohmann::ordered_json(nullptr);
  return j;
}

nlohmann::ordered_json cert_json(const engine::Problem& pb, const engine::CertificateSummary& c) {
  nlohmann::ordered_json j;
  j["status"] = engine::to_string(c.status);
  j["mu"] = c.mu;
  j["mu_mw"] = c.mu * pb.build.model.base_mva;
  j["exact"] = c.exact;
  j["binding"] = binding_json_w(pb, c.binding);
  j["strengthened"] = c.strengthened;
  if (c.model == engine::CertificateModel::kLure) {
    j["zbar"] = c.zbar;
    j["zbar_max"] = c.zbar_max;
    j["sector"] = c.sector;
    j["mu_consistency"] = json_number(c.mu_consistency);
    j["mu_predicates"] = json_number(c.mu_linear_part);
  }
  j["functionals"] = c.functionals;
  return j;
}

struct WorstFlags {
  ProblemFlags problem;
  WorstRun run;
  engine::BisectOptions bisect;
  bool no_falsify = false;
  std::string model_only;
  std::string json, write_witness;
  bool quiet = false;
};

int run_worst_cmd(WorstFlags& f, CLI::App* cmd) {
  engine::ProblemOptions o = resolve(f.problem, cmd);
  const auto threads = limit_threads(f.problem.threads);
  const bool with_q = cmd->count("--scenarios") > 0 || o.scenario_kind == engine::ScenarioKind::kFile;
  if (!with_q) o.scenarios = 1;  // the scenario set is not used
  if (o.eps < 0.0 || o.eps >= 1.0)
    throw CLI::ValidationError("--eps", "the robustness margin ε must lie in [0, 1) (default 0)");
  const engine::Problem pb = engine::make_problem(o);
  print_warnings(pb);
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<double> mu_q;
  engine::BisectSummary bs;
  if (with_q) {
    f.bisect.audit_points = 0;
    f.bisect.validate_options(pb.Q);
    const auto checker = pb.make_checker();
    bs = engine::bisect(*checker, pb.Q, f.bisect);
    if (bs.status == engine::BisectStatus::kOk || bs.status == engine::BisectStatus::kNotBinding) mu_q = bs.mu_star;
    if (bs.status == engine::BisectStatus::kInfeasibleAtZero) mu_q = 0.0;
  }
  WorstRun run = f.run;
  run.falsify = !f.no_falsify;
  run.falsifier.seed = o.seed;
  if (mu_q) run.falsifier.target_mu = *mu_q;
  const engine::WorstSummary w = run_worst(pb, run);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (!f.write_witness.empty() && w.falsifier.found) {
    engine::VectorScenarios src(pb.build.model.channels(), pb.steps, w.falsifier.witness);
    sim::write_scenarios(f.write_witness, src, 0, 1);
  }
  if (!f.quiet && f.json != "-") {
    std::cout << problem_text(pb) << "\n";
    std::cout << worst_text(pb, w, mu_q, pb.Q, run.falsify);
    if (run.falsify && w.falsifier.found) {
      std::cout << "replay: nadir simulate";
      for (const auto& a : {"--case " + o.case_name, "--spec " + o.spec}) std::cout << " " << a;
      std::cout << " --dt " << pb.dt << " --horizon " << pb.horizon;
      for (const auto& [k, v] : o.settings) std::cout << " --set " << k << "=" << v;
      if (o.zbar) std::cout << " --zbar " << exact17(*o.zbar);
      if (o.eps != 0.0) std::cout << " --eps " << o.eps;
      std::cout << " --scenarios-file " << (f.write_witness.empty() ? "WITNESS.npy" : f.write_witness)
                << " --scenario 0 --mu " << exact17(w.falsifier.mu) << "\n";
    }
    std::cout << "wall " << std::setprecision(3) << wall << " s\n";
  }
  if (!f.json.empty()) {
    nlohmann::ordered_json j;
    j["command"] = "worst";
    j["status"] = "ok";
    j["worst"] = worst_json(pb, w, run.falsify);
    if (with_q) {
      j["mu_star_q"] = mu_q ? nlohmann::ordered_json(*mu_q) : nlohmann::ordered_json(nullptr);
      j["bisect_status"] = engine::to_string(bs.status);
      j["Q"] = pb.Q;
      j["seed"] = o.seed;
    }
    j["witness_file"] = f.write_witness.empty() || !w.falsifier.found ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(f.write_witness);
    j["wall_seconds"] = wall;
    j["problem"] = problem_json(pb);
    j["warnings"] = pb.warnings;
    write_text_atomic(f.json, json_text(j));
  }
  return kExitOk;
}

}  // namespace

engine::WorstSummary run_worst(const engine::Problem& pb, const WorstRun& run) {
  engine::WorstSummary w;
  engine::CertificateOptions co = run.certificate;
  co.model = engine::CertificateModel::kLinear;
  w.linear = engine::certify(pb, co);
  co.model = engine::CertificateModel::kLure;
  w.lure = engine::certify(pb, co);
  if (run.falsify) w.falsifier = engine::falsify(pb, run.falsifier);
  return w;
}

std::string worst_text(const engine::Problem& pb, const engine::WorstSummary& w, std::optional<double> mu_q, long Q,
                       bool falsified) {
  const double base = pb.build.model.base_mva;
  std::ostringstream s;
  auto mu_col = [&](double mu) {
    std::ostringstream c;
    c << fmt(mu) << " p.u. (" << fmt(mu * base) << " MW)";
    std::string t = c.str();
    if (t.size() < 30) t += std::string(30 - t.size(), ' ');
    return t;
  };
  auto cert_note = [&](const engine::CertificateSummary& c) {
    if (c.status == engine::CertificateStatus::kInfeasibleAtZero) return std::string("the undisturbed system violates the spec");
    if (c.status == engine::CertificateStatus::kNotBinding) return std::string("nothing binds below the search cap");
    return std::string();
  };
  s << "\nworst case over every disturbance ‖w‖∞ ≤ 1 (robust μ of the Euler model):\n";
  s << "  μ_cert(linear)  = " << mu_col(w.linear.mu)
    << (w.linear.exact ? "exact robust μ of the linearised model" : "certified for the linearised model (strengthened)")
    << "\n      binding: " << binding_line(pb, w.linear.binding) << cert_note(w.linear) << "\n";
  s << "  μ_cert(Lur'e)   = " << mu_col(w.lure.mu) << "certified: every ‖w‖∞ ≤ 1 meets the spec for μ ≤ this (z̄' = "
    << fmt(w.lure.zbar) << " rad)\n      binding: " << binding_line(pb, w.lure.binding) << cert_note(w.lure) << "\n";
  if (falsified) {
    const auto& fz = w.falsifier;
    if (fz.found) {
      s << "  μ_fals          = " << mu_col(fz.mu) << "a witness w breaks the spec at this μ: robust μ ≤ this\n"
        << "      binding: sub-formula '" << fz.binding.subformula << "'";
      if (const auto bus = generator_bus(pb, fz.binding.generator)) s << " at generator bus " << *bus;
      if (fz.binding.sample >= 0) s << ", t = " << fz.binding.time << " s";
      s << " (ρ = " << fz.verdict.rho_lower << ")\n";
    } else {
      s << "  μ_fals          = none found below μ_max within the budget\n";
    }
  }
  if (mu_q) s << "  μ*_Q (Q = " << Q << ")" << std::string(Q < 10 ? 5 : Q < 100 ? 4 : Q < 1000 ? 3 : Q < 10000 ? 2 : 1, ' ')
              << "= " << mu_col(*mu_q) << "random scenarios: probabilistic (see the risk bound of nadir bisect)\n";
  if (!w.lure.strengthened.empty()) {
    s << "  strengthened (sufficient conditions, the bound stays valid):";
    for (const auto& x : w.lure.strengthened) s << "\n    " << x;
    s << "\n";
  }
  if (falsified) {
    const auto& fz = w.falsifier;
    s << "falsifier: " << fz.simulations << " simulations (budget " << fz.budget << ")";
    if (fz.simulations_to_first_violation >= 0) s << ", first violation after " << fz.simulations_to_first_violation;
    if (mu_q && *mu_q > 0.0) {
      if (fz.target_falsified)
        s << "; breaks the spec at μ*_Q after " << fz.simulations_to_target << " simulations (witness ρ at μ*_Q = "
          << fmt(fz.best_rho_at_target) << ")";
      else
        s << "; no violation found at μ*_Q (best ρ there " << fmt(fz.best_rho_at_target) << ")";
    }
    s << "\n";
    if (fz.found) s << "  witness: " << fz.origin << "\n";
  }
  return s.str();
}

nlohmann::ordered_json worst_json(const engine::Problem& pb, const engine::WorstSummary& w, bool falsified) {
  nlohmann::ordered_json j;
  j["mu_cert_linear"] = cert_json(pb, w.linear);
  j["mu_cert_lure"] = cert_json(pb, w.lure);
  if (falsified) {
    const auto& fz = w.falsifier;
    nlohmann::ordered_json f;
    f["found"] = fz.found;
    f["mu"] = fz.found ? nlohmann::ordered_json(fz.mu) : nlohmann::ordered_json(nullptr);
    f["mu_exact"] = fz.found ? nlohmann::ordered_json(exact17(fz.mu)) : nlohmann::ordered_json(nullptr);
    f["mu_feasible"] = fz.mu_feasible;
    f["rho"] = fz.found ? json_number(fz.verdict.rho_lower) : nlohmann::ordered_json(nullptr);
    nlohmann::ordered_json b;
    b["subformula"] = fz.binding.subformula;
    b["generator_bus"] = generator_bus_json(pb, fz.binding.generator);
    b["time"] = fz.binding.sample >= 0 ? nlohmann::ordered_json(fz.binding.time) : nlohmann::ordered_json(nullptr);
    f["binding"] = fz.found ? b : nlohmann::ordered_json(nullptr);
    f["origin"] = fz.origin;
    f["simulations"] = fz.simulations;
    f["budget"] = fz.budget;
    f["simulations_to_first_violation"] = fz.simulations_to_first_violation;
    f["target_falsified"] = fz.target_falsified;
    f["simulations_to_target"] = fz.simulations_to_target;
    f["best_rho_at_target"] = json_number(fz.best_rho_at_target);
    nlohmann::ordered_json h = nlohmann::ordered_json::array();
    for (const auto& [n, mu] : fz.history) h.push_back({{"simulations", n}, {"mu", mu}});
    f["history"] = h;
    j["mu_fals"] = f;
  }
  return j;
}

Runner add_worst_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand(
      "worst", "Worst case over every disturbance: certified lower bounds, a falsifier's witness, and μ*_Q");
  auto f = std::make_shared<WorstFlags>();
  add_problem_flags(cmd, f->problem, true);
  auto& fo = f->run.falsifier;
  auto& co = f->run.certificate;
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
  return [f, cmd] {
    f->run.certificate.mu_max = f->run.falsifier.mu_max;
    f->bisect.mu_max = f->run.falsifier.mu_max;
    return with_json_on_error("worst", f->json, [&] { return run_worst_cmd(*f, cmd); });
  };
}

}  // namespace nadir::app
