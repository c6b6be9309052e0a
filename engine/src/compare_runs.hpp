#pragma once
// The threshold runs of a discretisation study, shared by compare.cpp (the study's phases) and
// compare_runs.cpp (the runs themselves).
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "nadir/core/format.hpp"
#include "nadir/engine/check.hpp"
#include "nadir/engine/compare.hpp"
#include "nadir/engine/problem.hpp"
#include "grid.hpp"

namespace nadir::engine::detail {

/// Numbers in the study's messages and progress lines: 10 significant digits.
inline std::string num(double x) { return core::significant(x, 10); }

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0);

// The threshold grid of bisect (grid.hpp: Grid, make_grid), so that the warm-started search lands
// on the same grid points as bisect's refinement (tests/engine/test_compare.cpp checks the two agree).

struct Built {
  std::unique_ptr<Problem> pb;
  std::unique_ptr<Checker> checker;  // null for an unstable Euler step
};

// One problem of the study: the template with this run's Δt, hold, integrator and tolerances;
// in kFixed its scenarios are replaced by the held view of the study's one scenario set.
// stop is polled inside every simulation of the checker (CheckOptions::stop).
Built build(const ProblemOptions& base, double dt, double hold, Integrator integrator, double rtol,
            double atol, const std::shared_ptr<const sim::ScenarioSource>& held, bool make_checker,
            const std::atomic<bool>* stop);

/// μ_i* of every scenario: warm-started from guess (within ±spread relative) when given, else cold.
ThresholdRun thresholds(const Built& b, const CompareOptions& opt, const std::vector<double>* guess,
                        double spread, const std::atomic<bool>* stop);

/// (a − ref)/ref; nullopt unless ref > 0.
std::optional<double> rel(double a, double ref);

/// FNV-1a of w at t_j = j·spacing of the first few scenarios: equal across rows exactly when they
/// see the same disturbance values there.
std::string scenario_digest(const Problem& pb, double spacing);

struct TrajectoryErrors {
  double f = 0.0, rocof = 0.0, zmax = 0.0;
};

/// Per fixed-step scheme: max over samples and the given scenarios of |scheme − CVODE| at μ, for
/// f, RoCoF and zmax.
std::vector<TrajectoryErrors> trajectory_errors(std::span<const Checker* const> schemes, const Checker& cvode,
                                                std::span<const long> scenarios, double mu);

}  // namespace nadir::engine::detail
