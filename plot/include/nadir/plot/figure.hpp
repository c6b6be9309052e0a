#pragma once
// A figure: a title, a grid of panels and a caption, rendered to a self-contained SVG 1.1 file
// (no scripts, no CSS, no foreignObject, no filters: it opens in any browser, rsvg-convert,
// Inkscape and LaTeX toolchains). Coordinates are pixels at 96 dpi; the default width fits a
// page at about 100 %.
//
// Each panel has an x and a y axis (linear or log, nice ticks, a label with its unit) and draws,
// in this order: heat-map cells, bands (shaded rectangles), reference lines, line series and
// markers, clipped to the plot area. A legend row above the plot area lists the items that have
// a label, so the legend never covers data. Non-finite data never reach the file: a NaN or
// infinite point (or a non-positive one on a log axis) breaks the series' path there. Series with
// many more points than the plot has pixel columns are decimated per column to first, min, max and
// last point, which draws exactly the same picture.
//
// Element classes (for tests and for readers of the file): panel, frame, axis-x, axis-y,
// tick-label, axis-label, legend, series, band, rule, marker, heatmap-cell, colorbar, note.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "nadir/plot/ticks.hpp"

namespace nadir::plot {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Axis {
  std::string label;          ///< with its unit, e.g. "time t (s)"
  Scale scale = Scale::kLinear;
  std::optional<double> min;  ///< fixed range ends; unset: from the data, padded
  std::optional<double> max;
  int max_ticks = 7;          ///< upper bound: fewer are used when labels would collide
  std::vector<double> tick_values;  ///< explicit ticks (e.g. the parameter values of a screen);
                                    ///< empty: nice ticks
};

/// A polyline. x empty: x_k = x0 + k·dx (uniform samples, no copy of the time vector).
struct LineSeries {
  std::string label;          ///< legend text; empty = not in the legend
  std::vector<double> x, y;
  double x0 = 0.0, dx = 1.0;
  std::string color = "#1f77b4";
  double width = 1.5;         ///< stroke width, px
  std::string dash;           ///< SVG stroke-dasharray, e.g. "6 3"; empty = solid
  double opacity = 1.0;
  bool step = false;          ///< draw as a post-step function (empirical distributions)
  bool points = false;        ///< also draw a small circle at every (finite) point
  double x_at(long k) const { return x.empty() ? x0 + static_cast<double>(k) * dx : x[static_cast<std::size_t>(k)]; }
  long size() const { return static_cast<long>(y.size()); }
};

/// A shaded rectangle [x0, x1] × [y0, y1] in data coordinates; ±infinity (or bounds outside the
/// axis range) extend it to the edge of the plot area. Drawn only when it overlaps the plot area.
struct Band {
  std::string label;          ///< legend text; empty = not in the legend
  std::string tooltip;        ///< an SVG <title> for viewers that show it
  double x0 = -kInf, x1 = kInf, y0 = -kInf, y1 = kInf;
  std::string fill = "#2ca02c";
  double opacity = 0.18;
  std::string edge;           ///< stroke colour of the finite y edges (dashed); empty = none
};

/// A horizontal (value on y) or vertical (value on x) reference line across the plot area.
struct Rule {
  bool vertical = false;
  double value = 0.0;
  std::string label;          ///< written next to the line, inside the plot area
  bool in_legend = false;     ///< the label goes to the legend instead
  std::string color = "#333333";
  std::string dash = "5 3";
  double width = 1.2;
};

enum class MarkerShape { kCircle, kDiamond, kCross };

struct Marker {
  double x = 0.0, y = 0.0;
  std::string label;          ///< written next to the marker on a white backdrop
  std::string color = "#d62728";
  MarkerShape shape = MarkerShape::kCircle;
  double size = 5.0;          ///< radius, px
  bool in_legend = false;     ///< the label goes to the legend instead
};

/// A heat map on a grid of cell centres: values[iy][ix] at (x[ix], y[iy]). Cell edges are the
/// midpoints between centres (geometric on a log axis). NaN cells are drawn grey ("no value").
struct HeatMap {
  std::vector<double> x, y;
  std::vector<std::vector<double>> values;
  std::string colorbar_label;  ///< with its unit
  bool cell_text = true;       ///< write each value in its cell when the cells are large enough
};

struct Panel {
  std::string title;
  std::vector<std::string> notes;  ///< short grey lines under the title (what is shown, caveats)
  Axis x, y;
  std::vector<Band> bands;
  std::vector<Rule> rules;
  std::vector<LineSeries> lines;
  std::vector<Marker> markers;
  std::optional<HeatMap> heatmap;
  // Position in the figure's grid.
  int row = 0, col = 0, row_span = 1, col_span = 1;
};

struct Figure {
  std::string title;
  std::vector<std::string> subtitle;  ///< lines under the title
  std::vector<std::string> caption;   ///< paragraphs at the bottom (wrapped to the width)
  double width = 960.0;               ///< px
  int columns = 1;
  std::vector<double> row_heights;    ///< px per grid row; missing rows get 260
  std::vector<Panel> panels;

  /// The whole SVG document (UTF-8, with an XML declaration).
  std::string svg() const;
};

/// Colours used by the builders: a qualitative palette for series (10 colours, cycled) and one for
/// shaded bands.
const std::string& series_color(std::size_t i);
const std::string& band_color(std::size_t i);

/// Viridis-like colour for t ∈ [0, 1] (clamped), as "#rrggbb".
std::string colormap(double t);

}  // namespace nadir::plot
