// Offline evaluator: each node of the DAG as an array over the sample times it is needed at,
// windows clipped at the last sample (RTAMT's discrete-time convention). O(n) per node:
// van Herk / Gil-Werman for always/eventually, a block decomposition for the until/release cores.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "nadir/stl/error.hpp"
#include "nadir/stl/evaluate.hpp"
#include "program_data.hpp"

namespace nadir::stl {
namespace {
using namespace detail;

struct MinOp {
  static double pick(double a, double b) { return b < a ? b : a; }
  static constexpr double identity = kInf;
};
struct MaxOp {
  static double pick(double a, double b) { return b > a ? b : a; }
  static constexpr double identity = -kInf;
};

// y[t] = op over z[t .. t+w−1] for t in [0, T); z has T+w−1 entries. Van Herk / Gil-Werman:
// blocks of w; prefix (g) and suffix (h) scans within blocks; y[t] = op(h[t], g[t+w−1]).
template <class OpT>
void sliding(const std::vector<double>& z, long w, long T, std::vector<double>& y,
             std::vector<double>& g, std::vector<double>& h) {
  y.resize(static_cast<std::size_t>(T));
  if (w == 1) {
    std::copy(z.begin(), z.begin() + T, y.begin());
    return;
  }
  const long n = T + w - 1;
  g.resize(static_cast<std::size_t>(n));
  h.resize(static_cast<std::size_t>(n));
  for (long s = 0; s < n; s += w) {
    const long e = std::min(s + w, n);
    g[s] = z[s];
    for (long i = s + 1; i < e; ++i) g[i] = OpT::pick(g[i - 1], z[i]);
    h[e - 1] = z[e - 1];
    for (long i = e - 2; i >= s; --i) h[i] = OpT::pick(h[i + 1], z[i]);
  }
  for (long t = 0; t < T; ++t) y[t] = OpT::pick(h[t], g[t + w - 1]);
}

class Offline {
 public:
  Offline(const ProgramData& d, std::span<const double> x, long n, bool all)
      : d_(d), x_(x), n_(n), all_(all), vals_(d.nodes.size()) {
    // Consumers left per node, so arrays are freed as soon as nobody needs them (peak memory
    // stays a few arrays for specs like `uk`, whatever the node count).
    left_.assign(d.nodes.size(), 0);
    for (const auto& nd : d.nodes)
      for (const auto& e : nd.kids) ++left_[static_cast<std::size_t>(e.node)];
    keep_.assign(d.nodes.size(), false);
    keep_[static_cast<std::size_t>(d.root)] = true;
    for (int r : d.named_roots) keep_[static_cast<std::size_t>(r)] = true;
  }

  void run() {
    for (std::size_t i = 0; i < d_.nodes.size(); ++i) {
      compute(static_cast<int>(i));
      for (const auto& e : d_.nodes[i].kids) {
        const auto k = static_cast<std::size_t>(e.node);
        if (--left_[k] == 0 && !keep_[k]) std::vector<double>().swap(vals_[k]);
      }
    }
  }

  const std::vector<double>& values(int node) const { return vals_[static_cast<std::size_t>(node)]; }

 private:
  // Last time computed for a node: every sample when all values are asked, else the node's needed
  // range (clipped at the signal end).
  long last(const Node& nd) const { return all_ ? n_ - 1 : std::min(nd.hi, n_ - 1); }

  void compute(int id) {
    const Node& nd = d_.nodes[static_cast<std::size_t>(id)];
    std::vector<double>& y = vals_[static_cast<std::size_t>(id)];
    const long E = last(nd);
    const long T = E + 1;
    const int ns = static_cast<int>(d_.signal_names.size());
    switch (nd.op) {
      case Op::kConst: y.assign(static_cast<std::size_t>(T), nd.value); break;
      case Op::kPred: {
        const Linear& L = d_.preds[static_cast<std::size_t>(nd.pred)];
        y.resize(static_cast<std::size_t>(T));
        const std::size_t terms = L.sig.size();
        for (long t = 0; t < T; ++t) {
          const double* row = x_.data() + t * ns;
          double r = L.c;
          for (std::size_t k = 0; k < terms; ++k) r = r + L.w[k] * row[L.sig[k]];
          y[static_cast<std::size_t>(t)] = r != r ? -kInf : r;  // NaN (inf − inf): a violation
        }
        break;
      }
      case Op::kAnd:
      case Op::kOr: {
        const auto& k0 = values(nd.kids[0].node);
        y.assign(k0.begin(), k0.begin() + T);
        for (std::size_t k = 1; k < nd.kids.size(); ++k) {
          const auto& v = values(nd.kids[k].node);
          if (nd.op == Op::kAnd) {
            for (long t = 0; t < T; ++t) y[t] = MinOp::pick(y[t], v[t]);
          } else {
            for (long t = 0; t < T; ++t) y[t] = MaxOp::pick(y[t], v[t]);
          }
        }
        break;
      }
      case Op::kAlways:
      case Op::kEventually: {
        const bool is_min = nd.op == Op::kAlways;
        const auto& v = values(nd.kids[0].node);
        const long w = nd.b - nd.a + 1;
        // z[j] = child at time j + a, the identity past the last sample (clipping).
        z_.resize(static_cast<std::size_t>(T + w - 1));
        const double id_val = is_min ? kInf : -kInf;
        for (long j = 0; j < T + w - 1; ++j) {
          const long src = j + nd.a;
          z_[j] = src <= n_ - 1 ? v[static_cast<std::size_t>(src)] : id_val;
        }
        if (is_min) {
          sliding<MinOp>(z_, w, T, y, g_, h_);
        } else {
          sliding<MaxOp>(z_, w, T, y, g_, h_);
        }
        break;
      }
      case Op::kUntil: core<MaxOp, MinOp>(nd, T, y); break;
      case Op::kRelease: core<MinOp, MaxOp>(nd, T, y); break;
    }
  }

