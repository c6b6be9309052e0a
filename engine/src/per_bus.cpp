// The largest sustained loss of infeed bus by bus (per_bus.hpp).
#include "nadir/engine/per_bus.hpp"

#include <chrono>

#include "nadir/core/error.hpp"

namespace nadir::engine {

std::vector<PerBusRow> per_bus_step(const ProblemOptions& base, std::span<const int> buses,
                                    const BisectOptions& options, const std::atomic<bool>* stop) {
  std::vector<int> list(buses.begin(), buses.end());
  if (list.empty()) {
    // Every bus of the case, [G; L] order: build the base problem once for the bus list.
    ProblemOptions probe = base;
    probe.scenario_kind = ScenarioKind::kProfile;
    probe.profile = "step";
    probe.buses.clear();
    list = make_problem(probe).disturbed_buses();
  }
  std::vector<PerBusRow> rows;
  for (int bus : list) {
    if (stop && stop->load()) break;
    ProblemOptions o = base;
    o.scenario_kind = ScenarioKind::kProfile;
    o.profile = "step";
    o.buses = {bus};
    o.stop = stop;
    std::optional<Problem> built;
    try {
      built.emplace(make_problem(o));
    } catch (const core::Interrupted&) {  // in the integrator probes: this bus is not finished
      break;
    }
    const Problem& pb = *built;
    const auto checker = pb.make_checker();
    BisectOptions bo = options;
    bo.validation_scenarios = 0;
    bo.curve = -1;
    bo.discard = 0;
    const BisectSummary s = bisect(*checker, pb.Q, bo, nullptr, stop);
    PerBusRow r;
    r.bus = bus;
    r.status = s.status;
    r.mu_star = s.mu_star;
    r.mw = s.mu_star * pb.build.model.base_mva;
    r.binding = s.status == BisectStatus::kInfeasibleAtZero ? s.at_zero : s.critical_at_mu_star;
    r.simulations = s.simulations;
    rows.push_back(std::move(r));
  }
  return rows;
}

PerBusSummary per_bus(const ProblemOptions& base, std::span<const int> buses, const BisectOptions& options,
                      const std::atomic<bool>* stop) {
  const auto t0 = std::chrono::steady_clock::now();
  PerBusSummary out;
  out.rows = per_bus_step(base, buses, options, stop);
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.interrupted = stop && stop->load();
  if (!out.rows.empty()) {
    ProblemOptions first = base;
    first.stop = nullptr;  // a finished row's problem: its probes completed once already
    first.scenario_kind = ScenarioKind::kProfile;
    first.profile = "step";
    first.buses = {out.rows.front().bus};
    out.first.emplace(make_problem(first));
  }
  return out;
}

}  // namespace nadir::engine
