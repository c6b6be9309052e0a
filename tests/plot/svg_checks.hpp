#pragma once
// Checks every produced SVG must pass (used by tests/plot and tests/apps/test_plot_cli.cpp):
// well-formed XML (xml_check.hpp), an <svg> root in the SVG namespace, every coordinate attribute
// and every path number finite, no browser-only elements, and per panel a frame, an x and a y axis
// whose labelled ticks lie inside the frame and, on linear axes, are equally spaced multiples of
// 1, 2 or 5 × 10^k.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "plot/xml_check.hpp"

namespace nadir::testing {

/// Parses a number written by the SVG writer; NaN if the text is not one.
inline double parse_number(const std::string& s) {
  if (s.empty()) return NAN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return NAN;
  return v;
}

/// Numbers of a path's d attribute; false when a token is neither a command letter nor a number.
inline bool path_numbers(const std::string& d, std::vector<double>& out) {
  std::size_t i = 0;
  while (i < d.size()) {
    const char c = d[i];
    if (c == ' ' || c == ',') {
      ++i;
      continue;
    }
    if (c == 'M' || c == 'L' || c == 'Z') {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < d.size() && (std::isdigit(static_cast<unsigned char>(d[j])) || d[j] == '.' || d[j] == '-' || d[j] == 'e' || d[j] == '+'))
      ++j;
    if (j == i) return false;  // e.g. "nan", "inf"
    const double v = parse_number(d.substr(i, j - i));
    if (!std::isfinite(v)) return false;
    out.push_back(v);
    i = j;
  }
  return true;
}

struct PanelInfo {
  const XmlNode* node = nullptr;
  std::string title;
  double left = 0, top = 0, width = 0, height = 0;  ///< the frame
  std::vector<double> x_ticks, y_ticks;             ///< values of the labelled linear ticks
  int series = 0, bands = 0, markers = 0, rules = 0, cells = 0;
};

inline double tick_value(const std::string& label) {
  // Log labels "10⁻⁵" / "10⁸": decode the superscripts.
  static const char* const kSup[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  if (label.rfind("10", 0) == 0 && label.size() > 2 && static_cast<unsigned char>(label[2]) >= 0x80) {
    std::string rest = label.substr(2);
    bool neg = false;
    if (rest.rfind("⁻", 0) == 0) {
      neg = true;
      rest = rest.substr(std::string("⁻").size());
    }
    int e = 0;
    while (!rest.empty()) {
      bool found = false;
      for (int d = 0; d < 10; ++d)
        if (rest.rfind(kSup[d], 0) == 0) {
          e = 10 * e + d;
          rest = rest.substr(std::string(kSup[d]).size());
          found = true;
        }
      if (!found) return NAN;
    }
    return std::pow(10.0, neg ? -e : e);
  }
  return parse_number(label);
}

/// True when the values are equally spaced by m × 10^k, m ∈ {1, 2, 5} (relative 1e-6).
inline bool nice_linear(const std::vector<double>& v) {
  if (v.size() < 2) return true;
  const double step = v[1] - v[0];
  if (!(step > 0)) return false;
  for (std::size_t i = 2; i < v.size(); ++i)
    if (std::fabs((v[i] - v[i - 1]) - step) > 1e-6 * step) return false;
  const double p = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  const double m = step / p;
  for (double n : {1.0, 2.0, 5.0, 10.0})
    if (std::fabs(m - n) < 1e-6 * n) {
      // Multiples of the step (ticks are k·step, not offset).
      for (double x : v)
        if (std::fabs(x / step - std::round(x / step)) > 1e-6) return false;
      return true;
    }
  return false;
}

/// Runs every generic check (EXPECTs) and returns the parsed document and its panels.
struct SvgInfo {
  std::unique_ptr<XmlNode> root;
  std::vector<PanelInfo> panels;
};

inline SvgInfo check_svg(const std::string& text) {
  SvgInfo info;
  try {
    info.root = parse_xml(text);
  } catch (const std::exception& e) {
    ADD_FAILURE() << e.what();
    return info;
  }
  const XmlNode& svg = *info.root;
  EXPECT_EQ(svg.name, "svg");
  EXPECT_EQ(svg.attr("xmlns"), "http://www.w3.org/2000/svg");
  EXPECT_TRUE(std::isfinite(parse_number(svg.attr("width"))));
  EXPECT_TRUE(std::isfinite(parse_number(svg.attr("height"))));
  // No scripts, HTML islands, CSS or filters: SVG 1.1 static content only.
  for (const char* banned : {"script", "foreignObject", "style", "filter", "iframe"})
    EXPECT_TRUE(svg.by_name(banned).empty()) << banned;
  std::vector<const XmlNode*> all;
  svg.collect([](const XmlNode&) { return true; }, all);
  for (const XmlNode* n : all) {
    for (const char* key : {"x", "y", "x1", "x2", "y1", "y2", "cx", "cy", "r", "width", "height"}) {
      const std::string v = n->attr(key);
      if (!v.empty()) {
        EXPECT_TRUE(std::isfinite(parse_number(v))) << "<" << n->name << " " << key << "=\"" << v << "\">";
      }
    }
    if (n->name == "path") {
      std::vector<double> nums;
      EXPECT_TRUE(path_numbers(n->attr("d"), nums)) << "path d with a non-number: " << n->attr("d").substr(0, 200);
    }
  }
  for (const XmlNode* p : svg.by_class("panel")) {
    PanelInfo pi;
    pi.node = p;
    for (const auto& c : p->children)
      if (c->name == "title") pi.title = c->text;
    const auto frames = p->by_class("frame");
    EXPECT_EQ(frames.size(), 1u) << pi.title;
    if (frames.empty()) continue;
    pi.left = parse_number(frames[0]->attr("x"));
    pi.top = parse_number(frames[0]->attr("y"));
    pi.width = parse_number(frames[0]->attr("width"));
    pi.height = parse_number(frames[0]->attr("height"));
    EXPECT_GT(pi.width, 50) << pi.title;
    EXPECT_GT(pi.height, 40) << pi.title;
    const auto ax = p->by_class("axis-x"), ay = p->by_class("axis-y");
    EXPECT_EQ(ax.size(), 1u) << pi.title;
    EXPECT_EQ(ay.size(), 1u) << pi.title;
    pi.series = static_cast<int>(p->by_class("series").size());
    pi.bands = static_cast<int>(p->by_class("band").size());
    pi.markers = static_cast<int>(p->by_class("marker").size());
    pi.rules = static_cast<int>(p->by_class("rule").size());
    pi.cells = static_cast<int>(p->by_class("heatmap-cell").size());
    for (int axis = 0; axis < 2; ++axis) {
      if (axis == 0 ? ax.empty() : ay.empty()) continue;
      const auto labels = (axis == 0 ? ax[0] : ay[0])->by_class("tick-label");
      EXPECT_GE(labels.size(), 2u) << pi.title << (axis == 0 ? " x" : " y") << " axis has fewer than 2 tick labels";
      std::vector<double> values;
      bool log_labels = false;
      for (const XmlNode* t : labels) {
        const double v = tick_value(t->text);
        EXPECT_TRUE(std::isfinite(v)) << pi.title << ": tick label '" << t->text << "'";
        if (t->text.find("⁻") != std::string::npos || t->text.find("10") == 0) log_labels = log_labels || t->text.size() > 3;
        values.push_back(v);
        // Inside the frame (labels are centred on their tick).
        if (axis == 0) {
          const double x = parse_number(t->attr("x"));
          EXPECT_GE(x, pi.left - 0.5) << pi.title << " tick " << t->text;
          EXPECT_LE(x, pi.left + pi.width + 0.5) << pi.title << " tick " << t->text;
        } else {
          const double y = parse_number(t->attr("y")) - 4;  // baseline offset of the writer
          EXPECT_GE(y, pi.top - 0.5) << pi.title << " tick " << t->text;
          EXPECT_LE(y, pi.top + pi.height + 0.5) << pi.title << " tick " << t->text;
        }
      }
      (axis == 0 ? pi.x_ticks : pi.y_ticks) = values;
    }
    info.panels.push_back(pi);
  }
  return info;
}

}  // namespace nadir::testing
