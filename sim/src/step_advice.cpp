// The step each integrator needs (step_advice.hpp): probes against CVODE.
#include "nadir/sim/step_advice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <span>

#include "nadir/core/error.hpp"
#include "nadir/core/format.hpp"
#include "nadir/sim/cvode.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/sim/euler.hpp"
#include "nadir/sim/exp_euler.hpp"
#include "nadir/sim/stability.hpp"

namespace nadir::sim {

namespace {

// Six significant digits, as printf's %g: the precision these messages have always had.
std::string num(double x) { return core::significant(x, 6); }

constexpr double kInf = std::numeric_limits<double>::infinity();

// The probes: scenario 0 = −1 on every channel, scenario 1 = (−1)^c; held from t = 0.
class ProbeScenarios final : public ScenarioSource {
 public:
  ProbeScenarios(int channels, long steps) : channels_(channels), steps_(steps) {}
  long count() const override { return channels_ > 1 ? 2 : 1; }
  int channels() const override { return channels_; }
  long steps() const override { return steps_; }
  void fill(long i, long k0, long len, std::span<double> out) const override {
    if (i < 0 || i >= count() || k0 < 0 || len < 0 || k0 + len > steps_ ||
        out.size() < static_cast<std::size_t>(len) * channels_)
      throw std::out_of_range("ProbeScenarios::fill: range outside the probes");
    for (long k = 0; k < len; ++k)
      for (int c = 0; c < channels_; ++c) out[k * channels_ + c] = i == 0 ? -1.0 : (c % 2 ? 1.0 : -1.0);
  }

 private:
  int channels_;
  long steps_;
};

// Keeps the frequency deviations f − f(0) (rows 0 … m−1 of the signals; x_0 = 0, so f(0) is the
// nominal frequency whatever the simulator adds to y/2π) of every job at the samples k = j·every.
class FrequencyRecorder final : public StepObserver {
 public:
  FrequencyRecorder(int m, long every, std::vector<std::vector<double>>& out)
      : m_(m), every_(every), out_(out) {}
  void begin_block(long first_job, std::span<const LaneJob> jobs) override {
    job_.clear();
    for (std::size_t l = 0; l < jobs.size(); ++l) job_.push_back(first_job + static_cast<long>(l));
  }
  void on_sample(const SampleBlock& b) override {
    if (b.k == 0) f0_.assign(b.signals, b.signals + static_cast<long>(m_) * b.stride);
    if (b.k % every_ != 0) return;
    for (int l = 0; l < b.active; ++l)
      for (int g = 0; g < m_; ++g) out_[job_[l]].push_back(b.signals[g * b.stride + l] - f0_[g * b.stride + l]);
  }
  bool lane_decided(int) const override { return false; }
  void end_lane(int, long, LaneEnd, long) override {}
  void move_lane(int src, int dst) override { job_[dst] = job_[src]; }
  void finish(int) override {}