  // Until core W(s) = Outer over u in [s, s+c] of Inner(ψ_u, Inner over j in [s, u) of φ_j)
  // (Outer = max, Inner = min; the release swaps them). Blocks of L = c+1 samples, block m =
  // [mL, e_m], e_m = mL+c. For s in block m:
  //   W(s) = Outer(A(s), Inner(S(s), C(s+c)))
  //   A(s) = Outer(ψ_s, Inner(φ_s, A(s+1))), A(e_m) = ψ_{e_m}       (u within block m)
  //   S(s) = Inner over φ[s .. e_m−1] (identity when s = e_m)
  //   C(v) = Outer over u in [e_m+1, v] of Inner(ψ_u, Inner over φ[e_m .. u−1])   (next block)
  // with C over an empty range = Outer's identity (s = mL). Past the last sample ψ is Outer's
  // identity (that term is dropped: clipping) and φ Inner's identity (never used then).
  template <class Outer, class Inner>
  void core(const Node& nd, long T, std::vector<double>& y) {
    const auto& phi = values(nd.kids[0].node);
    const auto& psi = values(nd.kids[1].node);
    const long c = nd.b, L = c + 1;
    auto PSI = [&](long u) { return u <= n_ - 1 ? psi[static_cast<std::size_t>(u)] : Outer::identity; };
    auto PHI = [&](long u) { return u <= n_ - 1 ? phi[static_cast<std::size_t>(u)] : Inner::identity; };
    y.resize(static_cast<std::size_t>(T));
    A_.resize(static_cast<std::size_t>(L));
    S_.resize(static_cast<std::size_t>(L));
    for (long m0 = 0; m0 < T; m0 += L) {
      const long e = m0 + c;
      // Backward over block m.
      A_[c] = PSI(e);
      S_[c] = Inner::identity;
      for (long s = e - 1; s >= m0; --s) {
        const long i = s - m0;
        A_[i] = Outer::pick(PSI(s), Inner::pick(PHI(s), A_[i + 1]));
        S_[i] = Inner::pick(PHI(s), S_[i + 1]);
      }
      y[m0] = A_[0];
      // Forward over the next block, emitting s = v − c for v in [e+1, e+c].
      // (φ is read only up to v−1 ≤ E+c−1: its needed range.)
      if (e + 1 - c >= T) continue;
      double C = Outer::identity, pm = PHI(e);
      for (long v = e + 1; v <= e + c; ++v) {
        const long s = v - c;
        if (s >= T) break;
        if (v > e + 1) pm = Inner::pick(pm, PHI(v - 1));
        C = Outer::pick(C, Inner::pick(PSI(v), pm));
        y[s] = Outer::pick(A_[s - m0], Inner::pick(S_[s - m0], C));
      }
    }
  }

  const ProgramData& d_;
  std::span<const double> x_;
  long n_;
  bool all_;
  std::vector<std::vector<double>> vals_;
  std::vector<int> left_;
  std::vector<bool> keep_;
  std::vector<double> z_, g_, h_, A_, S_;
};

}  // namespace

OfflineResult evaluate(const Program& program, std::span<const double> samples, long num_samples,
                       bool all_samples) {
  const ProgramData& d = program.data();
  const long ns = program.num_signals();
  if (num_samples < 1) throw InputError("the signal has no samples");
  if (static_cast<long>(samples.size()) != num_samples * ns)
    throw InputError("signal data has " + std::to_string(samples.size()) + " values, expected " +
                     std::to_string(num_samples) + " samples × " + std::to_string(ns) + " signals");
  for (long k = 0; k < num_samples; ++k)
    for (long s = 0; s < ns; ++s)
      if (std::isnan(samples[static_cast<std::size_t>(k * ns + s)]))
        throw InputError("signal '" + d.signal_names[static_cast<std::size_t>(s)] +
                         "' is NaN at sample " + std::to_string(k));
  const long H = d.horizon;
  if (d.options.end == EndMode::kStrict && num_samples < H + 1)
    throw InputError("the signal has " + std::to_string(num_samples) + " samples but the spec needs " +
                     std::to_string(H + 1) + " (horizon " + std::to_string(H) + " samples = " +
                     std::to_string(static_cast<double>(H) * d.options.dt) +
                     " s): give a longer signal, or clip the windows with end = truncate");
  Offline off(d, samples, num_samples, all_samples);
  off.run();
  OfflineResult out;
  const auto& root = off.values(d.root);
  out.rho0 = root[0];
  if (all_samples) {
    const long count = d.options.end == EndMode::kStrict ? num_samples - H : num_samples;
    out.rho.assign(root.begin(), root.begin() + count);
  }
  for (int r : d.named_roots) out.subformula_rho0.push_back(off.values(r)[0]);
  return out;
}

}  // namespace nadir::stl
