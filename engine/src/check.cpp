#include "nadir/engine/check.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "nadir/engine/error.hpp"
#include "nadir/engine/metrics.hpp"

namespace nadir::engine {

const char* to_string(Integrator integrator) {
  switch (integrator) {
    case Integrator::kEuler: return "euler";
    case Integrator::kCvode: return "cvode";
    case Integrator::kExpEuler: return "exp-euler";
    case Integrator::kAuto: return "auto";
  }
  return "?";
}

const char* to_string(CheckStatus status) {
  switch (status) {
    case CheckStatus::kOk: return "ok";
    case CheckStatus::kDiverged: return "diverged";
    case CheckStatus::kSolverFailed: return "cvode_failed";
    case CheckStatus::kInterrupted: return "interrupted";
  }
  return "?";
}

std::string CheckResult::status_text() const {
  return status == CheckStatus::kSolverFailed ? std::string(to_string(status)) + ": " + message
                                              : std::string(to_string(status));
}

std::vector<std::string> integrator_names() { return {"euler", "cvode", "exp-euler", "auto"}; }

Integrator integrator_from_string(std::string_view text) {
  if (text == "euler") return Integrator::kEuler;
  if (text == "cvode") return Integrator::kCvode;
  if (text == "exp-euler") return Integrator::kExpEuler;
  if (text == "auto") return Integrator::kAuto;
  throw InputError("unknown integrator '" + std::string(text) + "': expected euler, cvode, exp-euler or auto");
}

std::unique_ptr<sim::LaneSimulator> make_lane_simulator(const sim::LureModel& model, Integrator integrator,
                                                        const sim::EulerOptions& options) {
  switch (integrator) {
    case Integrator::kEuler: return std::make_unique<sim::EulerSimulator>(model, options);
    case Integrator::kExpEuler: return std::make_unique<sim::ExpEulerSimulator>(model, options);
    case Integrator::kCvode:
    case Integrator::kAuto: break;
  }
  throw std::logic_error(std::string("make_lane_simulator: ") + to_string(integrator) +
                         " is not a fixed-step lane simulator");
}

void CheckOptions::validate() const {
  require(std::isfinite(eps), "check option eps", std::to_string(eps), "the robustness margin must be finite",
          "e.g. --eps 0");
  require(hold_steps >= 1, "check option hold_steps", std::to_string(hold_steps), "must be ≥ 1");
  require(integrator != Integrator::kAuto, "check option integrator", "auto",
          "resolve it per case first (make_problem does)");
  euler.validate();
  cvode.validate();
}

namespace {

constexpr double kInvTwoPi = 0.5 / std::numbers::pi;

CheckResult verdict_of(const stl::BatchMonitor& mon, int lane, double eps, sim::LaneEnd how,
                       long samples) {
  CheckResult r;
  r.samples = samples;
  if (how == sim::LaneEnd::kDiverged) {
    // A state that overflowed has no finite frequency: the grid code cannot hold.
    r.feasible = false;
    r.rho_lower = -INFINITY;
    r.rho_upper = -INFINITY;
    r.status = CheckStatus::kDiverged;
    return r;
  }
  r.rho_lower = mon.lower(lane);
  r.rho_upper = mon.upper(lane);
  r.feasible = r.rho_lower >= eps;
  r.decision = mon.decision(lane);
  return r;
}

}  // namespace

// The monitors of a Checker's Euler workers, kept between checks: building one per worker and
// check would redo the growth of its window buffers (and their page faults) on every one of a
// bisection's hundreds of small checks. All monitors of a pool have the same shape.
class MonitorPool {
 public:
  MonitorPool(const stl::Program& program, int m, int lanes) : program_(program), m_(m), lanes_(lanes) {}
  std::unique_ptr<stl::BatchMonitor> take() {
    {
      const std::lock_guard<std::mutex> lock(mu_);
      if (!free_.empty()) {
        auto mon = std::move(free_.back());
        free_.pop_back();
        return mon;
      }
    }
    return std::make_unique<stl::BatchMonitor>(program_, m_, lanes_);
  }
  void give(std::unique_ptr<stl::BatchMonitor> mon) {
    const std::lock_guard<std::mutex> lock(mu_);
    free_.push_back(std::move(mon));
  }

