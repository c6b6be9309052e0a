// and/or of temporal nodes: a single-time and/or holds the interval of its kids' intervals
// (folded incrementally where monotonicity allows); a range and/or combines its kids' streams,
// aligned by the delay rings, at each time it is needed.
#include <algorithm>

#include "monitor_impl.hpp"
#include "monitor_kernels.hpp"

namespace nadir::stl {
using namespace detail;

// Did kid k of single-time and/or i change at the current push?
bool BatchMonitor::Impl::kid_changed(int i, std::size_t k) const {
  const NodeState& s = state(i);
  if (s.kid_slot[k] >= 0) return slots[static_cast<std::size_t>(s.kid_slot[k])].write_push == now;
  const NodeState& ks = state(node(i).kids[k].node);
  return now >= ks.change_begin && now <= ks.change_end;
}

// Interval of a single-time and/or from its kids' intervals. The side that moves the same way
// as the connective (and: U, which only decreases; or: L, which only increases — more data only
// tightens a monotone evaluation) is folded incrementally with the kids that changed, unless
// `full`; the other side is recomputed (it is usually dominated by an unfinished kid: uniform).
void BatchMonitor::Impl::bool_bounds(int i, int active, bool full) {
  const Node& n = node(i);
  NodeState& s = state(i);
  const bool is_min = n.op == Op::kAnd;
  for (int side = 0; side < 2; ++side) {
    const bool upper = side == 1;
    if (!full && upper == is_min && incremental_side(i, active, upper)) continue;
    double uni = is_min ? kInf : -kInf;  // combination of the uniform kids
    const double* arrs[64];
    std::size_t na = 0;
    bool overflow = false;
    for (std::size_t k = 0; k < n.kids.size(); ++k) {
      const View v = kid_view(i, k, upper);
      if (v.v == nullptr) {
        uni = is_min ? std::min(uni, v.u) : std::max(uni, v.u);
      } else if (na < 64) {
        arrs[na++] = v.v;
      } else {
        overflow = true;
      }
    }
    std::vector<double>& out = upper ? s.U : s.L;
    bool& out_uni = upper ? s.U_uni : s.L_uni;
    double& out_u = upper ? s.U_u : s.L_u;
    const bool dominated = is_min ? uni == -kInf : uni == kInf;
    if (na == 0 || dominated) {
      out_uni = true;
      out_u = uni;
      continue;
    }
    out_uni = false;
    runs(active, [&](long c0, int len) {
      double* o = out.data() + c0;
      std::copy_n(arrs[0] + c0, len, o);
      for (std::size_t a = 1; a < na; ++a) {
        if (is_min) {
          k_min(o, arrs[a] + c0, len);
        } else {
          k_max(o, arrs[a] + c0, len);
        }
      }
      if (uni != (is_min ? kInf : -kInf))  // a finite uniform kid (not produced today)
        for (int l = 0; l < len; ++l) o[l] = is_min ? std::min(o[l], uni) : std::max(o[l], uni);
    });
    if (overflow) {  // more than 64 array kids: fold the rest one by one (rare)
      for (std::size_t k = 0; k < n.kids.size(); ++k) {
        const View v = kid_view(i, k, upper);
        if (!v.v) continue;
        for (long c = 0; c < cols; ++c)
          out[static_cast<std::size_t>(c)] = is_min ? std::min(out[c], v.v[c]) : std::max(out[c], v.v[c]);
      }
    }
  }
}

// Folds the kids that changed into the side of single-time and/or i that moves with the
// connective. Returns false when a full recomputation is needed instead.
bool BatchMonitor::Impl::incremental_side(int i, int active, bool upper) {
  const Node& n = node(i);
  NodeState& s = state(i);
  const bool is_min = n.op == Op::kAnd;
  std::vector<double>& out = upper ? s.U : s.L;
  bool& out_uni = upper ? s.U_uni : s.L_uni;
  double& out_u = upper ? s.U_u : s.L_u;
  const double dominating = is_min ? -kInf : kInf;
  if (out_uni && out_u == dominating) return true;  // stays dominated
  if (out_uni && out_u != -dominating) return false;
  for (std::size_t k = 0; k < n.kids.size(); ++k) {
    if (!kid_changed(i, k)) continue;
    const View v = kid_view(i, k, upper);
    if (v.v == nullptr) {
      if (v.u == dominating) {
        out_uni = true;
        out_u = dominating;
        return true;
      }
      if (v.u != -dominating) return false;  // a finite uniform: recompute
      continue;                               // the identity: no change
    }
    runs(active, [&](long c0, int len) {
      if (out_uni) {
        std::copy_n(v.v + c0, len, out.data() + c0);
      } else if (is_min) {
        k_min(out.data() + c0, v.v + c0, len);
      } else {
        k_max(out.data() + c0, v.v + c0, len);
      }
    });
    out_uni = false;
  }
  return true;
}

// Range and/or: the value at time t = k − h of the kids' aligned streams; the origin is that of
// the kid that decides (the first one on ties).
void BatchMonitor::Impl::range_bool(int i, int active, long k) {
  const Node& n = node(i);
  NodeState& s = state(i);
  const long t = k - n.h;
  if (absent(t)) return;
  const bool is_min = n.op == Op::kAnd;
  for (std::size_t kk = 0; kk < n.kids.size(); ++kk) {
    const KidOut ko = kid_out(i, kk, k);
    each_column(active, [&](long c) {
      const double v = ko.v[c];
      const long o = ko.o ? ko.o[c] : ko.o_scalar;
      if (kk == 0 || (is_min ? v < s.out[c] : v > s.out[c])) {
        s.out[c] = v;
        s.oorg[c] = o;
      }
    });
  }
}

}  // namespace nadir::stl
