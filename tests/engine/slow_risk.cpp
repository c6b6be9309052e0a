// Slow oracle (label `slow`): the paper's bound at Q = 10⁷ for large k, where no closed form or
// mpmath value is at hand, against the long-double evaluation of the paper's polynomial itself.
// Each check sums 10⁷ terms about 32 times (~10 s per k on the development machine).
#include <gtest/gtest.h>

#include <cmath>

#include "nadir/engine/risk.hpp"

namespace nadir::engine {
namespace {

// S(ε) = Σ_{q=k..Q} C(q,k) t^(q−k) / (C(Q,k) t^(Q−k)), t = 1 − ε, by the product recurrence
// C(q−1,k)/C(q,k) = (q−k)/q; the equation is S = (Q+1)/β and S increases with ε. Rounding: each
// term carries ≤ 2(Q−q) long-double roundings (u = 2^−64 ≈ 5.4e−20), so S is within
// 2·10⁷·5.4e−20 ≈ 1.1e−12 relative (worst case; a random walk gives ~1e−16), and
// d ln S / d ln ε ≥ 1 at the root, so the root is within 1.1e−12 relative as well.
long double poly_s(long k, long Q, long double eps) {
  const long double t = 1.0L - eps;
  long double term = 1.0L, s = 1.0L;
  for (long q = Q; q > k; --q) {
    term *= static_cast<long double>(q - k) / (static_cast<long double>(q) * t);
    s += term;
  }
  return s;
}

TEST(RiskNonconvexSlow, AgreesWithTheLongDoublePolynomialAtQ1e7ForLargeK) {
  const long Q = 10000000;
  const double beta = 0.05;
  const long double target = (Q + 1.0L) / beta;
  for (long k : {1L, 100000L, 5000000L, 9999000L}) {
    const double got = eps_nonconvex(k, Q, beta);
    // Bracket the polynomial's root within 1e−9 relative of `got`, then bisect 30 times.
    const long double h = 1e-9L * std::min<long double>(got, 1.0L - got) + 4e-16L;
    long double lo = got - h, hi = got + h;
    ASSERT_LT(poly_s(k, Q, lo), target) << "k " << k;
    ASSERT_GT(poly_s(k, Q, hi), target) << "k " << k;
    for (int it = 0; it < 30; ++it) {
      const long double mid = 0.5L * (lo + hi);
      (poly_s(k, Q, mid) < target ? lo : hi) = mid;
    }
    const double want = static_cast<double>(0.5L * (lo + hi));
    EXPECT_LT(std::fabs(got - want) / want, 2e-12) << "k " << k << " got " << got;
    std::printf("[ risk     ] Q = 1e7, k = %ld: eps = %.17g, oracle %.17g, rel %.1e\n", k, got,
                want, std::fabs(got - want) / want);
  }
}

}  // namespace
}  // namespace nadir::engine
