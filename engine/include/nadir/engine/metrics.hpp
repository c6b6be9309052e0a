#pragma once
// Engineering metrics of one simulated response, per generator:
// the frequency nadir and its time, the zenith, the largest |RoCoF| and the frequency at the end
// of the horizon, in Hz, s and Hz/s. Streamed sample by sample (memory independent of the
// horizon), from the same signals the STL monitor sees: f = f_nominal + y/2π and the forward
// difference rocof(j) = (f(j+1) − f(j))/Δt.
//
// Largest |RoCoF| by both definitions: the forward difference over Δt that the paper's presets
// use, and the rolling-window RoCoF of the grid codes (GB, ENTSO-E: 500 ms), computed exactly as
// the STL language's rocof_window(f, W) = (f(k) − f(k − W/Δt))/W, with the pre-event value f(0)
// before sample 0 (docs/stl.md, "Windowed quantities").
#include <optional>
#include <span>
#include <vector>

#include "nadir/engine/check.hpp"
#include "nadir/sim/lure.hpp"

namespace nadir::engine {

struct GeneratorMetrics {
  int bus = 0;                   ///< external bus id
  double nadir_hz = 0.0;         ///< min_k f(k), Hz
  double t_nadir = 0.0;          ///< first time attaining it, s
  double zenith_hz = 0.0;        ///< max_k f(k), Hz
  double t_zenith = 0.0;         ///< s
  double max_abs_rocof = 0.0;    ///< max_k |rocof(k)| (forward difference over Δt), Hz/s
  double t_max_abs_rocof = 0.0;  ///< s
  double f_end_hz = 0.0;         ///< f at the last sample N, Hz
  /// max_k |rocof_window(f, W)(k)| with W = Metrics::rocof_window_s, Hz/s; empty unless
  /// MetricsAccumulator::set_rocof_window was called
  std::optional<double> max_abs_rocof_window;
  double t_max_abs_rocof_window = 0.0;  ///< s (the end of the window)
};

struct Metrics {
  std::vector<GeneratorMetrics> per_generator;  ///< model order (LureModel::gen_buses)
  double dt = 0.0;                              ///< sample step, s
  long samples = 0;                             ///< samples seen (N + 1 for a whole run)
  std::optional<double> rocof_window_s;         ///< W of max_abs_rocof_window, when computed
};

/// Streams samples into Metrics. push() takes one sample's per-generator f and rocof.
class MetricsAccumulator {
 public:
  MetricsAccumulator(const sim::LureModel& model, double dt);
  /// Also the rolling-window RoCoF over W seconds (rounded to a whole number of steps ≥ 1), from
  /// a ring of the last W/Δt + 1 frequency samples per generator (sized here, not in push).
  void set_rocof_window(double window_s);
  /// Sample k's values: f[g] and rocof[g] at f[g·stride], rocof[g·stride], g < m.
  void push(long k, const double* f, const double* rocof, long stride = 1);
  const Metrics& metrics() const { return metrics_; }

 private:
  Metrics metrics_;
  long window_steps_ = 0;
  std::vector<double> ring_;  // window_steps_ + 1 samples × m
};

/// The rolling window of the grid codes that define RoCoF over a window (GB, ENTSO-E), s.
inline constexpr double kRocofWindowSeconds = 0.5;

/// Simulates one job to the end (Euler or CVODE, as the checker) and returns its metrics, the
/// windowed RoCoF over kRocofWindowSeconds included. Polls the checker's stop flag
/// (CheckOptions::stop) and throws core::Interrupted when it cut the run short.
Metrics simulate_metrics(const Checker& checker, const sim::LaneJob& job);

/// Metrics of a recorded trajectory (the same numbers as streaming it, windowed RoCoF included).
Metrics metrics_of(const sim::LureModel& model, const Trajectory& trajectory);

}  // namespace nadir::engine
