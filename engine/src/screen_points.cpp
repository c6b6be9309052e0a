// The operating points of a screen: --vary axes and their grid, a points file, their
// combination, and the checks every point's names and values pass before the first is computed.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "nadir/core/text_input.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/engine/screen.hpp"
#include "nadir/sim/case_io.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/sim/model.hpp"
#include "nadir/stl/spec.hpp"
#include "screen_text.hpp"

namespace nadir::engine {

using detail::parse_double;
using detail::parse_long;
using detail::trim;

namespace {

// Nearest double to x's 12-significant-digit decimal: grid values are the decimals people type.
double round12(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", x);
  return std::strtod(buf, nullptr);
}

std::string point_text(const PointSet& points, long p) {
  std::string s;
  for (std::size_t j = 0; j < points.names.size(); ++j)
    s += (j ? ", " : "") + points.names[j] + "=" + points.text(p, j);
  return s;
}

}  // namespace

std::vector<double> VaryAxis::values() const {
  std::vector<double> v;
  if (!levels.empty()) {
    for (std::size_t k = 0; k < levels.size(); ++k) v.push_back(static_cast<double>(k));
    return v;
  }
  if (count == 1) return {lo};
  for (long k = 0; k < count; ++k) {
    const double x = k == count - 1 ? hi : lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(count - 1);
    v.push_back(k == count - 1 ? hi : round12(x));
  }
  return v;
}

std::string VaryAxis::text(long k) const {
  if (!levels.empty()) return levels.at(static_cast<std::size_t>(k));
  return format_number(values().at(static_cast<std::size_t>(k)));
}

VaryAxis parse_vary(std::string_view text) {
  const std::string t(text);
  auto fail = [&](const std::string& rule) {
    throw InputError("--vary '" + t + "': " + rule + " (expected NAME=LO:HI:COUNT, e.g. inertia_scale=0.2:1.0:9)");
  };
  const auto eq = t.find('=');
  if (eq == std::string::npos) fail("no '='");
  VaryAxis a;
  a.name = trim(t.substr(0, eq));
  if (a.name.empty()) fail("empty parameter name");
  const std::string rest = t.substr(eq + 1);
  if (a.name == "spec") {
    // The categorical axis: one point per spec (presets or spec files), in the order given.
    std::stringstream ss(rest);
    for (std::string item; std::getline(ss, item, ',');) {
      const std::string name = trim(item);
      if (name.empty())
        throw InputError("--vary '" + t + "': an empty spec name (expected spec=NAME,NAME,…, e.g. spec=uk,ce,nordic)");
      if (std::find(a.levels.begin(), a.levels.end(), name) != a.levels.end())
        throw InputError("--vary '" + t + "': spec " + name + " is given twice");
      a.levels.push_back(name);
    }
    if (a.levels.empty() || rest.back() == ',')
      throw InputError("--vary '" + t + "': expected spec=NAME,NAME,… (presets or spec files), e.g. spec=uk,ce,nordic");
    a.count = static_cast<long>(a.levels.size());
    a.lo = 0;
    a.hi = static_cast<double>(a.count - 1);
    return a;
  }
  std::vector<std::string> parts;
  std::stringstream ss(rest);
  for (std::string item; std::getline(ss, item, ':');) parts.push_back(item);
  if (parts.size() != 3 || rest.back() == ':') fail("'" + rest + "' is not LO:HI:COUNT");
  const auto lo = parse_double(parts[0]), hi = parse_double(parts[1]);
  const auto count = parse_long(parts[2]);
  if (!lo || !std::isfinite(*lo)) fail("LO = '" + parts[0] + "' is not a finite number");
  if (!hi || !std::isfinite(*hi)) fail("HI = '" + parts[1] + "' is not a finite number");
  if (!count) fail("COUNT = '" + parts[2] + "' is not a whole number");
  a.lo = *lo;
  a.hi = *hi;
  a.count = *count;
  if (a.count < 1) fail("empty range: COUNT = " + parts[2] + " must be at least 1");
  if (a.hi < a.lo) fail("empty range: HI = " + parts[1] + " is below LO = " + parts[0] + "; swap them");
  if (a.count > 1 && a.hi == a.lo)
    fail("LO = HI gives one point, not " + parts[2] + ": use COUNT 1 or --set " + a.name + "=" + parts[0]);
  if (a.count > kMaxPoints) fail("COUNT = " + parts[2] + " exceeds " + std::to_string(kMaxPoints));
  return a;
}

std::vector<std::pair<std::string, double>> PointSet::settings(long p) const {
  std::vector<std::pair<std::string, double>> s;
  for (std::size_t j = 0; j < names.size(); ++j)
    if (!categorical(j)) s.emplace_back(names[j], values.at(p)[j]);
  return s;
}

std::string PointSet::spec(long p, const std::string& fallback) const {
  for (std::size_t j = 0; j < names.size(); ++j)
    if (names[j] == "spec" && categorical(j)) return text(p, j);
  return fallback;
}

std::string PointSet::text(long p, std::size_t j) const {
  const double v = values.at(p).at(j);
  if (categorical(j)) return levels[j].at(static_cast<std::size_t>(v));
  return format_number(v);
}

PointSet grid_points(const std::vector<VaryAxis>& axes) {
  PointSet ps;
  if (axes.empty()) return ps;
  std::vector<std::vector<double>> vals;
  long total = 1;
  for (const auto& a : axes) {
    if (std::find(ps.names.begin(), ps.names.end(), a.name) != ps.names.end())
      throw InputError("--vary " + a.name + " is given twice: one axis per parameter");
    ps.names.push_back(a.name);
    ps.levels.push_back(a.levels);
    vals.push_back(a.values());
    if (total > kMaxPoints / static_cast<long>(vals.back().size()))
      throw InputError("the grid has more than " + std::to_string(kMaxPoints) +
                       " points: split the screen into several");
    total *= static_cast<long>(vals.back().size());
  }
  ps.values.reserve(static_cast<std::size_t>(total));
  std::vector<std::size_t> k(axes.size(), 0);
  for (long p = 0; p < total; ++p) {
    std::vector<double> row(axes.size());
    for (std::size_t j = 0; j < axes.size(); ++j) row[j] = vals[j][k[j]];
    ps.values.push_back(std::move(row));
    // Odometer, last axis fastest.
    for (std::size_t j = axes.size(); j-- > 0;) {
      if (++k[j] < vals[j].size()) break;
      k[j] = 0;
    }
  }
  return ps;
}

PointSet read_points_csv(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError("--points " + path + ": cannot open the file");
  std::istringstream in(core::read_text_input(file, path));  // bounded: never /dev/zero's endless line
  PointSet ps;
  bool header = false;
  long lineno = 0;
  for (std::string line; std::getline(in, line);) {
    ++lineno;
    // A UTF-8 byte-order mark (spreadsheets write one) is not part of the first column's name.
    if (lineno == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto fields = split_csv(t);
    const std::string where = path + ":" + std::to_string(lineno) + ": ";
    if (!header) {
      for (const auto& f : fields) {
        const std::string name = trim(f);
        if (name.empty()) throw InputError(where + "empty column name in the header (expected parameter names, e.g. load_scale,H@2)");
        if (parse_double(name))
          throw InputError(where + "the first row must name the parameters, but '" + name + "' is a number");
        if (std::find(ps.names.begin(), ps.names.end(), name) != ps.names.end())
          throw InputError(where + "column '" + name + "' appears twice");
        ps.names.push_back(name);
      }
      ps.levels.assign(ps.names.size(), {});
      header = true;
      continue;
    }
    if (fields.size() != ps.names.size())
      throw InputError(where + std::to_string(fields.size()) + " field(s), but the header names " +
                       std::to_string(ps.names.size()) + " parameter(s)");
    std::vector<double> row;
    for (std::size_t j = 0; j < fields.size(); ++j) {
      if (ps.names[j] == "spec") {  // the categorical column: a preset or a spec file per point
        const std::string name = trim(fields[j]);
        if (name.empty()) throw InputError(where + "empty spec (expected a preset, e.g. ce, or a spec file)");
        auto& lv = ps.levels[j];
        const auto k = static_cast<std::size_t>(std::find(lv.begin(), lv.end(), name) - lv.begin());
        if (k == lv.size()) lv.push_back(name);
        row.push_back(static_cast<double>(k));
        continue;
      }
      const auto v = parse_double(fields[j]);
      if (!v || !std::isfinite(*v))
        throw InputError(where + ps.names[j] + " = '" + trim(fields[j]) + "' is not a finite number");
      row.push_back(*v);
    }
    ps.values.push_back(std::move(row));
    if (ps.size() > kMaxPoints) throw InputError(where + "more than " + std::to_string(kMaxPoints) + " points");
  }
  if (!header) throw InputError("--points " + path + ": empty file (expected a header row of parameter names)");
  if (ps.values.empty()) throw InputError("--points " + path + ": a header but no points");
  return ps;
}

PointSet combine_points(const PointSet& rows, const PointSet& grid) {
  if (rows.names.empty()) return grid;
  if (grid.names.empty()) return rows;
  for (const auto& n : rows.names)
    if (std::find(grid.names.begin(), grid.names.end(), n) != grid.names.end())
      throw InputError("parameter " + n + " is both a column of --points and a --vary axis: give it once");
  if (rows.size() > kMaxPoints / grid.size())
    throw InputError("the screen has more than " + std::to_string(kMaxPoints) + " points");
  PointSet ps;
  ps.names = rows.names;
  ps.names.insert(ps.names.end(), grid.names.begin(), grid.names.end());
  ps.levels = rows.levels;
  ps.levels.resize(rows.names.size());
  for (std::size_t j = 0; j < grid.names.size(); ++j)
    ps.levels.push_back(j < grid.levels.size() ? grid.levels[j] : std::vector<std::string>{});
  for (const auto& r : rows.values)
    for (const auto& g : grid.values) {
      std::vector<double> v = r;
      v.insert(v.end(), g.begin(), g.end());
      ps.values.push_back(std::move(v));
    }
  return ps;
}

void validate_points(const ProblemOptions& base, const PointSet& points) {
  if (points.size() == 0 || points.names.empty())
    throw InputError("no operating points: give --vary NAME=LO:HI:COUNT or --points FILE.csv");
  // Every spec of the screen (the base spec, or each level of a `spec` axis), loaded once: an
  // unknown preset or a bad spec file stops the screen here.
  std::map<std::string, stl::Spec> probes;
  const std::string base_spec = base.spec.empty() ? default_spec_name(base) : base.spec;
  for (long p = 0; p < points.size(); ++p) {
    const std::string sp = points.spec(p, base_spec);
    if (!probes.count(sp)) probes.emplace(sp, stl::load_spec(sp));
  }
  sim::Case kase = sim::load_case(base.case_name, base.sidecar);
  for (const auto& [sp, probe] : probes) {
    sim::Case copy = kase;
    for (const auto& [name, value] : base.settings)
      if (!probe.find_param(name)) {
        try {
          sim::apply_setting(copy, name, value);
        } catch (const sim::InputError& e) {
          if (probes.size() == 1) throw;
          throw InputError("--set " + name + ": " + e.what() + " (with spec " + sp + ")");
        }
      }
  }
  for (const auto& [name, value] : base.settings) {
    bool spec_param = false;
    for (const auto& [sp, probe] : probes) spec_param = spec_param || probe.find_param(name) != nullptr;
    if (!spec_param) sim::apply_setting(kase, name, value);
  }
  std::set<std::string> seen_names;
  for (const auto& name : points.names) {
    if (!seen_names.insert(name).second) throw InputError("parameter " + name + " is given twice");
    for (const auto& s : base.settings)
      if (s.first == name)
        throw InputError("parameter " + name + " is both a --set and a screened parameter: drop the --set " + name);
    if (name == "zbar" && base.zbar)
      throw InputError("parameter zbar is screened and also given by --zbar: drop --zbar");
  }
  for (std::size_t j = 0; j < points.names.size(); ++j) {
    const std::string& name = points.names[j];
    if (points.categorical(j)) continue;  // the spec axis: its specs were loaded above
    if (name == "spec") throw InputError("parameter spec takes spec names: --vary spec=uk,ce,nordic");
    std::set<std::pair<double, std::string>> seen;
    for (long p = 0; p < points.size(); ++p) {
      const double v = points.values[p][j];
      const std::string sp = points.spec(p, base_spec);
      const bool spec_param = probes.at(sp).find_param(name) != nullptr;
      if (!seen.insert({v, sp}).second) continue;
      auto fail = [&](const std::string& why) {
        throw InputError("point " + std::to_string(p) + " (" + point_text(points, p) + "): " + why);
      };
      if (!std::isfinite(v)) fail(name + " = " + format_number(v) + " is not finite");
      if (spec_param) continue;
      // Each (name, value) is checked once on a copy of the base case: apply_setting names an
      // unknown parameter (listing the valid ones) or the rule a value breaks.
      sim::Case copy = kase;
      try {
        sim::apply_setting(copy, name, v);
      } catch (const sim::InputError& e) {
        std::string why = e.what();
        if (why.find("unknown") != std::string::npos)
          why += "; spec parameters of '" + sp + "' may be screened too";
        fail(why);
      }
    }
  }
}

}  // namespace nadir::engine
