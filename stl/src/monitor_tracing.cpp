// Decision tracing (query time, one column): which named sub-formula, instance and sample decide
// a lane, followed from the root along the bound that decides.
#include "monitor_impl.hpp"

#include <algorithm>
#include <cmath>

namespace nadir::stl {
using namespace detail;

namespace {

// Ties at rounding level are resolved to the first instance (or child): a value within
// 1e-9·max(1, |best|) of the extremum counts as attaining it, so that which generator or
// requirement is named does not depend on the CPU's last bit (FMA contraction, vector width,
// another libm). ρ itself stays the exact extremum. 1e-9 is far above the rounding of a few
// thousand Euler steps (~1e-13 relative) and far below any margin an engineer reads (≥ 1e-6).
bool ties(double x, double best) {
  if (x == best || (std::isnan(x) && std::isnan(best))) return true;
  if (!std::isfinite(best) || !std::isfinite(x)) return false;
  return std::abs(x - best) <= 1e-9 * std::max(1.0, std::abs(best));
}

}  // namespace

// Follows the bound `upper` of node i down to where it comes from. Returns the sample and sets
// `named` to the outermost named node on the path.
long BatchMonitor::Impl::trace(int i, bool upper, long col, int& named) const {
  const Node& n = node(i);
  if (named < 0 && n.named >= 0) named = n.named;
  const NodeState& s = state(i);
  const std::size_t c = static_cast<std::size_t>(col);
  auto kid_named = [&](int kid) {
    if (named < 0 && node(kid).named >= 0) named = node(kid).named;
  };
  switch (n.op) {
    case Op::kAlways:
    case Op::kEventually: {
      const bool is_min = n.op == Op::kAlways;
      if (n.mirror) {
        if (mirror_absent(i)) return -1;
        return trace(n.kids[0].node, upper, col, named);
      }
      kid_named(n.kids[0].node);
      if (upper == is_min || complete(i)) return s.acc_o[c];
      return -1;
    }
    case Op::kUntil:
    case Op::kRelease: {
      const bool u = n.op == Op::kUntil;
      kid_named(n.kids[1].node);
      if (upper != u || complete(i)) return s.acc_o[c];
      const double a = s.acc[c], p = s.pm[c];
      const bool pm_wins = u ? p > a : p < a;
      return pm_wins ? s.pm_o[c] : s.acc_o[c];
    }
    default: {
      // The extremum over the children, then the first child that ties with it (see ties()).
      const bool is_min = n.op == Op::kAnd;
      auto value = [&](std::size_t k) {
        const View v = kid_view(i, k, upper);
        return v.v ? v.v[col] : v.u;
      };
      double bv = value(0);
      for (std::size_t k = 1; k < n.kids.size(); ++k) {
        const double x = value(k);
        if (is_min ? x < bv : x > bv) bv = x;
      }
      std::size_t best = 0;
      while (best + 1 < n.kids.size() && !ties(value(best), bv)) ++best;
      if (s.kid_slot[best] >= 0) {
        kid_named(n.kids[best].node);
        const int sl = s.kid_slot[best];
        return slot_known(sl) ? slots[static_cast<std::size_t>(sl)].o[c] : -1;
      }
      return trace(n.kids[best].node, upper, col, named);
    }
  }
}

Decision BatchMonitor::decision(int lane) const {
  Decision dec;
  const bool use_upper = upper(lane) < detail::kInf;
  const auto v = impl_->probe_view(0, use_upper);
  // ρ is the exact minimum over the instances; the instance named is the first that ties with it
  // (see ties()).
  auto value = [&](int g) { return v.v ? v.v[static_cast<std::size_t>(g) * lanes_ + lane] : v.u; };
  double bv = value(0);
  for (int g = 1; g < instances_; ++g) bv = std::min(bv, value(g));
  int best = 0;
  while (best + 1 < instances_ && !ties(value(best), bv)) ++best;
  dec.instance = best;
  dec.rho = bv;
  const long col = static_cast<long>(best) * lanes_ + lane;
  int named = -1;
  const int root = impl_->probe_node[0];
  const int root_slot = impl_->probe_slot[0];
  if (root_slot >= 0) {
    named = impl_->node(root).named;
    dec.sample = impl_->slot_known(root_slot)
                     ? impl_->slots[static_cast<std::size_t>(root_slot)].o[static_cast<std::size_t>(col)]
                     : -1;
  } else {
    dec.sample = impl_->trace(root, use_upper, col, named);
  }
  dec.subformula = named;
  return dec;
}

}  // namespace nadir::stl
