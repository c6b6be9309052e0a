#include "nadir/plot/figure.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "nadir/plot/svg.hpp"

namespace nadir::plot {

const std::string& series_color(std::size_t i) {
  // Tableau 10: distinguishable, also in greyscale print by lightness.
  static const std::string kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                        "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return kColors[i % 10];
}

const std::string& band_color(std::size_t i) {
  static const std::string kColors[] = {"#e15759", "#f28e2b", "#59a14f", "#4e79a7",
                                        "#b07aa1", "#9c755f", "#76b7b2", "#edc948"};
  return kColors[i % 8];
}

std::string colormap(double t) {
  // Viridis sampled at 9 points, linearly interpolated (perceptually ordered, colour-blind safe).
  static const double kAnchors[9][3] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},
                                        {44, 113, 142}, {33, 144, 141}, {39, 173, 129},
                                        {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};
  if (!std::isfinite(t)) t = 0.0;
  t = std::clamp(t, 0.0, 1.0) * 8.0;
  const int i = std::min(7, static_cast<int>(std::floor(t)));
  const double u = t - i;
  char buf[8];
  int rgb[3];
  for (int c = 0; c < 3; ++c)
    rgb[c] = static_cast<int>(std::lround(kAnchors[i][c] + u * (kAnchors[i + 1][c] - kAnchors[i][c])));
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
  return buf;
}