 private:
  const stl::Program& program_;
  int m_, lanes_;
  std::mutex mu_;
  std::vector<std::unique_ptr<stl::BatchMonitor>> free_;
};

namespace {

// Feeds the Euler simulator's samples into one vectorised monitor (taken from the Checker's pool
// and given back when the check ends); writes verdicts by job index.
class MonitorObserver final : public sim::StepObserver {
 public:
  MonitorObserver(MonitorPool& pool, double eps, bool early_stop, const std::atomic<bool>* stop,
                  std::span<CheckResult> results, const MetricsTap& tap, int m)
      : pool_(pool), held_(pool.take()), mon_(*held_), eps_(eps), early_stop_(early_stop), stop_(stop),
        results_(results), tap_(tap), m_(m) {}
  ~MonitorObserver() override { pool_.give(std::move(held_)); }
  MonitorObserver(const MonitorObserver&) = delete;
  MonitorObserver& operator=(const MonitorObserver&) = delete;
  // The monitor runs on the simulator's padded lanes (SampleBlock::lanes), so its loops stay
  // whole vectors too; only lanes below `active` are ever asked for a verdict.
  void begin_block(long first_job, std::span<const sim::LaneJob> jobs) override {
    mon_.reset(sim::padded_lanes(static_cast<int>(jobs.size())));
    const long t = static_cast<long>(tap_.job) - first_job;
    tap_lane_ = tap_.acc && t >= 0 && t < static_cast<long>(jobs.size()) ? static_cast<int>(t) : -1;
  }
  void on_sample(const sim::SampleBlock& b) override {
    mon_.push(b.signals, b.stride, b.lanes);
    if (tap_lane_ >= 0)
      tap_.acc->push(b.k, b.signals + tap_lane_, b.signals + m_ * b.stride + tap_lane_, b.stride);
  }
  bool lane_decided(int lane) const override {
    return (early_stop_ && mon_.decided(lane, eps_)) || stopped();
  }
  void end_lane(int lane, long job, sim::LaneEnd how, long samples) override {
    if (lane == tap_lane_) tap_lane_ = -1;
    results_[job] = verdict_of(mon_, lane, eps_, how, samples);
    if (how == sim::LaneEnd::kCompleted && results_[job].feasible)
      results_[job].subformula_rho = mon_.subformula_values(lane);
    if (how == sim::LaneEnd::kDecided && !(early_stop_ && mon_.decided(lane, eps_)))
      results_[job].status = CheckStatus::kInterrupted;  // ended by the stop flag, not by its verdict
  }
  // The block moves its last lane into the slot of one that ended (run_block's remove_lane).
  void move_lane(int src, int dst) override {
    mon_.move_lane(src, dst);
    if (src == tap_lane_) tap_lane_ = dst;
  }
  void finish(int active) override { mon_.finish(sim::padded_lanes(active)); }

 private:
  bool stopped() const { return stop_ && stop_->load(std::memory_order_relaxed); }
  MonitorPool& pool_;
  std::unique_ptr<stl::BatchMonitor> held_;
  stl::BatchMonitor& mon_;
  double eps_;
  bool early_stop_;
  const std::atomic<bool>* stop_;
  std::span<CheckResult> results_;
  MetricsTap tap_;
  int m_;
  int tap_lane_ = -1;  // the lane of the current block holding jobs[tap_.job], if any
};

// Turns CVODE's samples x_k into the monitor's signals. rocof_k needs f_{k+1}, so sample k is
// pushed when x_{k+1} arrives; the last sample N repeats the backward difference (as Euler does).
class CvodeLane {
 public:
  CvodeLane(const sim::LureModel& model, const stl::Program& program)
      : model_(model), mon_(program, model.m, 1), f_prev_(model.m), f_cur_(model.m),
        sig_(sim::kNumSignals * model.m), z_(model.lines), y_(model.m) {}

  stl::BatchMonitor& monitor() { return mon_; }

  void reset() {
    mon_.reset(1);
    have_prev_ = false;
    pushed_ = 0;
  }
  /// Also stream every pushed sample into `acc` (null: none).
  void set_metrics(MetricsAccumulator* acc) { metrics_ = acc; }

