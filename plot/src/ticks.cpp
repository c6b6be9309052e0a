#include "nadir/plot/ticks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace nadir::plot {

std::string_view to_string(Scale scale) { return scale == Scale::kLog ? "log" : "linear"; }

double nice_step(double raw) {
  if (!(raw > 0.0) || !std::isfinite(raw)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  // Relative slack 1e-9: raw = 0.2 must give 0.2, not 0.5, despite rounding in the division.
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw * (1.0 - 1e-9)) return m * p;
  return 10.0 * p;
}

std::string tick_label(double value, int decimals) {
  char buf[64];
  if (value == 0.0) value = 0.0;  // no "-0"
  if (std::fabs(value) >= 1e7 || decimals > 6) {
    std::snprintf(buf, sizeof buf, "%.3g", value);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", std::max(0, decimals), value);
  }
  std::string s(buf);
  if (s == "-0" || (s.size() > 1 && s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos))
    s.erase(0, 1);
  return s;
}

namespace {
std::string superscript_label(int exponent) {
  static const char* const kSup[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  std::string s = "10";
  if (exponent < 0) s += "⁻";
  const std::string digits = std::to_string(std::abs(exponent));
  for (char d : digits) s += kSup[d - '0'];
  return s;
}
}  // namespace

std::string power_of_ten_label(int exponent) {
  if (exponent >= -3 && exponent <= 4) {
    if (exponent >= 0) return "1" + std::string(static_cast<std::size_t>(exponent), '0');
    return "0." + std::string(static_cast<std::size_t>(-exponent - 1), '0') + "1";
  }
  return superscript_label(exponent);
}

namespace {

int decimals_for(double step) {
  // Enough digits to write every multiple of step exactly (step = m·10^k with m ∈ {1, 2, 5}).
  return std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
}

std::vector<Tick> linear_ticks(double lo, double hi, int max_ticks) {
  std::vector<Tick> ticks;
  const double span = hi - lo;
  if (!(span > 0.0) || !std::isfinite(span)) return ticks;
  max_ticks = std::max(1, max_ticks);
  double step = nice_step(span / max_ticks);
  // Fewer than 2 ticks inside (a narrow range between two multiples): halve the step down the
  // 1-2-5 ladder until two fit.
  for (int guard = 0; guard < 6; ++guard) {
    const double first = std::ceil(lo / step - 1e-9);
    const double last = std::floor(hi / step + 1e-9);
    if (last - first >= 1.0) break;
    // One rung down the 1-2-5 ladder: 5 -> 2 -> 1 -> 0.5 (× 10^k).
    const double p = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    const double m = std::round(step / p);
    step = m >= 5.0 ? 2.0 * p : (m >= 2.0 ? p : 0.5 * p);
  }
  const int dec = decimals_for(step);
  const double first = std::ceil(lo / step - 1e-9);
  const double last = std::floor(hi / step + 1e-9);
  for (double j = first; j <= last + 0.5; j += 1.0) {
    // Snap to the exact multiple (j·step, not a running sum) and then round to the label's digits
    // so the value and its label agree: 0.1 + 0.2 is written 0.3 and placed at 0.3.
    double v = j * step;
    if (dec <= 15) {
      const double scale = std::pow(10.0, dec);
      v = std::round(v * scale) / scale;
    }
    if (v < lo - 1e-9 * span || v > hi + 1e-9 * span) continue;
    ticks.push_back({v, tick_label(v, dec), true});
  }
  return ticks;
}

}  // namespace

std::vector<Tick> nice_ticks(double lo, double hi, Scale scale, int max_ticks) {
  if (scale == Scale::kLinear) return linear_ticks(lo, hi, max_ticks);
  std::vector<Tick> ticks;
  if (!(lo > 0.0) || !(hi > lo) || !std::isfinite(hi)) return ticks;
  const double llo = std::log10(lo), lhi = std::log10(hi);
  const int d0 = static_cast<int>(std::ceil(llo - 1e-9)), d1 = static_cast<int>(std::floor(lhi + 1e-9));
  const int decades = d1 - d0 + 1;
  if (decades >= 2) {
    const int every = std::max(1, (decades + max_ticks - 1) / std::max(1, max_ticks));
    // One style per axis: plain numbers only when every labelled decade has a short plain form.
    const bool plain = d0 >= -3 && d1 <= 4;
    for (int d = d0; d <= d1; ++d) {
      const double v = std::pow(10.0, d);
      if (((d % every) + every) % every == 0)
        ticks.push_back({v, plain ? power_of_ten_label(d) : superscript_label(d), true});
      else ticks.push_back({v, "", false});
    }
    if (every == 1 && decades <= 6) {
      for (int d = d0 - 1; d <= d1; ++d)
        for (int m = 2; m <= 9; ++m) {
          const double v = m * std::pow(10.0, d);
          if (v >= lo && v <= hi) ticks.push_back({v, "", false});
        }
    }
    std::sort(ticks.begin(), ticks.end(), [](const Tick& a, const Tick& b) { return a.value < b.value; });
    return ticks;
  }
  // Less than two decades: 1, 2, 5 × 10^k labelled.
  for (int d = d0 - 1; d <= d1; ++d)
    for (int m : {1, 2, 5}) {
      const double v = m * std::pow(10.0, d);
      if (v >= lo * (1 - 1e-12) && v <= hi * (1 + 1e-12)) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", v);
        ticks.push_back({v, buf, true});
      }
    }
  if (ticks.size() >= 2) return ticks;
  return linear_ticks(lo, hi, std::min(max_ticks, 5));
}

Range padded_range(double data_min, double data_max, Scale scale, double pad_fraction) {
  if (scale == Scale::kLog) {
    if (!(data_min > 0.0) || !std::isfinite(data_min) || !std::isfinite(data_max) || data_max < data_min)
      return {1.0, 10.0};
    double a = std::log10(data_min), b = std::log10(data_max);
    if (b - a < 1e-12) {
      a -= 0.5;
      b += 0.5;
    }
    const double pad = std::max(0.05, pad_fraction * (b - a));
    return {std::pow(10.0, a - pad), std::pow(10.0, b + pad)};
  }
  if (!std::isfinite(data_min) || !std::isfinite(data_max) || data_max < data_min) return {0.0, 1.0};
  double span = data_max - data_min;
  if (span <= 0.0) {
    const double half = std::max(1.0, std::fabs(data_min)) * 0.05;
    return {data_min - half, data_max + half};
  }
  return {data_min - pad_fraction * span, data_max + pad_fraction * span};
}

}  // namespace nadir::plot