 private:
  int m_;
  long every_;
  std::vector<std::vector<double>>& out_;
  std::vector<long> job_;
  std::vector<double> f0_;  // f at sample 0, m rows × stride
};

// f of every probe at t_j = j·dt_out, simulated with the scheme at step dt_out / sub.
std::vector<std::vector<double>> run_scheme(const LureModel& md, bool exponential, double dt_out, long sub,
                                            long n_out, const std::vector<LaneJob>& jobs, bool linear) {
  EulerOptions eo;
  eo.dt = dt_out / static_cast<double>(sub);
  eo.steps = n_out * sub;
  eo.batch_size = 8;
  eo.linear_only = linear;
  std::unique_ptr<LaneSimulator> sim;
  if (exponential) sim = std::make_unique<ExpEulerSimulator>(md, eo);
  else sim = std::make_unique<EulerSimulator>(md, eo);
  const ProbeScenarios src(md.channels(), eo.steps);
  std::vector<std::vector<double>> f(jobs.size());
  auto ws = sim->make_workspace();
  FrequencyRecorder rec(md.m, sub, f);
  sim->run_block(*ws, src, 0, jobs, rec);
  return f;
}

// f of every probe at t_j = j·dt by CVODE (tight tolerances, constant w: one segment).
std::vector<std::vector<double>> run_cvode(const LureModel& md, double dt, long n, const std::vector<LaneJob>& jobs,
                                           const std::atomic<bool>* stop) {
  CvodeOptions co;
  co.rtol = 1e-10;
  co.atol = 1e-12;
  CvodeIntegrator cv(md, co);
  const ProbeScenarios src(md.channels(), n);
  std::vector<std::vector<double>> f(jobs.size());
  std::vector<double> w(static_cast<std::size_t>(n) * md.channels());
  Eigen::VectorXd y(md.m);
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    src.fill(jobs[j].scenario, 0, n, w);
    const CvodeResult r = cv.run(dt, n, jobs[j].mu, w, n, [&](long, std::span<const double> x) {
      y.noalias() = md.C_y * Eigen::Map<const Eigen::VectorXd>(x.data(), md.nx);
      for (int g = 0; g < md.m; ++g) f[j].push_back(y[g] * (0.5 / std::numbers::pi));  // f − f_0 (Hz)
      return !(stop && stop->load(std::memory_order_relaxed));
    });
    core::throw_if_stopped(stop);
    if (r.status != CvodeStatus::kOk)
      throw InputError("step advice: the CVODE reference failed on probe " + std::to_string(j) + ": " + r.message);
  }
  return f;
}

// Worst over probes of max |Δf − Δf_ref| / max |Δf_ref| (deviations from the nominal frequency).
double relative_error(const std::vector<std::vector<double>>& f, const std::vector<std::vector<double>>& ref) {
  double worst = 0.0;
  for (std::size_t j = 0; j < f.size(); ++j) {
    double e = 0.0, dev = 0.0;
    if (f[j].size() != ref[j].size()) return kInf;  // the scheme diverged
    for (std::size_t i = 0; i < f[j].size(); ++i) {
      const double d = std::fabs(f[j][i] - ref[j][i]);
      e = std::isnan(d) ? kInf : std::max(e, d);
      dev = std::max(dev, std::fabs(ref[j][i]));
    }
    worst = std::max(worst, dev > 0.0 ? e / dev : 0.0);
  }
  return worst;
}

// Measures the scheme at dt_out (sub steps per output interval) and at half that step.
void measure(SchemeStep& s, const LureModel& md, bool exponential, double dt_out, long sub, long n_out,
             const std::vector<LaneJob>& jobs, const std::vector<std::vector<double>>& ref, double target) {
  s.measured = true;
  s.probe_dt = dt_out / static_cast<double>(sub);
  s.error = relative_error(run_scheme(md, exponential, dt_out, sub, n_out, jobs, false), ref);
  s.error_half = relative_error(run_scheme(md, exponential, dt_out, 2 * sub, n_out, jobs, false), ref);
  s.order = 1.0;
  if (s.error > 0.0 && s.error_half > 0.0 && std::isfinite(s.error) && s.error_half < s.error)
    s.order = std::clamp(std::log2(s.error / s.error_half), 0.5, 3.0);
  const double cap = 10.0 * s.probe_dt;
  if (!(s.error > 0.0)) {
    s.accurate_dt = cap;
  } else if (!std::isfinite(s.error)) {
    s.accurate_dt = 0.0;
  } else {
    s.accurate_dt = std::min(cap, s.probe_dt * std::pow(target / s.error, 1.0 / s.order));
  }
  s.accurate_capped = s.accurate_dt >= cap;
}

}  // namespace

void StepAdviceOptions::validate() const {
  auto req = [](bool ok, const char* field, double v, const char* rule) {
    require(ok, std::string("step advice option ") + field, num(v), rule);
  };
  req(dt > 0.0 && std::isfinite(dt), "dt", dt, "must be a positive step in seconds, e.g. 0.005");
  req(target > 0.0 && target <= 0.5, "target", target, "must lie in (0, 0.5], e.g. 0.01 for 1 %");
  req(horizon >= 10.0 * dt && std::isfinite(horizon), "horizon", horizon, "must be at least 10·dt seconds");
  req(probe_df > 0.0 && std::isfinite(probe_df), "probe_df", probe_df, "must be > 0 Hz, e.g. 0.5");
  req(probe_z > 0.0 && std::isfinite(probe_z), "probe_z", probe_z, "must be > 0 rad, e.g. 0.3");
  req(stiff_dt > 0.0 && std::isfinite(stiff_dt), "stiff_dt", stiff_dt, "must be > 0 s, e.g. 0.001");
}

