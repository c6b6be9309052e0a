#pragma once
// Axis scales and "nice" ticks: steps of 1, 2 or 5 × 10^k on linear axes, decades (with 2 and 5
// when the range is short) on log axes; labels with just enough decimals to tell ticks apart.
#include <string>
#include <string_view>
#include <vector>

namespace nadir::plot {

enum class Scale { kLinear, kLog };
std::string_view to_string(Scale scale);  ///< "linear" / "log"

struct Tick {
  double value = 0.0;
  std::string label;   ///< empty for minor ticks
  bool major = true;   ///< minor ticks (log axes: 2 … 9 × 10^k) get a short mark and no label
};

/// The nice step for a linear axis: the smallest of 1, 2, 5 × 10^k that is ≥ raw (raw > 0).
double nice_step(double raw);

/// Ticks inside [lo, hi] (lo < hi; for kLog 0 < lo). Linear: multiples of nice_step(range /
/// max_ticks), at most max_ticks + 1 of them and at least 2 when the range allows (ticks are
/// snapped to exact multiples so 0.1 + 0.2 prints "0.3"). Log: every decade, or every k-th when
/// there are more than max_ticks, with minor ticks at 2 … 9 × 10^k; when fewer than 2 decades fall
/// inside, 2 and 5 × 10^k are labelled too, and below that the linear rule is used.
std::vector<Tick> nice_ticks(double lo, double hi, Scale scale, int max_ticks = 6);

/// Formats a tick value with `decimals` digits after the point (no "-0"); values of magnitude
/// ≥ 1e7 or with more than 6 decimals use a short scientific form ("2.5e-08").
std::string tick_label(double value, int decimals);

/// Powers of ten as "10⁻⁵", "10⁸" (Unicode superscripts); plain numbers for 10^-3 … 10^4.
std::string power_of_ten_label(int exponent);

/// A data range widened for an axis: 5 % of the span on each side (linear; a zero span becomes
/// ±max(1, |v|)·0.05), or ±0.05 decade (log, non-positive values ignored). Returns {lo, hi} with
/// lo < hi; {0, 1} (linear) or {1, 10} (log) when there is no finite data.
struct Range {
  double lo = 0.0;
  double hi = 1.0;
};
Range padded_range(double data_min, double data_max, Scale scale, double pad_fraction = 0.05);

}  // namespace nadir::plot
