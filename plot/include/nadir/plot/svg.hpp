#pragma once
// Text helpers of the SVG writer: XML escaping, compact coordinates, text width estimates.
#include <string>
#include <string_view>

namespace nadir::plot {

/// Escapes & < > " ' for XML text and attribute values; drops bytes XML 1.0 forbids (control
/// characters other than tab, newline and carriage return) so the output always parses.
std::string xml_escape(std::string_view text);

/// A coordinate in pixels with at most 2 decimals, trailing zeros dropped ("12.5", "-3", "0").
/// Non-finite values must never reach it: it returns "0" for them (callers skip such points).
std::string coord(double pixels);

/// Number of Unicode code points of UTF-8 text.
int utf8_length(std::string_view text);

/// Estimated width in pixels of `text` at `font_size` px in a sans-serif font: 0.6 em per code
/// point (DejaVu Sans averages about 0.55 em; the margin keeps labels from touching).
double text_width(std::string_view text, double font_size);

/// A short general-purpose number for annotations: `digits` significant digits, no trailing
/// zeros ("0.8779", "1.2e-05", "87.79").
std::string format_number(double value, int digits = 4);

}  // namespace nadir::plot
