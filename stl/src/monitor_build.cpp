// Monitor construction: per-node state and schedule ranges, delay rings, slots, and the check
// that the worst case of the state fits in memory before anything is allocated.
#include <algorithm>
#include <string>

#include "monitor_impl.hpp"
#include "nadir/stl/error.hpp"

namespace nadir::stl {
using namespace detail;

namespace {
constexpr long kFirstDequeCap = 16;  // entries per column before the first growth
}  // namespace

// Bytes the range nodes and delay rings may need at most (the rest is a few arrays per node).
// A deque reaches its window length only for a signal that is monotone over a whole window;
// the check refuses specs whose worst case cannot fit, rather than fail in the middle of a run.
double BatchMonitor::Impl::planned_bytes(const ProgramData& data, long cols) {
  double b = 0;
  const double c = static_cast<double>(cols);
  for (const auto& n : data.nodes) {
    if (n.kind == Kind::kRange && (n.op == Op::kAlways || n.op == Op::kEventually))
      b += c * (static_cast<double>(n.b - n.a + 1) * 24.0 + 32.0);
    if (n.kind == Kind::kRange && (n.op == Op::kUntil || n.op == Op::kRelease))
      b += c * static_cast<double>(n.b + 1) * 64.0;
    for (const auto& e : n.kids) b += c * static_cast<double>(e.delay + 1) * 16.0;
    b += c * 64.0;
  }
  if (data.max_lag > 0)  // at most every signal lagged
    b += c * static_cast<double>(data.max_lag + 1) * static_cast<double>(data.signal_names.size()) * 8.0;
  return b;
}

void BatchMonitor::Impl::build(const ProgramData& data, int instances, int nlanes) {
  d = &data;
  G = instances;
  lanes = nlanes;
  cols = static_cast<long>(G) * lanes;
  constexpr double kLimit = 16.0 * (1ull << 30);
  const double need = planned_bytes(data, cols);
  if (need > kLimit)
    throw InputError("the monitor could need " + std::to_string(static_cast<long>(need / (1 << 20))) +
                     " MiB of state for " + std::to_string(G) + " instances × " + std::to_string(lanes) +
                     " lanes (windows needed on a range of times keep up to one value per sample of "
                     "the window): use fewer lanes, a coarser dt or shorter nested windows");
  hist_of.assign(d->signal_names.size(), -1);
  for (const auto& l : d->preds)
    for (std::size_t t = 0; t < l.sig.size(); ++t)
      if (l.lag[t] > 0 && hist_of[static_cast<std::size_t>(l.sig[t])] < 0) {
        hist_of[static_cast<std::size_t>(l.sig[t])] = static_cast<int>(hist_signal.size());
        hist_signal.push_back(l.sig[t]);
      }
  hist.resize(static_cast<std::size_t>(cols) * hist_signal.size() * static_cast<std::size_t>(d->max_lag + 1));
  st.resize(d->nodes.size());
  for (std::size_t i = 0; i < d->nodes.size(); ++i) build_node(static_cast<int>(i));
  std::vector<int> roots{d->root};
  roots.insert(roots.end(), d->named_roots.begin(), d->named_roots.end());
  for (int r : roots) {
    probe_node.push_back(r);
    probe_slot.push_back(node(r).kind == Kind::kSingle ? -1 : add_slot(r, 0));
  }
  build_schedule();
}

void BatchMonitor::Impl::build_node(int i) {
  const Node& n = node(i);
  NodeState& s = state(i);
  const std::size_t C_ = static_cast<std::size_t>(cols);
  s.kid_ring.assign(n.kids.size(), -1);
  s.kid_slot.assign(n.kids.size(), -1);
  s.t0 = n.lo;
  if (n.kind == Kind::kPointwise) {
    s.out.resize(C_);
    s.work_begin = n.lo;
    s.work_end = n.hi;
  } else if (n.kind == Kind::kRange) {
    s.out.resize(C_);
    s.oorg.resize(C_);
    if (n.op == Op::kAlways || n.op == Op::kEventually) {
      const long hk = node(n.kids[0].node).h;
      s.work_begin = n.lo + n.a + hk;
      s.work_end = n.hi + n.b + hk;
      Deque& q = s.dq;
      q.cap_max = n.b - n.a + 1;
      q.cap = std::min(kFirstDequeCap, q.cap_max);
      q.v.allocate(C_ * static_cast<std::size_t>(q.cap));
      q.t_last.allocate(C_ * static_cast<std::size_t>(q.cap));
      q.x.allocate(C_ * static_cast<std::size_t>(q.cap));
      q.head.resize(C_);
      q.size.resize(C_);
    } else if (n.op == Op::kUntil || n.op == Op::kRelease) {
      s.work_begin = n.lo + n.align;
      s.work_end = n.hi + n.b + n.align;
      s.blk = n.b + 1;
      const std::size_t cells = C_ * static_cast<std::size_t>(s.blk);
      for (auto* v : {&s.bpsi, &s.bphi, &s.A, &s.S}) v->allocate(cells);
      for (auto* v : {&s.bpsi_o, &s.bphi_o, &s.A_o, &s.S_o}) v->allocate(cells);
      s.C.resize(C_);
      s.C_o.resize(C_);
      s.pm.resize(C_);
      s.pm_o.resize(C_);
    } else {  // and/or
      s.work_begin = n.lo + n.h;
      s.work_end = n.hi + n.h;
    }
  } else {  // single
    if (n.op == Op::kAlways || n.op == Op::kEventually) {
      const Node& kid = node(n.kids[0].node);
      if (n.mirror) {
        const NodeState& ks = state(n.kids[0].node);
        s.change_begin = ks.change_begin;
        s.change_end = ks.change_end;
      } else {
        s.acc.resize(C_);
        s.acc_o.resize(C_);
        s.work_begin = n.lo + n.a + kid.h;
        s.work_end = n.lo + n.b + kid.h;
        s.last_consume = s.work_end;
        s.change_begin = s.work_begin;
        s.change_end = s.work_end;
      }
    } else if (n.op == Op::kUntil || n.op == Op::kRelease) {
      for (auto* v : {&s.acc, &s.pm, &s.bnd}) v->resize(C_);
      for (auto* v : {&s.acc_o, &s.pm_o}) v->resize(C_);
      s.work_begin = n.lo + n.align;
      s.work_end = n.lo + n.b + n.align;
      s.last_consume = s.work_end;
      s.change_begin = s.work_begin;
      s.change_end = s.work_end;
    } else {  // and/or: interval of the kids
      s.L.resize(C_);
      s.U.resize(C_);
      long cb = kNever, ce = -1;
      for (std::size_t k = 0; k < n.kids.size(); ++k) {
        const int kid = n.kids[k].node;
        const Node& kn = node(kid);
        if (kn.kind == Kind::kSingle) {
          const NodeState& ks = state(kid);
          if (ks.change_end >= ks.change_begin) {
            cb = std::min(cb, ks.change_begin);
            ce = std::max(ce, ks.change_end);
          }
        } else {
          s.kid_slot[k] = add_slot(kid, n.lo);
          const long wp = slots[static_cast<std::size_t>(s.kid_slot[k])].write_push;
          cb = std::min(cb, wp);
          ce = std::max(ce, wp);
        }
      }
      s.change_begin = cb;
      s.change_end = ce;
      s.work_begin = cb;
      s.work_end = ce;
    }
  }
  // Delayed edges.
  for (std::size_t k = 0; k < n.kids.size(); ++k) {
    if (n.kids[k].delay <= 0) continue;
    Ring r;
    r.delay = n.kids[k].delay;
    const int kid = n.kids[k].node;
    r.kid_pointwise = node(kid).kind == Kind::kPointwise;
    const std::size_t cells = C_ * static_cast<std::size_t>(r.delay + 1);
    r.v.allocate(cells);
    if (!r.kid_pointwise) r.o.allocate(cells);
    rings.push_back(std::move(r));
    s.kid_ring[k] = static_cast<int>(rings.size()) - 1;
    state(kid).rings_out.push_back(s.kid_ring[k]);
  }
}

int BatchMonitor::Impl::add_slot(int kid, long t0) {
  Slot sl;
  sl.kid = kid;
  sl.t0 = t0;
  sl.write_push = t0 + node(kid).h;  // pointwise h = 0: the push of time t0
  sl.v.resize(static_cast<std::size_t>(cols));
  sl.o.resize(static_cast<std::size_t>(cols));
  slots.push_back(std::move(sl));
  const int id = static_cast<int>(slots.size()) - 1;
  state(kid).slots_out.push_back(id);
  return id;
}

}  // namespace nadir::stl
