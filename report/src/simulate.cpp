#include "nadir/report/simulate.hpp"

#include <iomanip>
#include <sstream>

#include "nadir/plot/svg.hpp"

namespace nadir::report {

std::string disturbance_name(const engine::Problem& pb, long scenario) {
  const auto& o = pb.options;
  if (o.scenario_kind == engine::ScenarioKind::kProfile) return "profile " + o.profile;
  if (o.scenario_kind == engine::ScenarioKind::kFile)
    return "scenario " + std::to_string(scenario) + " of " + o.scenarios_file;
  return "random scenario " + std::to_string(scenario) + " (seed " + std::to_string(o.seed) + ")";
}

std::string simulate_text(const engine::Problem& pb, long scenario, double mu, const engine::TrajectoryResult& tr) {
  const engine::CheckResult& v = tr.verdict;
  const auto& names = pb.program->subformula_names();
  std::ostringstream out;
  out << problem_text(pb) << "\n";
  out << "disturbance: " << disturbance_name(pb, scenario) << ", μ = " << mu << " p.u. ("
      << mu * pb.build.model.base_mva << " MW per disturbed bus)\n";
  const engine::DisturbanceSize dist = engine::disturbance_size(pb, scenario, mu);
  out << "  largest total imbalance Σ|u| = " << dist.max_imbalance_mw << " MW at t = " << dist.max_imbalance_time
      << " s, largest net imbalance |Σu| = " << dist.max_net_imbalance_mw << " MW\n";
  if (!v.ok()) {
    out << "simulation: " << v.status_text() << " after " << v.samples << " samples: the spec is violated\n";
  } else {
    out << "robustness ρ = " << v.rho_lower << " → " << (v.feasible ? "feasible" : "VIOLATED")
        << " (ρ ≥ ε = " << pb.options.eps << " required)\n";
    for (std::size_t i = 0; i < names.size() && i < tr.subformula_rho.size(); ++i)
      out << "  " << std::left << std::setw(12) << names[i] << " ρ = " << tr.subformula_rho[i] << "\n";
    out << "tightest: " << binding_text(pb, v.decision) << "\n";
  }
  out << "frequency per generator:\n" << metrics_text(engine::metrics_of(pb.build.model, tr.trajectory));
  return out.str();
}

Json simulate_json(const engine::Problem& pb, long scenario, double mu, const engine::TrajectoryResult& tr) {
  const engine::CheckResult& v = tr.verdict;
  const auto& names = pb.program->subformula_names();
  Json j;
  j["command"] = "simulate";
  j["status"] = v.status_text();
  j["problem"] = problem_json(pb);
  j["mu"] = mu;
  j["mu_mw"] = mu * pb.build.model.base_mva;
  j["scenario"] = scenario;
  j["rho"] = json_number(v.rho_lower);
  j["feasible"] = v.feasible;
  Json subs = Json::object();
  for (std::size_t i = 0; i < names.size() && i < tr.subformula_rho.size(); ++i)
    subs[names[i]] = json_number(tr.subformula_rho[i]);
  j["subformulas"] = subs;
  j["tightest"] = binding_json(pb, v.decision);
  j["samples"] = v.samples;
  j["disturbance"] = disturbance_json(pb, engine::disturbance_size(pb, scenario, mu));
  j["metrics"] = metrics_json(engine::metrics_of(pb.build.model, tr.trajectory));
  return j;
}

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

long long trajectory_csv_max_bytes(const engine::Problem& pb) {
  const auto& md = pb.build.model;
  const long long columns = 2LL + 2LL * md.m + static_cast<long long>(pb.active_channels().size());
  const long long header = 64LL * columns;  // "f_<bus>" names: far below 64 characters each
  return header + (static_cast<long long>(pb.steps) + 1) * (25 * columns + 1);
}

std::string simulate_svg(const engine::Problem& pb, long scenario, double mu, const engine::TrajectoryResult& tr) {
  return plot::simulate_figure(response_data(pb, tr, mu, disturbance_name(pb, scenario))).svg();
}

plot::ResponseData response_data(const engine::Problem& pb, const engine::TrajectoryResult& tr, double mu,
                                 const std::string& what) {
  const auto& md = pb.build.model;
  const engine::Trajectory& t = tr.trajectory;
  plot::ResponseData d;
  d.dt = pb.dt;
  const long n = t.samples();
  const int m = md.m;
  d.f.assign(static_cast<std::size_t>(m), std::vector<double>(static_cast<std::size_t>(n)));
  d.rocof = d.f;
  for (int g = 0; g < m; ++g) {
    d.generators.push_back("gen bus " + std::to_string(md.gen_buses[g]));
    for (long k = 0; k < n; ++k) {
      d.f[g][k] = t.f[k * m + g];
      d.rocof[g][k] = t.rocof[k * m + g];
    }
  }
  d.zmax = t.zmax;
  const std::vector<int> chans = pb.active_channels();
  const std::vector<int> buses = pb.disturbed_buses();
  const int nc = md.channels();
  const long nw = nc > 0 ? static_cast<long>(t.w.size()) / nc : 0;
  for (std::size_t i = 0; i < chans.size(); ++i) {
    d.channels.push_back("bus " + std::to_string(buses[i]));
    std::vector<double> w(static_cast<std::size_t>(nw));
    for (long k = 0; k < nw; ++k) w[k] = mu * t.w[k * nc + chans[i]];  // as applied, p.u.
    d.w.push_back(std::move(w));
  }
  d.envelope = plot::envelope_from_spec(pb.spec, pb.dt, pb.horizon);
  const stl::Decision& dec = tr.verdict.decision;
  const auto& names = pb.program->subformula_names();
  if (tr.verdict.ok() && dec.subformula >= 0 && dec.subformula < static_cast<int>(names.size()) &&
      dec.sample >= 0)
    d.tightest = plot::ResponseData::Tightest{names[dec.subformula], dec.instance,
                                              static_cast<double>(dec.sample) * pb.dt, dec.rho};
  std::ostringstream title;
  title << pb.kase.name << ", spec " << pb.spec_label << ", " << what << ", μ = " << plot::format_number(mu, 7)
        << " p.u. (" << plot::format_number(mu * md.base_mva, 4) << " MW per bus)";
  d.title = title.str();
  std::ostringstream sub;
  sub << "Δt = " << pb.dt << " s, horizon " << pb.horizon << " s, integrator "
      << engine::to_string(pb.options.integrator) << "; ρ = " << plot::format_number(tr.verdict.rho_lower, 4) << " → "
      << (!tr.verdict.ok() ? tr.verdict.status_text() : (tr.verdict.feasible ? "feasible" : "VIOLATED"));
  d.subtitle.push_back(sub.str());
  if (!pb.clipped.empty())
    d.caption.push_back("The horizon (" + plot::format_number(pb.horizon, 6) +
                        " s) is shorter than the spec's: windows past it are clipped, as in the verdict.");
  return d;
}

}  // namespace nadir::report
