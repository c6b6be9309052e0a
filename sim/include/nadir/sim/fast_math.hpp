#pragma once
// Branch-free, auto-vectorisable sine for the simulator's hot loop.
//
// Why not std::sin: glibc's scalar sin costs ~15 ns, and the Lur'e nonlinearity needs one sine per
// line per scenario step (9 for ieee9), which alone would exceed the whole step budget. Eigen 3.4
// vectorises sin only for float. This kernel is fdlibm/FreeBSD's __kernel_sin/__kernel_cos
// (minimax polynomials on [-π/4, π/4], coefficients copied from msun/src/k_sin.c, k_cos.c) after a
// four-part Cody–Waite reduction by π/2 (constants from msun/src/e_rem_pio2.c). Every step is
// plain double arithmetic and compares, so GCC vectorises loops over it with SSE2/AVX alike, and
// the same element gives the same bits whether it lands in a vector body or a scalar epilogue
// (nadir builds with -ffp-contract=off), which keeps results independent of batch size.
//
// Accuracy (derived and measured against long-double sinl in tests/sim/test_fast_math.cpp): < 1 ulp
// for |x| ≤ π/4, ≤ 4 ulp for |x| ≤ kFastSinMaxArg (measured worst 2.1 ulp: the reduced argument
// is rounded and its tail, which fdlibm passes on, is dropped). Beyond that the reduction loses
// bits, so callers use std::sin there (rare, already diverging arguments).
//
// The simulator's step loop calls lure_sine_span(), which needs no reduction for line angles
// within 45° of their equilibrium and falls back on fast_sin beyond.
#include <bit>
#include <cmath>
#include <cstddef>

namespace nadir::sim {

/// Largest |x| for which fast_sin keeps full accuracy: |k| < 2^19 quadrants, so k·pio2_1 (33
/// significant bits) is exact.
inline constexpr double kFastSinMaxArg = 8.0e5;

/// sin(x) for |x| ≤ kFastSinMaxArg, branch-free.
inline double fast_sin(double x) {
  constexpr double kInvPio2 = 6.36619772367581382433e-01;  // 2/π
  constexpr double kPio2_1 = 1.57079632673412561417e+00;   // first 33 bits of π/2
  constexpr double kPio2_2 = 6.07710050630396597660e-11;   // next 33 bits
  constexpr double kPio2_3 = 2.02226624871116645580e-21;   // next 33 bits
  constexpr double kPio2_3t = 8.47842766036889956997e-32;  // π/2 − (the three above)
  constexpr double kRound = 6755399441055744.0;            // 1.5·2^52: adding it rounds to integer
  // Nearest quadrant index k (exact integer in a double) and the reduced argument r ∈ [-π/4, π/4].
  const double kd = (x * kInvPio2 + kRound) - kRound;
  const double r = (((x - kd * kPio2_1) - kd * kPio2_2) - kd * kPio2_3) - kd * kPio2_3t;
  // n = k mod 4 without integer ops: floor(k/4) = round(k/4 − 0.375) exactly, as k/4 has a
  // fractional part in {0, .25, .5, .75}.
  const double fq = (kd * 0.25 - 0.375 + kRound) - kRound;
  const double n = kd - 4.0 * fq;
  const double z = r * r;
  // __kernel_sin (k_sin.c), tail y = 0.
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double sr = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  const double s = r + (z * r) * (S1 + z * sr);
  // __kernel_cos (k_cos.c), tail y = 0.
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double w4 = z * z;
  const double cr = z * (C1 + z * (C2 + z * C3)) + w4 * w4 * (C4 + z * (C5 + z * C6));
  const double hz = 0.5 * z;
  const double w = 1.0 - hz;
  const double c = w + (((1.0 - w) - hz) + z * cr);
  // Quadrant: 0 → sin r, 1 → cos r, 2 → −sin r, 3 → −cos r. Selected with exact arithmetic
  // instead of ?: (which GCC does not if-convert here, leaving control flow in callers' loops):
  // up = floor(n/2) and odd = n − 2·up are exactly 0 or 1, so s·(1 − odd) + c·odd is exactly s
  // or c, and the product with 1 − 2·up exactly ± that (only the sign of a zero may change).
  const double up = (n * 0.5 - 0.25 + kRound) - kRound;
  const double odd = n - 2.0 * up;
  return (s * (1.0 - odd) + c * odd) * (1.0 - 2.0 * up);
}

/// Largest |z| for which lure_sine_small() is used: the minimax polynomials of the fdlibm kernels
/// hold on [−π/4, π/4] (a bound just below π/4, so that rounding in the check cannot let an
/// argument past the interval).
inline constexpr double kLureSmallMaxArg = 0.785398;

/// v = sin(φ + z) − sin φ − cos φ·z for |z| ≤ kLureSmallMaxArg, from sp = sin φ and cp = cos φ,
/// as sin φ·(cos z − 1) + cos φ·(sin z − z). Both brackets come straight from fdlibm's kernels
/// (fast_sin's coefficients) without forming cos z or sin z, so each keeps its relative accuracy
/// (a few 10⁻¹⁵: the kernels' leading coefficients S1, C1 differ from −1/6, 1/24 by that much)
/// where the textbook sin(φ+z) − sin φ − cos φ·z loses everything but an absolute 10⁻¹⁶ to
/// cancellation (v is O(z²)). No reduction and no quadrant select: about half the work of
/// fast_sin. Branch-free; same bits in vector body and scalar epilogue (-ffp-contract=off).
inline double lure_sine_small(double z, double sp, double cp) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z2 = z * z;
  // sin z − z = z³·(S1 + z²·(S2 + …)), __kernel_sin without its leading x.
  const double sr = S2 + z2 * (S3 + z2 * (S4 + z2 * (S5 + z2 * S6)));
  const double sin_m_z = (z2 * z) * (S1 + z2 * sr);
  // cos z − 1 = −z²/2 + z²·cr, __kernel_cos without its leading 1.
  const double w4 = z2 * z2;
  const double cr = z2 * (C1 + z2 * (C2 + z2 * C3)) + w4 * w4 * (C4 + z2 * (C5 + z2 * C6));
  const double cos_m_1 = z2 * cr - 0.5 * z2;
  return sp * cos_m_1 + cp * sin_m_z;
}

