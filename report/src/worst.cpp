#include "nadir/report/worst.hpp"

#include <iomanip>
#include <sstream>

#include "nadir/core/format.hpp"

namespace nadir::report {

namespace {

std::string fmt(double x) { return core::significant(x, 7); }

std::string binding_line(const engine::Problem& pb, const engine::WorstBinding& b) {
  std::ostringstream s;
  if (b.kind == engine::BindingKind::kNone) return "none";
  if (b.kind == engine::BindingKind::kConsistency) {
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

Json binding_json_w(const engine::Problem& pb, const engine::WorstBinding& b) {
  if (b.kind == engine::BindingKind::kNone) return nullptr;
  Json j;
  j["kind"] = engine::to_string(b.kind);
  j["subformula"] = b.subformula;
  j["predicate"] = b.predicate;
  j["generator_bus"] = generator_bus_json(pb, b.generator);
  j["line"] = b.line >= 0 ? Json(b.line) : Json(nullptr);
  j["sample"] = b.sample >= 0 ? Json(b.sample) : Json(nullptr);
  j["time"] = b.sample >= 0 ? Json(b.time) : Json(nullptr);
  return j;
}

Json cert_json(const engine::Problem& pb, const engine::CertificateSummary& c) {
  Json j;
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

}  // namespace

std::string digits17(double x) {
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

std::string worst_text(const engine::Problem& pb, const engine::WorstSummary& w, std::optional<double> mu_q, long Q) {
  if (w.interrupted)
    return "\nworst case over every disturbance ‖w‖∞ ≤ 1: interrupted (SIGINT/SIGTERM) before it "
           "finished; no bound is reported\n";
  const double base = pb.build.model.base_mva;
  const bool falsified = w.falsifier_ran;
  std::ostringstream s;
  auto mu_col = [&](double mu) {
    std::ostringstream c;
    c << fmt(mu) << " p.u. (" << fmt(mu * base) << " MW)";
    std::string t = c.str();
    if (t.size() < 30) t += std::string(30 - t.size(), ' ');
    return t;
  };
  auto cert_note = [&](const engine::CertificateSummary& c) {
    if (c.status == engine::CertificateStatus::kInfeasibleAtZero)
      return std::string("the undisturbed system violates the spec");
    if (c.status == engine::CertificateStatus::kNotBinding) return std::string("nothing binds below the search cap");
    return std::string();
  };
  s << "\nworst case over every disturbance ‖w‖∞ ≤ 1 (robust μ of the Euler model):\n";
  s << "  μ_cert(linear)  = " << mu_col(w.linear.mu)
    << (w.linear.exact ? "exact robust μ of the linearised model" : "certified for the linearised model (strengthened)")
    << "\n      binding: " << binding_line(pb, w.linear.binding) << cert_note(w.linear) << "\n";
  s << "  μ_cert(Lur'e)   = " << mu_col(w.lure.mu) << "certified: every ‖w‖∞ ≤ 1 meets the spec for μ ≤ this (z̄' = "
    << fmt(w.lure.zbar) << " rad)\n      binding: " << binding_line(pb, w.lure.binding) << cert_note(w.lure) << "\n";
  s << "      (certified in floating-point arithmetic with stated relative margins, μ_cert × (1 − "
    << engine::CertificateOptions{}.safety << "), not interval arithmetic: docs/worst-case.md)\n";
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
  if (mu_q)
    s << "  μ*_Q (Q = " << Q << ")" << std::string(Q < 10 ? 5 : Q < 100 ? 4 : Q < 1000 ? 3 : Q < 10000 ? 2 : 1, ' ')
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

Json worst_json(const engine::Problem& pb, const engine::WorstSummary& w) {
  Json j;
  if (w.interrupted) {  // nothing of an unfinished pipeline is a bound
    j["status"] = "interrupted";
    return j;
  }
  j["certificate_arithmetic"] = "floating point with stated relative margins (mu_cert x (1 - " +
                                core::shortest(engine::CertificateOptions{}.safety) +
                                "), sector bound x (1 + 1e-12) + 1e-14), not interval arithmetic";
  j["mu_cert_linear"] = cert_json(pb, w.linear);
  j["mu_cert_lure"] = cert_json(pb, w.lure);
  if (w.falsifier_ran) {
    const auto& fz = w.falsifier;
    Json f;
    f["found"] = fz.found;
    f["mu"] = fz.found ? Json(fz.mu) : Json(nullptr);
    f["mu_exact"] = fz.found ? Json(digits17(fz.mu)) : Json(nullptr);
    f["mu_feasible"] = fz.mu_feasible;
    f["rho"] = fz.found ? json_number(fz.verdict.rho_lower) : Json(nullptr);
    Json b;
    b["subformula"] = fz.binding.subformula;
    b["generator_bus"] = generator_bus_json(pb, fz.binding.generator);
    b["time"] = fz.binding.sample >= 0 ? Json(fz.binding.time) : Json(nullptr);
    f["binding"] = fz.found ? b : Json(nullptr);
    f["origin"] = fz.origin;
    f["simulations"] = fz.simulations;
    f["budget"] = fz.budget;
    f["simulations_to_first_violation"] = fz.simulations_to_first_violation;
    f["target_falsified"] = fz.target_falsified;
    f["simulations_to_target"] = fz.simulations_to_target;
    f["best_rho_at_target"] = json_number(fz.best_rho_at_target);
    Json h = Json::array();
    for (const auto& [n, mu] : fz.history) h.push_back({{"simulations", n}, {"mu", mu}});
    f["history"] = h;
    j["mu_fals"] = f;
  }
  return j;
}

std::string worst_command_text(const engine::Problem& pb, const engine::WorstSummary& w,
                               const std::string& witness_file) {
  const auto& o = pb.options;
  std::ostringstream out;
  out << problem_text(pb) << "\n";
  out << worst_text(pb, w, w.mu_star_q, pb.Q);
  if (w.interrupted && w.bisect) {
    out << "μ*_Q (Q = " << pb.Q << "): " << engine::to_string(w.bisect->status);
    if (w.mu_star_q) out << ", " << fmt(*w.mu_star_q) << " p.u.";
    out << "\n";
  }
  if (w.falsifier_ran && w.falsifier.found) {
    out << "replay: nadir simulate";
    for (const auto& a : {"--case " + o.case_name, "--spec " + o.spec}) out << " " << a;
    out << " --dt " << pb.dt << " --horizon " << pb.horizon;
    for (const auto& [k, v] : o.settings) out << " --set " << k << "=" << v;
    if (o.zbar) out << " --zbar " << digits17(*o.zbar);
    if (o.eps != 0.0) out << " --eps " << o.eps;
    out << " --scenarios-file " << (witness_file.empty() ? "WITNESS.npy" : witness_file) << " --scenario 0 --mu "
        << digits17(w.falsifier.mu) << "\n";
  }
  out << "wall " << std::setprecision(3) << w.wall_seconds << " s\n";
  return out.str();
}

Json worst_command_json(const engine::Problem& pb, const engine::WorstSummary& w, const std::string& witness_file) {
  Json j;
  j["command"] = "worst";
  j["status"] = w.interrupted ? "interrupted" : "ok";
  j["worst"] = worst_json(pb, w);
  if (w.bisect) {
    j["mu_star_q"] = w.mu_star_q ? Json(*w.mu_star_q) : Json(nullptr);
    j["bisect_status"] = engine::to_string(w.bisect->status);
    j["Q"] = pb.Q;
    j["seed"] = pb.options.seed;
  }
  j["witness_file"] = witness_file.empty() || !w.falsifier.found ? Json(nullptr) : Json(witness_file);
  j["wall_seconds"] = w.wall_seconds;
  j["problem"] = problem_json(pb);
  j["warnings"] = pb.warnings;
  return j;
}

}  // namespace nadir::report
