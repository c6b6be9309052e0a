#include "nadir/engine/compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <set>
#include <sstream>

#include <tbb/parallel_invoke.h>

#include "compare_runs.hpp"
#include "nadir/core/fit.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/sim/error.hpp"
#include "grid.hpp"

namespace nadir::engine {

using namespace detail;  // the runs of the study (compare_runs.hpp)

const char* to_string(HoldMode mode) { return mode == HoldMode::kFixed ? "fixed" : "follows_dt"; }

HoldMode hold_mode_from_string(std::string_view text) {
  if (text == "fixed") return HoldMode::kFixed;
  if (text == "follows_dt" || text == "follows-dt") return HoldMode::kFollowsDt;
  throw InputError("unknown hold mode '" + std::string(text) + "': expected fixed or follows_dt");
}

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::kOk: return "ok";
    case RunStatus::kNotBinding: return "not_binding";
    case RunStatus::kInfeasibleAtZero: return "infeasible_at_zero";
    case RunStatus::kUnstable: return "unstable";
    case RunStatus::kInterrupted: return "interrupted";
    case RunStatus::kSkipped: return "skipped";
  }
  return "?";
}

const char* to_string(CompareStatus status) {
  switch (status) {
    case CompareStatus::kOk: return "ok";
    case CompareStatus::kInfeasibleAtZero: return "infeasible_at_zero";
    case CompareStatus::kInterrupted: return "interrupted";
  }
  return "?";
}

void CompareOptions::validate() const {
  auto req = [](bool ok, const char* field, const std::string& value, const std::string& rule) {
    require(ok, std::string("compare option ") + field, value, rule);
  };
  for (double dt : dt_list)
    req(dt > 0.0 && std::isfinite(dt), "dt_list", num(dt), "every Δt must be a positive number of seconds");
  {
    std::vector<double> s = dt_list;
    std::sort(s.begin(), s.end());
    for (std::size_t i = 1; i < s.size(); ++i)
      req(!(std::fabs(s[i] - s[i - 1]) <= 1e-12 * s[i]), "dt_list", num(s[i]), "appears twice; list each Δt once");
  }
  req(hold >= 0.0 && std::isfinite(hold), "hold", num(hold), "must be > 0 seconds (0 = the largest Δt)");
  req(!rtol_list.empty(), "rtol_list", "(empty)", "give at least one CVODE tolerance, e.g. 1e-6,1e-8,1e-10");
  for (double r : rtol_list)
    req(r >= 1e-14 && r <= 1e-2, "rtol_list", num(r), "every rtol must lie in 1e-14 … 1e-2 (CVODE's range)");
  req(atol_at_tightest > 0.0 && std::isfinite(atol_at_tightest), "atol", num(atol_at_tightest),
      "must be > 0 (the state starts at 0), default 1e-12");
  req(mu >= 0.0 && std::isfinite(mu), "mu", num(mu), "must be ≥ 0 p.u. (0 = the CVODE μ*_Q)");
  req(within > 0.0 && within < 1.0, "within", num(within), "must lie in (0, 1), e.g. 0.01 for 1 %");
  detail::validate_grid("CompareOptions", mu_max, tol);
  req(!integrators.empty(), "integrators", "(empty)", "study at least one of euler, exp-euler");
  for (std::size_t i = 0; i < integrators.size(); ++i) {
    req(is_fixed_step(integrators[i]), "integrators", to_string(integrators[i]),
        "CVODE is always the reference; list euler and/or exp-euler");
    for (std::size_t j = 0; j < i; ++j)
      req(integrators[j] != integrators[i], "integrators", to_string(integrators[i]), "appears twice");
  }
}

