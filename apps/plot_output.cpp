#include "plot_output.hpp"

#include <sstream>

#include "nadir/plot/svg.hpp"

namespace nadir::app {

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
  if (tr.verdict.status == "ok" && dec.subformula >= 0 && dec.subformula < static_cast<int>(names.size()) && dec.sample >= 0)
    d.tightest = plot::ResponseData::Tightest{names[dec.subformula], dec.instance, static_cast<double>(dec.sample) * pb.dt,
                                              dec.rho};
  std::ostringstream title;
  title << pb.kase.name << ", spec " << pb.spec_label << ", " << what << ", μ = " << plot::format_number(mu, 7)
        << " p.u. (" << plot::format_number(mu * md.base_mva, 4) << " MW per bus)";
  d.title = title.str();
  std::ostringstream sub;
  sub << "Δt = " << pb.dt << " s, horizon " << pb.horizon << " s, integrator " << engine::to_string(pb.options.integrator)
      << "; ρ = " << plot::format_number(tr.verdict.rho_lower, 4) << " → "
      << (tr.verdict.status != "ok" ? tr.verdict.status : (tr.verdict.feasible ? "feasible" : "VIOLATED"));
  d.subtitle.push_back(sub.str());
  if (!pb.clipped.empty())
    d.caption.push_back("The horizon (" + plot::format_number(pb.horizon, 6) +
                        " s) is shorter than the spec's: windows past it are clipped, as in the verdict.");
  return d;
}

std::string bisect_plot(const engine::Problem& pb, const engine::Checker& checker, const engine::BisectSummary& s,
                        const engine::BisectOptions& options, bool all) {
  plot::BisectData b;
  const bool critical = s.critical_scenario >= 0;
  const long scenario = critical ? s.critical_scenario : 0;
  const double mu = critical ? s.mu_star : (s.status == engine::BisectStatus::kInfeasibleAtZero ? 0.0 : options.mu_max);
  const engine::TrajectoryResult tr = engine::simulate_trajectory(checker, sim::LaneJob{scenario, mu});
  std::string what = critical ? "critical scenario " + std::to_string(scenario) + " of Q = " + std::to_string(pb.Q)
                              : "scenario 0 (" + std::string(engine::to_string(s.status)) + ")";
  b.critical = response_data(pb, tr, mu, what);
  std::ostringstream sub;
  sub << "μ*_Q = " << plot::format_number(s.mu_star, 7) << " p.u.; risk ε ≤ " << plot::format_number(s.eps_nonconvex, 4)
      << " (non-convex)";
  if (s.eps_convex) sub << ", ≤ " << plot::format_number(*s.eps_convex, 4) << " (convex, audit passed)";
  sub << " with confidence " << plot::format_number(1.0 - options.beta, 4);
  b.critical.subtitle.insert(b.critical.subtitle.begin(), sub.str());
  b.mu_star = s.mu_star;
  b.Q = pb.Q;
  b.critical_scenario = s.critical_scenario;
  b.mu_max = options.mu_max;
  b.all_thresholds = all && !s.mu_i.empty();
  if (b.all_thresholds) {
    b.thresholds = s.mu_i;
  } else {
    for (const auto& [i, t] : s.refined) b.thresholds.push_back(t);
  }
  for (const auto& c : s.curve) b.curve.push_back({c.discarded, c.mu_star, c.eps_nonconvex, c.eps_discard});
  b.convex_valid = s.eps_convex.has_value();
  return plot::bisect_figure(b).svg();
}

}  // namespace nadir::app