  // Called with x_k; returns the signals of sample k−1 pushed (or nothing at k = 0).
  void on_state(long k, std::span<const double> x, double dt, bool last,
                Trajectory* traj) {
    Eigen::Map<const Eigen::VectorXd> xv(x.data(), static_cast<Eigen::Index>(x.size()));
    y_.noalias() = model_.C_y * xv;
    z_.noalias() = model_.C_z * xv;
    double zmax = 0.0;
    for (int l = 0; l < model_.lines; ++l) zmax = std::max(zmax, std::fabs(z_[l]));
    const int m = model_.m;
    for (int g = 0; g < m; ++g) f_cur_[g] = model_.f_nominal + y_[g] * kInvTwoPi;
    if (have_prev_) {
      for (int g = 0; g < m; ++g) {
        last_rocof_[g] = (f_cur_[g] - f_prev_[g]) / dt;
        sig_[g] = f_prev_[g];
        sig_[m + g] = last_rocof_[g];
        sig_[2 * m + g] = zmax_prev_;
      }
      push(traj);
    }
    if (last) {
      if (!have_prev_) last_rocof_.assign(m, 0.0);
      for (int g = 0; g < m; ++g) {
        sig_[g] = f_cur_[g];
        sig_[m + g] = last_rocof_[g];
        sig_[2 * m + g] = zmax;
      }
      push(traj);
    }
    f_prev_ = f_cur_;
    zmax_prev_ = zmax;
    have_prev_ = true;
    (void)k;
  }

 private:
  void push(Trajectory* traj) {
    mon_.push(sig_.data(), 1, 1);
    if (metrics_) metrics_->push(pushed_, sig_.data(), sig_.data() + model_.m);
    ++pushed_;
    if (traj) {
      const int m = model_.m;
      traj->f.insert(traj->f.end(), sig_.begin(), sig_.begin() + m);
      traj->rocof.insert(traj->rocof.end(), sig_.begin() + m, sig_.begin() + 2 * m);
      traj->zmax.push_back(sig_[2 * m]);
    }
  }

  const sim::LureModel& model_;
  stl::BatchMonitor mon_;
  std::vector<double> f_prev_, f_cur_, sig_;
  std::vector<double> last_rocof_ = std::vector<double>(model_.m, 0.0);
  Eigen::VectorXd z_, y_;
  double zmax_prev_ = 0.0;
  bool have_prev_ = false;
  MetricsAccumulator* metrics_ = nullptr;
  long pushed_ = 0;
};

struct CvodeWorker {
  std::unique_ptr<sim::CvodeIntegrator> integrator;
  std::unique_ptr<CvodeLane> lane;
  std::vector<double> w;
};

CheckResult run_cvode(CvodeWorker& wk, const Checker& ch, const sim::LaneJob& job, bool early_stop,
                      Trajectory* traj) {
  const auto& opt = ch.options();
  const auto& md = ch.model();
  const long N = opt.euler.steps;
  const int nc = md.channels();
  wk.w.resize(static_cast<std::size_t>(N) * nc);
  ch.source().fill(job.scenario, 0, N, wk.w);
  if (traj) traj->w = wk.w;
  CvodeLane& lane = *wk.lane;
  lane.reset();
  long samples = 0;
  bool decided = false, stopped = false;
  const double dt = opt.euler.dt;
  auto sink = [&](long k, std::span<const double> x) {
    lane.on_state(k, x, dt, k == N, traj);
    samples = k + 1;
    if (early_stop && k < N && lane.monitor().decided(0, opt.eps)) {
      decided = true;
      return false;
    }
    if (opt.stop && opt.stop->load(std::memory_order_relaxed) && k < N) {
      stopped = true;
      return false;
    }
    return true;
  };
  const sim::CvodeResult res = wk.integrator->run(dt, N, job.mu, wk.w, opt.hold_steps, sink);
  CheckResult r;
  if (stopped) {
    r.samples = samples;
    r.status = CheckStatus::kInterrupted;
    return r;
  }
  if (res.status == sim::CvodeStatus::kFailed) {
    r.feasible = false;
    r.rho_lower = -INFINITY;
    r.rho_upper = INFINITY;
    r.samples = samples;
    r.status = CheckStatus::kSolverFailed;
    r.message = res.message;
    return r;
  }
  if (!decided) lane.monitor().finish(1);
  return verdict_of(lane.monitor(), 0, opt.eps,
                    decided ? sim::LaneEnd::kDecided : sim::LaneEnd::kCompleted, samples);
}

// Lane 0 of a one-lane block run to the end: its verdict, its sub-formula values and (when
// `traj` is set) its samples.
class RecordingObserver final : public sim::StepObserver {
 public:
  RecordingObserver(const stl::Program& program, int m, int channels, double eps, Trajectory* t,
                    CheckResult& result, const std::atomic<bool>* stop)
      : mon_(program, m, 1), m_(m), channels_(channels), eps_(eps), traj_(t), result_(result), stop_(stop) {}
  void begin_block(long, std::span<const sim::LaneJob>) override { mon_.reset(1); }
  void on_sample(const sim::SampleBlock& b) override {
    mon_.push(b.signals, b.stride, b.active);
    if (!traj_) return;
    Trajectory& t = *traj_;
    for (int g = 0; g < m_; ++g) {
      t.f.push_back(b.signals[g * b.stride]);
      t.rocof.push_back(b.signals[(m_ + g) * b.stride]);
    }
    t.zmax.push_back(b.signals[2 * m_ * b.stride]);
    if (b.w)
      for (int c = 0; c < channels_; ++c) t.w.push_back(b.w[c * b.stride]);
  }
  // Only the stop flag ends a recorded run early (checked every few samples by the lanes).
  bool lane_decided(int) const override { return stop_ && stop_->load(std::memory_order_relaxed); }
  void end_lane(int lane, long, sim::LaneEnd how, long samples) override {
    result_ = verdict_of(mon_, lane, eps_, how, samples);
    if (how == sim::LaneEnd::kDecided) result_.status = CheckStatus::kInterrupted;
    if (how != sim::LaneEnd::kDiverged) subformulas = mon_.subformula_values(lane);
  }
  void move_lane(int src, int dst) override { mon_.move_lane(src, dst); }
  void finish(int active) override { mon_.finish(active); }
  std::vector<double> subformulas;

