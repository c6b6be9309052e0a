// The SVG writer: escaping, well-formed output, breaks at non-finite data, one path per series,
// bands clipped to the plot area, decimation that keeps every extreme, heat maps, legends.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "nadir/plot/figure.hpp"
#include "nadir/plot/svg.hpp"
#include "plot/svg_checks.hpp"

namespace {

using namespace nadir::plot;
using nadir::testing::check_svg;
using nadir::testing::parse_number;
using nadir::testing::path_numbers;

TEST(XmlChecker, RejectsMalformedDocuments) {
  // The checker must be able to fail, or the figure tests below prove nothing.
  for (const char* bad : {"<a>", "<a></b>", "<a x=1/>", "<a x=\"1\" x=\"2\"/>", "<a>&nbsp;</a>", "<a>x < y</a>",
                          "<a/><b/>", "<a x=\"<\"/>", "<a>&amp</a>", "<a>\x01</a>"})
    EXPECT_THROW(nadir::testing::parse_xml(bad), std::runtime_error) << bad;
  const auto ok = nadir::testing::parse_xml("<?xml version=\"1.0\"?><a k='v &amp; w'><!-- c --><b>t&lt;&#233;</b></a>");
  EXPECT_EQ(ok->attr("k"), "v & w");
  EXPECT_EQ(ok->children[0]->text, "t<é");
}

TEST(XmlEscape, EscapesMarkupAndDropsForbiddenControls) {
  EXPECT_EQ(xml_escape("a<b & \"c\" 'd' >"), "a&lt;b &amp; &quot;c&quot; &apos;d&apos; &gt;");
  EXPECT_EQ(xml_escape(std::string("x\x01y\tz")), "xy\tz");
  EXPECT_EQ(xml_escape("μ* ≤ 50 Hz"), "μ* ≤ 50 Hz");  // UTF-8 passes through
}

TEST(Coord, TwoDecimalsNoTrailingZerosNoNegativeZero) {
  EXPECT_EQ(coord(12.5), "12.5");
  EXPECT_EQ(coord(3.0), "3");
  EXPECT_EQ(coord(-0.001), "0");
  EXPECT_EQ(coord(1.23456), "1.23");
  EXPECT_EQ(coord(NAN), "0");
}

Figure one_panel(Panel p) {
  Figure f;
  f.title = "t";
  f.panels.push_back(std::move(p));
  return f;
}

TEST(Svg, TextIsEscapedAndTheDocumentParses) {
  Panel p;
  p.title = "A <title> & \"quotes\"";
  p.x.label = "x < 1 & y > 2";
  p.y.label = "y";
  LineSeries s;
  s.x = {0, 1, 2};
  s.y = {0, 1, 4};
  s.label = "series <1>";
  p.lines.push_back(s);
  Figure f = one_panel(p);
  f.title = "Figure & <co>";
  f.caption = {"caption with ' and \""};
  const std::string svg = f.svg();
  const auto info = check_svg(svg);
  ASSERT_TRUE(info.root);
  EXPECT_NE(info.root->all_text().find("x < 1 & y > 2"), std::string::npos);
  ASSERT_EQ(info.panels.size(), 1u);
  EXPECT_EQ(info.panels[0].title, "A <title> & \"quotes\"");
  EXPECT_EQ(info.panels[0].series, 1);
}

TEST(Svg, NonFiniteAndNonPositiveLogPointsBreakThePathWithoutNaN) {
  Panel p;
  p.y.scale = Scale::kLog;
  LineSeries s;
  s.x = {1, 2, 3, 4, 5, 6, 7};
  s.y = {1, 2, NAN, 4, -1, 6, INFINITY};
  p.lines.push_back(s);
  const std::string svg = one_panel(p).svg();
  const auto info = check_svg(svg);
  ASSERT_EQ(info.panels.size(), 1u);
  const auto paths = info.root->by_class("series");
  ASSERT_EQ(paths.size(), 1u);  // one path per series, however many pieces
  const std::string d = paths[0]->attr("d");
  // Pieces: {1,2}, {4}, {6}: three moves, one line segment.
  EXPECT_EQ(std::count(d.begin(), d.end(), 'M'), 3) << d;
  EXPECT_EQ(std::count(d.begin(), d.end(), 'L'), 1) << d;
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

TEST(Svg, OnePathPerSeriesAndLegendEntriesForLabelledItems) {
  Panel p;
  for (int i = 0; i < 4; ++i) {
    LineSeries s;
    s.x = {0, 1};
    s.y = {double(i), double(i + 1)};
    s.label = i < 3 ? "s" + std::to_string(i) : "";  // the last is not in the legend
    p.lines.push_back(s);
  }
  Band b;
  b.x0 = 0.2;
  b.x1 = 0.4;
  b.label = "band";
  p.bands.push_back(b);
  const auto info = check_svg(one_panel(p).svg());
  ASSERT_EQ(info.panels.size(), 1u);
  EXPECT_EQ(info.panels[0].series, 4);
  const auto legend = info.root->by_class("legend");
  ASSERT_EQ(legend.size(), 1u);
  EXPECT_EQ(legend[0]->by_name("text").size(), 4u);  // s0, s1, s2, band
}

TEST(Svg, BandsAreClippedToThePlotAreaAndDroppedOutsideIt) {
  Panel p;
  p.x.min = 0;
  p.x.max = 10;
  p.y.min = 0;
  p.y.max = 1;
  Band inside;  // infinite in y: full height; x clipped at 10
  inside.x0 = 5;
  inside.x1 = 20;
  Band outside;
  outside.x0 = 11;
  outside.x1 = 12;
  p.bands = {inside, outside};
  const auto info = check_svg(one_panel(p).svg());
  ASSERT_EQ(info.panels.size(), 1u);
  const auto& pi = info.panels[0];
  const auto bands = info.root->by_class("band");
  ASSERT_EQ(bands.size(), 1u);
  const double x = parse_number(bands[0]->attr("x")), w = parse_number(bands[0]->attr("width"));
  EXPECT_NEAR(x, pi.left + pi.width / 2, 0.02);
  EXPECT_NEAR(x + w, pi.left + pi.width, 0.02);
  EXPECT_NEAR(parse_number(bands[0]->attr("height")), pi.height, 0.02);
}

TEST(Svg, DecimationOfLongSeriesKeepsEveryExtremeAndShrinksTheFile) {
  // 200 000 samples of a fast oscillation with one spike: the drawn path must reach the spike and
  // the true minimum (same picture), with far fewer points than samples.
  Panel p;
  LineSeries s;
  s.dx = 0.001;
  const long n = 200000;
  s.y.resize(n);
  for (long k = 0; k < n; ++k) s.y[k] = std::sin(0.37 * k) * 0.5;
  s.y[123457] = 3.0;
  s.y[4321] = -2.0;
  p.lines.push_back(s);
  p.y.min = -4;
  p.y.max = 4;
  const std::string svg = one_panel(p).svg();
  const auto info = check_svg(svg);
  ASSERT_EQ(info.panels.size(), 1u);
  const auto& pi = info.panels[0];
  std::vector<double> nums;
  ASSERT_TRUE(path_numbers(info.root->by_class("series")[0]->attr("d"), nums));
  double ymin = 1e9, ymax = -1e9;
  for (std::size_t i = 1; i < nums.size(); i += 2) {
    ymin = std::min(ymin, nums[i]);
    ymax = std::max(ymax, nums[i]);
  }
  // y pixel of value v: top + (4 − v)/8 · height (coordinates rounded to 0.01 px).
  EXPECT_NEAR(ymin, pi.top + (4.0 - 3.0) / 8.0 * pi.height, 0.01);
  EXPECT_NEAR(ymax, pi.top + (4.0 + 2.0) / 8.0 * pi.height, 0.01);
  EXPECT_LT(nums.size() / 2, 4 * static_cast<std::size_t>(pi.width) + 8);
  EXPECT_LT(svg.size(), 200000u);
}

TEST(Svg, StepSeriesWriteOnlyTheCornersOfConstantRuns) {
  Panel p;
  LineSeries s;
  s.x = {0, 1, 2, 3, 4};
  s.y = {1, 1, 1, 2, 2};
  s.step = true;
  p.lines.push_back(s);
  p.x.min = 0;
  p.x.max = 4;
  const auto info = check_svg(one_panel(p).svg());
  ASSERT_EQ(info.panels.size(), 1u);
  const std::string d = info.root->by_class("series")[0]->attr("d");
  // M (0,1), L (3,1), L (3,2), L (4,2): the repeated values at x = 1, 2 add nothing.
  EXPECT_EQ(std::count(d.begin(), d.end(), 'M'), 1) << d;
  EXPECT_EQ(std::count(d.begin(), d.end(), 'L'), 3) << d;
  std::vector<double> nums;
  ASSERT_TRUE(path_numbers(d, nums));
  ASSERT_EQ(nums.size(), 8u);
  const auto& pi = info.panels[0];
  EXPECT_NEAR(nums[2], pi.left + 0.75 * pi.width, 0.02);  // the corner at x = 3
  EXPECT_NEAR(nums[6], pi.left + pi.width, 0.02);         // the run ends at x = 4
  EXPECT_NEAR(nums[7], nums[5], 1e-9);
}

TEST(Svg, HorizontalRunsKeepOnlyTheirEnds) {
  Panel p;
  LineSeries s;
  s.x = {0, 1, 2, 3, 4, 5};
  s.y = {0, 1, 1, 1, 1, 0};
  p.lines.push_back(s);
  const auto info = check_svg(one_panel(p).svg());
  ASSERT_EQ(info.panels.size(), 1u);
  std::vector<double> nums;
  ASSERT_TRUE(path_numbers(info.root->by_class("series")[0]->attr("d"), nums));
  EXPECT_EQ(nums.size(), 8u);  // (0,0) (1,1) (4,1) (5,0): the plateau's inner points dropped
}

TEST(Svg, ZoomedAxisDrawsOnlyTheVisiblePartOfAUniformSeries) {
  Panel p;
  LineSeries s;
  s.dx = 1.0;
  s.y.assign(100000, 1.0);
  p.lines.push_back(s);
  p.x.min = 0;
  p.x.max = 10;
  const std::string svg = one_panel(p).svg();
  check_svg(svg);
  EXPECT_LT(svg.size(), 20000u);
}

TEST(Svg, HeatMapHasOneCellPerValueAndAColorbar) {
  Panel p;
  HeatMap h;
  h.x = {1, 2, 3};
  h.y = {10, 20};
  h.values = {{0.1, 0.2, 0.3}, {0.4, NAN, 0.6}};
  h.colorbar_label = "μ* (p.u.)";
  p.heatmap = h;
  p.x.tick_values = h.x;
  p.y.tick_values = h.y;
  const auto info = check_svg(one_panel(p).svg());
  ASSERT_EQ(info.panels.size(), 1u);
  EXPECT_EQ(info.panels[0].cells, 6);
  EXPECT_EQ(info.root->by_class("colorbar").size(), 1u);
  EXPECT_EQ(info.panels[0].x_ticks, (std::vector<double>{1, 2, 3}));
  // The NaN cell is grey.
  int grey = 0;
  for (const auto* c : info.root->by_class("heatmap-cell")) grey += c->attr("fill") == "#cccccc";
  EXPECT_EQ(grey, 1);
}

TEST(Svg, MarkersAndRulesOutsideTheRangeAreNotDrawn) {
  Panel p;
  p.x.min = 0;
  p.x.max = 1;
  p.y.min = 0;
  p.y.max = 1;
  p.markers = {Marker{0.5, 0.5, "in"}, Marker{2, 0.5, "out"}, Marker{NAN, 0.5, "nan"}};
  Rule a, b;
  a.value = 0.5;
  b.value = 7;
  p.rules = {a, b};
  const auto info = check_svg(one_panel(p).svg());
  ASSERT_EQ(info.panels.size(), 1u);
  EXPECT_EQ(info.panels[0].markers, 1);
  EXPECT_EQ(info.panels[0].rules, 1);
}

TEST(Colormap, EndsAndClamping) {
  EXPECT_EQ(colormap(0), "#440154");
  EXPECT_EQ(colormap(1), "#fde725");
  EXPECT_EQ(colormap(-5), colormap(0));
  EXPECT_EQ(colormap(NAN), colormap(0));
}

}  // namespace
