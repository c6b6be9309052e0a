// Recursive impulse responses and ℓ1 gains of the Euler model (impulse.hpp).
#include "nadir/sim/impulse.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "nadir/core/error.hpp"
#include "nadir/sim/error.hpp"

namespace nadir::sim {

void ImpulseOptions::validate(const LureModel& model) const {
  using std::to_string;
  require(dt > 0.0 && std::isfinite(dt), "ImpulseOptions.dt", to_string(dt), "the Euler step must be > 0 s");
  require(hold_steps >= 1, "ImpulseOptions.hold_steps", to_string(hold_steps),
          "the hold must be at least one step (1 = w changes every step)");
  for (int c : channels)
    if (c < 0 || c >= model.channels())
      throw InputError("ImpulseOptions.channels: channel " + to_string(c) + " is not in 0 … " +
                       to_string(model.channels() - 1));
  require(max_checkpoints >= 1, "ImpulseOptions.max_checkpoints", to_string(max_checkpoints), "must be ≥ 1");
  if (exponential && (exponential->dt != dt || exponential->Phi.rows() != model.nx))
    throw InputError("ImpulseOptions.exponential: the exp-euler matrices are for dt = " +
                     std::to_string(exponential->dt) + " s and " + std::to_string(exponential->Phi.rows()) +
                     " states, not dt = " + std::to_string(dt) + " s and " + std::to_string(model.nx));
}

std::size_t ImpulseBounds::checkpoint_of(long k) const {
  const auto it = std::lower_bound(checkpoints.begin(), checkpoints.end(), k);
  return it == checkpoints.end() ? checkpoints.size() - 1 : static_cast<std::size_t>(it - checkpoints.begin());
}

namespace {

struct Discrete {
  Eigen::MatrixXd Abar, Bu, Bv;  // Ā, B̄_u restricted to the active channels, B̄_v
};

Discrete discretise(const LureModel& md, const ImpulseOptions& o) {
  Discrete d;
  std::vector<int> ch = o.channels;
  if (ch.empty())
    for (int c = 0; c < md.channels(); ++c) ch.push_back(c);
  d.Bu.resize(md.nx, static_cast<Eigen::Index>(ch.size()));
  if (o.exponential) {
    d.Abar = o.exponential->Phi;
    for (std::size_t j = 0; j < ch.size(); ++j) d.Bu.col(static_cast<Eigen::Index>(j)) = o.exponential->Gamma_u.col(ch[j]);
    d.Bv = o.exponential->Gamma_v;
    return d;
  }
  d.Abar = Eigen::MatrixXd::Identity(md.nx, md.nx) + o.dt * md.A;
  for (std::size_t j = 0; j < ch.size(); ++j) d.Bu.col(static_cast<Eigen::Index>(j)) = o.dt * md.B_u.col(ch[j]);
  d.Bv = o.dt * md.B_v;
  return d;
}

// Iterates p_i (row vectors): p_0 = r1, p_1 = r0 + r1Ā, p_{i+1} = p_i Ā, calling visit(i, p_i).
// Polls `stop` every 4096 samples (a few hundred µs of work even for large models).
template <class Visit>
void impulse(const Discrete& d, const OutputFunctional& out, long last, const std::atomic<bool>* stop,
             Visit&& visit) {
  const Eigen::Index nx = d.Abar.rows();
  Eigen::RowVectorXd p = out.r1.size() ? Eigen::RowVectorXd(out.r1.transpose()) : Eigen::RowVectorXd::Zero(nx);
  Eigen::RowVectorXd next(nx);
  for (long i = 0; i <= last; ++i) {
    if ((i & 4095) == 0) core::throw_if_stopped(stop);
    visit(i, p);
    if (i == 0) {
      next = p * d.Abar;
      if (out.r0.size()) next += out.r0.transpose();
    } else {
      next.noalias() = p * d.Abar;
    }
    p.swap(next);
  }
}

}  // namespace

ImpulseBounds l1_bounds(const LureModel& model, const ImpulseOptions& options, const OutputFunctional& out,
                        long k_lo, long k_hi) {
  options.validate(model);
  if (k_lo < 0 || k_hi < k_lo)
    throw InputError("l1_bounds: sample range [" + std::to_string(k_lo) + ", " + std::to_string(k_hi) +
                     "] is empty or negative");
  const Discrete d = discretise(model, options);
  const Eigen::Index nch = d.Bu.cols();
  const int nl = model.lines;
  const long H = options.hold_steps;
  ImpulseBounds b;
  b.k_lo = k_lo;
  b.k_hi = k_hi;
  b.lines = nl;
  b.gamma_u.assign(static_cast<std::size_t>(k_hi - k_lo + 1), 0.0);
  // Checkpoints: every S samples from k_lo on, and k_hi.
  const long span = k_hi - k_lo + 1;
  const long S = std::max(1L, (span + options.max_checkpoints - 1) / options.max_checkpoints);
  for (long c = k_lo + S - 1; c < k_hi; c += S) b.checkpoints.push_back(c);
  b.checkpoints.push_back(k_hi);
  b.gamma_v.assign(b.checkpoints.size() * static_cast<std::size_t>(nl), 0.0);

  Eigen::RowVectorXd hu(nch), hv(nl);
  Eigen::VectorXd gv = Eigen::VectorXd::Zero(nl);  // running Σ |p_i B̄_v|
  std::size_t next_cp = 0;
  double run_u = 0.0;                               // H = 1: running Σ ‖p_i B̄_u‖₁
  std::vector<double> P;                            // H > 1: prefix sums P(i) = Σ_{i' < i} p_i' B̄_u
  if (H > 1) P.assign(static_cast<std::size_t>(k_hi + 2) * static_cast<std::size_t>(nch), 0.0);
  impulse(d, out, k_hi, options.stop, [&](long i, const Eigen::RowVectorXd& p) {
    hu.noalias() = p * d.Bu;
    hv.noalias() = p * d.Bv;
    gv += hv.transpose().cwiseAbs();
    while (next_cp < b.checkpoints.size() && b.checkpoints[next_cp] == i) {
      for (int l = 0; l < nl; ++l) b.gamma_v[next_cp * static_cast<std::size_t>(nl) + static_cast<std::size_t>(l)] = gv[l];
      ++next_cp;
    }
    if (H == 1) {
      run_u += hu.cwiseAbs().sum();
      if (i >= k_lo) b.gamma_u[static_cast<std::size_t>(i - k_lo)] = run_u;
    } else {
      double* dst = &P[static_cast<std::size_t>(i + 1) * static_cast<std::size_t>(nch)];
      const double* src = &P[static_cast<std::size_t>(i) * static_cast<std::size_t>(nch)];
      for (Eigen::Index c = 0; c < nch; ++c) dst[c] = src[c] + hu[c];
    }
  });
  if (H > 1) {
    // For sample k = s + nH (s = k mod H) the input blocks, in impulse index i = k − j, are
    // [0, s] (the block holding k itself) and [s+1+mH, s+(m+1)H] for m = 0 … n−1: per residue s
    // the block sums accumulate along n, O(K·channels) in all.
    auto Prow = [&](long i) { return &P[static_cast<std::size_t>(i) * static_cast<std::size_t>(nch)]; };
    for (long s = 0; s < H && s <= k_hi; ++s) {
      double first = 0.0;
      for (Eigen::Index c = 0; c < nch; ++c) first += std::fabs(Prow(s + 1)[c]);
      double acc = 0.0;  // Σ_{m < n} ‖block m‖₁
      for (long n = 0;; ++n) {
        const long k = s + n * H;
        if (k > k_hi) break;
        if (k >= k_lo) b.gamma_u[static_cast<std::size_t>(k - k_lo)] = first + acc;
        // Block m = n, needed by k + H: i in [s+1+nH, s+(n+1)H].
        const long i0 = s + 1 + n * H, i1 = s + (n + 1) * H;
        if (i1 > k_hi) break;  // the next sample s+(n+1)H = i1 is out of range
        const double* a = Prow(i0);
        const double* z = Prow(i1 + 1);
        for (Eigen::Index c = 0; c < nch; ++c) acc += std::fabs(z[c] - a[c]);
      }
    }
  }
  for (double g : b.gamma_u) b.gamma_u_max = std::max(b.gamma_u_max, g);
  return b;
}

std::vector<double> worst_sign_pattern(const LureModel& model, const ImpulseOptions& options,
                                       const OutputFunctional& out, long k, long steps) {
  options.validate(model);
  if (k < 0 || k >= steps)
    throw InputError("worst_sign_pattern: sample " + std::to_string(k) + " is not in 0 … " +
                     std::to_string(steps - 1) + " (the input of step k must exist)");
  const Discrete d = discretise(model, options);
  const Eigen::Index nch = d.Bu.cols();
  std::vector<int> ch = options.channels;
  if (ch.empty())
    for (int c = 0; c < model.channels(); ++c) ch.push_back(c);
  const int nc = model.channels();
  const long H = options.hold_steps;
  // Coefficient of w_j (j = k − i) summed over its hold block.
  std::vector<double> coef(static_cast<std::size_t>(steps / H + 1) * static_cast<std::size_t>(nch), 0.0);
  Eigen::RowVectorXd hu(nch);
  impulse(d, out, k, options.stop, [&](long i, const Eigen::RowVectorXd& p) {
    hu.noalias() = p * d.Bu;
    const long blk = (k - i) / H;
    for (Eigen::Index c = 0; c < nch; ++c) coef[static_cast<std::size_t>(blk) * static_cast<std::size_t>(nch) + static_cast<std::size_t>(c)] += hu[c];
  });
  std::vector<double> w(static_cast<std::size_t>(steps) * static_cast<std::size_t>(nc), 0.0);
  for (long j = 0; j <= k; ++j) {
    const long blk = j / H;
    for (Eigen::Index c = 0; c < nch; ++c) {
      const double a = coef[static_cast<std::size_t>(blk) * static_cast<std::size_t>(nch) + static_cast<std::size_t>(c)];
      w[static_cast<std::size_t>(j) * static_cast<std::size_t>(nc) + static_cast<std::size_t>(ch[static_cast<std::size_t>(c)])] =
          a > 0 ? -1.0 : (a < 0 ? 1.0 : 0.0);
    }
  }
  // The rest of the last block (j > k) keeps the block's value so that w stays held.
  const long end_blk = std::min(steps, (k / H + 1) * H);
  for (long j = k + 1; j < end_blk; ++j)
    for (int c = 0; c < nc; ++c)
      w[static_cast<std::size_t>(j) * static_cast<std::size_t>(nc) + static_cast<std::size_t>(c)] =
          w[static_cast<std::size_t>(k) * static_cast<std::size_t>(nc) + static_cast<std::size_t>(c)];
  return w;
}

double sine_residual_bound(double phi, double zbar) {
  if (!(zbar >= 0.0) || !std::isfinite(zbar) || !std::isfinite(phi))
    throw InputError("sine_residual_bound: z̄ = " + std::to_string(zbar) + " must be finite and ≥ 0");
  const double sp = std::sin(phi), cp = std::cos(phi);
  auto v = [&](double z) { return std::fabs(std::sin(phi + z) - sp - cp * z); };
  double best = std::max(v(zbar), v(-zbar));
  const double two_pi = 2.0 * std::numbers::pi;
  // Critical points −2φ + 2πn in [−z̄, z̄].
  const long n0 = static_cast<long>(std::ceil((-zbar + 2.0 * phi) / two_pi));
  const long n1 = static_cast<long>(std::floor((zbar + 2.0 * phi) / two_pi));
  for (long n = n0; n <= n1; ++n) {
    const double z = -2.0 * phi + two_pi * static_cast<double>(n);
    if (std::fabs(z) <= zbar) best = std::max(best, v(z));
  }
  return best * (1.0 + 1e-12) + 1e-14;
}

}  // namespace nadir::sim