 private:
  stl::BatchMonitor mon_;
  int m_, channels_;
  double eps_;
  Trajectory* traj_;
  CheckResult& result_;
  const std::atomic<bool>* stop_;
};

// Streams lane 0's samples of a one-lane block into a metrics accumulator (no monitor). Only
// the stop flag ends the run early; stopped() then says the metrics are of a cut run.
class MetricsObserver final : public sim::StepObserver {
 public:
  MetricsObserver(MetricsAccumulator& acc, int m, const std::atomic<bool>* stop)
      : acc_(acc), m_(m), stop_(stop) {}
  void begin_block(long, std::span<const sim::LaneJob>) override {}
  void on_sample(const sim::SampleBlock& b) override {
    acc_.push(b.k, b.signals, b.signals + m_ * b.stride, b.stride);
  }
  bool lane_decided(int) const override { return stop_ && stop_->load(std::memory_order_relaxed); }
  void end_lane(int, long, sim::LaneEnd how, long) override { stopped_ = how == sim::LaneEnd::kDecided; }
  void move_lane(int, int) override {}
  void finish(int) override {}
  bool stopped() const { return stopped_; }

 private:
  MetricsAccumulator& acc_;
  int m_;
  const std::atomic<bool>* stop_;
  bool stopped_ = false;
};

}  // namespace

Checker::Checker(const sim::LureModel& model, const stl::Program& program,
                 const sim::ScenarioSource& source, const CheckOptions& options)
    : model_(model), program_(program), source_(source), options_(options) {
  options_.validate();
  if (source.channels() != model.channels())
    throw InputError("scenarios have " + std::to_string(source.channels()) +
                     " channels but the case has m + n = " + std::to_string(model.channels()));
  if (source.steps() < options_.euler.steps)
    throw InputError("scenarios have " + std::to_string(source.steps()) +
                     " steps but the horizon needs " + std::to_string(options_.euler.steps));
  // The Euler simulator refuses an unstable Δt unless allowed; exp-euler computes Φ and Γ here,
  // once for every check. CVODE runs never build one: the continuous-time reference has no
  // step-size stability limit (that is what it is for).
  if (is_fixed_step(options_.integrator)) {
    lanes_ = make_lane_simulator(model, options_.integrator, options_.euler);
    monitors_ = std::make_unique<MonitorPool>(program, model.m,
                                              sim::padded_lanes(options_.euler.batch_size));
  }
}

Checker::~Checker() = default;

CheckCounters Checker::check(std::span<const sim::LaneJob> jobs,
                             std::span<CheckResult> results) const {
  return check(jobs, results, MetricsTap{});
}

CheckCounters Checker::check(std::span<const sim::LaneJob> jobs, std::span<CheckResult> results,
                             const MetricsTap& tap) const {
  CheckCounters counters;
  if (jobs.empty()) return counters;
  if (results.size() < jobs.size())
    throw std::invalid_argument("Checker::check: results shorter than jobs");
  if (lanes_) {
    const sim::EulerCounters c = lanes_->run(source_, jobs, [&] {
      return std::make_unique<MonitorObserver>(*monitors_, options_.eps, options_.early_stop, options_.stop,
                                               results, tap, model_.m);
    });
    counters.simulations = c.lanes;
    counters.scenario_steps = c.lane_steps;
    counters.busy_seconds = c.busy_seconds;
    for (std::size_t j = 0; j < jobs.size(); ++j) counters.diverged += results[j].status == CheckStatus::kDiverged;
    return counters;
  }
  tbb::enumerable_thread_specific<CvodeWorker> workers;
  tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t j) {
    CvodeWorker& wk = workers.local();
    if (!wk.integrator) {
      wk.integrator = std::make_unique<sim::CvodeIntegrator>(model_, options_.cvode);
      wk.lane = std::make_unique<CvodeLane>(model_, program_);
    }
    wk.lane->set_metrics(tap.acc && j == tap.job ? tap.acc : nullptr);
    results[j] = run_cvode(wk, *this, jobs[j], options_.early_stop, nullptr);
  });
  counters.simulations = static_cast<long long>(jobs.size());
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    counters.scenario_steps += std::max(0L, results[j].samples - 1);
    counters.diverged += results[j].status == CheckStatus::kDiverged;
    counters.solver_failures += results[j].solver_failed();
  }
  return counters;
}

