#include "nadir/engine/bisect.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <utility>

#include <unistd.h>

#include "nadir/engine/error.hpp"
#include "nadir/engine/risk.hpp"
#include "grid.hpp"

namespace nadir::engine {

const char* to_string(BisectStatus status) {
  switch (status) {
    case BisectStatus::kOk: return "ok";
    case BisectStatus::kNotBinding: return "not_binding";
    case BisectStatus::kInfeasibleAtZero: return "infeasible_at_zero";
    case BisectStatus::kInterrupted: return "interrupted";
  }
  return "?";
}

const char* to_string(Refinement refinement) {
  return refinement == Refinement::kSecant ? "secant" : "octasection";
}

Refinement refinement_from_string(std::string_view text) {
  if (text == "secant") return Refinement::kSecant;
  if (text == "octasection") return Refinement::kOctasection;
  throw OptionError("unknown refinement '" + std::string(text) + "': expected secant or octasection");
}

void BisectOptions::validate_options(long Q) const {
  using std::to_string;
  require(Q >= 1, "Q", to_string(Q), "at least one scenario is needed", "--scenarios 1000");
  detail::validate_grid("BisectOptions", mu_max, tol);
  require(beta > 0.0 && beta < 1.0, "beta", to_string(beta), "must lie in (0, 1)", "default 0.05: 95 % confidence");
  require(discard >= 0 && discard < Q, "discard", to_string(discard), "must be in 0 … Q−1 = " + to_string(Q - 1));
  require(curve < Q, "curve", to_string(curve), "must be below Q = " + to_string(Q));
  // Each curve point inverts a binomial tail (eps_discard) and the audit simulates every point on
  // each of the r + 1 critical scenarios: bounded, so that a typo cannot start a run of days.
  require<OptionError>(curve >= -1 && curve <= kMaxCurve, "BisectOptions.curve", to_string(curve),
                       "must lie in 0 … " + to_string(kMaxCurve), "−1: no curve");
  require<OptionError>(audit_points >= 0 && audit_points <= kMaxAuditPoints, "BisectOptions.audit_points",
                       to_string(audit_points), "must lie in 0 … " + to_string(kMaxAuditPoints), "default 50");
  require<OptionError>(!(static_cast<double>(discard + 1) * audit_points > kMaxAuditSimulations),
                       "BisectOptions.audit_points", to_string(audit_points) + " with discard = " + to_string(discard),
                       "the audit would run (discard + 1) × audit_points = " +
                           to_string((discard + 1LL) * audit_points) + " simulations, more than " +
                           to_string(kMaxAuditSimulations) + "; use fewer audit points");
  require(validate >= 0, "validate", to_string(validate), "must be ≥ 0");
  require(round_size >= 1, "round_size", to_string(round_size), "must be ≥ 1");
  require<OptionError>(refine_lanes >= 8 && refine_lanes <= 256, "BisectOptions.refine_lanes", to_string(refine_lanes),
                       "must lie in 8 … 256", "lanes a refinement level fills; default 16");
  // --all keeps T(i) for every scenario (and each refinement): 24 bytes per scenario.
  if (naive) require_memory(24.0 * static_cast<double>(Q), "every scenario's threshold (--all) for Q = " + std::to_string(Q));
}

void require_memory(double bytes, const std::string& what) {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return;  // unknown: let the allocation decide
  const double have = static_cast<double>(pages) * static_cast<double>(page);
  if (bytes > have) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.3g GB, more than this machine's %.3g GB of memory", bytes / 1e9,
                  have / 1e9);
    throw InputError(what + " needs " + buf + "; use fewer scenarios");
  }
}

