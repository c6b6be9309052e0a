// The simulator's sine kernels (sim/include/nadir/sim/fast_math.hpp) against independent oracles:
// glibc's long-double sinl for fast_sin, and Taylor series summed in long double for the Lur'e
// nonlinearity's small-angle form.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "nadir/sim/fast_math.hpp"

namespace nadir::sim {
namespace {

// Distance in units in the last place of the double nearest to `exact`.
double ulps(double got, long double exact) {
  const double e = static_cast<double>(exact);
  const double ulp = std::nextafter(std::fabs(e), std::numeric_limits<double>::infinity()) - std::fabs(e);
  return static_cast<double>(std::fabs(static_cast<long double>(got) - exact) / ulp);
}

// Bounds. |x| ≤ π/4: no reduction (k = 0, r = x exactly), so only fdlibm's kernel error, < 1 ulp.
// Beyond: x − k·pio2_1 and the subtraction of k·pio2_2 are exact (33-bit parts, |k| < 2¹⁹), the
// next two subtractions round once each (≤ ½ ulp of r; the four parts leave π/2 − Σ below
// 10⁻⁴⁷, so even a sine of 10⁻¹⁷ next to a multiple of π keeps its digits) and the tail of r is
// not passed to the kernel (≤ ½ ulp): 1.5 ulp of r, which a sine of r ∈ [½, π/4] can turn into
// 3 ulp of a result in the binade below, plus the kernel's < 1 ulp: ≤ 4 ulp. Long double has 11
// more bits than double, so sinl's own error moves the measured figures by < 2⁻¹¹ ulp.
TEST(FastSin, IsWithinTheDerivedUlpBoundsOfLongDoubleSine) {
  std::mt19937_64 rng(42);
  std::vector<double> xs;
  for (double scale : {1e-8, 1e-3, 0.5, 1.0, 3.0, 10.0, 1e3, 1e5, kFastSinMaxArg}) {
    std::uniform_real_distribution<double> u(-scale, scale);
    for (int i = 0; i < 20000; ++i) xs.push_back(u(rng));
  }
  // Next to the multiples of π/2 (the quadrant edges, where the reduced argument is smallest or
  // the quadrant select switches).
  for (int k = -2000; k <= 2000; ++k) {
    const double x = k * (std::numbers::pi / 2);
    for (double d : {-1e-9, 0.0, 1e-9}) xs.push_back(x + d);
    xs.push_back(std::nextafter(x, 1e9));
    xs.push_back(std::nextafter(x, -1e9));
  }
  double worst_small = 0.0, worst = 0.0, at = 0.0;
  for (double x : xs) {
    const double e = ulps(fast_sin(x), sinl(static_cast<long double>(x)));
    if (std::fabs(x) <= std::numbers::pi / 4) worst_small = std::max(worst_small, e);
    if (e > worst) worst = e, at = x;
  }
  std::printf("fast_sin: worst %.3f ulp for |x| <= pi/4, %.3f ulp overall (at x = %.17g), %zu arguments\n",
              worst_small, worst, at, xs.size());
  EXPECT_LT(worst_small, 1.0);
  EXPECT_LE(worst, 4.0);
}

// sin z − z and cos z − 1 by their Taylor series in long double: the terms fall factorially for
// |z| ≤ π/4, so 30 terms leave a truncation far below long double's 2⁻⁶⁴.
long double sin_minus_z(long double z) {
  long double term = z, sum = 0.0L;
  for (int k = 1; k < 30; ++k) {
    term *= -z * z / ((2 * k) * (2 * k + 1));
    sum += term;
  }
  return sum;
}
long double cos_minus_1(long double z) {
  long double term = 1.0L, sum = 0.0L;
  for (int k = 1; k < 30; ++k) {
    term *= -z * z / ((2 * k - 1) * (2 * k));
    sum += term;
  }
  return sum;
}

// The small-angle form v = sin φ·(cos z − 1) + cos φ·(sin z − z) keeps relative accuracy in each
// bracket. Error budget per bracket: fdlibm's leading coefficients are minimax, not Taylor — S1
// differs from −1/6 by 3.4e-16 (relative 2.05e-15) and C1 from 1/24 by 6.5e-17 (relative
// 1.56e-15), which dominates for small z; the minimax residual (2⁻⁵⁸ of sin, 2⁻⁵⁸ of cos, i.e.
// ≤ 5e-16 of the brackets at z = π/4) and ~8 roundings of 2⁻⁵³ add < 1.5e-15. So each bracket is
// within 3.6e-15 relative, and v (two products and a sum: 3 more roundings) within
// 4e-15·(|sin φ·(cos z − 1)| + |cos φ·(sin z − z)|) absolute.
TEST(LureSine, SmallAngleFormKeepsRelativeAccuracyAgainstTheTaylorSeries) {
  const std::vector<double> phis{-1.3, -0.4, 0.0, 0.02, 0.3, 0.9, 1.5, 2.8};
  double worst = 0.0;
  for (double phi : phis) {
    const double sp = std::sin(phi), cp = std::cos(phi);
    for (double mag = 1e-9; mag <= kLureSmallMaxArg; mag *= 1.07) {
      for (double z : {mag, -mag, kLureSmallMaxArg, -kLureSmallMaxArg}) {
        const long double a = sp * cos_minus_1(z), b = cp * sin_minus_z(z);
        const long double exact = a + b;
        const double scale = static_cast<double>(std::fabs(a) + std::fabs(b));
        const double err = static_cast<double>(std::fabs(lure_sine_small(z, sp, cp) - exact)) / scale;
        worst = std::max(worst, err);
        ASSERT_LE(err, 4e-15) << "phi " << phi << " z " << z;
      }
    }
  }
  std::printf("lure_sine_small: worst error %.3g relative to the terms' magnitudes\n", worst);
}

// The textbook form's cancellation: at z = 1e-6 on φ = 0.3 it keeps only ~6 digits of v ~ 1e-13,
// the small-angle form all of them (against the long-double series).
TEST(LureSine, BeatsTheTextbookFormWhereItCancels) {
  const double phi = 0.3, sp = std::sin(phi), cp = std::cos(phi), z = 1e-6;
  const long double exact = sp * cos_minus_1(z) + cp * sin_minus_z(z);
  const double textbook = std::sin(phi + z) - sp - cp * z;
  const double small = lure_sine_small(z, sp, cp);
  const double rel_small = static_cast<double>(std::fabs(small - exact) / std::fabs(exact));
  const double rel_textbook = static_cast<double>(std::fabs(textbook - exact) / std::fabs(exact));
  EXPECT_LT(rel_small, 1e-14);
  EXPECT_GT(rel_textbook, 1e-6);  // |error| ~ 2⁻⁵³·(|sin(φ+z)| + |sin φ|) ≈ 6e-17 against 1.5e-13
}

// Past 45° (and for ±∞, NaN) the span switches to the full-angle form, element by element: an
// element's value is the same whatever its neighbours and wherever it sits in the span (the
// simulator's batch-size independence rests on this).
TEST(LureSine, SpanChoosesTheFormPerElementAndIgnoresNeighbours) {
  const double phi = 0.4, sp = std::sin(phi), cp = std::cos(phi);
  const std::vector<double> z{0.1, -0.7, 0.9, -2.5, kLureSmallMaxArg, std::nextafter(kLureSmallMaxArg, 1.0),
                              std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(),
                              1e-12, 2e6};
  std::vector<double> out(z.size());
  lure_sine_span(z.data(), phi, sp, cp, out.data(), z.size());
  for (std::size_t i = 0; i < z.size(); ++i) {
    double alone = 0.0;
    lure_sine_span(&z[i], phi, sp, cp, &alone, 1);
    if (std::isnan(z[i]) || std::isinf(z[i])) {
      EXPECT_TRUE(std::isnan(out[i])) << i;
      EXPECT_TRUE(std::isnan(alone)) << i;
      continue;
    }
    EXPECT_EQ(std::bit_cast<long long>(out[i]), std::bit_cast<long long>(alone)) << "element " << i;
    const double textbook = std::sin(phi + z[i]) - sp - cp * z[i];
    if (std::fabs(z[i]) <= kLureSmallMaxArg) {
      EXPECT_EQ(out[i], lure_sine_small(z[i], sp, cp)) << i;
    } else {
      // fast_sin (or std::sin past its range) of the full angle: within an ulp of the textbook
      // value's terms.
      EXPECT_NEAR(out[i], textbook, 4e-16 * (1.0 + std::fabs(cp * z[i]))) << i;
    }
  }
}

}  // namespace
}  // namespace nadir::sim
