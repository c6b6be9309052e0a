#pragma once
// Internal: the state of the incremental, lane-vectorised monitor (monitor.hpp has the contract,
// program_data.hpp the DAG). All lanes advance in lock-step, so the schedule — which node does
// what at push k — is lane-independent and precomputed; the per-lane work is plain loops over
// contiguous lane arrays (column = instance · lanes + lane), which the compiler vectorises for
// the pointwise nodes and single-time accumulators (the whole of the `uk` preset). Range nodes
// use per-column scalar code.
//
// Streams: a pointwise node's output at push k is its value at time k; a range node's output at
// push k is its value at time k − h (h = latency). Kids of different latency are aligned by delay
// rings on the edges. Single-time nodes hold an interval [L, U] for their one time t0; kids they
// read as intervals that are not single-time themselves are captured into slots when final.
// Past the end of a truncated signal (finish), a kid value at time ≥ N is absent: the consuming
// window skips it (its operator's identity), which is exactly the clipping convention.
//
// Memory: nothing is sized by a bound the data may never reach. The monotone deques of the range
// always/eventually nodes start small and double when a column's deque is full (a deque holds
// the window's pending extremes, usually a handful, at most one entry per sample of the window,
// and one entry for a run of equal values); buffers are allocated without being zero-filled, so
// pages the run never touches are never faulted in. One monitor serves every block of a worker
// (reset() clears only per-column heads and accumulators).
//
// The implementation is split along these lines:
//   monitor_kernels.cpp    lane kernels (vectorised loops)
//   monitor_build.cpp      construction: per-node state, delay rings, slots, the memory check
//   monitor_state.cpp      state queries, interval views, kid streams, reset, lane moves, bytes
//   monitor_schedule.cpp   push schedule, feeding rings and slots, the flush past the end
//   monitor_pointwise.cpp  predicates and and/or of pointwise nodes
//   monitor_boolean.cpp    and/or of temporal nodes: single-time intervals, range streams
//   monitor_windows.cpp    always/eventually: single-time accumulators, range deques
//   monitor_until.cpp      until/release: single-time accumulators, range block core
//   monitor_tracing.cpp    which sub-formula, instance and sample decide a lane
//   monitor.cpp            the BatchMonitor façade
#include <cstddef>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "nadir/stl/monitor.hpp"
#include "program_data.hpp"

namespace nadir::stl {
namespace detail {

/// An array that is allocated but never value-initialised: a large buffer costs no memset, and
/// its pages are faulted in only when written. Every element is written before it is read.
template <class T>
class Buffer {
 public:
  void allocate(std::size_t n) {
    p_ = n ? std::make_unique_for_overwrite<T[]>(n) : nullptr;
    n_ = n;
  }
  T* data() { return p_.get(); }
  const T* data() const { return p_.get(); }
  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  T& operator[](std::size_t i) { return p_[i]; }
  const T& operator[](std::size_t i) const { return p_[i]; }

 private:
  std::unique_ptr<T[]> p_;
  std::size_t n_ = 0;
};

/// Interval side of a single-time node: per column, or uniform (`v == nullptr`: every column `u`).
struct View {
  const double* v = nullptr;
  double u = 0;
};

/// A kid's stream at one push: values per column and origins (nullptr: origin o_scalar for every
/// column, as for a pointwise kid, whose origin is its time).
struct KidOut {
  const double* v;
  const long* o;
  long o_scalar;
};

inline constexpr long kNever = std::numeric_limits<long>::max();

}  // namespace detail

struct BatchMonitor::Impl {
  const detail::ProgramData* d = nullptr;
  int G = 0, lanes = 0;
  long cols = 0;