double nice_step_below(double x) {
  if (!(x > 0.0) || !std::isfinite(x)) return x;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= x * (1.0 + 1e-12)) return m * p;
  return p;
}

StepAdvice step_advice(const LureModel& md, const StepAdviceOptions& o) {
  o.validate();
  StepAdvice a;
  a.dt = o.dt;
  a.target = o.target;
  const EulerStability st = euler_stability(md, o.dt);
  if (st.continuous_abscissa > 0.0)
    throw InputError("step advice: the linearised system of case '" + md.name + "' is unstable (eigenvalue with "
                     "real part " + num(st.continuous_abscissa) + " /s): no step gives an accurate simulation");
  const long n = std::max(10L, std::lround(o.horizon / o.dt));
  a.horizon = static_cast<double>(n) * o.dt;

  // Probe scales from the linear response at μ = 1 (exact in exp-euler at any step).
  const ProbeScenarios probes(md.channels(), n);
  std::vector<LaneJob> jobs;
  for (long i = 0; i < probes.count(); ++i) jobs.push_back({i, 1.0});
  {
    EulerOptions eo;
    eo.dt = o.dt;
    eo.steps = n;
    eo.batch_size = 8;
    eo.linear_only = true;
    const ExpEulerSimulator sim(md, eo);
    struct Peaks final : StepObserver {
      std::vector<double> df, z, f0;  // per probe: max |f − f(0)| over generators, max zmax; f(0)
      void begin_block(long, std::span<const LaneJob> j) override {
        df.assign(j.size(), 0.0);
        z.assign(j.size(), 0.0);
      }
      void on_sample(const SampleBlock& b) override {
        if (b.k == 0) f0.assign(b.signals, b.signals + static_cast<long>(b.m) * b.stride);
        for (int l = 0; l < b.active; ++l) {
          for (int g = 0; g < b.m; ++g)
            df[l] = std::max(df[l], std::fabs(b.signals[g * b.stride + l] - f0[g * b.stride + l]));
          z[l] = std::max(z[l], b.signals[2 * b.m * b.stride + l]);
        }
      }
      bool lane_decided(int) const override { return false; }
      void end_lane(int, long, LaneEnd, long) override {}
      void move_lane(int, int) override {}
      void finish(int) override {}
    } peaks;
    auto ws = sim.make_workspace();
    sim.run_block(*ws, probes, 0, jobs, peaks);
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      double mu = kInf;
      if (peaks.df[j] > 0.0) mu = std::min(mu, o.probe_df / peaks.df[j]);
      if (peaks.z[j] > 0.0) mu = std::min(mu, o.probe_z / peaks.z[j]);
      jobs[j].mu = std::isfinite(mu) ? mu : 1.0;
      a.probe_mu.push_back(jobs[j].mu);
    }
  }
  const std::vector<std::vector<double>> ref = run_cvode(md, o.dt, n, jobs, o.stop);

  a.exp_euler.scheme = "exp-euler";
  a.exp_euler.stable_dt = kInf;
  measure(a.exp_euler, md, true, o.dt, 1, n, jobs, ref, o.target);
  a.exp_euler.needed_dt = a.exp_euler.accurate_dt;

  a.euler.scheme = "euler";
  a.euler.stable_dt = st.max_stable_dt;
  a.stiff = st.max_stable_dt < o.stiff_dt;
  if (!a.stiff && st.max_stable_dt > 0.0) {
    // Probe on a step that divides Δt and is at most half the stability limit (|1 + Δtλ| well
    // inside the unit circle, so the error measured is accuracy, not the edge of stability).
    const long sub = std::max(1L, static_cast<long>(std::ceil(o.dt / (0.5 * st.max_stable_dt) - 1e-9)));
    measure(a.euler, md, false, o.dt, sub, n, jobs, ref, o.target);
    a.euler.needed_dt = std::min(a.euler.accurate_dt, 0.9 * st.max_stable_dt);
  } else {
    a.euler.needed_dt = 0.9 * st.max_stable_dt;
  }

  return a;
}

}  // namespace nadir::sim