std::optional<double> fit_order(std::span<const double> dts, std::span<const double> errs) {
  const auto fit = core::fit_power_law(dts, errs);
  return fit ? std::optional<double>(fit->order) : std::nullopt;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

namespace {

// w_k = base w_{⌊k/ratio⌋}: each hold value is fetched once from the base and copied to the other
// steps of its interval (fill() stays allocation-free and thread-safe: out is the caller's).
class HeldScenarios final : public sim::ScenarioSource {
 public:
  HeldScenarios(std::shared_ptr<const sim::ScenarioSource> base, long ratio, long steps)
      : base_(std::move(base)), ratio_(ratio), steps_(steps) {}
  long count() const override { return base_->count(); }
  int channels() const override { return base_->channels(); }
  long steps() const override { return steps_; }
  void fill(long i, long k0, long len, std::span<double> out) const override {
    const std::size_t c = static_cast<std::size_t>(channels());
    if (k0 < 0 || len < 0 || k0 + len > steps_ || out.size() < static_cast<std::size_t>(len) * c)
      throw std::out_of_range("HeldScenarios::fill: range outside the scenario");
    for (long k = k0; k < k0 + len; ++k) {
      const std::span<double> row = out.subspan(static_cast<std::size_t>(k - k0) * c, c);
      if (k == k0 || k % ratio_ == 0) {
        base_->fill(i, k / ratio_, 1, row);
      } else {
        const std::span<const double> previous = out.subspan(static_cast<std::size_t>(k - k0 - 1) * c, c);
        std::copy(previous.begin(), previous.end(), row.begin());
      }
    }
  }

 private:
  std::shared_ptr<const sim::ScenarioSource> base_;
  long ratio_, steps_;
};

}  // namespace

std::unique_ptr<sim::ScenarioSource> expand_hold(std::shared_ptr<const sim::ScenarioSource> base,
                                                 long ratio, long steps) {
  if (!base) throw InputError("expand_hold: no base scenario source");
  if (ratio < 1) throw InputError("expand_hold: ratio = " + std::to_string(ratio) + " must be ≥ 1");
  if (steps < 1 || steps > ratio * base->steps())
    throw InputError("expand_hold: steps = " + std::to_string(steps) + " must lie in 1 … ratio · base steps = " +
                     std::to_string(ratio * base->steps()));
  return std::make_unique<HeldScenarios>(std::move(base), ratio, steps);
}

Problem compare_probe(const ProblemOptions& base, const CompareOptions& options) {
  ProblemOptions po = base;
  po.scenario_kind = ScenarioKind::kRandom;
  po.scenarios = 1;
  po.dt = options.dt_list.empty() ? 0.0 : *std::max_element(options.dt_list.begin(), options.dt_list.end());
  return make_problem(po);
}

namespace {

// What every phase of a study shares: the template problem (its horizon fixed in seconds), the
// steps and tolerances, kFixed's one scenario set, the stop flag and the progress callback.
struct Study {
  const CompareOptions& opt;
  ProblemOptions base;
  std::vector<double> dts;    ///< largest first
  std::vector<double> rtols;  ///< loosest first: warm starts tighten
  double rtol_ref = 0.0;      ///< the tightest rtol: the reference
  bool fixed = true;          ///< HoldMode::kFixed
  std::shared_ptr<const sim::ScenarioSource> held;  ///< kFixed: one value per hold interval
  const std::atomic<bool>* stop = nullptr;
  const CompareProgress& progress;
  bool study_euler = true;  ///< Integrator::kEuler is among opt.integrators
  bool study_exp = true;    ///< Integrator::kExpEuler is among opt.integrators

  bool stopped() const { return stop && stop->load(); }
  void say(const std::string& s) const {
    if (progress) progress(s);
  }
  double atol_for(double rtol) const { return opt.atol_at_tightest * rtol / rtol_ref; }
};

// The steps of the study, largest first: the list given, or the case's recommended step and 1/2,
// 1/5, 1/10 of it (all divide it).
std::vector<double> study_steps(const ProblemOptions& base, const CompareOptions& opt) {
  std::vector<double> dts = opt.dt_list;
  if (dts.empty()) {
    ProblemOptions o = base;
    o.dt = 0.0;
    o.hold = 0.0;
    o.scenario_kind = ScenarioKind::kRandom;
    o.scenarios = 1;
    const double dt0 = make_problem(o).dt;
    dts = {dt0, dt0 / 2.0, dt0 / 5.0, dt0 / 10.0};
  }
  std::sort(dts.begin(), dts.end(), std::greater<>());
  return dts;
}

// kFixed: the study's one scenario set, one value per hold interval h, viewed on every grid; every
// Δt must divide h.
std::shared_ptr<const sim::ScenarioSource> held_scenarios(const Study& st, CompareSummary& out) {
  const double dt_max = st.dts.front();
  const double h = st.opt.hold > 0.0 ? st.opt.hold : dt_max;
  out.hold = h;
  for (double dt : st.dts) {
    try {
      (void)sim::hold_steps_from_seconds(h, dt);
    } catch (const sim::InputError&) {
      throw InputError("compare: the hold h = " + num(h) + " s" +
                       (st.opt.hold > 0.0 ? std::string(" (--hold)") : std::string(" (the largest Δt of --dt-list)")) +
                       " is not a whole multiple of Δt = " + num(dt) +
                       " s; the disturbance is held fixed across the study, so every Δt must divide h: "
                       "choose steps such as h, h/2, h/5, h/10, … or set --hold to a common multiple");
    }
  }
  const long n_hold = static_cast<long>(std::ceil(out.horizon / h - 1e-9));
  ProblemOptions o = st.base;
  o.dt = dt_max;
  o.scenario_kind = ScenarioKind::kRandom;
  o.scenarios = 1;
  const Problem probe = make_problem(o);
  const int channels = probe.build.model.channels();
  if (st.base.scenario_kind == ScenarioKind::kFile)
    return sim::read_scenarios_file(st.base.scenarios_file, channels, n_hold, st.base.allow_unbounded);
  sim::RandomScenarioOptions ro;
  ro.seed = st.base.seed;
  ro.hold_steps = 1;
  ro.active_channels = probe.channels;
  ro.channels = channels;
  ro.steps = n_hold;
  return sim::make_random_scenarios(ro, st.base.scenarios);
}

// Phase 1: the study's steps, tolerances, horizon (the template's, or the spec's at the largest
// Δt, in seconds, fixed for every row) and, in kFixed, its scenarios.
Study plan_study(const ProblemOptions& base_in, const CompareOptions& opt, const std::atomic<bool>* stop,
                 const CompareProgress& progress, CompareSummary& out) {
  Study st{opt, base_in, study_steps(base_in, opt), opt.rtol_list, 0.0, opt.hold_mode == HoldMode::kFixed,
           nullptr, stop, progress};
  st.rtol_ref = *std::min_element(opt.rtol_list.begin(), opt.rtol_list.end());
  std::sort(st.rtols.begin(), st.rtols.end(), std::greater<>());
  if (st.base.scenario_kind == ScenarioKind::kProfile)
    throw InputError("compare: profiles are not supported; use random scenarios or --scenarios-file");
  if (!st.fixed && st.base.scenario_kind == ScenarioKind::kFile)
    throw InputError("compare --hold-follows-dt redraws w every step of each Δt, which a scenario file (one "
                     "fixed grid) cannot provide: drop --scenarios-file or --hold-follows-dt");
  {
    ProblemOptions o = st.base;
    o.dt = st.dts.front();
    o.hold = 0.0;
    o.scenario_kind = ScenarioKind::kRandom;
    o.scenarios = 1;
    const Problem probe = make_problem(o);
    out.horizon = probe.horizon;
    st.base.horizon = probe.horizon;
  }
  if (st.fixed) st.held = held_scenarios(st, out);
  auto studied = [&](Integrator i) {
    return std::find(opt.integrators.begin(), opt.integrators.end(), i) != opt.integrators.end();
  };
  st.study_euler = studied(Integrator::kEuler);
  st.study_exp = studied(Integrator::kExpEuler);
  return st;
}

// The last and the second-to-last Euler runs with a μ*_Q (rows are largest Δt first), or null.
std::pair<const ThresholdRun*, const ThresholdRun*> last_two_euler(const std::vector<CompareRow>& rows) {
  const ThresholdRun* last = nullptr;
  const ThresholdRun* prev = nullptr;
  for (const auto& row : rows)
    if (row.euler.has_mu_star()) {
      prev = last;
      last = &row.euler;
    }
  return {last, prev};
}

// The same for the exp-euler runs.
std::pair<const ThresholdRun*, const ThresholdRun*> last_two_exp(const std::vector<CompareRow>& rows) {
  const ThresholdRun* last = nullptr;
  const ThresholdRun* prev = nullptr;
  for (const auto& row : rows)
    if (row.exp_euler && row.exp_euler->run.has_mu_star()) {
      prev = last;
      last = &row.exp_euler->run;
    }
  return {last, prev};
}

// The run at this row to guess from: exp-euler (first order in the nonlinearity only) before
// Euler; null when neither has a μ*_Q.
const ThresholdRun* best_fixed_step(const CompareRow& row) {
  if (row.exp_euler && row.exp_euler->run.has_mu_star()) return &row.exp_euler->run;
  return row.euler.has_mu_star() ? &row.euler : nullptr;
}

// First-order errors: the next run moves by about the last change between usable Euler rows.
double euler_spread(const std::vector<CompareRow>& rows, double fallback) {
  const auto [last, prev] = last_two_euler(rows);
  if (last && prev && last->mu_star > 0.0)
    return std::max(1e-4, std::fabs(last->mu_star - prev->mu_star) / last->mu_star);
  return fallback;
}

// Phase 2: Euler at every Δt, largest first (each warm-started from the previous usable run).
void euler_rows(const Study& st, CompareSummary& out) {
  const double hold = st.fixed ? out.hold : 0.0;
  out.rows.reserve(st.dts.size());
  for (double dt : st.dts) {
    CompareRow row;
    row.dt = dt;
    const auto t0 = Clock::now();
    Built b = build(st.base, dt, hold, Integrator::kEuler, 0, 0, st.held, false, st.stop);
    for (const auto& w : b.pb->warnings) {
      // --hold-follows-dt changes the disturbance process with Δt on purpose (the study's second
      // column measures exactly that): make_problem's warning about it would only repeat per row.
      if (!st.fixed && w.rfind("--dt ", 0) == 0) continue;
      if (std::find(out.problem_warnings.begin(), out.problem_warnings.end(), w) == out.problem_warnings.end())
        out.problem_warnings.push_back(w);
    }
    out.Q = b.pb->Q;
    row.steps = b.pb->steps;
    row.hold_steps = b.pb->hold_steps;
    row.stability = b.pb->stability;
    row.euler.dt = dt;
    row.scenario_digest = scenario_digest(*b.pb, st.fixed ? out.hold : st.dts.front());
    if (!st.study_euler) {
      row.euler.status = RunStatus::kSkipped;
    } else if (!row.stability.stable) {
      row.euler.status = RunStatus::kUnstable;
    } else if (st.stopped()) {
      row.euler.status = RunStatus::kInterrupted;
    } else {
      st.say("euler dt " + num(dt));
      b.checker = b.pb->make_checker();
      const ThresholdRun* last_euler = last_two_euler(out.rows).first;
      std::vector<double> guess;
      if (last_euler) {
        if (st.fixed) guess = last_euler->mu_i;
        else guess.assign(static_cast<std::size_t>(out.Q), last_euler->median);  // other draws: a statistic only
      }
      // Δt ratio ≤ 1: the next row moves by about the last change; other draws: the guess is only
      // the previous median.
      const double spread = st.fixed ? euler_spread(out.rows, 2e-3) : 0.05;
      row.euler = thresholds(b, st.opt, last_euler ? &guess : nullptr, spread, st.stop);
    }
    row.wall_seconds = seconds_since(t0);
    out.rows.push_back(std::move(row));
  }
}

// Phase 2b: exponential Euler at every Δt, largest first: stable at every step, so every row runs.
// Each run is warm-started from the previous exp-euler run, the first from Euler at the same Δt.
void exp_euler_rows(const Study& st, CompareSummary& out) {
  if (!st.study_exp) return;
  const double hold = st.fixed ? out.hold : 0.0;
  for (auto& row : out.rows) {
    row.exp_euler.emplace();
    ThresholdRun& run = row.exp_euler->run;
    run.dt = row.dt;
    if (st.stopped()) {
      run.status = RunStatus::kInterrupted;
      continue;
    }
    const auto t0 = Clock::now();
    Built b = build(st.base, row.dt, hold, Integrator::kExpEuler, 0, 0, st.held, false, st.stop);
    try {
      b.checker = b.pb->make_checker();
    } catch (const sim::InputError& e) {
      // Too many states for the dense scheme: the study goes on without it.
      out.warnings.push_back(std::string("exp-euler skipped: ") + e.what());
      for (auto& r : out.rows) r.exp_euler.reset();
      return;
    }
    st.say("exp-euler dt " + num(row.dt));
    const auto [last_exp, prev_exp] = last_two_exp(out.rows);
    std::vector<double> guess;
    double spread = 2e-3;
    const ThresholdRun* from = last_exp ? last_exp : (row.euler.has_mu_star() ? &row.euler : nullptr);
    if (from) {
      if (st.fixed) guess = from->mu_i;
      else guess.assign(static_cast<std::size_t>(out.Q), from->median);
    }
    if (!last_exp && from) spread = 0.05;  // from Euler: off by Euler's error
    if (last_exp && prev_exp && last_exp->mu_star > 0.0)
      spread = std::max(1e-4, std::fabs(last_exp->mu_star - prev_exp->mu_star) / last_exp->mu_star);
    if (!st.fixed) spread = 0.05;
    run = thresholds(b, st.opt, from ? &guess : nullptr, spread, st.stop);
    row.wall_seconds += seconds_since(t0);
  }
}

// Phase 3: the CVODE reference, every rtol loosest first, sampled at the reference Δt (kFixed:
// the finest; kFollowsDt: the largest).
void cvode_reference(const Study& st, CompareSummary& out) {
  out.reference_dt = st.fixed ? st.dts.back() : st.dts.front();
  const ThresholdRun* guess_run = nullptr;
  for (const auto& row : out.rows)
    if (row.dt == out.reference_dt && best_fixed_step(row)) guess_run = best_fixed_step(row);
  if (!guess_run && st.fixed)
    for (const auto& row : out.rows)  // the finest usable Δt (rows run largest first)
      if (best_fixed_step(row)) guess_run = best_fixed_step(row);
  std::vector<double> guess;
  if (guess_run) guess = guess_run->mu_i;
  // From the guess's scheme: its error at the finest Δt ≈ the change from the previous row (first
  // order).
  double spread = euler_spread(out.rows, 1e-2);
  if (const auto [last, prev] = last_two_exp(out.rows); last && prev && last->mu_star > 0.0)
    spread = std::max(1e-4, std::fabs(last->mu_star - prev->mu_star) / last->mu_star);
  for (double rtol : st.rtols) {
    ReferencePoint p;
    if (st.stopped()) {
      p.run.status = RunStatus::kInterrupted;
      p.run.dt = out.reference_dt;
      p.run.rtol = rtol;
      p.run.atol = st.atol_for(rtol);
      out.reference.push_back(std::move(p));
      continue;
    }
    st.say("cvode reference rtol " + num(rtol) + " dt " + num(out.reference_dt));
    const Built b = build(st.base, out.reference_dt, st.fixed ? out.hold : 0.0, Integrator::kCvode, rtol,
                          st.atol_for(rtol), st.held, true, st.stop);
    p.run = thresholds(b, st.opt, guess.empty() ? nullptr : &guess, spread, st.stop);
    if (!out.reference.empty() && out.reference.back().run.has_mu_star() && p.run.has_mu_star()) {
      const ThresholdRun& prev = out.reference.back().run;
      p.rel_change_mu_star = rel(p.run.mu_star, prev.mu_star);
      double mx = 0.0;
      for (std::size_t i = 0; i < p.run.mu_i.size(); ++i)
        if (prev.mu_i[i] > 0.0) mx = std::max(mx, std::fabs(p.run.mu_i[i] - prev.mu_i[i]) / prev.mu_i[i]);
      p.max_rel_change_mu_i = mx;
    }
    if (p.run.has_mu_star()) {
      guess = p.run.mu_i;
      spread = 1e-7;  // the next tolerance moves μ_i* by about CVODE's error: a few grid steps
    }
    out.reference.push_back(std::move(p));
  }
}

// Phase 4: CVODE on each row's own grid (kFollowsDt: its own process; kFixed: on request).
void cvode_each_dt(const Study& st, CompareSummary& out) {
  if (st.fixed && !st.opt.cvode_each_dt) return;
  const ThresholdRun& ref = out.reference.back().run;
  const ThresholdRun* last_cvode = nullptr;
  for (auto& row : out.rows) {
    if (st.stopped()) {
      row.cvode = ThresholdRun{};
      row.cvode->status = RunStatus::kInterrupted;
      continue;
    }
    if (row.dt == out.reference_dt) {  // the same problem as the reference: reuse it
      row.cvode = ref;
      if (ref.has_mu_star()) last_cvode = &*row.cvode;
      continue;
    }
    st.say("cvode dt " + num(row.dt));
    const Built b = build(st.base, row.dt, st.fixed ? out.hold : 0.0, Integrator::kCvode, st.rtol_ref,
                          st.atol_for(st.rtol_ref), st.held, true, st.stop);
    std::vector<double> guess;
    // Euler at the same Δt is off by its integration error, about the row's error to the reference.
    double spread = 1e-2;
    if (const ThresholdRun* same = best_fixed_step(row)) {
      guess = same->mu_i;
      if (ref.has_mu_star()) spread = std::max(1e-4, std::fabs(same->mu_star - ref.mu_star) / ref.mu_star);
    } else if (st.fixed && ref.has_mu_star()) {
      guess = ref.mu_i;  // unstable Euler: the reference on the same scenarios
    } else if (!st.fixed && last_cvode) {
      guess.assign(static_cast<std::size_t>(out.Q), last_cvode->median);  // other draws: a statistic
      spread = 0.05;
    }
    row.cvode = thresholds(b, st.opt, guess.empty() ? nullptr : &guess, spread, st.stop);
    if (row.cvode->has_mu_star()) last_cvode = &*row.cvode;
  }
}

// Phase 5: relative errors of μ*_Q and of the median μ_i* (kFixed: against the reference;
// kFollowsDt: against CVODE on the same grid, and each CVODE row against the largest Δt's).
void relative_errors(const Study& st, CompareSummary& out) {
  const ThresholdRun& ref = out.reference.back().run;
  for (auto& row : out.rows) {
    const ThresholdRun* against = st.fixed ? &ref : (row.cvode ? &*row.cvode : nullptr);
    if (row.euler.has_mu_star()) {
      if (against && against->has_mu_star()) {
        row.rel_err_mu_star = rel(row.euler.mu_star, against->mu_star);
        row.rel_err_median = rel(row.euler.median, against->median);
      }
      if (st.fixed && row.cvode && row.cvode->has_mu_star())
        row.rel_err_mu_star_same_dt = rel(row.euler.mu_star, row.cvode->mu_star);
    }
    if (row.exp_euler && row.exp_euler->run.has_mu_star()) {
      SchemeRow& x = *row.exp_euler;
      if (against && against->has_mu_star()) {
        x.rel_err_mu_star = rel(x.run.mu_star, against->mu_star);
        x.rel_err_median = rel(x.run.median, against->median);
      }
      if (st.fixed && row.cvode && row.cvode->has_mu_star())
        x.rel_err_mu_star_same_dt = rel(x.run.mu_star, row.cvode->mu_star);
    }
  }
  if (!st.fixed && !out.rows.empty() && out.rows.front().cvode && out.rows.front().cvode->has_mu_star()) {
    for (auto& row : out.rows)
      if (row.cvode && row.cvode->has_mu_star())
        row.process_effect = rel(row.cvode->mu_star, out.rows.front().cvode->mu_star);
  }
}

// Phase 6: trajectory errors at one μ on the critical scenarios of every run, their local orders
// between consecutive rows and the fitted order.
void trajectory_study(const Study& st, CompareSummary& out) {
  const ThresholdRun& ref = out.reference.back().run;
  {
    std::set<long> crit;
    if (ref.critical >= 0) crit.insert(ref.critical);
    for (const auto& row : out.rows) {
      if (row.euler.has_mu_star() && row.euler.critical >= 0) crit.insert(row.euler.critical);
      if (row.cvode && row.cvode->has_mu_star() && row.cvode->critical >= 0) crit.insert(row.cvode->critical);
      if (row.exp_euler && row.exp_euler->run.has_mu_star() && row.exp_euler->run.critical >= 0)
        crit.insert(row.exp_euler->run.critical);
    }
    out.trajectory_scenarios.assign(crit.begin(), crit.end());
    out.trajectory_mu = st.opt.mu > 0.0 ? st.opt.mu : (ref.has_mu_star() ? ref.mu_star : 0.0);
  }
  if (out.trajectory_mu > 0.0 && !out.trajectory_scenarios.empty()) {
    for (auto& row : out.rows) {
      const bool euler_here = st.study_euler && row.stability.stable;
      const bool exp_here = row.exp_euler.has_value();
      if ((!euler_here && !exp_here) || st.stopped()) continue;
      st.say("trajectories dt " + num(row.dt));
      const auto t0 = Clock::now();
      const double hold = st.fixed ? out.hold : 0.0;
      std::vector<Built> schemes;
      if (euler_here) schemes.push_back(build(st.base, row.dt, hold, Integrator::kEuler, 0, 0, st.held, true, st.stop));
      if (exp_here) schemes.push_back(build(st.base, row.dt, hold, Integrator::kExpEuler, 0, 0, st.held, true, st.stop));
      const Built c = build(st.base, row.dt, hold, Integrator::kCvode, st.rtol_ref, st.atol_for(st.rtol_ref),
                            st.held, true, st.stop);
      std::vector<const Checker*> checkers;
      for (const Built& b : schemes) checkers.push_back(b.checker.get());
      const std::vector<TrajectoryErrors> te =
          trajectory_errors(checkers, *c.checker, out.trajectory_scenarios, out.trajectory_mu);
      if (st.stopped()) break;  // trajectories cut short by the stop flag: no error figures
      std::size_t i = 0;
      if (euler_here) {
        row.err_f = te[i].f;
        row.err_rocof = te[i].rocof;
        row.err_zmax = te[i].zmax;
        ++i;
      }
      if (exp_here) {
        row.exp_euler->err_f = te[i].f;
        row.exp_euler->err_rocof = te[i].rocof;
        row.exp_euler->err_zmax = te[i].zmax;
      }
      row.wall_seconds += seconds_since(t0);
    }
  }
  // Local and fitted orders of one scheme's trajectory error (err_f of each row, where measured).
  auto orders = [&](auto err_of, auto order_of) {
    std::vector<double> d, e;
    CompareRow* prev = nullptr;
    for (auto& row : out.rows) {
      const std::optional<double>* err = err_of(row);
      if (!err || !*err) continue;
      d.push_back(row.dt);
      e.push_back(**err);
      if (prev) {
        const double ep = **err_of(*prev);
        if (ep > 0.0 && **err > 0.0 && std::isfinite(**err) && std::isfinite(ep))
          *order_of(row) = std::log(**err / ep) / std::log(row.dt / prev->dt);
      }
      prev = &row;
    }
    return fit_order(d, e);
  };
  out.fitted_order = orders([](CompareRow& r) { return &r.err_f; },
                            [](CompareRow& r) { return &r.local_order; });
  if (st.study_exp)
    out.exp_euler_fitted_order =
        orders([](CompareRow& r) { return r.exp_euler ? &r.exp_euler->err_f : nullptr; },
               [](CompareRow& r) { return &r.exp_euler->local_order; });
}

// Phase 7: the largest Δt from which on every finer usable row is within the tolerance.
std::optional<double> largest_dt_within(const std::vector<CompareRow>& rows, double within) {
  std::optional<double> best;
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) {
    if (!it->euler.has_mu_star()) {
      if (it->euler.status == RunStatus::kUnstable) break;  // an unstable finer step ends the run of good rows
      continue;
    }
    if (!it->rel_err_mu_star || std::fabs(*it->rel_err_mu_star) > within) break;
    best = it->dt;
  }
  return best;
}

// The same for exp-euler (never unstable: a row without a μ*_Q ends the run of good rows).
std::optional<double> exp_euler_largest_dt_within(const std::vector<CompareRow>& rows, double within) {
  std::optional<double> best;
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) {
    if (!it->exp_euler || !it->exp_euler->run.has_mu_star()) continue;
    const auto& e = it->exp_euler->rel_err_mu_star;
    if (!e || std::fabs(*e) > within) break;
    best = it->dt;
  }
  return best;
}