/// out[i] = sin(φ + z[i]) − sin φ − cos φ·z[i] for i < count (the Lur'e line nonlinearity), from
/// phi = φ, sp = sin φ, cp = cos φ; z and out must not alias. |z| ≤ kLureSmallMaxArg takes
/// lure_sine_small(); a larger |z| (a line past 45°, or ±∞, NaN) is recomputed from the sine of
/// the full angle, so every element gets one fixed formula chosen by its own value only and the
/// result does not depend on its neighbours.
inline void lure_sine_span(const double* z, double phi, double sp, double cp, double* out,
                           std::size_t count) {
  // Two simple loops rather than one: GCC vectorises the polynomial loop, and the range check as
  // an integer OR-reduction on the bit patterns (for non-negative doubles, including +∞ and NaN,
  // the IEEE bit pattern orders like the value), which a double max-reduction would not allow.
  for (std::size_t i = 0; i < count; ++i) out[i] = lure_sine_small(z[i], sp, cp);
  constexpr long long kAbsMask = 0x7fffffffffffffffLL;
  const long long limit = std::bit_cast<long long>(kLureSmallMaxArg);
  long long large = 0;
  for (std::size_t i = 0; i < count; ++i)
    large |= static_cast<long long>((std::bit_cast<long long>(z[i]) & kAbsMask) > limit);
  if (large) {
    for (std::size_t i = 0; i < count; ++i) {
      if (!(std::fabs(z[i]) <= kLureSmallMaxArg)) {
        const double x = phi + z[i];
        const double sx = std::fabs(x) <= kFastSinMaxArg ? fast_sin(x) : std::sin(x);
        out[i] = (sx - sp) - cp * z[i];
      }
    }
  }
}

}  // namespace nadir::sim
