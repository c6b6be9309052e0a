#pragma once
// `nadir simulate`: one scenario at one μ; the verdict, every named sub-formula's robustness,
// the tightest point, the trajectory as CSV and the figure. Also the figure data of any
// simulated response (bisect's figure reuses it).
#include <string>

#include "nadir/engine/check.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/plot/figures.hpp"
#include "nadir/report/common.hpp"

namespace nadir::report {

/// "random scenario 3 (seed 1)", "profile step" or "scenario 3 of FILE": which disturbance.
std::string disturbance_name(const engine::Problem& pb, long scenario);
/// The human report: problem, disturbance and μ (with its largest imbalance in MW), verdict,
/// sub-formulas, tightest point, the frequency metrics per generator.
std::string simulate_text(const engine::Problem& pb, long scenario, double mu, const engine::TrajectoryResult& tr);
/// {command, status, problem, mu, mu_mw, scenario, rho, feasible, subformulas, tightest, samples,
/// disturbance, metrics} (disturbance_json, metrics_json of common.hpp).
Json simulate_json(const engine::Problem& pb, long scenario, double mu, const engine::TrajectoryResult& tr);
/// t, f_<bus>, rocof_<bus>, zmax, w_<bus> (w normalised; empty cells at the last sample).
std::string trajectory_csv(const engine::Problem& pb, const engine::Trajectory& t);
/// An upper bound on the bytes of trajectory_csv for the whole horizon (every value at most 24
/// characters, "-1.2345678901234567e-308", plus its comma), known before the simulation runs.
long long trajectory_csv_max_bytes(const engine::Problem& pb);
/// The figure (SVG): frequency with the spec's bands, RoCoF, zmax, μ·w.
std::string simulate_svg(const engine::Problem& pb, long scenario, double mu, const engine::TrajectoryResult& tr);

/// The response of one simulation for a figure: signals per generator, μ·w per disturbed bus,
/// the spec's envelope (clipped to the horizon), the tightest point, a title naming case, spec, μ
/// and `what` was simulated.
plot::ResponseData response_data(const engine::Problem& pb, const engine::TrajectoryResult& tr, double mu,
                                 const std::string& what);

}  // namespace nadir::report
