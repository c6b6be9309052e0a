// The push schedule: which nodes work at push k (it changes only at a few boundary pushes),
// feeding delay rings and slots, and the flush past the end of a truncated signal, which visits
// only the pushes where some node still has a value to compute.
#include <algorithm>

#include "monitor_impl.hpp"

namespace nadir::stl {
using namespace detail;

void BatchMonitor::Impl::build_schedule() {
  const std::size_t nn = st.size();
  visit_begin.assign(nn, 0);
  visit_end.assign(nn, -1);
  for (std::size_t i = 0; i < nn; ++i) {
    const Node& n = d->nodes[i];
    const NodeState& s = st[i];
    long b = s.work_begin, e = s.work_end;
    if (!s.rings_out.empty() || !s.slots_out.empty()) {
      const bool pw = n.kind == Kind::kPointwise;
      const long eb = pw ? n.lo : n.lo + n.h, ee = pw ? n.hi : n.hi + n.h;
      if (e < b) {
        b = eb;
        e = ee;
      } else {
        b = std::min(b, eb);
        e = std::max(e, ee);
      }
    }
    visit_begin[i] = b;
    visit_end[i] = e;
    if (e >= b) {
      boundaries.push_back(b);
      boundaries.push_back(e + 1);
    }
  }
  std::sort(boundaries.begin(), boundaries.end());
  boundaries.erase(std::unique(boundaries.begin(), boundaries.end()), boundaries.end());
  active_nodes.reserve(nn);
  flush_runs.reserve(2 * nn + 1);
}

void BatchMonitor::Impl::reschedule(long k) {
  active_nodes.clear();
  for (std::size_t i = 0; i < st.size(); ++i)
    if (k >= visit_begin[i] && k <= visit_end[i]) active_nodes.push_back(static_cast<int>(i));
  while (next_boundary < boundaries.size() && boundaries[next_boundary] <= k) ++next_boundary;
}

void BatchMonitor::Impl::push(const double* data, long stride, int active, long k) {
  now = k;
  if (data && !hist_signal.empty()) record(data, stride, active, k);
  if (k == 0 || (next_boundary < boundaries.size() && k >= boundaries[next_boundary])) {
    if (k == 0) next_boundary = 0;
    reschedule(k);
  }
  for (const int i : active_nodes) {
    const Node& n = node(i);
    const NodeState& s = state(i);
    if (k >= s.work_begin && k <= s.work_end) {
      const bool window = n.op == Op::kAlways || n.op == Op::kEventually;
      const bool until = n.op == Op::kUntil || n.op == Op::kRelease;
      switch (n.kind) {
        case Kind::kPointwise:
          if (data) pointwise(i, data, stride, active);
          break;
        case Kind::kSingle:
          if (window) single_window(i, active, k);
          else if (until) single_until(i, active, k);
          else bool_bounds(i, active, k == s.change_begin);
          break;
        case Kind::kRange:
          if (window) range_window(i, active, k);
          else if (until) range_until(i, active, k);
          else range_bool(i, active, k);
          break;
      }
    }
    if (!s.rings_out.empty() || !s.slots_out.empty()) feed(i, active, k);
  }
  const NodeState* rs = probe_slot[0] >= 0 ? nullptr : &state(probe_node[0]);
  const bool root_changes =
      rs ? (k >= rs->change_begin && k <= rs->change_end)
         : k == slots[static_cast<std::size_t>(probe_slot[0])].write_push;
  if (root_changes) root_dirty = true;
}

// Rings and slots fed by node i at push k (after i has computed its output).
void BatchMonitor::Impl::feed(int i, int active, long k) {
  const Node& n = node(i);
  NodeState& s = state(i);
  const bool pw = n.kind == Kind::kPointwise;
  const long emit_begin = pw ? n.lo : n.lo + n.h, emit_end = pw ? n.hi : n.hi + n.h;
  if (k < emit_begin || k > emit_end) return;
  if (absent(pw ? k : k - n.h)) return;  // nothing is computed for a time past the end
  for (int ri : s.rings_out) {
    Ring& r = rings[static_cast<std::size_t>(ri)];
    const std::size_t off = static_cast<std::size_t>((k % (r.delay + 1)) * cols);
    for (int g = 0; g < G; ++g) {
      const std::size_t c0 = static_cast<std::size_t>(g) * lanes;
      std::copy_n(s.out.data() + c0, active, r.v.data() + off + c0);
      if (!pw) std::copy_n(s.oorg.data() + c0, active, r.o.data() + off + c0);
    }
  }
  for (int si : s.slots_out) {
    Slot& sl = slots[static_cast<std::size_t>(si)];
    if (k != sl.write_push || absent(sl.t0)) continue;
    for (int g = 0; g < G; ++g) {
      const std::size_t c0 = static_cast<std::size_t>(g) * lanes;
      std::copy_n(s.out.data() + c0, active, sl.v.data() + c0);
      if (pw) {
        std::fill_n(sl.o.data() + c0, active, k);
      } else {
        std::copy_n(s.oorg.data() + c0, active, sl.o.data() + c0);
      }
    }
  }
}

// End of a signal of N samples shorter than the spec's horizon: the pipeline continues with every
// time ≥ N absent until the last range node has emitted its last real time. Only the pushes where
// some node consumes a real value or emits one are run (a window of 30 min after a 100 s signal
// is ~360 000 pushes, nearly all of them empty); a skipped push would have done nothing.
void BatchMonitor::Impl::flush(long N, int active) {
  n_end = N;
  flush_runs.clear();
  auto add = [&](long b, long e) {
    b = std::max(b, N);
    if (e >= b) flush_runs.emplace_back(b, e);
  };
  for (std::size_t i = 0; i < st.size(); ++i) {
    const Node& n = d->nodes[i];
    const NodeState& s = st[i];
    const bool window = n.op == Op::kAlways || n.op == Op::kEventually;
    const bool until = n.op == Op::kUntil || n.op == Op::kRelease;
    const long last_real = std::min(n.hi, N - 1);  // last time this node computes
    if (n.kind == Kind::kRange) {
      if (window) {
        const long hk = node(n.kids[0].node).h;
        add(s.work_begin, std::min(s.work_end, N - 1 + hk));  // real kid values still arriving
        add(n.lo + n.h, last_real + n.h);                      // emissions of real times
      } else if (until) {
        add(s.work_begin, std::min(s.work_end, last_real + n.h));  // every step of its blocks
      } else {
        add(n.lo + n.h, last_real + n.h);
      }
    } else if (n.kind == Kind::kSingle && !n.mirror) {
      if (window) add(s.work_begin, std::min(s.work_end, N - 1 + node(n.kids[0].node).h));
      else if (until) add(s.work_begin, std::min(s.work_end, N + n.align));
      // and/or change only when a kid does: covered by the kids' pushes.
    }
  }
  std::sort(flush_runs.begin(), flush_runs.end());
  long done = N - 1;  // last push run
  for (const auto& [b, e] : flush_runs) {
    for (long k = std::max(b, done + 1); k <= e; ++k) push(nullptr, 0, active, k);
    done = std::max(done, e);
  }
}

}  // namespace nadir::stl
