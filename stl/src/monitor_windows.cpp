// always / eventually. Needed at a single time: a running min / max with its origin per column
// (vectorised). Needed on a range of times: a sliding-window min / max per column with a monotone
// deque, O(1) amortised per sample, so nested windows (eventually[a,b] always[c,d], the paper's
// ψ3 and ψ4) cost O(1) per sample too.
#include <algorithm>

#include "monitor_impl.hpp"
#include "monitor_kernels.hpp"

namespace nadir::stl {
using namespace detail;

void BatchMonitor::Impl::single_window(int i, int active, long k) {
  const Node& n = node(i);
  NodeState& s = state(i);
  if (n.mirror) return;
  const long j = k - node(n.kids[0].node).h;  // kid time
  if (absent(j)) return;
  const KidOut ko = kid_out(i, 0, k);
  const bool is_min = n.op == Op::kAlways;
  runs(active, [&](long c0, int len) {
    double* __restrict acc = s.acc.data() + c0;
    long* __restrict ao = s.acc_o.data() + c0;
    const double* __restrict v = ko.v + c0;
    if (ko.o == nullptr) {
      if (is_min) {
        k_fold_min(acc, ao, v, ko.o_scalar, len);
      } else {
        k_fold_max(acc, ao, v, ko.o_scalar, len);
      }
    } else {
      const long* __restrict vo = ko.o + c0;
      for (int l = 0; l < len; ++l) {
        const bool m = is_min ? v[l] < acc[l] : v[l] > acc[l];
        acc[l] = m ? v[l] : acc[l];
        ao[l] = m ? vo[l] : ao[l];
      }
    }
  });
}

// Doubles the deque's entries per column, up to the window's length (every column: they share
// one stride), keeping each column's entries in order from the start of its new ring. At most
// log2(window) times in the life of a monitor, which serves every block of its worker.
void BatchMonitor::Impl::grow_deque(Deque& q) {
  const long cap = q.cap, ncap = std::min(2 * cap, q.cap_max);
  const std::size_t cells = static_cast<std::size_t>(cols) * static_cast<std::size_t>(ncap);
  Buffer<double> v;
  Buffer<long> t_last, x;
  v.allocate(cells);
  t_last.allocate(cells);
  x.allocate(cells);
  for (long c = 0; c < cols; ++c) {
    const long head = q.head[c], size = q.size[c];
    for (long e = 0; e < size; ++e) {
      long from = head + e;
      if (from >= cap) from -= cap;
      from += c * cap;
      const long to = c * ncap + e;
      v[to] = q.v[from];
      t_last[to] = q.t_last[from];
      x[to] = q.x[from];
    }
    q.head[c] = 0;
  }
  q.v = std::move(v);
  q.t_last = std::move(t_last);
  q.x = std::move(x);
  q.cap = ncap;
}

// Push k brings kid time j = k − h(kid) into the window and emits the value at time t = j − b
// (window [t + a, t + b]) once t is needed. Entries older than the window leave at the front; a
// new value removes the entries it dominates at the back (it is as extreme and stays longer);
// older equal values stay, so the earliest sample wins ties. A run of equal values of a pointwise
// kid at consecutive samples is one entry (a constant signal keeps one entry, not one per sample).
void BatchMonitor::Impl::range_window(int i, int active, long k) {
  const Node& n = node(i);
  NodeState& s = state(i);
  Deque& q = s.dq;
  const bool is_min = n.op == Op::kAlways;
  const bool kid_pw = node(n.kids[0].node).kind == Kind::kPointwise;
  const long j = k - node(n.kids[0].node).h;  // kid time entering the window
  const long t = j - n.b;                      // time emitted (window [t+a, t+b])
  const long first = t + n.a;
  const bool add = !absent(j);
  const bool emit = t >= n.lo && t <= n.hi && !absent(t);
  if (!add && !emit) return;  // the flush past the end: entries leave lazily at the next emit
  const KidOut ko = kid_out(i, 0, k);
  const double identity = is_min ? kInf : -kInf;
  for (int g = 0; g < G; ++g) {
    const long c0 = static_cast<long>(g) * lanes;
    for (long c = c0; c < c0 + active; ++c) {
      long head = q.head[c], size = q.size[c];
      long cap = q.cap;
      double* dv = q.v.data() + c * cap;
      long* dt = q.t_last.data() + c * cap;
      long* dx = q.x.data() + c * cap;
      while (size > 0 && dt[head] < first) {
        head = head + 1 == cap ? 0 : head + 1;
        --size;
      }
      if (add) {
        const double v = ko.v[c];
        const long o = ko.o ? ko.o[c] : ko.o_scalar;
        long back = head + size - 1;  // index of the last entry (when size > 0)
        if (back >= cap) back -= cap;
        while (size > 0 && (is_min ? dv[back] > v : dv[back] < v)) {
          --size;
          back = back == 0 ? cap - 1 : back - 1;
        }
        if (size > 0 && dv[back] == v && (kid_pw ? dt[back] == j - 1 : dx[back] == o)) {
          dt[back] = j;  // the run goes on
        } else {
          if (size == cap) {
            q.head[c] = head;
            q.size[c] = size;
            grow_deque(q);
            head = 0;
            cap = q.cap;
            dv = q.v.data() + c * cap;
            dt = q.t_last.data() + c * cap;
            dx = q.x.data() + c * cap;
          }
          long pos = head + size;
          if (pos >= cap) pos -= cap;
          dv[pos] = v;
          dt[pos] = j;
          dx[pos] = kid_pw ? j : o;
          ++size;
        }
      }
      q.head[c] = head;
      q.size[c] = size;
      if (emit) {
        if (size > 0) {
          s.out[c] = dv[head];
          // A pointwise run's earliest sample in the window; otherwise the kid's origin.
          s.oorg[c] = kid_pw ? std::max(dx[head], first) : dx[head];
        } else {
          s.out[c] = identity;
          s.oorg[c] = -1;
        }
      }
    }
  }
}

}  // namespace nadir::stl
