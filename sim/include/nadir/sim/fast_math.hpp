#pragma once
// Branch-free, auto-vectorisable sine for the simulator's hot loop.
//
// Why not std::sin: glibc's scalar sin costs ~15 ns, and the Lur'e nonlinearity needs one sine per
// line per scenario step (9 for ieee9), which alone would exceed the whole step budget. Eigen 3.4
// vectorises sin only for float. This kernel is fdlibm/FreeBSD's __kernel_sin/__kernel_cos
// (minimax polynomials on [-π/4, π/4], coefficients copied from msun/src/k_sin.c, k_cos.c) after a
// three-part Cody–Waite reduction by π/2 (constants from msun/src/e_rem_pio2.c). Every step is
// plain double arithmetic and compares, so GCC vectorises loops over it with SSE2/AVX alike, and
// the same element gives the same bits whether it lands in a vector body or a scalar epilogue
// (nadir builds with -ffp-contract=off), which keeps results independent of batch size.
//
// Accuracy: within 1 ulp of the correctly rounded sine for |x| ≤ kFastSinMaxArg (tested against
// std::sin in tests/sim/test_fast_math.cpp). Beyond that the reduction loses bits, so callers use
// fast_sin_span(), which redoes such (rare, already diverging) arguments with std::sin.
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
  constexpr double kRound = 6755399441055744.0;            // 1.5·2^52: adding it rounds to integer
  // Nearest quadrant index k (exact integer in a double) and the reduced argument r ∈ [-π/4, π/4].
  const double kd = (x * kInvPio2 + kRound) - kRound;
  const double r = ((x - kd * kPio2_1) - kd * kPio2_2) - kd * kPio2_3;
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

/// out[i] = sin(in[i]) for i < count; in and out must not alias. Arguments beyond kFastSinMaxArg
/// (and ±∞, NaN) are recomputed with std::sin so the result is always right.
inline void fast_sin_span(const double* in, double* out, std::size_t count) {
  // Two simple loops rather than one: GCC vectorises the sine loop, and the range check as an
  // integer OR-reduction on the bit patterns (for non-negative doubles, including +∞ and NaN, the
  // IEEE bit pattern orders like the value), which a double max-reduction would not allow.
  for (std::size_t i = 0; i < count; ++i) out[i] = fast_sin(in[i]);
  constexpr long long kAbsMask = 0x7fffffffffffffffLL;
  const long long limit = std::bit_cast<long long>(kFastSinMaxArg);
  long long out_of_range = 0;
  for (std::size_t i = 0; i < count; ++i)
    out_of_range |= static_cast<long long>((std::bit_cast<long long>(in[i]) & kAbsMask) > limit);
  if (out_of_range) {
    for (std::size_t i = 0; i < count; ++i)
      if (std::fabs(in[i]) > kFastSinMaxArg) out[i] = std::sin(in[i]);
  }
}

}  // namespace nadir::sim
