// Pointwise nodes: predicates (affine in the signals) and and/or of pointwise kids, evaluated at
// the current sample for every column with the vectorised lane kernels.
#include <algorithm>

#include "monitor_impl.hpp"
#include "monitor_kernels.hpp"

namespace nadir::stl {
using namespace detail;

// Keeps sample k of the lagged signals (before the predicates of push k read their past).
void BatchMonitor::Impl::record(const double* data, long stride, int active, long k) {
  const std::size_t nj = hist_signal.size();
  const std::size_t slot = static_cast<std::size_t>(k % (d->max_lag + 1));
  for (std::size_t j = 0; j < nj; ++j)
    for (int g = 0; g < G; ++g)
      std::copy_n(data + (static_cast<long>(hist_signal[j]) * G + g) * stride, active,
                  hist.begin() + static_cast<long>(((slot * nj + j) * static_cast<std::size_t>(G) +
                                                    static_cast<std::size_t>(g)) *
                                                   static_cast<std::size_t>(lanes)));
}

void BatchMonitor::Impl::pointwise(int i, const double* data, long stride, int active) {
  const Node& n = node(i);
  NodeState& s = state(i);
  if (n.op == Op::kConst) return;
  if (n.op == Op::kPred) {
    const Linear& L = d->preds[static_cast<std::size_t>(n.pred)];
    const std::size_t terms = L.sig.size();
    const double c = L.c;
    // One run over all instances when the caller's rows are laid out like ours.
    const bool whole = active == lanes && stride == lanes;
    for (int g = 0; g < (whole ? 1 : G); ++g) {
      double* __restrict o = s.out.data() + static_cast<std::size_t>(g) * lanes;
      const int len = whole ? static_cast<int>(cols) : active;
      if (terms == 0) {
        for (int l = 0; l < len; ++l) o[l] = c;
        continue;
      }
      // r = c + w0·x0 + w1·x1 + …, in this order (as the offline evaluator). A lagged term reads
      // the history (laid out like our columns: stride `lanes`, so `whole` holds for it too).
      auto x = [&](std::size_t t) -> const double* {
        if (L.lag[t] == 0) return data + (static_cast<long>(L.sig[t]) * G + g) * stride;
        const long at = L.lag[t] > now ? 0 : now - L.lag[t];
        const std::size_t slot = static_cast<std::size_t>(at % (d->max_lag + 1));
        const std::size_t j = static_cast<std::size_t>(hist_of[static_cast<std::size_t>(L.sig[t])]);
        return hist.data() + ((slot * hist_signal.size() + j) * static_cast<std::size_t>(G) +
                              static_cast<std::size_t>(g)) *
                                 static_cast<std::size_t>(lanes);
      };
      if (terms == 1) {
        k_affine_nan(o, x(0), c, L.w[0], len);
      } else {
        k_affine(o, x(0), c, L.w[0], len);
        for (std::size_t t = 1; t + 1 < terms; ++t) k_affine_add(o, x(t), L.w[t], len);
        k_affine_add_nan(o, x(terms - 1), L.w[terms - 1], len);
      }
    }
    return;
  }
  // and/or of pointwise kids
  const bool is_min = n.op == Op::kAnd;
  runs(active, [&](long c0, int len) {
    double* o = s.out.data() + c0;
    const double* a = state(n.kids[0].node).out.data() + c0;
    const double* b1 = state(n.kids[1].node).out.data() + c0;
    if (is_min) {
      k_min2(o, a, b1, len);
    } else {
      k_max2(o, a, b1, len);
    }
    for (std::size_t k = 2; k < n.kids.size(); ++k) {
      const double* b = state(n.kids[k].node).out.data() + c0;
      if (is_min) {
        k_min(o, b, len);
      } else {
        k_max(o, b, len);
      }
    }
  });
}

}  // namespace nadir::stl
