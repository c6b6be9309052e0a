// Per-generator engineering metrics of a response (metrics.hpp).
#include "nadir/engine/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nadir/engine/error.hpp"

namespace nadir::engine {

MetricsAccumulator::MetricsAccumulator(const sim::LureModel& model, double dt) {
  metrics_.dt = dt;
  metrics_.per_generator.resize(static_cast<std::size_t>(model.m));
  for (int g = 0; g < model.m; ++g) {
    auto& gm = metrics_.per_generator[static_cast<std::size_t>(g)];
    gm.bus = g < static_cast<int>(model.gen_buses.size()) ? model.gen_buses[g] : g + 1;
    gm.nadir_hz = std::numeric_limits<double>::infinity();
    gm.zenith_hz = -std::numeric_limits<double>::infinity();
  }
}

void MetricsAccumulator::set_rocof_window(double window_s) {
  if (!(window_s > 0.0) || !std::isfinite(window_s))
    throw InputError("RoCoF window " + std::to_string(window_s) + " s: must be a positive time");
  // A whole number of steps, at least one (the STL's windows round the same way).
  const long steps = std::max(1L, std::lround(window_s / metrics_.dt));
  window_steps_ = steps;
  metrics_.rocof_window_s = static_cast<double>(steps) * metrics_.dt;
  ring_.assign(static_cast<std::size_t>((steps + 1) * static_cast<long>(metrics_.per_generator.size())), 0.0);
  for (auto& gm : metrics_.per_generator) gm.max_abs_rocof_window = 0.0;
}

void MetricsAccumulator::push(long k, const double* f, const double* rocof, long stride) {
  const double t = static_cast<double>(k) * metrics_.dt;
  const long m = static_cast<long>(metrics_.per_generator.size());
  for (long g = 0; g < m; ++g) {
    auto& gm = metrics_.per_generator[static_cast<std::size_t>(g)];
    const double fg = f[g * stride], rg = std::fabs(rocof[g * stride]);
    // Strict comparisons keep the first time an extreme is reached; NaN never replaces a value.
    if (fg < gm.nadir_hz) gm.nadir_hz = fg, gm.t_nadir = t;
    if (fg > gm.zenith_hz) gm.zenith_hz = fg, gm.t_zenith = t;
    if (rg > gm.max_abs_rocof) gm.max_abs_rocof = rg, gm.t_max_abs_rocof = t;
    gm.f_end_hz = fg;
    if (window_steps_ > 0) {
      // rocof_window(f, W)(k) = (f(k) − f(max(k − W/Δt, 0)))/W: before sample 0 the system sat
      // at its pre-event equilibrium f(0) (the definition of the STL language, docs/stl.md).
      const long W = window_steps_;
      const std::size_t slot = static_cast<std::size_t>((k % (W + 1)) * m + g);
      const long back = std::max(k - W, 0L);
      const double f_back = k == 0 ? fg : ring_[static_cast<std::size_t>((back % (W + 1)) * m + g)];
      const double r = std::fabs(fg - f_back) / (static_cast<double>(W) * metrics_.dt);
      if (r > *gm.max_abs_rocof_window) gm.max_abs_rocof_window = r, gm.t_max_abs_rocof_window = t;
      ring_[slot] = fg;
    }
  }
  metrics_.samples = k + 1;
}

Metrics metrics_of(const sim::LureModel& model, const Trajectory& t) {
  MetricsAccumulator acc(model, t.dt);
  acc.set_rocof_window(kRocofWindowSeconds);
  const long n = t.samples();
  for (long k = 0; k < n; ++k)
    acc.push(k, t.f.data() + k * model.m, t.rocof.data() + k * model.m);
  return acc.metrics();
}

}  // namespace nadir::engine
