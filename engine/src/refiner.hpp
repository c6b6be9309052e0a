#pragma once
// Internal: the threshold search of one falsifying scenario and the refinements of a bisection in
// progress (the search itself is described in nadir/engine/bisect.hpp). bisect.cpp runs the
// falsification pass; this file holds what happens to a scenario once it was found infeasible:
// its bracket on the grid, the probes of each level (secant or octasection), and the Refiner,
// which advances every open bracket one level per check and keeps what the answer needs.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "grid.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/check.hpp"

namespace nadir::engine::detail {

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
  std::vector<double> sub_lo_rho;  // every named sub-formula's ρ at lo (empty: not known)
  bool done() const { return hi - lo <= 1; }
};

// ρ − ε of the undisturbed system, for the spec and for each named sub-formula.
struct AtZero {
  double g = 0.0;
  std::vector<double> sub;
  double eps = 0.0;  // ε (sub-formula values measured later are shifted by it too)
};

/// Octasection: the 7 points dividing the bracket into eighths (refiner.cpp).
void octasection_probes(const Bracket& b, std::vector<long long>& out);

/// Where ρ(μ) − ε crosses 0 inside the bracket (NaN when the ends say nothing usable; refiner.cpp).
double estimate(const Bracket& b, const AtZero& z);

/// The probes of one level of the secant refinement, ascending and distinct (refiner.cpp).
void secant_probes(const Bracket& b, const AtZero& z, int k, std::vector<long long>& out);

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

  // True when every open bracket is narrow: its lo was found feasible (its check ran to the end)
  // and hi − lo ≤ hi / kTightRatio. bound() is then within that ratio of thresholds the search
  // keeps, so a round checked there finds few scenarios infeasible that the finished search
  // would not have refined (not so while a bracket is as wide as the first scenario's, from
  // [0, μ_max], or a new falsifier's [0, μ̂]).
  bool tight() const {
    for (const Open& o : open_)
      if (o.b.lo <= 0 || (o.b.hi - o.b.lo) * kTightRatio > o.b.hi) return false;
    return true;
  }

  // The keep-th smallest upper bound known on the kept thresholds: of the `kept` ones and hi − 1
  // of every open bracket (T ≤ hi − 1); grid.top when fewer than `keep` are known. A scenario
  // after all these that is feasible there cannot be among the `keep` smallest (T, scenario).
  long long bound(const Kept& kept, std::size_t keep) {
    bound_ = kept;
    for (const Open& o : open_) bound_.emplace_back(o.b.hi - 1, o.b.scenario);
    if (bound_.size() < keep) return grid_.top;
    std::nth_element(bound_.begin(), bound_.begin() + static_cast<long>(keep - 1), bound_.end());
    return bound_[keep - 1].first;
  }

  // Appends one level's probes of every open bracket to `jobs`, about `lanes` of them in all (at
  // least 7 per bracket). With `kept` (the falsification
  // pass; not --all), a secant refinement first stops once its scenario cannot be among the
  // `keep` smallest thresholds: (lo, i) above the keep-th smallest of the upper bounds known on
  // (T, scenario) — kept thresholds and hi − 1 of every open bracket (T ≥ lo, T ≤ hi − 1).
  void probes(const Kept* kept, std::size_t keep, std::vector<sim::LaneJob>& jobs, int lanes) {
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
                      : std::max(7, lanes / std::max(1, static_cast<int>(open_.size())));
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
        b.sub_lo_rho = r.subformula_rho;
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
  static constexpr long long kTightRatio = 64;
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

/// After an interruption: the number N of leading scenarios whose answer is known (refiner.cpp).
long completed_prefix(long start, const Refiner& refiner);

}  // namespace nadir::engine::detail
