// The screen itself: one operating point (its problem, its bisection, its status) and the loop
// over a shard's points, in parallel, rows delivered in point order. The points are in
// screen_points.cpp, the configuration hash and the table in screen_table.cpp, shards in
// shards.cpp.
#include "nadir/engine/screen.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <set>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "nadir/engine/error.hpp"
#include "nadir/sim/case_io.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/sim/model.hpp"
#include "nadir/stl/error.hpp"
#include "nadir/stl/spec.hpp"

namespace nadir::engine {

namespace {

bool is_input_error(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const core::InputError&) {  // every library's bad input
    return true;
  } catch (...) {
    return false;
  }
}

}  // namespace

void ScreenOptions::validate(long Q) const {
  bisect.validate(Q);
  shard.validate();
}

const char* to_string(PointStatus status) {
  switch (status) {
    case PointStatus::kOk: return "ok";
    case PointStatus::kNotBinding: return "not_binding";
    case PointStatus::kInfeasibleAtZero: return "infeasible_at_zero";
    case PointStatus::kNoEquilibrium: return "no_equilibrium";
    case PointStatus::kUnstableStep: return "unstable_step";
    case PointStatus::kFailed: return "failed";
    case PointStatus::kInterrupted: return "interrupted";
  }
  return "?";
}

const char* to_string(ScreenStatus status) {
  return status == ScreenStatus::kOk ? "ok" : "interrupted";
}

// ---- One point -----------------------------------------------------------------------------

Problem make_point_problem(const ProblemOptions& base, const PointSet& points, long p,
                           const std::atomic<bool>* stop) {
  ProblemOptions o = base;
  o.stop = stop;
  o.spec = points.spec(p, base.spec);
  for (auto& s : points.settings(p)) o.settings.push_back(std::move(s));
  return make_problem(o);
}

std::optional<Problem> first_point_problem(const ProblemOptions& base, const PointSet& points) {
  for (long p = 0; p < points.size(); ++p) {
    try {
      return make_point_problem(base, points, p);
    } catch (const sim::NoEquilibriumError&) {
    }
  }
  return std::nullopt;
}

namespace {

// The model part of make_problem alone (case, case settings, build_model): when make_problem
// fails, this tells a property of the point (no equilibrium, no AC power flow) from an error
// every point shares (spec, scenario file), which must stop the screen.
void build_point_model(const ProblemOptions& base, const PointSet& points, long p) {
  const stl::Spec probe = stl::load_spec(points.spec(p, base.spec.empty() ? default_spec_name(base) : base.spec));
  sim::Case kase = sim::load_case(base.case_name, base.sidecar);
  ProblemOptions o = base;
  for (auto& s : points.settings(p)) o.settings.push_back(std::move(s));
  for (const auto& [name, value] : o.settings)
    if (!probe.find_param(name)) sim::apply_setting(kase, name, value);
  (void)sim::build_model(kase);
}

}  // namespace

