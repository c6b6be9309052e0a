// Disturbance size in MW and deterministic profiles (disturbance.hpp).
#include "nadir/engine/disturbance.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "nadir/engine/error.hpp"
#include "nadir/sim/profile_file.hpp"

namespace nadir::engine {

DisturbanceSize disturbance_size(const Problem& pb, long scenario, double mu) {
  const sim::LureModel& md = pb.build.model;
  DisturbanceSize d;
  d.buses = pb.disturbed_buses();
  const double base = md.base_mva;
  d.mw_per_bus = mu * base;
  const int nc = md.channels();
  const long chunk = 4096;
  std::vector<double> w(static_cast<std::size_t>(chunk) * nc);
  const std::vector<int> chans = pb.active_channels();
  for (long k0 = 0; k0 < pb.steps; k0 += chunk) {
    const long len = std::min(chunk, pb.steps - k0);
    pb.scenarios->fill(scenario, k0, len, std::span<double>(w.data(), static_cast<std::size_t>(len) * nc));
    for (long k = 0; k < len; ++k) {
      double total = 0.0, net = 0.0;
      for (int c : chans) {
        const double u = mu * w[static_cast<std::size_t>(k * nc + c)];
        total += std::fabs(u);
        net += u;
      }
      if (total * base > d.max_imbalance_mw) {
        d.max_imbalance_mw = total * base;
        d.max_imbalance_time = static_cast<double>(k0 + k) * pb.dt;
      }
      d.max_net_imbalance_mw = std::max(d.max_net_imbalance_mw, std::fabs(net) * base);
    }
  }
  return d;
}

bool is_deterministic(const Problem& pb) {
  return pb.options.scenario_kind == ScenarioKind::kProfile && pb.options.profile != "scenario2";
}

std::string no_risk_reason(const Problem& pb) {
  const std::string what = sim::is_profile_file(pb.options.profile)
                               ? "the profile in " + pb.options.profile
                               : "the `" + pb.options.profile + "` profile";
  return "deterministic disturbance (" + what +
         "): μ* is the largest scale this one disturbance withstands; no risk statement applies "
         "(a risk bound needs a distribution of disturbances: random scenarios, a scenario file "
         "or --profile scenario2 --scenarios Q)";
}

}  // namespace nadir::engine