  struct Ring {  // delayed edge: outputs of `kid` for the last delay+1 pushes, [slot][col]
    long delay = 0;
    bool kid_pointwise = false;
    detail::Buffer<double> v;
    detail::Buffer<long> o;
  };
  struct Slot {  // the final value of `kid` at time t0, captured at push write_push
    int kid = -1;
    long t0 = 0;
    long write_push = 0;
    std::vector<double> v;
    std::vector<long> o;
  };
  // Monotone deque per column of a range always/eventually node: a ring of `cap` entries per column, laid out [col][cap]. An entry is a run of equal kid values: its value, the
  // last time of the run (it leaves the window after that time) and either the first time of the
  // run (a pointwise kid: consecutive samples, the origin is the run's earliest sample in the
  // window) or the kid's origin (shared by the whole run).
  struct Deque {
    long cap = 0;       // allocated entries per column, 0 before build
    long cap_max = 0;   // entries a column can need: one per sample of the window
    detail::Buffer<double> v;
    detail::Buffer<long> t_last, x;
    std::vector<long> head, size;
  };
  struct NodeState {
    // Pointwise: out = value at time k. Range: out/oorg = value/origin at time k − h.
    std::vector<double> out;
    std::vector<long> oorg;
    // Single-time accumulators (G/F stream, until/release core).
    std::vector<double> acc, pm, bnd;
    std::vector<long> acc_o, pm_o;
    // Single-time and/or: the interval, per column or uniform.
    std::vector<double> L, U;
    bool L_uni = true, U_uni = true;
    double L_u = -detail::kInf, U_u = detail::kInf;
    // Range G/F.
    Deque dq;
    // Range until/release core: block buffers per column (block length blk = c+1), [col][blk].
    long blk = 0;
    detail::Buffer<double> bpsi, bphi, A, S;
    detail::Buffer<long> bpsi_o, bphi_o, A_o, S_o;
    std::vector<double> C;
    std::vector<long> C_o;
    // Schedule (pushes, lane-independent).
    long work_begin = 0, work_end = -1;      // pushes with work
    long change_begin = 0, change_end = -1;  // pushes where a single-time interval may change
    long last_consume = -1;                  // single-time: complete once this push is done
    long t0 = 0;
    std::vector<int> rings_out;   // delayed edges fed by this node
    std::vector<int> slots_out;   // slots fed by this node
    std::vector<int> kid_ring;    // per kid: ring index or −1
    std::vector<int> kid_slot;    // per kid (single-time and/or): slot index or −1
  };
  std::vector<NodeState> st;
  std::vector<Ring> rings;
  std::vector<Slot> slots;
  std::vector<int> probe_slot;  // per root (0 = spec, 1.. = named): slot index or −1 (single-time)
  std::vector<int> probe_node;
  // Past samples of the signals that predicates read lagged (past, rocof_window): the last
  // max_lag + 1 pushes, [slot = time mod (max_lag + 1)][lagged signal j][col].
  std::vector<int> hist_signal;  // signal index of lagged signal j
  std::vector<int> hist_of;      // per signal: j, or −1
  std::vector<double> hist;
  long now = -1;       // index of the push being processed / last processed
  long n_end = -1;     // finish: number of samples N (times ≥ N are absent); −1 while running
  bool finished = false;
  bool root_dirty = false;

  const detail::Node& node(int i) const { return d->nodes[static_cast<std::size_t>(i)]; }
  NodeState& state(int i) { return st[static_cast<std::size_t>(i)]; }
  const NodeState& state(int i) const { return st[static_cast<std::size_t>(i)]; }

  // Calls f(first column, count) over the active columns: one run of G·lanes columns when every
  // lane is active (the instance blocks are then contiguous), else one run per instance.
  template <class F>
  void runs(int active, F&& f) const {
    if (active == lanes) {
      f(0L, static_cast<int>(cols));
      return;
    }
    for (int g = 0; g < G; ++g) f(static_cast<long>(g) * lanes, active);
  }
  // Calls f(column) for every active column, instance by instance.
  template <class F>
  void each_column(int active, F&& f) const {
    for (int g = 0; g < G; ++g) {
      const long c0 = static_cast<long>(g) * lanes;
      for (long c = c0; c < c0 + active; ++c) f(c);
    }
  }

  // ---- construction (monitor_build.cpp) ----
  static double planned_bytes(const detail::ProgramData& data, long cols);
  void build(const detail::ProgramData& data, int instances, int nlanes);
  void build_node(int i);
  int add_slot(int kid, long t0);

  // ---- state (monitor_state.cpp) ----
  std::size_t bytes() const;
  bool complete(int i) const { return finished || now >= state(i).last_consume; }
  bool slot_known(int sl) const {
    return finished || now >= slots[static_cast<std::size_t>(sl)].write_push;
  }
  bool absent(long t) const { return n_end >= 0 && t >= n_end; }
  // A mirror reads its kid at t0 + a; past the end of a truncated signal that time is absent.
  bool mirror_absent(int i) const { return finished && absent(node(i).lo + node(i).a); }
  detail::View slot_view(int sl, bool upper) const;
  detail::View view(int i, bool upper) const;
  detail::View kid_view(int i, std::size_t k, bool upper) const;
  detail::View probe_view(std::size_t r, bool upper) const;
  detail::KidOut kid_out(int i, std::size_t k, long push) const;
  void reset(int active);
  void recompute_all(int active);
  void lane_bounds(std::vector<double>& lower, std::vector<double>& upper, int active);
  void move_lane(int src, int dst);