namespace {

constexpr double kTickFont = 11, kLabelFont = 12, kTitleFont = 13, kLegendFont = 11, kNoteFont = 11;
constexpr double kPixelLimit = 1e5;  // coordinates are clamped here: far outside, still finite

std::vector<std::string> wrap(const std::string& text, double width, double font) {
  std::vector<std::string> lines;
  std::string line, word;
  std::istringstream in(text);
  while (in >> word) {
    const std::string trial = line.empty() ? word : line + " " + word;
    if (!line.empty() && text_width(trial, font) > width) {
      lines.push_back(line);
      line = word;
    } else {
      line = trial;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

/// Data -> pixel along one axis. p0 is the pixel of lo, p1 of hi (p1 < p0 for y).
struct Mapper {
  double lo = 0, hi = 1, p0 = 0, p1 = 1;
  Scale scale = Scale::kLinear;
  bool usable(double v) const { return std::isfinite(v) && (scale == Scale::kLinear || v > 0.0); }
  double operator()(double v) const {
    double u;
    if (scale == Scale::kLog) u = (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
    else u = (v - lo) / (hi - lo);
    return std::clamp(p0 + u * (p1 - p0), -kPixelLimit, kPixelLimit);
  }
  /// Clamps a possibly infinite data value into [lo, hi] (for bands).
  double clamp_data(double v) const { return std::clamp(v, lo, hi); }
};

struct Extent {
  double lo = kInf, hi = -kInf;
  void add(double v, Scale s) {
    if (!std::isfinite(v) || (s == Scale::kLog && v <= 0.0)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return lo > hi; }
};

/// Cell edges from centres: midpoints (geometric on a log axis), ends mirrored.
std::vector<double> cell_edges(const std::vector<double>& c, Scale s) {
  std::vector<double> e;
  const std::size_t n = c.size();
  if (n == 0) return e;
  auto mid = [&](double a, double b) { return s == Scale::kLog ? std::sqrt(a * b) : 0.5 * (a + b); };
  if (n == 1) {
    if (s == Scale::kLog) return {c[0] / std::sqrt(10.0), c[0] * std::sqrt(10.0)};
    const double h = std::max(0.5, std::fabs(c[0]) * 0.5);
    return {c[0] - h, c[0] + h};
  }
  e.resize(n + 1);
  for (std::size_t i = 1; i < n; ++i) e[i] = mid(c[i - 1], c[i]);
  if (s == Scale::kLog) {
    e[0] = c[0] * c[0] / e[1];
    e[n] = c[n - 1] * c[n - 1] / e[n - 1];
  } else {
    e[0] = c[0] - (e[1] - c[0]);
    e[n] = c[n - 1] + (c[n - 1] - e[n - 1]);
  }
  return e;
}

/// The x range of a panel: fixed ends, else from lines, markers, vertical rules, heat map.
Range x_range(const Panel& p) {
  Extent e;
  const Scale s = p.x.scale;
  if (!(p.x.min && p.x.max)) {
    for (const auto& l : p.lines)
      for (long k = 0; k < l.size(); ++k)
        if (std::isfinite(l.y[static_cast<std::size_t>(k)])) e.add(l.x_at(k), s);
    for (const auto& m : p.markers) e.add(m.x, s);
    for (const auto& r : p.rules)
      if (r.vertical) e.add(r.value, s);
    if (p.heatmap)
      for (double v : cell_edges(p.heatmap->x, s)) e.add(v, s);
  }
  const bool heat_only = p.heatmap && p.lines.empty();
  Range r = e.empty() ? padded_range(NAN, NAN, s) : (heat_only ? Range{e.lo, e.hi} : padded_range(e.lo, e.hi, s, 0.02));
  if (p.x.min) r.lo = *p.x.min;
  if (p.x.max) r.hi = *p.x.max;
  if (!(r.hi > r.lo)) r = padded_range(r.lo, r.lo, s);
  return r;
}

/// The y range: fixed ends, else from the data inside the x range, markers, horizontal rules,
/// the finite edges of bands overlapping the x range, and the heat map.
Range y_range(const Panel& p, const Range& xr) {
  Extent e;
  const Scale s = p.y.scale;
  auto in_x = [&](double x) { return x >= xr.lo && x <= xr.hi; };
  if (!(p.y.min && p.y.max)) {
    for (const auto& l : p.lines)
      for (long k = 0; k < l.size(); ++k)
        if (in_x(l.x_at(k))) e.add(l.y[static_cast<std::size_t>(k)], s);
    for (const auto& m : p.markers)
      if (in_x(m.x)) e.add(m.y, s);
    for (const auto& r : p.rules)
      if (!r.vertical) e.add(r.value, s);
    for (const auto& b : p.bands)
      if (b.x1 > xr.lo && b.x0 < xr.hi) {
        e.add(b.y0, s);
        e.add(b.y1, s);
      }
    if (p.heatmap)
      for (double v : cell_edges(p.heatmap->y, s)) e.add(v, s);
  }
  const bool heat_only = p.heatmap && p.lines.empty();
  Range r = e.empty() ? padded_range(NAN, NAN, s) : (heat_only ? Range{e.lo, e.hi} : padded_range(e.lo, e.hi, s));
  if (p.y.min) r.lo = *p.y.min;
  if (p.y.max) r.hi = *p.y.max;
  if (!(r.hi > r.lo)) r = padded_range(r.lo, r.lo, s);
  return r;
}

std::vector<Tick> axis_ticks(const Axis& a, const Range& r, int max_ticks) {
  if (!a.tick_values.empty()) {
    std::vector<Tick> t;
    // Explicit ticks (parameter values): thin them evenly when there are more than fit.
    std::vector<double> inside;
    for (double v : a.tick_values)
      if (std::isfinite(v) && v >= r.lo && v <= r.hi) inside.push_back(v);
    const std::size_t every = std::max<std::size_t>(1, (inside.size() + max_ticks - 1) / std::max(1, max_ticks));
    for (std::size_t i = 0; i < inside.size(); ++i)
      t.push_back({inside[i], i % every == 0 ? format_number(inside[i], 4) : "", i % every == 0});
    return t;
  }
  return nice_ticks(r.lo, r.hi, a.scale, max_ticks);
}

struct LegendItem {
  enum Kind { kLine, kBand, kMarker, kRule } kind = kLine;
  std::string label, color, dash;
  double opacity = 1.0, width = 1.5;
  MarkerShape shape = MarkerShape::kCircle;
};

std::vector<LegendItem> legend_items(const Panel& p) {
  std::vector<LegendItem> items;
  for (const auto& l : p.lines)
    if (!l.label.empty()) items.push_back({LegendItem::kLine, l.label, l.color, l.dash, l.opacity, std::max(2.0, l.width)});
  for (const auto& b : p.bands)
    if (!b.label.empty()) items.push_back({LegendItem::kBand, b.label, b.fill, "", b.opacity, 1.0});
  for (const auto& r : p.rules)
    if (r.in_legend && !r.label.empty()) items.push_back({LegendItem::kRule, r.label, r.color, r.dash, 1.0, r.width});
  for (const auto& m : p.markers)
    if (m.in_legend && !m.label.empty()) {
      LegendItem it{LegendItem::kMarker, m.label, m.color, "", 1.0, 1.0};
      it.shape = m.shape;
      items.push_back(it);
    }
  return items;
}

class Writer {
 public:
  std::ostringstream o;
  void text(double x, double y, const std::string& s, double size, const char* anchor = "start",
            const char* cls = nullptr, const char* extra = nullptr) {
    o << "<text x=\"" << coord(x) << "\" y=\"" << coord(y) << "\" font-size=\"" << coord(size) << "\"";
    if (std::string_view(anchor) != "start") o << " text-anchor=\"" << anchor << "\"";
    if (cls) o << " class=\"" << cls << "\"";
    if (extra) o << " " << extra;
    o << ">" << xml_escape(s) << "</text>\n";
  }
  void line(double x1, double y1, double x2, double y2, const std::string& stroke, double width,
            const std::string& dash = "", const char* cls = nullptr) {
    o << "<line x1=\"" << coord(x1) << "\" y1=\"" << coord(y1) << "\" x2=\"" << coord(x2) << "\" y2=\""
      << coord(y2) << "\" stroke=\"" << xml_escape(stroke) << "\" stroke-width=\"" << coord(width) << "\"";
    if (!dash.empty()) o << " stroke-dasharray=\"" << xml_escape(dash) << "\"";
    if (cls) o << " class=\"" << cls << "\"";
    o << "/>\n";
  }
  void rect(double x, double y, double w, double h, const std::string& fill, double opacity = 1.0,
            const char* cls = nullptr, const std::string& stroke = "", const std::string& title = "") {
    o << "<rect x=\"" << coord(x) << "\" y=\"" << coord(y) << "\" width=\"" << coord(std::max(0.0, w))
      << "\" height=\"" << coord(std::max(0.0, h)) << "\" fill=\"" << xml_escape(fill) << "\"";
    if (opacity < 1.0) o << " fill-opacity=\"" << coord(opacity) << "\"";
    if (!stroke.empty()) o << " stroke=\"" << xml_escape(stroke) << "\"";
    if (cls) o << " class=\"" << cls << "\"";
    if (title.empty()) {
      o << "/>\n";
    } else {
      o << "><title>" << xml_escape(title) << "</title></rect>\n";
    }
  }
  /// Text on a white backdrop (annotations over data).
  void label(double x, double y, const std::string& s, double size, bool anchor_end, const char* cls) {
    const double w = text_width(s, size);
    const double x0 = anchor_end ? x - w : x;
    rect(x0 - 2, y - size, w + 4, size + 4, "#ffffff", 0.85);
    text(x, y, s, size, anchor_end ? "end" : "start", cls);
  }
  void marker_shape(double x, double y, double r, MarkerShape shape, const std::string& color, const char* cls) {
    switch (shape) {
      case MarkerShape::kCircle:
        o << "<circle cx=\"" << coord(x) << "\" cy=\"" << coord(y) << "\" r=\"" << coord(r) << "\" fill=\""
          << xml_escape(color) << "\" stroke=\"#000000\" stroke-width=\"1\"";
        break;
      case MarkerShape::kDiamond:
        o << "<path d=\"M" << coord(x) << " " << coord(y - r * 1.3) << "L" << coord(x + r * 1.3) << " " << coord(y)
          << "L" << coord(x) << " " << coord(y + r * 1.3) << "L" << coord(x - r * 1.3) << " " << coord(y)
          << "Z\" fill=\"" << xml_escape(color) << "\" stroke=\"#000000\" stroke-width=\"1\"";
        break;
      case MarkerShape::kCross:
        o << "<path d=\"M" << coord(x - r) << " " << coord(y - r) << "L" << coord(x + r) << " " << coord(y + r)
          << "M" << coord(x - r) << " " << coord(y + r) << "L" << coord(x + r) << " " << coord(y - r)
          << "\" fill=\"none\" stroke=\"" << xml_escape(color) << "\" stroke-width=\"2\"";
        break;
    }
    if (cls) o << " class=\"" << cls << "\"";
    o << "/>\n";
  }
};

/// Appends one series' path data: breaks at unusable points, per-column decimation of long
/// monotone series, and only the points inside the x range (plus one on each side).
std::string series_path(const LineSeries& s, const Mapper& mx, const Mapper& my, double plot_w) {
  const long n = s.size();
  std::string d;
  d.reserve(static_cast<std::size_t>(std::min<long>(n, 8 * static_cast<long>(plot_w) + 16)) * 14);
  bool monotone = true;
  if (!s.x.empty()) {
    for (long k = 1; k < n && monotone; ++k)
      if (!(s.x_at(k) >= s.x_at(k - 1))) monotone = false;
  } else {
    monotone = s.dx > 0.0;
  }
  long k_lo = 0, k_hi = n - 1;
  if (monotone && n > 0) {
    // Only the part inside the x range, plus the neighbour on each side so the line meets the edge.
    while (k_lo + 1 < n && s.x_at(k_lo + 1) < mx.lo) ++k_lo;
    k_hi = k_lo;
    while (k_hi + 1 < n && s.x_at(k_hi) <= mx.hi) ++k_hi;
  }
  // A step function with far more steps than pixel columns looks like its per-column extremes
  // joined, so it is decimated like a line.
  const bool decimate = monotone && (k_hi - k_lo + 1) > 4 * static_cast<long>(plot_w);
  const bool stepping = s.step && !decimate;
  bool pen_up = true;
  double prev_py = 0.0;
  // Steps: points repeating the previous value lie on the horizontal already drawn; only the last
  // one of such a run is needed, to end the line (`pending`).
  double run_y = 0.0, pend_px = 0.0;
  bool pending = false;
  auto end_run = [&] {
    if (pending) d += "L" + coord(pend_px) + " " + coord(prev_py);
    pending = false;
  };
  // Horizontal runs at pixel resolution (a constant signal, a settled response): a point at the
  // same y as the two before it replaces the middle one, which adds nothing to the picture.
  std::size_t last_pos = 0;
  std::string y_last;
  int run_points = 0;
  auto emit = [&](double px, double py) {
    pending = false;
    if (stepping && !pen_up) {
      d += "L" + coord(px) + " " + coord(prev_py);
    }
    const std::string ys = coord(py);
    if (!stepping && !pen_up && ys == y_last) {
      if (run_points >= 2) d.resize(last_pos);
      else ++run_points;
    } else {
      run_points = 1;
    }
    last_pos = d.size();
    d += (pen_up ? "M" : "L") + coord(px) + " " + ys;
    y_last = ys;
    pen_up = false;
    prev_py = py;
  };
  // Decimation state: the current pixel column's first, min, max and last points.
  long col = 0;
  bool have = false;
  long i_first = 0, i_min = 0, i_max = 0, i_last = 0;
  auto flush = [&] {
    if (!have) return;
    long idx[4] = {i_first, i_min, i_max, i_last};
    std::sort(idx, idx + 4);
    long prev = -1;
    for (long i : idx) {
      if (i == prev) continue;
      prev = i;
      emit(mx(s.x_at(i)), my(s.y[static_cast<std::size_t>(i)]));
    }
    have = false;
  };
  for (long k = k_lo; k <= k_hi; ++k) {
    const double x = s.x_at(k), y = s.y[static_cast<std::size_t>(k)];
    if (!mx.usable(x) || !my.usable(y)) {
      if (decimate) flush();
      end_run();
      pen_up = true;
      continue;
    }
    if (!decimate) {
      if (stepping && !pen_up && y == run_y) {
        pending = true;
        pend_px = mx(x);
        continue;
      }
      emit(mx(x), my(y));
      run_y = y;
      continue;
    }
    const long c = static_cast<long>(std::floor(mx(x)));
    if (have && c != col) flush();
    if (!have) {
      have = true;
      col = c;
      i_first = i_min = i_max = i_last = k;
      continue;
    }
    i_last = k;
    if (y < s.y[static_cast<std::size_t>(i_min)]) i_min = k;
    if (y > s.y[static_cast<std::size_t>(i_max)]) i_max = k;
  }
  if (decimate) flush();
  end_run();
  return d;
}

struct Cell {
  double x, y, w, h;
};

void render_panel(Writer& w, const Panel& p, const Cell& c, int index) {
  w.o << "<g class=\"panel\">\n";
  if (!p.title.empty()) w.o << "<title>" << xml_escape(p.title) << "</title>\n";
  const double left_text = c.x + 20;
  const double right_edge = c.x + c.w - 12;
  double cursor = c.y + 2;
  if (!p.title.empty()) {
    w.text(left_text, cursor + kTitleFont, p.title, kTitleFont, "start", "panel-title", "font-weight=\"bold\"");
    cursor += kTitleFont + 6;
  }
  for (const auto& note : p.notes)
    for (const auto& line : wrap(note, right_edge - left_text, kNoteFont)) {
      w.text(left_text, cursor + kNoteFont, line, kNoteFont, "start", "note", "fill=\"#555555\"");
      cursor += kNoteFont + 4;
    }
  // Legend rows across the cell (independent of the plot area, which depends on the tick labels).
  const std::vector<LegendItem> items = legend_items(p);
  if (!items.empty()) {
    w.o << "<g class=\"legend\">\n";
    double lx = left_text;
    double ly = cursor + 2;
    for (const auto& it : items) {
      const double iw = 26 + text_width(it.label, kLegendFont) + 14;
      if (lx > left_text && lx + iw > right_edge) {
        lx = left_text;
        ly += 16;
      }
      const double sy = ly + 8;
      switch (it.kind) {
        case LegendItem::kLine:
        case LegendItem::kRule:
          w.line(lx, sy, lx + 22, sy, it.color, it.width, it.dash);
          break;
        case LegendItem::kBand:
          w.rect(lx, sy - 6, 22, 12, it.color, std::max(0.25, it.opacity), nullptr, it.color);
          break;
        case LegendItem::kMarker:
          w.marker_shape(lx + 11, sy, 4.5, it.shape, it.color, nullptr);
          break;
      }
      w.text(lx + 26, sy + 4, it.label, kLegendFont);
      lx += iw;
    }
    w.o << "</g>\n";
    cursor = ly + 16;
  }
  const double top = cursor + 8;
  const double bottom = c.y + c.h - 38;
  const double plot_h = std::max(20.0, bottom - top);

  const Range xr = x_range(p);
  const Range yr = y_range(p, xr);
  const int y_max_ticks = std::min(p.y.max_ticks, std::max(2, static_cast<int>(plot_h / 24)));
  const std::vector<Tick> yt = axis_ticks(p.y, yr, y_max_ticks);
  double ylab_w = 0;
  for (const auto& t : yt) ylab_w = std::max(ylab_w, text_width(t.label, kTickFont));
  const double left = c.x + (p.y.label.empty() ? 6 : 22) + ylab_w + 8;
  double right = right_edge;
  std::vector<Tick> cbt;
  double vmin = 0, vmax = 1;
  if (p.heatmap) {
    for (const auto& row : p.heatmap->values)
      for (double v : row)
        if (std::isfinite(v)) {
          if (vmin > vmax || v < vmin) vmin = v;
          if (v > vmax) vmax = v;
        }
    Extent e;
    for (const auto& row : p.heatmap->values)
      for (double v : row) e.add(v, Scale::kLinear);
    if (e.empty()) {
      vmin = 0;
      vmax = 1;
    } else {
      vmin = e.lo;
      vmax = e.hi;
      if (!(vmax > vmin)) {
        const Range r = padded_range(vmin, vmax, Scale::kLinear);
        vmin = r.lo;
        vmax = r.hi;
      }
    }
    cbt = nice_ticks(vmin, vmax, Scale::kLinear, std::max(2, static_cast<int>(plot_h / 34)));
    double cw = 0;
    for (const auto& t : cbt) cw = std::max(cw, text_width(t.label, kTickFont));
    right -= 10 + 14 + 4 + cw + (p.heatmap->colorbar_label.empty() ? 0 : 20);
  }
  const double plot_w = std::max(20.0, right - left);
  // x ticks: as many as fit without labels colliding.
  std::vector<Tick> xt;
  for (int target = p.x.max_ticks; target >= 2; --target) {
    xt = axis_ticks(p.x, xr, target);
    const Mapper m{xr.lo, xr.hi, left, left + plot_w, p.x.scale};
    double prev_end = -kInf;
    bool ok = true;
    for (const auto& t : xt) {
      if (t.label.empty()) continue;
      const double half = 0.5 * text_width(t.label, kTickFont);
      const double px = m(t.value);
      if (px - half < prev_end + 10) ok = false;
      prev_end = px + half;
    }
    if (ok) break;
  }
  const Mapper mx{xr.lo, xr.hi, left, left + plot_w, p.x.scale};
  const Mapper my{yr.lo, yr.hi, top + plot_h, top, p.y.scale};

  const std::string clip = "clip" + std::to_string(index);
  w.o << "<defs><clipPath id=\"" << clip << "\"><rect x=\"" << coord(left) << "\" y=\"" << coord(top)
      << "\" width=\"" << coord(plot_w) << "\" height=\"" << coord(plot_h) << "\"/></clipPath></defs>\n";
  w.rect(left, top, plot_w, plot_h, "#ffffff");
  // Grid lines at the major ticks.
  w.o << "<g class=\"grid\">\n";
  for (const auto& t : xt)
    if (t.major && !p.heatmap) w.line(mx(t.value), top, mx(t.value), top + plot_h, "#e6e6e6", 1);
  for (const auto& t : yt)
    if (t.major && !p.heatmap) w.line(left, my(t.value), left + plot_w, my(t.value), "#e6e6e6", 1);
  w.o << "</g>\n";

  w.o << "<g clip-path=\"url(#" << clip << ")\">\n";
  if (p.heatmap) {
    const HeatMap& h = *p.heatmap;
    const auto ex = cell_edges(h.x, p.x.scale), ey = cell_edges(h.y, p.y.scale);
    for (std::size_t iy = 0; iy < h.y.size() && iy < h.values.size(); ++iy)
      for (std::size_t ix = 0; ix < h.x.size() && ix < h.values[iy].size(); ++ix) {
        if (!mx.usable(ex[ix]) || !mx.usable(ex[ix + 1]) || !my.usable(ey[iy]) || !my.usable(ey[iy + 1])) continue;
        const double v = h.values[iy][ix];
        const double x0 = mx(ex[ix]), x1 = mx(ex[ix + 1]), y0 = my(ey[iy + 1]), y1 = my(ey[iy]);
        const bool ok = std::isfinite(v);
        const double u = ok ? (v - vmin) / (vmax - vmin) : 0.0;
        w.rect(std::min(x0, x1), std::min(y0, y1), std::fabs(x1 - x0), std::fabs(y1 - y0),
               ok ? colormap(u) : "#cccccc", 1.0, "heatmap-cell", "#ffffff",
               format_number(h.x[ix], 4) + ", " + format_number(h.y[iy], 4) + ": " + (ok ? format_number(v, 6) : "no value"));
        const std::string s = ok ? format_number(v, 3) : "n/a";
        if (h.cell_text && std::fabs(x1 - x0) > text_width(s, kTickFont) + 6 && std::fabs(y1 - y0) > kTickFont + 6)
          w.text(0.5 * (x0 + x1), 0.5 * (y0 + y1) + 4, s, kTickFont, "middle", "cell-text",
                 ok && u < 0.6 ? "fill=\"#ffffff\"" : "fill=\"#000000\"");
      }
  }
  for (const auto& b : p.bands) {
    const double bx0 = mx.clamp_data(b.x0), bx1 = mx.clamp_data(b.x1);
    const double by0 = my.clamp_data(b.y0), by1 = my.clamp_data(b.y1);
    if (!(bx1 > bx0) || !(by1 > by0)) continue;  // outside the plotted range
    const double px0 = mx(bx0), px1 = mx(bx1), py0 = my(by1), py1 = my(by0);
    w.rect(px0, py0, px1 - px0, py1 - py0, b.fill, b.opacity, "band", "", b.tooltip);
    if (!b.edge.empty()) {
      if (std::isfinite(b.y0) && b.y0 >= yr.lo && b.y0 <= yr.hi) w.line(px0, py1, px1, py1, b.edge, 1.2, "4 3", "band-edge");
      if (std::isfinite(b.y1) && b.y1 >= yr.lo && b.y1 <= yr.hi) w.line(px0, py0, px1, py0, b.edge, 1.2, "4 3", "band-edge");
    }
  }
  for (const auto& r : p.rules) {
    const Mapper& m = r.vertical ? mx : my;
    const Range& rr = r.vertical ? xr : yr;
    if (!m.usable(r.value) || r.value < rr.lo || r.value > rr.hi) continue;
    const double v = m(r.value);
    if (r.vertical) w.line(v, top, v, top + plot_h, r.color, r.width, r.dash, "rule");
    else w.line(left, v, left + plot_w, v, r.color, r.width, r.dash, "rule");
  }
  for (const auto& s : p.lines) {
    const std::string d = series_path(s, mx, my, plot_w);
    w.o << "<path class=\"series\" d=\"" << d << "\" fill=\"none\" stroke=\"" << xml_escape(s.color)
        << "\" stroke-width=\"" << coord(s.width) << "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"";
    if (!s.dash.empty()) w.o << " stroke-dasharray=\"" << xml_escape(s.dash) << "\"";
    if (s.opacity < 1.0) w.o << " stroke-opacity=\"" << coord(s.opacity) << "\"";
    w.o << ">";
    if (!s.label.empty()) w.o << "<title>" << xml_escape(s.label) << "</title>";
    w.o << "</path>\n";
    if (s.points)
      for (long k = 0; k < s.size(); ++k) {
        const double x = s.x_at(k), y = s.y[static_cast<std::size_t>(k)];
        if (mx.usable(x) && my.usable(y)) w.marker_shape(mx(x), my(y), 3.0, MarkerShape::kCircle, s.color, "point");
      }
  }
  w.o << "</g>\n";
  // Inline labels of rules and markers, above the data and unclipped (kept inside the frame).
  for (const auto& r : p.rules) {
    if (r.in_legend || r.label.empty()) continue;
    const Mapper& m = r.vertical ? mx : my;
    const Range& rr = r.vertical ? xr : yr;
    if (!m.usable(r.value) || r.value < rr.lo || r.value > rr.hi) continue;
    const double v = m(r.value);
    if (r.vertical) {
      const bool flip = v + 6 + text_width(r.label, kTickFont) > left + plot_w;
      w.label(flip ? v - 4 : v + 4, top + 14, r.label, kTickFont, flip, "rule-label");
    } else {
      const bool below = v - 16 < top;
      w.label(left + plot_w - 4, below ? v + 14 : v - 4, r.label, kTickFont, true, "rule-label");
    }
  }
  for (const auto& m : p.markers) {
    if (!mx.usable(m.x) || !my.usable(m.y) || m.x < xr.lo || m.x > xr.hi || m.y < yr.lo || m.y > yr.hi) continue;
    const double px = mx(m.x), py = my(m.y);
    w.marker_shape(px, py, m.size, m.shape, m.color, "marker");
    if (m.in_legend || m.label.empty()) continue;
    const bool flip = px + m.size + 6 + text_width(m.label, kTickFont) > left + plot_w;
    const bool below = py - m.size - 16 < top;
    w.label(flip ? px - m.size - 4 : px + m.size + 4, below ? py + m.size + 14 : py - m.size - 4, m.label, kTickFont,
            flip, "marker-label");
  }
  w.rect(left, top, plot_w, plot_h, "none", 1.0, "frame", "#444444");

  // Axes: ticks, labels, axis titles.
  w.o << "<g class=\"axis-x\">\n";
  for (const auto& t : xt) {
    const double px = mx(t.value);
    w.line(px, top + plot_h, px, top + plot_h + (t.major ? 5 : 3), "#444444", 1);
    if (!t.label.empty()) w.text(px, top + plot_h + 6 + kTickFont, t.label, kTickFont, "middle", "tick-label");
  }
  if (!p.x.label.empty())
    w.text(left + plot_w / 2, top + plot_h + 33, p.x.label, kLabelFont, "middle", "axis-label");
  w.o << "</g>\n<g class=\"axis-y\">\n";
  for (const auto& t : yt) {
    const double py = my(t.value);
    w.line(left - (t.major ? 5 : 3), py, left, py, "#444444", 1);
    if (!t.label.empty()) w.text(left - 7, py + 4, t.label, kTickFont, "end", "tick-label");
  }
  if (!p.y.label.empty()) {
    const double lx = c.x + 14, ly = top + plot_h / 2;
    const std::string tr = "transform=\"rotate(-90 " + coord(lx) + " " + coord(ly) + ")\"";
    w.text(lx, ly, p.y.label, kLabelFont, "middle", "axis-label", tr.c_str());
  }
  w.o << "</g>\n";
  if (p.heatmap) {
    const double bx = left + plot_w + 10;
    w.o << "<g class=\"colorbar\">\n";
    const int steps = 48;
    for (int i = 0; i < steps; ++i) {
      const double y0 = top + plot_h * (1.0 - static_cast<double>(i + 1) / steps);
      w.rect(bx, y0, 14, plot_h / steps + 0.5, colormap((i + 0.5) / steps));
    }
    w.rect(bx, top, 14, plot_h, "none", 1.0, nullptr, "#444444");
    const Mapper mc{vmin, vmax, top + plot_h, top, Scale::kLinear};
    double cw = 0;
    for (const auto& t : cbt) {
      w.line(bx + 14, mc(t.value), bx + 18, mc(t.value), "#444444", 1);
      w.text(bx + 20, mc(t.value) + 4, t.label, kTickFont, "start", "tick-label");
      cw = std::max(cw, text_width(t.label, kTickFont));
    }
    if (!p.heatmap->colorbar_label.empty()) {
      const double lx = bx + 20 + cw + 12, ly = top + plot_h / 2;
      const std::string tr = "transform=\"rotate(-90 " + coord(lx) + " " + coord(ly) + ")\"";
      w.text(lx, ly, p.heatmap->colorbar_label, kLabelFont, "middle", "axis-label", tr.c_str());
    }
    w.o << "</g>\n";
  }
  w.o << "</g>\n";
}

}  // namespace

std::string Figure::svg() const {
  Writer w;
  const double W = width;
  const double text_w = W - 40;
  // Bold glyphs are about 8 % wider than the regular estimate.
  std::vector<std::string> title_lines = wrap(title, text_w, 16 * 1.08);
  std::vector<std::string> sub_lines;
  for (const auto& s : subtitle)
    for (auto& l : wrap(s, text_w, 12)) sub_lines.push_back(l);
  std::vector<std::string> cap_lines;
  for (const auto& s : caption)
    for (auto& l : wrap(s, text_w, 11)) cap_lines.push_back(l);

  double y = 8;
  y += 22.0 * static_cast<double>(title_lines.size());
  y += 16.0 * static_cast<double>(sub_lines.size());
  const double grid_top = y + 8;
  int rows = 0;
  for (const auto& p : panels) rows = std::max(rows, p.row + p.row_span);
  std::vector<double> heights(static_cast<std::size_t>(rows), 260.0);
  for (int r = 0; r < rows && r < static_cast<int>(row_heights.size()); ++r) heights[r] = row_heights[r];
  std::vector<double> row_y(static_cast<std::size_t>(rows) + 1, grid_top);
  const double gap = 10;
  for (int r = 0; r < rows; ++r) row_y[r + 1] = row_y[r] + heights[r] + gap;
  const double caption_top = row_y[rows] + 4;
  const double H = caption_top + 15.0 * static_cast<double>(cap_lines.size()) + 10;

  w.o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  w.o << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << coord(W) << "\" height=\""
      << coord(H) << "\" viewBox=\"0 0 " << coord(W) << " " << coord(H)
      << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n";
  if (!title.empty()) w.o << "<title>" << xml_escape(title) << "</title>\n";
  w.rect(0, 0, W, H, "#ffffff");
  double ty = 8;
  for (const auto& l : title_lines) {
    ty += 22;
    w.text(W / 2, ty - 4, l, 16, "middle", "figure-title", "font-weight=\"bold\"");
  }
  for (const auto& l : sub_lines) {
    ty += 16;
    w.text(W / 2, ty - 2, l, 12, "middle", "subtitle", "fill=\"#333333\"");
  }
  const int cols = std::max(1, columns);
  const double col_w = (W - 20) / cols;
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const Panel& p = panels[i];
    const int r1 = std::min(rows, p.row + p.row_span);
    const Cell c{10 + col_w * p.col, row_y[p.row], col_w * std::min(p.col_span, cols - p.col),
                 row_y[r1] - row_y[p.row] - gap};
    render_panel(w, p, c, static_cast<int>(i));
  }
  double cy = caption_top;
  for (const auto& l : cap_lines) {
    cy += 15;
    w.text(20, cy - 3, l, 11, "start", "caption", "fill=\"#333333\"");
  }
  w.o << "</svg>\n";
  return w.o.str();
}

}  // namespace nadir::plot
