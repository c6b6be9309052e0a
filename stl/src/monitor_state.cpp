// Monitor state: interval views of single-time nodes, kid streams through delay rings, reset,
// the root bounds, lane moves and the bytes held.
#include <algorithm>

#include "monitor_impl.hpp"
#include "monitor_kernels.hpp"

namespace nadir::stl {
using namespace detail;

std::size_t BatchMonitor::Impl::bytes() const {
  std::size_t b = 0;
  auto add = [&](const auto& v) { b += v.size() * sizeof(v[0]); };
  for (const auto& s : st) {
    for (const auto* v : {&s.out, &s.acc, &s.pm, &s.bnd, &s.L, &s.U, &s.C}) add(*v);
    for (const auto* v : {&s.oorg, &s.acc_o, &s.pm_o, &s.dq.head, &s.dq.size, &s.C_o}) add(*v);
    add(s.dq.v);
    add(s.dq.t_last);
    add(s.dq.x);
    for (const auto* v : {&s.bpsi, &s.bphi, &s.A, &s.S}) add(*v);
    for (const auto* v : {&s.bpsi_o, &s.bphi_o, &s.A_o, &s.S_o}) add(*v);
  }
  for (const auto& r : rings) {
    add(r.v);
    add(r.o);
  }
  for (const auto& s : slots) {
    add(s.v);
    add(s.o);
  }
  add(hist);
  return b;
}

// ---------------- reset ----------------
// Clears what a block reads before it writes: accumulators, deque heads and sizes. Window
// buffers, rings and slots are written before they are read, so they are left as they are.
void BatchMonitor::Impl::reset(int active) {
  now = -1;
  n_end = -1;
  finished = false;
  next_boundary = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const Node& n = d->nodes[i];
    NodeState& s = st[i];
    auto fill = [&](std::vector<double>& v, double x) {
      for (int g = 0; g < G; ++g) std::fill_n(v.begin() + static_cast<long>(g) * lanes, active, x);
    };
    auto filll = [&](std::vector<long>& v, long x) {
      for (int g = 0; g < G; ++g) std::fill_n(v.begin() + static_cast<long>(g) * lanes, active, x);
    };
    if (n.op == Op::kConst) fill(s.out, n.value);  // constant for ever
    if (n.kind == Kind::kSingle) {
      if ((n.op == Op::kAlways || n.op == Op::kEventually) && !n.mirror) {
        fill(s.acc, n.op == Op::kAlways ? kInf : -kInf);
        filll(s.acc_o, -1);
      }
      if (n.op == Op::kUntil || n.op == Op::kRelease) {
        const bool u = n.op == Op::kUntil;
        fill(s.acc, u ? -kInf : kInf);
        fill(s.pm, u ? kInf : -kInf);
        fill(s.bnd, u ? kInf : -kInf);
        filll(s.acc_o, -1);
        filll(s.pm_o, -1);
      }
    }
    if (n.kind == Kind::kRange && (n.op == Op::kAlways || n.op == Op::kEventually)) {
      filll(s.dq.size, 0);
      filll(s.dq.head, 0);
    }
  }
  recompute_all(active);
}

// ---------------- bounds ----------------
void BatchMonitor::Impl::recompute_all(int active) {
  for (std::size_t i = 0; i < st.size(); ++i) {
    const Node& n = d->nodes[i];
    if (n.kind == Kind::kSingle && (n.op == Op::kAnd || n.op == Op::kOr))
      bool_bounds(static_cast<int>(i), active);
  }
  root_dirty = true;  // the BatchMonitor refreshes lower_/upper_ (it owns them)
}

// Per lane: the root's interval, min over instances.
void BatchMonitor::Impl::lane_bounds(std::vector<double>& lower, std::vector<double>& upper,
                                     int active) {
  for (int side = 0; side < 2; ++side) {
    const View v = probe_view(0, side == 1);
    double* o = side == 1 ? upper.data() : lower.data();
    if (!v.v) {
      for (int l = 0; l < active; ++l) o[l] = v.u;
      continue;
    }
    std::copy_n(v.v, active, o);
    for (int g = 1; g < G; ++g) k_min(o, v.v + static_cast<std::size_t>(g) * lanes, active);
  }
  root_dirty = false;
}

// ---------------- lanes ----------------
void BatchMonitor::Impl::move_lane(int src, int dst) {
  auto mv = [&](auto& v, long width) {
    if (v.empty()) return;
    for (int g = 0; g < G; ++g) {
      const long cs = static_cast<long>(g) * lanes + src, cd = static_cast<long>(g) * lanes + dst;
      std::copy_n(v.data() + cs * width, width, v.data() + cd * width);
    }
  };
  for (auto& s : st) {
    for (auto* v : {&s.out, &s.acc, &s.pm, &s.bnd, &s.L, &s.U, &s.C}) mv(*v, 1);
    for (auto* v : {&s.oorg, &s.acc_o, &s.pm_o, &s.C_o}) mv(*v, 1);
    for (auto* v : {&s.bpsi, &s.bphi, &s.A, &s.S}) mv(*v, s.blk);
    for (auto* v : {&s.bpsi_o, &s.bphi_o, &s.A_o, &s.S_o}) mv(*v, s.blk);
    Deque& q = s.dq;
    if (q.cap == 0) continue;
    // Only the live entries of the deque, unwrapped to the start of the destination's ring.
    for (int g = 0; g < G; ++g) {
      const long cs = static_cast<long>(g) * lanes + src, cd = static_cast<long>(g) * lanes + dst;
      const long head = q.head[cs], size = q.size[cs];
      for (long e = 0; e < size; ++e) {
        long from = head + e;
        if (from >= q.cap) from -= q.cap;
        from += cs * q.cap;
        const long to = cd * q.cap + e;
        q.v[to] = q.v[from];
        q.t_last[to] = q.t_last[from];
        q.x[to] = q.x[from];
      }
      q.head[cd] = 0;
      q.size[cd] = size;
    }
  }
  // Rings and slots are laid out [slot][col]: move the column in every slot.
  auto mv_slots = [&](auto& v) {
    if (v.empty()) return;
    const long nslots = static_cast<long>(v.size()) / cols;
    for (long q = 0; q < nslots; ++q)
      for (int g = 0; g < G; ++g)
        v[static_cast<std::size_t>(q * cols + static_cast<long>(g) * lanes + dst)] =
            v[static_cast<std::size_t>(q * cols + static_cast<long>(g) * lanes + src)];
  };
  for (auto& r : rings) {
    mv_slots(r.v);
    mv_slots(r.o);
  }
  for (auto& sl : slots) {
    mv_slots(sl.v);
    mv_slots(sl.o);
  }
  mv_slots(hist);  // [slot][lagged signal][col]: the same column move
}

}  // namespace nadir::stl