  // ---- schedule (monitor_schedule.cpp) ----
  std::vector<long> visit_begin, visit_end, boundaries;  // boundaries: sorted, unique
  std::vector<int> active_nodes;                         // capacity = node count (no allocation)
  std::size_t next_boundary = 0;
  std::vector<std::pair<long, long>> flush_runs;  // capacity reserved at build
  void build_schedule();
  void reschedule(long k);
  void push(const double* data, long stride, int active, long k);
  void feed(int i, int active, long k);
  void flush(long N, int active);

  // ---- nodes ----
  void record(const double* data, long stride, int active, long k);    // monitor_pointwise.cpp
  void pointwise(int i, const double* data, long stride, int active);
  bool kid_changed(int i, std::size_t k) const;                        // monitor_boolean.cpp
  void bool_bounds(int i, int active, bool full = true);
  bool incremental_side(int i, int active, bool upper);
  void range_bool(int i, int active, long k);
  void single_window(int i, int active, long k);  // monitor_windows.cpp
  void range_window(int i, int active, long k);
  void grow_deque(Deque& q);
  void single_until(int i, int active, long k);  // monitor_until.cpp
  void range_until(int i, int active, long k);

  // ---- tracing (monitor_tracing.cpp) ----
  long trace(int i, bool upper, long col, int& named) const;
};

// ---- inline state queries (hot: called per node per push) ----
inline detail::View BatchMonitor::Impl::slot_view(int sl, bool upper) const {
  if (slot_known(sl)) return {slots[static_cast<std::size_t>(sl)].v.data(), 0};
  return {nullptr, upper ? detail::kInf : -detail::kInf};
}

// Interval side of a single-time node.
inline detail::View BatchMonitor::Impl::view(int i, bool upper) const {
  const detail::Node& n = node(i);
  const NodeState& s = state(i);
  switch (n.op) {
    case detail::Op::kAlways:
    case detail::Op::kEventually: {
      const bool is_min = n.op == detail::Op::kAlways;
      if (n.mirror) {
        if (mirror_absent(i)) return {nullptr, is_min ? detail::kInf : -detail::kInf};
        return view(n.kids[0].node, upper);
      }
      // G: U = running min, L = −∞ until complete. F: L = running max, U = +∞ until complete.
      if (upper == is_min || complete(i)) return {s.acc.data(), 0};
      return {nullptr, upper ? detail::kInf : -detail::kInf};
    }
    case detail::Op::kUntil:
    case detail::Op::kRelease: {
      const bool is_until = n.op == detail::Op::kUntil;
      if (upper != is_until || complete(i)) return {s.acc.data(), 0};
      return {s.bnd.data(), 0};
    }
    default:  // and/or
      if (upper) return s.U_uni ? detail::View{nullptr, s.U_u} : detail::View{s.U.data(), 0};
      return s.L_uni ? detail::View{nullptr, s.L_u} : detail::View{s.L.data(), 0};
  }
}

// Interval view of kid k of a single-time and/or (a single-time node or a slot).
inline detail::View BatchMonitor::Impl::kid_view(int i, std::size_t k, bool upper) const {
  const NodeState& s = state(i);
  if (s.kid_slot[k] >= 0) return slot_view(s.kid_slot[k], upper);
  return view(node(i).kids[k].node, upper);
}

inline detail::View BatchMonitor::Impl::probe_view(std::size_t r, bool upper) const {
  if (probe_slot[r] >= 0) return slot_view(probe_slot[r], upper);
  return view(probe_node[r], upper);
}

inline detail::KidOut BatchMonitor::Impl::kid_out(int i, std::size_t k, long push) const {
  const detail::Node& n = node(i);
  const int kid = n.kids[k].node;
  const NodeState& s = state(i);
  const NodeState& ks = state(kid);
  const bool kp = node(kid).kind == detail::Kind::kPointwise;
  if (s.kid_ring[k] < 0) return {ks.out.data(), kp ? nullptr : ks.oorg.data(), push};
  const Ring& r = rings[static_cast<std::size_t>(s.kid_ring[k])];
  const long slot = (push - r.delay) % (r.delay + 1);
  const std::size_t off = static_cast<std::size_t>(slot * cols);
  return {r.v.data() + off, kp ? nullptr : r.o.data() + off, push - r.delay};
}

}  // namespace nadir::stl
