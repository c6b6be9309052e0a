#pragma once
// `--plot FILE.svg`: fills the plain data structs of nadir::plot from a problem and a trajectory.
#include <string>

#include "nadir/engine/bisect.hpp"
#include "nadir/engine/check.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/plot/figures.hpp"

namespace nadir::app {

/// The response of one simulation for a figure: signals per generator, μ·w per disturbed bus,
/// the spec's envelope (clipped to the horizon), the tightest point, a title naming case, spec, μ.
plot::ResponseData response_data(const engine::Problem& pb, const engine::TrajectoryResult& tr, double mu,
                                 const std::string& what);

/// The bisect figure: the critical scenario's response at μ* (simulated again, to the end), the
/// thresholds the summary holds (every μ_i with `all`, else the refined ones) and the --curve
/// trade-off. Without a critical scenario (infeasible at μ = 0, not binding) scenario 0 is shown
/// at μ = 0 or at μ_max.
std::string bisect_plot(const engine::Problem& pb, const engine::Checker& checker, const engine::BisectSummary& s,
                        const engine::BisectOptions& options, bool all);

}  // namespace nadir::app