// Phase 8: the study's status and warnings.
void status_and_warnings(const Study& st, CompareSummary& out) {
  bool interrupted = false, infeasible = false;
  auto look = [&](const ThresholdRun& r) {
    interrupted |= r.status == RunStatus::kInterrupted;
    infeasible |= r.status == RunStatus::kInfeasibleAtZero;
  };
  for (const auto& row : out.rows) {
    look(row.euler);
    if (row.cvode) look(*row.cvode);
    if (row.exp_euler) look(row.exp_euler->run);
  }
  for (const auto& p : out.reference) look(p.run);
  out.status = interrupted || st.stopped() ? CompareStatus::kInterrupted
                                           : (infeasible ? CompareStatus::kInfeasibleAtZero : CompareStatus::kOk);
  if (out.reference.size() >= 2) {
    const auto& last = out.reference.back();
    if (last.rel_change_mu_star && std::fabs(*last.rel_change_mu_star) > st.opt.within / 10.0)
      out.warnings.push_back("the CVODE reference has not converged: μ*_Q changed by " +
                             num(100.0 * *last.rel_change_mu_star) +
                             " % between the two tightest rtol; add a tighter rtol to --rtol-list");
  }
  if (st.study_euler &&
      std::none_of(out.rows.begin(), out.rows.end(), [](const CompareRow& r) { return r.stability.stable; }))
    out.warnings.push_back("forward Euler is unstable at every Δt of the list (largest stable Δt " +
                           num(out.rows.front().stability.max_stable_dt) + " s): only CVODE" +
                           (st.study_exp && out.rows.front().exp_euler ? std::string(" and exp-euler") : std::string()) +
                           " answered");
  if (st.fixed && !out.rows.empty()) {
    for (const auto& row : out.rows)
      if (row.scenario_digest != out.rows.front().scenario_digest)
        out.warnings.push_back("internal: the scenarios differ between Δt = " + num(out.rows.front().dt) +
                               " and Δt = " + num(row.dt) + " s although the hold is fixed");
  }
}

}  // namespace

CompareSummary compare(const ProblemOptions& base, const CompareOptions& opt, const std::atomic<bool>* stop,
                       const CompareProgress& progress) {
  opt.validate();
  base.validate();
  const auto t_start = Clock::now();
  CompareSummary out;
  out.mode = opt.hold_mode;
  out.grid_step = make_grid(opt.mu_max, opt.tol).h;
  const Study st = plan_study(base, opt, stop, progress, out);
  euler_rows(st, out);
  exp_euler_rows(st, out);
  cvode_reference(st, out);
  cvode_each_dt(st, out);
  relative_errors(st, out);
  trajectory_study(st, out);
  out.largest_dt_within = largest_dt_within(out.rows, opt.within);
  out.exp_euler_largest_dt_within = exp_euler_largest_dt_within(out.rows, opt.within);
  status_and_warnings(st, out);
  out.wall_seconds = seconds_since(t_start);
  return out;
}

}  // namespace nadir::engine
