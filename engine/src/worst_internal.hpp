#pragma once
// Internal to the worst-case engine (certificate.cpp, falsifier.cpp): a structural evaluator of
// the compiled spec over arbitrary per-predicate values with provenance, and the decomposition of
// every predicate into linear terms of the Euler state.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "nadir/engine/problem.hpp"
#include "nadir/engine/worst.hpp"
#include "nadir/sim/impulse.hpp"
#include "nadir/stl/program_view.hpp"

namespace nadir::engine::detail {

/// A robustness value and the predicate value it came from (tag −1: a constant or an empty window).
struct Tagged {
  double v = 0.0;
  std::int64_t tag = -1;
};

/// Evaluates ρ(Ψ, 0) of a ProgramView from predicate values supplied per node and sample, with
/// the program's semantics (windows clipped at `last`, the last sample). Because every operator
/// of the NNF DAG is monotone, lower bounds of the predicate values give a lower bound of ρ.
/// always/eventually by monotone deques, until/release through the identities
///   φ U[0,b] ψ = min(F[0,b] ψ, U∞),  U∞(t) = max(ψ(t), min(φ(t), U∞(t+1))),
///   φ R[0,b] ψ = max(G[0,b] ψ, R∞),  R∞(t) = min(ψ(t), max(φ(t), R∞(t+1))),
/// (U∞ over all i up to the end of the kids' ranges, a superset of [0, b]), O(n) per node.
class DagEval {
 public:
  DagEval(const stl::ProgramView& view, long last);
  const stl::ProgramView& view() const { return view_; }
  long last() const { return last_; }
  /// Needed sample range of node i for ρ(Ψ, 0) of the spec root alone, clipped at last; empty
  /// (lo > hi) for nodes the root does not read.
  long lo(int i) const { return lo_[static_cast<std::size_t>(i)]; }
  long hi(int i) const { return hi_[static_cast<std::size_t>(i)]; }
  bool live(int i) const { return lo(i) <= hi(i); }
  /// Only predicates, constants, `and` and `always` are read: ρ is the minimum of predicate values.
  bool min_only() const { return min_only_; }
  /// Named sub-formula owning node i (nearest named ancestor on some path from the root), −1 none.
  int owner(int i) const { return owner_[static_cast<std::size_t>(i)]; }
  /// Temporal and `or` operators that a lower-bound propagation strengthens (text per operator).
  std::vector<std::string> strengthened() const;

  using Fill = std::function<void(int node, long lo, long hi, Tagged* out)>;
  /// ρ(Ψ, 0) from fill(node, lo, hi, out) giving out[t − lo] for every live predicate node.
  Tagged run(const Fill& fill) const;

 private:
  const stl::ProgramView& view_;
  long last_;
  std::vector<long> lo_, hi_;
  std::vector<int> owner_;
  bool min_only_ = true;
};

/// c + a_f·f_g + a_r·rocof_g + a_z·zmax of one predicate (coefficients summed per signal).
struct PredForm {
  double c = 0.0, af = 0.0, ar = 0.0, az = 0.0;
};
PredForm pred_form(const stl::ViewPredicate& p, const std::vector<std::string>& signal_names);

/// The linear output a_f·(f_g − 50) + a_r·rocof_g + s_z·C_z,ℓ·x at sample k, as
/// r0·x_{k'} + r1·x_{k'+1}: k' = k normally; at the last sample N with a_r ≠ 0 (rocof there is the
/// backward difference) k' = N − 1 (`end`). line < 0: no z term.
sim::OutputFunctional make_functional(const sim::LureModel& md, double dt, int g, double af, double ar,
                                      int line, double sz, bool end);

/// Impulse-response options of the problem's discrete model: its Δt, hold and channels, and for
/// exp-euler its Φ, Γ_v, Γ_u (computed here once); the Euler recursion otherwise. `stop` is
/// polled by the recursions (core::Interrupted).
sim::ImpulseOptions impulse_options(const Problem& pb, int max_checkpoints,
                                    const std::atomic<bool>* stop = nullptr);

/// One linear term of a predicate: value(k) = c0 + mult·F(k'), F = functionals[functional].
struct Term {
  int functional = -1;  ///< −1: constant term (no signal)
  double mult = 1.0;
  double c0 = 0.0;
  int line = -1;        ///< zmax line of the term, −1 none
};
struct Functional {
  sim::OutputFunctional f;  ///< canonical: largest |entry| is +1
  bool end = false;
  long klo = 0, khi = -1;   ///< representation samples k' needed
  sim::ImpulseBounds bounds;
};
/// A predicate node's terms for one instance: main (k < N, or every k without rocof) and end (k = N).
struct PredTerms {
  std::vector<Term> main, end;
  bool use_end = false;     ///< a_r ≠ 0: sample N uses `end`
};

/// Every live predicate of the spec split into linear terms (pred value ≥ min over terms, with
/// equality for the linear model when no zmax has a positive coefficient), with the ℓ1 gains.
struct TermSet {
  std::vector<Functional> functionals;
  std::vector<std::vector<PredTerms>> terms;  ///< [node][instance], empty for non-predicate nodes
  std::vector<std::string> strengthened;      ///< predicates with zmax bounded below by 0
  int max_terms = 1;                          ///< largest main + end count (tag packing)
  int instances = 1;
};
TermSet build_terms(const Problem& pb, const DagEval& dag, int checkpoints, const std::atomic<bool>* stop = nullptr);

/// Tag packing: (k, node, sub) ↔ one integer.
struct TagCodec {
  long nodes = 1;
  long subs = 1;
  std::int64_t pack(long k, int node, int sub) const { return (static_cast<std::int64_t>(k) * nodes + node) * subs + sub; }
  void unpack(std::int64_t tag, long& k, int& node, int& sub) const {
    sub = static_cast<int>(tag % subs);
    node = static_cast<int>((tag / subs) % nodes);
    k = static_cast<long>(tag / subs / nodes);
  }
};

/// The text of a predicate: "c + w·signal … >= 0".
std::string predicate_text(const stl::ViewPredicate& p, const std::vector<std::string>& signal_names);

/// A linear-model worst case of one term: μ at which it alone reaches ε, and its sign pattern data.
struct LinearCandidate {
  double mu = 0.0;
  int node = -1, instance = 0, sub = 0;
  long k = 0;  ///< predicate sample
};
/// The tightest term per (predicate node, instance), sorted by μ (ties: node, instance order).
std::vector<LinearCandidate> linear_candidates(const Problem& pb, const DagEval& dag, const TermSet& ts);

/// The term (main or end list) behind a tag's sub index.
const Term& term_of(const TermSet& ts, int node, int instance, int sub);

}  // namespace nadir::engine::detail