namespace {

using detail::Grid;
using detail::make_grid;

// A falsifying scenario's search on the grid: lo was found feasible (0 always is: the
// undisturbed system was checked), hi infeasible; T = lo once hi = lo + 1. At each end, what the
// check there said: g = ρ − ε (at lo a lower bound, exact when the check ran to the end; at hi an
// upper bound, the check stopped at the first violation) and the piece of ρ that decided
// (named sub-formula and generator instance; −1 when unknown).
struct Bracket {
  long scenario = 0;
  long long lo = 0, hi = 0;
  double g_lo = 0.0, g_hi = 0.0;
  int sub_lo = -1, sub_hi = -1, inst_lo = -1, inst_hi = -1;
  int kept_lo = 0, kept_hi = 0;  // levels in a row each end stayed where it was (Illinois)
  bool done() const { return hi - lo <= 1; }
};

// ρ − ε of the undisturbed system, for the spec and for each named sub-formula.
struct AtZero {
  double g = 0.0;
  std::vector<double> sub;
};

// Octasection: the 7 points dividing the bracket into eighths (hi − lo is a power of 8 when the
// bracket started as [0, top]).
void octasection_probes(const Bracket& b, std::vector<long long>& out) {
  const long long span = std::max<long long>(1, (b.hi - b.lo) / 8);
  for (int q = 1; q <= 7; ++q)
    if (b.lo + q * span < b.hi) out.push_back(b.lo + q * span);
}

// Where ρ(μ) − ε crosses 0 inside the bracket, from what the checks at its ends said (NaN when
// they said nothing usable, e.g. a diverged end at −∞):
//  - both ends decided by the same piece (sub-formula and instance): regula falsi between them,
//    an end kept for a second level having its value halved per extra level (Illinois);
//  - else a piece taken through its value at μ = 0: each predicate is affine in the outputs,
//    which are linear in μ for the linearised model, so a piece is close to a line from
//    (0, ρ_piece(0)) (exact for a one-predicate sub-formula and the linearised model) — the
//    piece that is tightest at lo (if lo > 0), else the one that broke the spec at hi;
//  - else regula falsi on the spec's ρ between the ends.
double estimate(const Bracket& b, const AtZero& z) {
  const double lo = static_cast<double>(b.lo), hi = static_cast<double>(b.hi);
  const double glo = std::ldexp(b.g_lo, -std::min(b.kept_lo > 1 ? b.kept_lo - 1 : 0, 60));
  const double ghi = std::ldexp(b.g_hi, -std::min(b.kept_hi > 1 ? b.kept_hi - 1 : 0, 60));
  auto falsi = [&](double gl, double gh) -> double {
    if (!(std::isfinite(gl) && std::isfinite(gh) && gl >= 0.0 && gh < 0.0)) return NAN;
    return lo + (hi - lo) * (gl / (gl - gh));
  };
  const bool same_piece = b.lo > 0 && b.sub_hi >= 0 && b.sub_lo == b.sub_hi && b.inst_lo == b.inst_hi;
  if (same_piece) return falsi(glo, ghi);
  auto intercept = [&](int sub) {  // ρ_piece(0) − ε, or NaN
    return sub >= 0 && static_cast<std::size_t>(sub) < z.sub.size() ? z.sub[static_cast<std::size_t>(sub)]
                                                                     : NAN;
  };
  // Through the feasible end first: its value is exact when its check ran to the end, where the
  // infeasible end's is only the bound at the first violation.
  const double c_lo = intercept(b.sub_lo);
  if (b.lo > 0 && std::isfinite(c_lo) && std::isfinite(b.g_lo) && b.g_lo >= 0.0 && c_lo > b.g_lo) {
    const double x = lo * (c_lo / (c_lo - b.g_lo));
    if (x < hi) return x;
  }
  const double c_hi = intercept(b.sub_hi);
  if (std::isfinite(c_hi) && c_hi > 0.0 && std::isfinite(b.g_hi) && b.g_hi < 0.0) {
    const double x = hi * (c_hi / (c_hi - b.g_hi));
    if (x > lo) return x;
  }
  return falsi(glo, ghi);
}

// The probes of one level of the secant refinement, ascending and distinct, inside (lo, hi): the
// two grid points around the estimate and a fan outwards on each side whose gaps grow by a
// constant factor up to an eighth of the room from the bracket's end, so that a good estimate
// closes the bracket at once and a poor one still shrinks it. A bracket with at most k interior points is
// checked point by point; without an estimate the level divides the bracket evenly.
void secant_probes(const Bracket& b, const AtZero& z, int k, std::vector<long long>& out) {
  const long long interior = b.hi - b.lo - 1;
  if (interior <= k) {
    for (long long j = b.lo + 1; j < b.hi; ++j) out.push_back(j);
    return;
  }
  const double x = estimate(b, z);
  if (!std::isfinite(x)) {
    for (int q = 1; q <= k; ++q)
      out.push_back(b.lo + static_cast<long long>(static_cast<double>(interior + 1) * q / (k + 1)));
  } else {
    const double xc = std::clamp(x, static_cast<double>(b.lo + 1), static_cast<double>(b.hi - 2));
    const long long c0 = static_cast<long long>(std::floor(xc));
    out.push_back(c0);
    out.push_back(c0 + 1);
    const int rest = k - 2;
    const double room_lo = static_cast<double>(c0 - b.lo), room_hi = static_cast<double>(b.hi - c0 - 1);
    int m = rest / 2, n = rest - m;
    if (room_lo > room_hi) std::swap(m, n);  // an odd probe to the side with more room
    auto fan = [&](double room, int count, long long from, int dir) {
      if (count <= 0 || room <= 1.0) return;
      // Distances s, s², …, s^count with s^count = 7/8 of the room: the outermost probe leaves
      // an eighth of it (a poor estimate still shrinks the bracket by 8 on that side).
      const double s = std::pow(0.875 * room, 1.0 / count);
      double d = s;
      for (int i = 0; i < count; ++i, d *= s) {
        const long long j = from + dir * std::max<long long>(1, std::llround(d));
        if (j > b.lo && j < b.hi) out.push_back(j);
      }
    };
    fan(room_lo, m, c0, -1);
    fan(room_hi, n, c0 + 1, +1);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

// A scenario to refine: infeasible at grid index `at`, where its check said `r`.
struct Falsifier {
  long scenario;
  long long at;
  CheckResult r;
};

// The smallest thresholds found so far, (T, scenario) sorted, of which the answer keeps `keep`.
using Kept = std::vector<std::pair<long long, long>>;

// The refinements in progress: each an open bracket, all advanced one level per check, their
// probes checked together (and, in the falsification pass, beside the next round's checks).
class Refiner {
 public:
  Refiner(const Grid& grid, const BisectOptions& opt, const AtZero& zero, double eps)
      : grid_(grid), opt_(opt), zero_(zero), eps_(eps) {}

  // Opens the refinement of a scenario found infeasible at grid index f.at.
  void add(const Falsifier& f) {
    Open o;
    Bracket& b = o.b;
    b.scenario = f.scenario;
    b.lo = 0;
    b.g_lo = zero_.g;
    if (opt_.refinement == Refinement::kOctasection) {
      b.hi = grid_.top;  // the plain search always starts from [0, μ_max]
      b.g_hi = -INFINITY;
    } else {
      b.hi = f.at;
      b.g_hi = f.r.rho_upper - eps_;
      b.sub_hi = f.r.decision.subformula;
      b.inst_hi = f.r.decision.instance;
    }
    if (b.done()) {
      finished_.emplace_back(b.scenario, b.lo);
      return;
    }
    open_.push_back(std::move(o));
  }

  bool idle() const { return open_.empty(); }

  // Appends one level's probes of every open bracket to `jobs`. With `kept` (the falsification
  // pass; not --all), a secant refinement first stops once its scenario cannot be among the
  // `keep` smallest thresholds: (lo, i) above the keep-th smallest of the upper bounds known on
  // (T, scenario) — kept thresholds and hi − 1 of every open bracket (T ≥ lo, T ≤ hi − 1).
  void probes(const Kept* kept, std::size_t keep, std::vector<sim::LaneJob>& jobs) {
    if (kept && opt_.refinement == Refinement::kSecant && !open_.empty()) {
      bound_ = *kept;
      for (const Open& o : open_) bound_.emplace_back(o.b.hi - 1, o.b.scenario);
      if (bound_.size() >= keep) {
        std::nth_element(bound_.begin(), bound_.begin() + static_cast<long>(keep - 1), bound_.end());
        const auto kth = bound_[keep - 1];
        long relied = -1;  // the last scenario among the `keep` smallest bounds
        for (std::size_t j = 0; j < keep; ++j) relied = std::max(relied, bound_[j].second);
        for (Open& o : open_)
          if (std::make_pair(o.b.lo, o.b.scenario) > kth) {
            finished_.emplace_back(o.b.scenario, -1);  // stopped: T not computed
            pruned_.emplace_back(o.b.scenario, relied);
            o.b.hi = o.b.lo;                            // (removed below)
          }
        std::erase_if(open_, [](const Open& o) { return o.b.hi <= o.b.lo; });
      }
    }
    // Probes per scenario: at least 7; more when few scenarios share the level's lanes.
    const int k = opt_.refinement == Refinement::kOctasection
                      ? 7
                      : std::max(7, opt_.refine_lanes / std::max(1, static_cast<int>(open_.size())));
    for (Open& o : open_) {
      o.probes.clear();
      if (opt_.refinement == Refinement::kOctasection) octasection_probes(o.b, o.probes);
      else secant_probes(o.b, zero_, k, o.probes);
      for (long long j : o.probes) jobs.push_back({o.b.scenario, grid_.mu(j)});
    }
  }

  // The results of the probes, in the order probes() appended them: each bracket keeps the
  // sub-bracket below its first infeasible probe.
  void update(std::span<const CheckResult> res) {
    std::size_t at = 0;
    for (Open& o : open_) {
      Bracket& b = o.b;
      const long long lo0 = b.lo, hi0 = b.hi;
      for (std::size_t q = 0; q < o.probes.size(); ++q) {
        const CheckResult& r = res[at + q];
        if (!r.feasible) {
          b.hi = o.probes[q];
          b.g_hi = r.rho_upper - eps_;
          b.sub_hi = r.decision.subformula;
          b.inst_hi = r.decision.instance;
          note_break(o, res.subspan(at, o.probes.size()), q);
          break;
        }
        b.lo = o.probes[q];
        b.g_lo = r.rho_lower - eps_;
        b.sub_lo = r.decision.subformula;
        b.inst_lo = r.decision.instance;
      }
      at += o.probes.size();
      b.kept_lo = b.lo == lo0 ? b.kept_lo + 1 : 0;
      b.kept_hi = b.hi == hi0 ? b.kept_hi + 1 : 0;
      if (b.done()) finished_.emplace_back(b.scenario, b.lo);
    }
    std::erase_if(open_, [](const Open& o) { return o.b.done(); });
  }

  // (scenario, T) of the refinements finished (T = −1: stopped) since the last call.
  std::vector<std::pair<long, long long>> take_finished() { return std::exchange(finished_, {}); }

  // The smallest scenario whose refinement is open (LONG_MAX: none).
  long first_open() const {
    long first = std::numeric_limits<long>::max();
    for (const Open& o : open_) first = std::min(first, o.b.scenario);
    return first;
  }
  // (scenario, r) of every refinement stopped because its scenario could not be among the kept
  // thresholds, r the last scenario whose bound that decision used.
  const std::vector<std::pair<long, long>>& pruned() const { return pruned_; }
  // The breaks seen so far, in the order they were seen (which depends only on results).
  const std::vector<RefinementBreak>& breaks() const { return breaks_; }

 private:
  struct Open {
    Bracket b;
    std::vector<long long> probes;
    bool broke = false;  // a break of this scenario was recorded
  };

  // A feasible probe above the level's first infeasible one (probe q) proves the scenario's
  // feasible set is not an interval: recorded (the largest such probe), once per scenario. Every
  // probe of a level is simulated, so this costs nothing; the search itself goes on below q.
  void note_break(Open& o, std::span<const CheckResult> res, std::size_t q) {
    if (o.broke) return;
    for (std::size_t p = o.probes.size(); p-- > q + 1;)
      if (res[p].feasible) {
        breaks_.push_back({o.b.scenario, grid_.mu(o.probes[q]), grid_.mu(o.probes[p])});
        o.broke = true;
        return;
      }
  }
  const Grid& grid_;
  const BisectOptions& opt_;
  const AtZero& zero_;
  double eps_;
  std::vector<Open> open_;
  std::vector<std::pair<long, long long>> finished_;
  std::vector<std::pair<long, long>> pruned_;
  std::vector<RefinementBreak> breaks_;
  Kept bound_;
};

// After an interruption: the number N of leading scenarios 0 … N−1 whose answer is known, so that
// μ̂ is exactly their scenario solution μ*_N. Every scenario below `start` was checked at the
// bound of its round; N stops at the first whose refinement is still open and at the first whose
// refinement was cut off by a bound that needed a scenario ≥ N (for scenarios 0 … N−1 alone that
// bound may not hold).
long completed_prefix(long start, const Refiner& refiner) {
  long n = std::min(start, refiner.first_open());
  for (bool again = true; again;) {
    again = false;
    for (const auto& [sc, relied] : refiner.pruned())
      if (sc < n && relied >= n) {
        n = sc;
        again = true;
      }
  }
  return n;
}

// Rounds of at least this many scenarios are checked beside the refinement levels of earlier
// falsifiers, at the bound known then (a level is one lane vector; such a round is 8 or more).
constexpr long kRideAlong = 64;

BisectSummary bisect_scenarios(const Checker& checker, long Q, const BisectOptions& options,
                               const Checker* validation_checker, const std::atomic<bool>* stop,
                               const std::function<void(long, long, double)>& progress,
                               const SharedBound* shared) {
  options.validate_options(Q);
  if (checker.source().count() < Q)
    throw InputError("the scenario set holds " + std::to_string(checker.source().count()) +
                     " scenarios but Q = " + std::to_string(Q) + " were asked for");
  // Copies of the checkers that poll the stop flag inside every simulation, so that an interrupt
  // takes effect within a few samples of work, not at the end of a round of refinements.
  std::unique_ptr<Checker> own_checker, own_validation;
  if (stop) {
    CheckOptions co = checker.options();
    co.stop = stop;
    own_checker = std::make_unique<Checker>(checker.model(), checker.program(), checker.source(), co);
    if (validation_checker) {
      CheckOptions vo = validation_checker->options();
      vo.stop = stop;
      own_validation = std::make_unique<Checker>(validation_checker->model(), validation_checker->program(),
                                                 validation_checker->source(), vo);
    }
  }
  const Checker& ch = own_checker ? *own_checker : checker;
  const Checker* vch = own_validation ? own_validation.get() : validation_checker;
  auto stopped = [&] { return stop && stop->load(); };
  BisectSummary out;
  out.Q = Q;
  const Grid grid = make_grid(options.mu_max, options.tol);
  out.grid_step = grid.h;
  out.full_pass_steps = static_cast<long long>(Q) * ch.options().euler.steps;
  CheckCounters counters;
  auto run = [&](std::span<const sim::LaneJob> jobs, std::span<CheckResult> res) {
    counters += ch.check(jobs, res);
  };
  auto finish_counts = [&] {
    out.simulations = counters.simulations;
    out.scenario_steps = counters.scenario_steps;
    out.diverged = counters.diverged;
    out.solver_failures = counters.solver_failures;
  };

  // μ = 0: the undisturbed system (x stays at the equilibrium) must meet the spec. It is run to
  // the end, for the value of every sub-formula there.
  std::vector<double> zero_subformulas;
  {
    const TrajectoryResult z = simulate_to_end(ch, {0, 0.0});
    const CheckResult& r = z.verdict;
    counters.simulations += 1;
    counters.scenario_steps += std::max(0L, r.samples - 1);
    counters.diverged += r.status == "diverged";
    counters.solver_failures += r.solver_failed();
    zero_subformulas = z.subformula_rho;
    out.at_zero = r;
    if (r.interrupted() || stopped()) {
      out.status = BisectStatus::kInterrupted;
      out.mu_star = options.mu_max;
      finish_counts();
      return out;
    }
    if (!r.feasible) {
      out.status = BisectStatus::kInfeasibleAtZero;
      out.mu_star = 0.0;
      finish_counts();
      return out;
    }
  }

  const double eps = ch.options().eps;
  AtZero zero;  // ρ − ε of the undisturbed system and of its sub-formulas (the secant's intercepts)
  zero.g = out.at_zero.rho_lower - eps;
  for (double v : zero_subformulas) zero.sub.push_back(v - eps);
  const std::size_t keep = static_cast<std::size_t>(std::max(options.discard, options.curve) + 1);
  // The `keep` smallest (T, scenario) found so far, sorted.
  std::vector<std::pair<long long, long>> best;
  auto insert_best = [&](long long t, long s) {
    best.emplace_back(t, s);
    std::sort(best.begin(), best.end());
    if (best.size() > keep) best.resize(keep);
  };
  const std::size_t rank = static_cast<std::size_t>(options.discard);  // μ̂ = best[rank]
  auto mu_hat_index = [&]() -> long long {
    // Checking against the largest kept threshold keeps every value the curve needs exact.
    const std::size_t need = keep - 1;
    return best.size() > need ? best[need].first : grid.top;
  };
  // The bound a round is checked at: this run's own, or one above a shared bound b when that is
  // lower. A scenario feasible at b + 1 has T > b, so at least `keep` scenarios of the whole
  // bisection (those behind b) come before it and it cannot be among the `keep` smallest; every
  // scenario with T ≤ b, ties with b's own included, is refined as without the bound.
  auto round_index = [&]() -> long long {
    long long hat = mu_hat_index();
    if (shared == nullptr || !shared->read) return hat;
    const std::optional<long long> b = shared->read();
    if (b && (*b < 0 || *b >= grid.top))
      throw InputError("shared bound: grid index " + std::to_string(*b) + " is not in 0 … " +
                       std::to_string(grid.top - 1) + " (a bound of another bisection?)");
    if (b && *b + 1 < hat) {
      hat = *b + 1;
      ++out.shared_bound_rounds;
    }
    return hat;
  };
  long long offered = grid.top;
  auto offer_bound = [&] {
    const long long own = mu_hat_index();
    if (shared == nullptr || !shared->offer || own >= offered) return;
    offered = own;
    shared->offer(own, grid.mu(own));
  };
  bool interrupted = false;
  std::vector<long long> refined_at;  // the grid index of each entry of out.refined

  Refiner refiner(grid, options, zero, eps);
  std::vector<sim::LaneJob> jobs;
  std::vector<CheckResult> res;
  // One check of `jobs`; false when the stop flag cut it short: its verdicts then mean nothing
  // and are not used.
  auto check = [&] {
    res.assign(jobs.size(), CheckResult{});
    run(jobs, res);
    if (stopped()) interrupted = true;
    return !interrupted;
  };
  if (options.naive) {
    out.mu_i.assign(static_cast<std::size_t>(Q), options.mu_max);
    for (long start = 0; start < Q && !interrupted; start += options.round_size) {
      const long end = std::min<long>(Q, start + options.round_size);
      jobs.clear();
      for (long i = start; i < end; ++i) jobs.push_back({i, options.mu_max});
      if (!check()) break;
      for (std::size_t j = 0; j < jobs.size(); ++j)
        if (!res[j].feasible) {
          refiner.add({jobs[j].scenario, grid.top, res[j]});
          ++out.refinements;
        }
      while (!refiner.idle() && !interrupted) {
        jobs.clear();
        refiner.probes(nullptr, keep, jobs);
        if (!check()) break;
        ++out.refinement_levels;
        refiner.update(res);
      }
      // A block the stop flag cut short is dropped whole (its scenarios keep no threshold).
      if (interrupted) break;
      for (const auto& [sc, t] : refiner.take_finished()) {
        out.mu_i[static_cast<std::size_t>(sc)] = grid.mu(t);
        insert_best(t, sc);
        out.refined.emplace_back(sc, grid.mu(t));
        refined_at.push_back(t);
      }
      out.checked = end;
      if (progress) progress(end, Q, grid.mu(mu_hat_index()));
    }
    // Thresholds only for the blocks that completed.
    if (interrupted) out.mu_i.resize(static_cast<std::size_t>(out.checked));
  } else {
    // Rounds of sizes 1, 2, 4, … round_size, each checked at the bound of that moment; small
    // rounds wait for the refinements before them (the bound drops fast), large ones are checked
    // beside the refinement levels of the earlier falsifiers (both cores busy while a level of a
    // few lanes runs). The order of events depends only on results, never on threads.
    long start = 0, size = 1;
    auto collect = [&] {
      for (const auto& [sc, t] : refiner.take_finished()) {
        if (t < 0) continue;  // stopped: it cannot be among the kept thresholds
        insert_best(t, sc);
        out.refined.emplace_back(sc, grid.mu(t));
        refined_at.push_back(t);
      }
      offer_bound();  // when the keep-th smallest dropped
    };
    while (((start < Q) || !refiner.idle()) && !interrupted) {
      jobs.clear();
      refiner.probes(&best, keep, jobs);
      collect();
      const std::size_t nprobe = jobs.size();
      // (The plain octasection keeps the strictly sequential pass: its counts are the reference.)
      const bool ride_along = options.refinement == Refinement::kSecant && size >= kRideAlong;
      const bool round = start < Q && (nprobe == 0 || ride_along);
      const long long hat = round ? round_index() : grid.top;
      const long end = round ? std::min<long>(Q, start + size) : start;
      for (long i = start; i < end; ++i) jobs.push_back({i, grid.mu(hat)});
      if (jobs.empty()) continue;  // every open refinement was stopped
      if (!check()) break;  // neither this level nor this round counts
      if (nprobe > 0) {
        ++out.refinement_levels;
        refiner.update(std::span<const CheckResult>(res.data(), nprobe));
        collect();
      }
      if (round) {
        for (std::size_t j = nprobe; j < jobs.size(); ++j)
          if (!res[j].feasible) {
            refiner.add({jobs[j].scenario, hat, res[j]});
            ++out.refinements;
          }
        collect();
        start = end;
        size = std::min<long>(2 * size, options.round_size);
        if (progress) progress(start, Q, grid.mu(mu_hat_index()));
      }
    }
    out.checked = interrupted ? completed_prefix(start, refiner) : Q;
    if (interrupted) {
      // μ̂ of the scenarios 0 … checked−1 alone: their thresholds, none of a later scenario.
      best.clear();
      for (std::size_t j = 0; j < out.refined.size(); ++j)
        if (out.refined[j].first < out.checked) insert_best(refined_at[j], out.refined[j].first);
    }
    // The last report: every refinement finished (or, after an interruption, the scenarios whose
    // answer is known, which may be fewer than the last round reported), at the final μ̂.
    if (progress) progress(out.checked, Q, grid.mu(mu_hat_index()));
  }
  if (!interrupted) out.checked = Q;

  out.breaks = refiner.breaks();

  // The answer: the (r+1)-th smallest threshold, or μ_max when fewer scenarios bind.
  if (best.size() > rank) {
    out.mu_star = grid.mu(best[rank].first);
    out.critical_scenario = best[rank].second;
    out.support_size = options.discard + 1;
    out.status = BisectStatus::kOk;
  } else {
    out.mu_star = options.mu_max;
    out.critical_scenario = -1;
    out.support_size = 0;
    out.status = BisectStatus::kNotBinding;
  }
  if (interrupted) out.status = BisectStatus::kInterrupted;

  // Audit (docs/method.md §6): the critical scenario(s) must be feasible on a grid in (0, μ*], all in
  // one check. (Skipped after an interruption: the user asked to stop, and μ̂ is only an upper
  // bound.) Its last point is μ* itself.
  std::optional<CheckResult> critical_run;  // the audit's check of (critical scenario, μ*)
  if (options.audit_points > 0 && out.critical_scenario >= 0 && out.mu_star > 0.0 && !interrupted) {
    out.audit.ran = true;
    out.audit.points = options.audit_points;
    std::vector<sim::LaneJob> jobs;
    for (std::size_t k = 0; k <= rank && k < best.size(); ++k)
      for (int j = 1; j <= options.audit_points; ++j)
        jobs.push_back({best[k].second, j == options.audit_points
                                            ? out.mu_star
                                            : out.mu_star * static_cast<double>(j) / options.audit_points});
    std::vector<CheckResult> res(jobs.size());
    run(jobs, res);
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      if (!res[j].feasible) out.audit.infeasible_mu.push_back(jobs[j].mu);
      if (jobs[j].scenario == out.critical_scenario && jobs[j].mu == out.mu_star) critical_run = res[j];
    }
    out.audit.passed = out.audit.infeasible_mu.empty();
    if (stopped()) {  // an audit cut short proves nothing: no convex bound
      out.audit = AuditResult{};
      critical_run.reset();
      interrupted = true;
    }
  }

  // Binding requirement: the critical scenario at μ*, run to the end. A check that ran all its
  // samples (a feasible verdict the monitor could only give at the end) is that run already.
  if (out.critical_scenario >= 0) {
    const long all_samples = ch.options().euler.steps + 1;
    if (critical_run && critical_run->samples == all_samples) {
      out.critical_at_mu_star = *critical_run;
    } else {
      CheckOptions full = ch.options();
      full.early_stop = false;
      const Checker full_checker(ch.model(), ch.program(), ch.source(), full);
      const sim::LaneJob job{out.critical_scenario, out.mu_star};
      CheckResult r;
      counters += full_checker.check(std::span<const sim::LaneJob>(&job, 1), std::span<CheckResult>(&r, 1));
      out.critical_at_mu_star = r;
      if (r.interrupted()) interrupted = true;
    }
  }
  if (interrupted) out.status = BisectStatus::kInterrupted;

  // Risk (docs/method.md §7), for the scenarios whose answer is known: after an interruption μ̂
  // is the scenario solution of those `checked` scenarios alone, and the bound is theirs.
  const long q_risk = out.checked;
  out.risk_Q = q_risk;
  if (q_risk >= 1) {
    const long k = std::min<long>(out.support_size, q_risk);
    out.eps_nonconvex = eps_nonconvex(k, q_risk, options.beta);
  } else {
    out.eps_nonconvex = 1.0;  // nothing checked: no statement
  }
  // The convex bound needs interval-shaped feasible sets: given only when the audit ran and
  // found no break and the refinement saw none (never on trust, e.g. with --audit-points 0 or
  // after an interruption).
  if (out.audit.ran && out.audit.passed && out.breaks.empty() && !interrupted) {
    out.eps_convex = options.discard == 0 ? eps_convex(Q, options.beta)
                                          : eps_discard(options.discard, Q, options.beta);
  }
  for (int r = 0; r <= options.curve; ++r) {
    CurvePoint p;
    p.discarded = r;
    if (static_cast<std::size_t>(r) < best.size()) {
      p.mu_star = grid.mu(best[r].first);
      p.scenario = best[r].second;
    } else {
      p.mu_star = options.mu_max;
    }
    if (q_risk >= 1) {
      p.eps_nonconvex = eps_nonconvex(std::min<long>(r + 1, q_risk), q_risk, options.beta);
      p.eps_discard = r == 0 ? eps_convex(q_risk, options.beta)
                             : r < q_risk ? eps_discard(r, q_risk, options.beta) : 1.0;
    }
    out.curve.push_back(p);
  }

  // Validation on fresh scenarios, in batches; an interrupt keeps the batches that completed.
  if (options.validate > 0 && vch && !interrupted) {
    long done = 0;
    for (long start = 0; start < options.validate; start += 4096) {
      const long end = std::min<long>(options.validate, start + 4096);
      std::vector<sim::LaneJob> jobs;
      for (long i = start; i < end; ++i) jobs.push_back({i, out.mu_star});
      std::vector<CheckResult> res(jobs.size());
      counters += vch->check(jobs, res);
      if (stopped()) {
        out.validation.interrupted = true;
        out.status = BisectStatus::kInterrupted;
        break;
      }
      for (const auto& r : res) out.validation.violations += r.feasible ? 0 : 1;
      done = end;
    }
    if (done > 0) {
      out.validation.ran = true;
      out.validation.scenarios = done;
      out.validation.rate = static_cast<double>(out.validation.violations) / static_cast<double>(done);
      out.validation.clopper_pearson_upper =
          out.validation.violations >= done ? 1.0 : eps_discard(out.validation.violations, done, options.beta);
    }
  }
  finish_counts();
  return out;
}

}  // namespace

BisectSummary bisect(const Checker& checker, long Q, const BisectOptions& options,
                     const Checker* validation_checker, const std::atomic<bool>* stop,
                     const std::function<void(long, long, double)>& progress, const SharedBound* shared) {
  const auto t0 = std::chrono::steady_clock::now();
  BisectSummary out = bisect_scenarios(checker, Q, options, validation_checker, stop, progress, shared);
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

BisectSummary bisect(const Problem& problem, const BisectOptions& options, const std::atomic<bool>* stop,
                     const std::function<void(long, long, double)>& progress) {
  const auto checker = problem.make_checker();
  std::unique_ptr<sim::ScenarioSource> vsrc;
  std::unique_ptr<Checker> vchecker;
  if (options.validate > 0) {
    vsrc = make_validation_scenarios(problem, options.validate);
    vchecker = std::make_unique<Checker>(problem.build.model, *problem.program, *vsrc, problem.check);
  }
  BisectSummary s = bisect(*checker, problem.Q, options, vchecker.get(), stop, progress);
  describe_critical_scenario(problem, s);
  return s;
}

void describe_critical_scenario(const Problem& problem, BisectSummary& s) {
  if (s.status != BisectStatus::kOk || s.critical_scenario < 0) return;
  const auto checker = problem.make_checker();
  s.disturbance = disturbance_size(problem, s.critical_scenario, s.mu_star);
  s.metrics = simulate_metrics(*checker, sim::LaneJob{s.critical_scenario, s.mu_star});
}

CriticalResponse critical_response(const Problem& problem, const BisectSummary& s, const BisectOptions& options) {
  CriticalResponse c;
  const bool critical = s.critical_scenario >= 0;
  c.scenario = critical ? s.critical_scenario : 0;
  c.mu = critical ? s.mu_star : (s.status == BisectStatus::kInfeasibleAtZero ? 0.0 : options.mu_max);
  const auto checker = problem.make_checker();
  c.response = simulate_trajectory(*checker, sim::LaneJob{c.scenario, c.mu});
  return c;
}

}  // namespace nadir::engine
