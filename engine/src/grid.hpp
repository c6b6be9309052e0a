#pragma once
// Internal: the fixed dyadic threshold grid shared by bisect.cpp and compare.cpp.
//
// μ_j = j·h, h = μ_max·2^−K, j = 0 … 2^K, with K = 3·levels the smallest multiple of 3 (at least
// 3) such that h ≤ tol. K is at most kMaxGridBits = 48, so every index fits a long long with room
// to spare and every grid point j·h is an exact double (j < 2^53, h a power-of-two multiple of
// μ_max): two indices never give the same μ, and μ_j < μ_{j+1} always. Options that would need
// a finer grid are refused by validate_grid (the field, its value, the rule and a hint).
#include <cmath>
#include <string>

namespace nadir::engine::detail {

inline constexpr int kMaxGridBits = 48;     // 2^48 ≈ 2.8·10^14 grid steps below μ_max
inline constexpr double kMaxMuMax = 1.0e6;  // p.u. of the case base (10^8 MW on 100 MVA)

struct Grid {
  int levels = 0;     // K / 3 (octasection levels from [0, μ_max] to one grid step)
  long long top = 0;  // 2^K: the index of μ_max
  double h = 0.0;     // grid step (p.u.)
  double mu(long long j) const { return static_cast<double>(j) * h; }
  /// The largest grid index j with μ_j ≤ mu (mu ≥ 0), clamped to [0, top].
  long long floor_index(double mu) const {
    if (!(mu > 0.0)) return 0;
    const double j = std::floor(mu / h);
    if (j >= static_cast<double>(top)) return top;
    long long i = static_cast<long long>(j);
    while (i > 0 && this->mu(i) > mu) --i;  // mu / h may round up
    while (i < top && this->mu(i + 1) <= mu) ++i;
    return i;
  }
};

/// Throws InputError unless 0 < tol < mu_max ≤ kMaxMuMax and mu_max / tol ≤ 2^kMaxGridBits.
/// `who` names the options struct in the message (e.g. "BisectOptions").
void validate_grid(const std::string& who, double mu_max, double tol);

/// The grid of validated options (validate_grid).
Grid make_grid(double mu_max, double tol);

}  // namespace nadir::engine::detail