PointResult screen_point(const ProblemOptions& base, const PointSet& points, long p,
                         const BisectOptions& options, const std::atomic<bool>* stop) {
  const auto t0 = std::chrono::steady_clock::now();
  PointResult r;
  r.point = p;
  r.values = points.values.at(p);
  for (std::size_t j = 0; j < points.names.size(); ++j) r.texts.push_back(points.text(p, j));
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  std::optional<Problem> pb;
  try {
    pb.emplace(make_point_problem(base, points, p, stop));
  } catch (const core::Interrupted&) {  // in the integrator probes: the point is not finished
    r.status = PointStatus::kInterrupted;
    r.wall_seconds = wall();
    return r;
  } catch (const sim::NoEquilibriumError& e) {
    r.status = PointStatus::kNoEquilibrium;
    r.message = e.what();
    r.wall_seconds = wall();
    return r;
  } catch (const std::exception&) {
    const std::exception_ptr original = std::current_exception();
    if (!is_input_error(original)) {
      r.status = PointStatus::kFailed;
      try {
        std::rethrow_exception(original);
      } catch (const std::exception& e) {
        r.message = e.what();
      }
      r.wall_seconds = wall();
      return r;
    }
    try {
      build_point_model(base, points, p);
    } catch (const sim::InputError& e) {
      r.status = PointStatus::kNoEquilibrium;  // no AC power flow, or a case the settings broke
      r.message = e.what();
      r.wall_seconds = wall();
      return r;
    }
    std::rethrow_exception(original);  // shared by every point: stop the screen
  }
  r.warnings = pb->warnings;
  const sim::LureModel& md = pb->build.model;
  if (pb->options.integrator == Integrator::kEuler && !pb->options.allow_unstable && !pb->stability.stable) {
    std::ostringstream msg;
    msg << "forward Euler with dt = " << pb->dt << " s is unstable here (spectral radius "
        << pb->stability.spectral_radius << " >= 1; largest stable step " << pb->stability.max_stable_dt
        << " s): use a smaller --dt, --integrator exp-euler (stable at every step), --integrator cvode or "
           "--allow-unstable";
    r.status = PointStatus::kUnstableStep;
    r.message = msg.str();
    r.wall_seconds = wall();
    return r;
  }

  BisectSummary s;
  try {
    const auto checker = pb->make_checker();
    std::unique_ptr<sim::ScenarioSource> vsrc;
    std::unique_ptr<Checker> vchecker;
    if (options.validation_scenarios > 0) {
      vsrc = make_validation_scenarios(*pb, options.validation_scenarios);
      vchecker = std::make_unique<Checker>(md, *pb->program, *vsrc, pb->check);
    }
    s = bisect(*checker, pb->Q, options, vchecker.get(), stop);
  } catch (const std::exception&) {
    const std::exception_ptr e = std::current_exception();
    if (is_input_error(e)) std::rethrow_exception(e);
    r.status = PointStatus::kFailed;
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& x) {
      r.message = x.what();
    }
    r.wall_seconds = wall();
    return r;
  }
  switch (s.status) {
    case BisectStatus::kOk: r.status = PointStatus::kOk; break;
    case BisectStatus::kNotBinding: r.status = PointStatus::kNotBinding; break;
    case BisectStatus::kInfeasibleAtZero: r.status = PointStatus::kInfeasibleAtZero; break;
    case BisectStatus::kInterrupted: r.status = PointStatus::kInterrupted; break;
  }
  r.mu_star = s.mu_star;
  r.mu_star_mw = s.mu_star * md.base_mva;
  r.grid_step = s.grid_step;
  r.critical_scenario = s.critical_scenario;
  r.support_size = s.support_size;
  r.eps_nonconvex = s.eps_nonconvex;
  r.eps_convex = s.eps_convex;
  const bool has_binding = s.critical_scenario >= 0 || s.status == BisectStatus::kInfeasibleAtZero;
  if (has_binding) {
    const stl::Decision& d = s.critical_scenario >= 0 ? s.critical_at_mu_star.decision : s.at_zero.decision;
    const auto& names = pb->program->subformula_names();
    r.binding_subformula = d.subformula >= 0 && d.subformula < static_cast<int>(names.size()) ? names[d.subformula] : "spec";
    if (d.instance >= 0 && d.instance < static_cast<int>(md.gen_buses.size())) r.binding_bus = md.gen_buses[d.instance];
    if (d.sample >= 0) r.binding_time = static_cast<double>(d.sample) * pb->dt;
    r.binding_rho = d.rho;
  }
  r.audit_ran = s.audit.ran;
  r.audit_passed = s.audit.ran && s.audit.passed;
  r.validation = s.validation;
  for (const auto& c : s.curve) r.curve_mu_star.push_back(c.mu_star);
  r.refinements = s.refinements;
  r.simulations = s.simulations;
  r.scenario_steps = s.scenario_steps;
  // As `nadir bisect` says it (issue 19, item 12): simulations without a trajectory counted as
  // violations can only lower μ*, so the row says how many there were.
  if (s.diverged > 0 || s.solver_failures > 0)
    r.message = std::to_string(s.diverged) + " simulation(s) diverged (NaN/Inf state) and " +
                std::to_string(s.solver_failures) + " CVODE run(s) failed, each counted as a violation: "
                "mu* may be lowered by them";
  r.wall_seconds = wall();
  return r;
}

ScreenSummary screen(const ProblemOptions& base, const PointSet& points, std::span<const long> todo,
                     const ScreenOptions& options, const std::atomic<bool>* stop,
                     const std::function<void(const PointResult&)>& on_row) {
  options.shard.validate();
  for (long p : todo)
    if (p < 0 || p >= points.size())
      throw InputError("point " + std::to_string(p) + " is not among the " + std::to_string(points.size()) + " points");
  const auto t0 = std::chrono::steady_clock::now();
  std::mutex mutex;
  std::atomic<long> computed{0}, interrupted{0}, not_started{0};
  std::map<std::string, long> by_status;
  // Grain 1 and isolation: a thread waiting inside one point's parallel checks only helps that
  // point, so a point's wall time measures that point and at most `threads` points are open.
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, todo.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
          if (stop && stop->load()) {
            not_started.fetch_add(1);
            continue;
          }
          const PointResult r = tbb::this_task_arena::isolate(
              [&] { return screen_point(base, points, todo[k], options.bisect, stop); });
          if (r.status == PointStatus::kInterrupted) {
            interrupted.fetch_add(1);
            continue;
          }
          const std::lock_guard<std::mutex> lock(mutex);
          if (on_row) on_row(r);
          ++by_status[to_string(r.status)];
          computed.fetch_add(1);
        }
      },
      tbb::simple_partitioner());
  ScreenSummary out;
  out.computed = computed.load();
  out.interrupted = interrupted.load();
  out.not_started = not_started.load();
  out.status = out.interrupted + out.not_started > 0 ? ScreenStatus::kInterrupted : ScreenStatus::kOk;
  out.by_status = std::move(by_status);
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace nadir::engine
