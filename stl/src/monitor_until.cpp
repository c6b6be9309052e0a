// until / release cores (window [0, c], program_data.hpp). Needed at a single time: running
// accumulators with exact bounds while pending. Needed on a range of times: a streaming block
// decomposition (the offline twin is in evaluate.cpp), O(1) amortised per sample.
#include <algorithm>

#include "monitor_impl.hpp"

namespace nadir::stl {
using namespace detail;

// Step j (push j + align) brings ψ_j and φ_{j−1}. pm = Inner of φ so far, acc = Outer over the
// steps of Inner(ψ_j, pm); the pending bound is Outer(acc, pm).
void BatchMonitor::Impl::single_until(int i, int active, long k) {
  const Node& n = node(i);
  NodeState& s = state(i);
  const bool u = n.op == Op::kUntil;
  const long j = k - n.align;  // aligned step: ψ_j and φ_{j−1}
  const long i_rel = j - n.lo;
  const KidOut phi = kid_out(i, 0, k), psi = kid_out(i, 1, k);
  const bool phi_in = i_rel >= 1, phi_absent = absent(j - 1), psi_absent = absent(j);
  each_column(active, [&](long c) {
    if (phi_in) {
      const double f = phi_absent ? (u ? kInf : -kInf) : phi.v[c];
      const long fo = phi_absent ? -1 : (phi.o ? phi.o[c] : phi.o_scalar);
      if (u ? f < s.pm[c] : f > s.pm[c]) {
        s.pm[c] = f;
        s.pm_o[c] = fo;
      }
    }
    if (!psi_absent) {
      const double p = psi.v[c];
      const long po = psi.o ? psi.o[c] : psi.o_scalar;
      // term = Inner(ψ_j, pm); acc = Outer(acc, term)
      double term = p;
      long to = po;
      if (u ? s.pm[c] < p : s.pm[c] > p) {
        term = s.pm[c];
        to = s.pm_o[c];
      }
      if (u ? term > s.acc[c] : term < s.acc[c]) {
        s.acc[c] = term;
        s.acc_o[c] = to;
      }
    }
    s.bnd[c] = u ? std::max(s.acc[c], s.pm[c]) : std::min(s.acc[c], s.pm[c]);
  });
}

// Streaming until/release core over blocks of L = c+1 aligned steps. Step j (push j + align)
// brings ψ_j and φ_{j−1}. Block m = [B, E], E = B + c: at j = E the block is complete: backward
// A(s) = Outer(ψ_s, Inner(φ_s, A(s+1))), A(E) = ψ_E, S(s) = Inner φ[s .. E−1], and W(B) = A(B) is
// emitted. At j = B + p (p < c) the previous block's s = j − c is emitted:
// W(s) = Outer(A(s), Inner(S(s), C)), C the running Outer over u in [B, j] of
// Inner(ψ_u, Inner φ[B−1 .. u−1]).
void BatchMonitor::Impl::range_until(int i, int active, long k) {
  const Node& n = node(i);
  NodeState& s = state(i);
  const bool u = n.op == Op::kUntil;
  const double outer_id = u ? -kInf : kInf, inner_id = u ? kInf : -kInf;
  auto outer_better = [u](double a, double b) { return u ? a > b : a < b; };  // a replaces b
  auto inner_better = [u](double a, double b) { return u ? a < b : a > b; };
  const long c = n.b, L = s.blk;
  const long j = k - n.align;
  const long rel = j - n.lo;
  const long p = rel % L;
  const bool first_block = rel < L;
  const KidOut phi = kid_out(i, 0, k), psi = kid_out(i, 1, k);
  const bool psi_absent = absent(j), phi_absent = absent(j - 1);
  const long t_emit = j - c;
  const bool emit = t_emit >= n.lo && t_emit <= n.hi && !absent(t_emit);
  each_column(active, [&](long col) {
    const long base = col * L;
    const double psv = psi_absent ? outer_id : psi.v[col];
    const long pso = psi_absent ? -1 : (psi.o ? psi.o[col] : psi.o_scalar);
    double phv = inner_id;
    long pho = -1;
    if (rel >= 1) {
      phv = phi_absent ? inner_id : phi.v[col];
      pho = phi_absent ? -1 : (phi.o ? phi.o[col] : phi.o_scalar);
    }
    s.bpsi[base + p] = psv;
    s.bpsi_o[base + p] = pso;
    if (p >= 1) {
      s.bphi[base + p - 1] = phv;
      s.bphi_o[base + p - 1] = pho;
    }
    if (p == c) {
      // Block complete: backward scan.
      double a = s.bpsi[base + c];
      long ao = s.bpsi_o[base + c];
      double sx = inner_id;
      long so = -1;
      s.A[base + c] = a;
      s.A_o[base + c] = ao;
      s.S[base + c] = sx;
      s.S_o[base + c] = so;
      for (long q = c - 1; q >= 0; --q) {
        const double f = s.bphi[base + q];
        const long fo = s.bphi_o[base + q];
        // inner = Inner(φ_q, A(q+1))
        double in = a;
        long ino = ao;
        if (inner_better(f, a)) {
          in = f;
          ino = fo;
        }
        // A(q) = Outer(ψ_q, inner); ψ wins ties (it is the earlier leaf of the term).
        a = s.bpsi[base + q];
        ao = s.bpsi_o[base + q];
        if (outer_better(in, a)) {
          a = in;
          ao = ino;
        }
        if (inner_better(f, sx)) {
          sx = f;
          so = fo;
        }
        s.A[base + q] = a;
        s.A_o[base + q] = ao;
        s.S[base + q] = sx;
        s.S_o[base + q] = so;
      }
      s.C[col] = outer_id;
      s.C_o[col] = -1;
      if (emit) {
        s.out[col] = s.A[base];
        s.oorg[col] = s.A_o[base];
      }
    } else if (!first_block) {
      // Forward state of the previous block (φ from its last sample on).
      if (p == 0) {
        s.pm[col] = phv;
        s.pm_o[col] = pho;
      } else if (inner_better(phv, s.pm[col])) {
        s.pm[col] = phv;
        s.pm_o[col] = pho;
      }
      double term = psv;
      long to = pso;
      if (inner_better(s.pm[col], psv)) {
        term = s.pm[col];
        to = s.pm_o[col];
      }
      if (outer_better(term, s.C[col])) {
        s.C[col] = term;
        s.C_o[col] = to;
      }
      if (emit) {
        const long q = p + 1;  // index of s = j − c in the previous block
        double in = s.C[col];
        long ino = s.C_o[col];
        if (inner_better(s.S[base + q], in)) {
          in = s.S[base + q];
          ino = s.S_o[base + q];
        }
        double w = s.A[base + q];
        long wo = s.A_o[base + q];
        if (outer_better(in, w)) {
          w = in;
          wo = ino;
        }
        s.out[col] = w;
        s.oorg[col] = wo;
      }
    }
  });
}

}  // namespace nadir::stl
