// The threshold search of one falsifying scenario (refiner.hpp): the probes of a level and the
// estimate of the crossing they are placed around.
#include "refiner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace nadir::engine::detail {

// Octasection: the 7 points dividing the bracket into eighths (hi − lo is a power of 8 when the
// bracket started as [0, top]).
void octasection_probes(const Bracket& b, std::vector<long long>& out) {
  const long long span = std::max<long long>(1, (b.hi - b.lo) / 8);
  for (int q = 1; q <= 7; ++q)
    if (b.lo + q * span < b.hi) out.push_back(b.lo + q * span);
}

// The first crossing of ε by a named sub-formula when every one's value at a feasible lo is known
// (a check that ran to the end): each sub-formula p taken as the line through (0, ρ_p(0) − ε) and
// (lo, ρ_p(lo) − ε), the smallest root of those that fall. For the linearised model a
// one-predicate sub-formula is exactly such a line, so this finds the crossing of the piece that
// breaks first even when another piece is tightest at lo; +∞ when nothing is known or none falls.
static double first_crossing(const Bracket& b, const AtZero& z, double lo) {
  double x = INFINITY;
  if (b.lo <= 0 || b.sub_lo_rho.size() != z.sub.size()) return x;
  for (std::size_t p = 0; p < z.sub.size(); ++p) {
    const double c = z.sub[p], v = b.sub_lo_rho[p] - z.eps;
    if (std::isfinite(c) && std::isfinite(v) && v >= 0.0 && c > v) x = std::min(x, lo * (c / (c - v)));
  }
  return x;
}

// Where ρ(μ) − ε crosses 0 inside the bracket, from what the checks at its ends said (NaN when
// they said nothing usable, e.g. a diverged end at −∞):
//  - both ends decided by the same piece (sub-formula and instance): regula falsi between them,
//    an end kept for a second level having its value halved per extra level (Illinois);
//  - else, when the check at lo gave every named sub-formula's value (it ran to the end), the
//    first of them to cross ε, each a line through its values at 0 and lo (first_crossing): the
//    piece tightest at lo is often not the one that breaks first;
//  - else a piece taken through its value at μ = 0: each predicate is affine in the outputs,
//    which are linear in μ for the linearised model, so a piece is close to a line from
//    (0, ρ_piece(0)) (exact for a one-predicate sub-formula and the linearised model) — the
//    piece that is tightest at lo (if lo > 0), else the one that broke the spec at hi;
//  - else regula falsi on the spec's ρ between the ends.
double estimate(const Bracket& b, const AtZero& z) {
  const double lo = static_cast<double>(b.lo), hi = static_cast<double>(b.hi);
  const double glo = std::ldexp(b.g_lo, -std::min(b.kept_lo > 1 ? b.kept_lo - 1 : 0, 60));
  const double ghi = std::ldexp(b.g_hi, -std::min(b.kept_hi > 1 ? b.kept_hi - 1 : 0, 60));
  auto falsi = [&](double gl, double gh) -> double {
    if (!(std::isfinite(gl) && std::isfinite(gh) && gl >= 0.0 && gh < 0.0)) return NAN;
    return lo + (hi - lo) * (gl / (gl - gh));
  };
  const bool same_piece = b.lo > 0 && b.sub_hi >= 0 && b.sub_lo == b.sub_hi && b.inst_lo == b.inst_hi;
  if (same_piece) return falsi(glo, ghi);
  if (const double x = first_crossing(b, z, lo); x < hi) return x;
  auto intercept = [&](int sub) {  // ρ_piece(0) − ε, or NaN
    return sub >= 0 && static_cast<std::size_t>(sub) < z.sub.size() ? z.sub[static_cast<std::size_t>(sub)]
                                                                     : NAN;
  };
  // Through the feasible end first: its value is exact when its check ran to the end, where the
  // infeasible end's is only the bound at the first violation.
  const double c_lo = intercept(b.sub_lo);
  if (b.lo > 0 && std::isfinite(c_lo) && std::isfinite(b.g_lo) && b.g_lo >= 0.0 && c_lo > b.g_lo) {
    const double x = lo * (c_lo / (c_lo - b.g_lo));
    if (x < hi) return x;
  }
  const double c_hi = intercept(b.sub_hi);
  if (std::isfinite(c_hi) && c_hi > 0.0 && std::isfinite(b.g_hi) && b.g_hi < 0.0) {
    const double x = hi * (c_hi / (c_hi - b.g_hi));
    if (x > lo) return x;
  }
  return falsi(glo, ghi);
}

// The probes of one level of the secant refinement, ascending and distinct, inside (lo, hi): the
// two grid points around the estimate and a fan outwards on each side whose gaps grow by a
// constant factor up to an eighth of the room from the bracket's end, so that a good estimate
// closes the bracket at once and a poor one still shrinks it. A bracket with at most k interior points is
// checked point by point; without an estimate the level divides the bracket evenly.
void secant_probes(const Bracket& b, const AtZero& z, int k, std::vector<long long>& out) {
  const long long interior = b.hi - b.lo - 1;
  if (interior <= k) {
    for (long long j = b.lo + 1; j < b.hi; ++j) out.push_back(j);
    return;
  }
  const double x = estimate(b, z);
  if (!std::isfinite(x)) {
    for (int q = 1; q <= k; ++q)
      out.push_back(b.lo + static_cast<long long>(static_cast<double>(interior + 1) * q / (k + 1)));
  } else {
    const double xc = std::clamp(x, static_cast<double>(b.lo + 1), static_cast<double>(b.hi - 2));
    const long long c0 = static_cast<long long>(std::floor(xc));
    out.push_back(c0);
    out.push_back(c0 + 1);
    const int rest = k - 2;
    const double room_lo = static_cast<double>(c0 - b.lo), room_hi = static_cast<double>(b.hi - c0 - 1);
    int m = rest / 2, n = rest - m;
    if (room_lo > room_hi) std::swap(m, n);  // an odd probe to the side with more room
    auto fan = [&](double room, int count, long long from, int dir) {
      if (count <= 0 || room <= 1.0) return;
      // Distances s, s², …, s^count with s^count = 7/8 of the room: the outermost probe leaves
      // an eighth of it (a poor estimate still shrinks the bracket by 8 on that side).
      const double s = std::pow(0.875 * room, 1.0 / count);
      double d = s;
      for (int i = 0; i < count; ++i, d *= s) {
        const long long j = from + dir * std::max<long long>(1, std::llround(d));
        if (j > b.lo && j < b.hi) out.push_back(j);
      }
    };
    fan(room_lo, m, c0, -1);
    fan(room_hi, n, c0 + 1, +1);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

// After an interruption: the number N of leading scenarios 0 … N−1 whose answer is known, so that
// μ̂ is exactly their scenario solution μ*_N. Every scenario below `start` was checked at the
// bound of its round; N stops at the first whose refinement is still open and at the first whose
// refinement was cut off by a bound that needed a scenario ≥ N (for scenarios 0 … N−1 alone that
// bound may not hold).
long completed_prefix(long start, const Refiner& refiner) {
  long n = std::min(start, refiner.first_open());
  for (bool again = true; again;) {
    again = false;
    for (const auto& [sc, relied] : refiner.pruned())
      if (sc < n && relied >= n) {
        n = sc;
        again = true;
      }
  }
  return n;
}

}  // namespace nadir::engine::detail