namespace {

TrajectoryResult run_to_end(const Checker& checker, const sim::LaneJob& job, bool keep) {
  TrajectoryResult out;
  out.trajectory.dt = checker.options().euler.dt;
  const auto& md = checker.model();
  Trajectory* traj = keep ? &out.trajectory : nullptr;
  if (checker.options().integrator == Integrator::kCvode) {
    CvodeWorker wk;
    wk.integrator = std::make_unique<sim::CvodeIntegrator>(md, checker.options().cvode);
    wk.lane = std::make_unique<CvodeLane>(md, checker.program());
    out.verdict = run_cvode(wk, checker, job, false, traj);
    if (out.verdict.ok()) out.subformula_rho = wk.lane->monitor().subformula_values(0);
    return out;
  }
  // The checker's own simulator, one lane in a block: lanes are bit-identical whatever the block
  // (lanes.hpp), and exp-euler's Φ and Γ are not computed again.
  const sim::LaneSimulator* sim1 = checker.lane_simulator();
  auto ws = sim1->make_workspace();
  RecordingObserver obs(checker.program(), md.m, md.channels(), checker.options().eps, traj,
                        out.verdict, checker.options().stop);
  sim1->run_block(*ws, checker.source(), 0, std::span<const sim::LaneJob>(&job, 1), obs);
  out.subformula_rho = obs.subformulas;
  return out;
}

}  // namespace

TrajectoryResult simulate_trajectory(const Checker& checker, const sim::LaneJob& job) {
  return run_to_end(checker, job, true);
}

TrajectoryResult simulate_to_end(const Checker& checker, const sim::LaneJob& job) {
  return run_to_end(checker, job, false);
}

Metrics simulate_metrics(const Checker& checker, const sim::LaneJob& job) {
  const auto& md = checker.model();
  MetricsAccumulator acc(md, checker.options().euler.dt);
  acc.set_rocof_window(kRocofWindowSeconds);
  if (checker.options().integrator == Integrator::kCvode) {
    CvodeWorker wk;
    wk.integrator = std::make_unique<sim::CvodeIntegrator>(md, checker.options().cvode);
    wk.lane = std::make_unique<CvodeLane>(md, checker.program());
    wk.lane->set_metrics(&acc);
    if (run_cvode(wk, checker, job, false, nullptr).interrupted()) throw core::Interrupted();
    return acc.metrics();
  }
  const sim::LaneSimulator* sim1 = checker.lane_simulator();  // as run_to_end
  auto ws = sim1->make_workspace();
  MetricsObserver obs(acc, md.m, checker.options().stop);
  sim1->run_block(*ws, checker.source(), 0, std::span<const sim::LaneJob>(&job, 1), obs);
  if (obs.stopped()) throw core::Interrupted();  // metrics of part of the run are no metrics
  return acc.metrics();
}

}  // namespace nadir::engine
