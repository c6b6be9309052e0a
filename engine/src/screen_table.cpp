// What a screen writes and reads back: the configuration text and its hash (so --resume and
// merge refuse rows of another configuration), and the results table (columns, rows, CSV, resume,
// merge of shards).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "nadir/core/text_input.hpp"
#include "nadir/core/format.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/engine/screen.hpp"
#include "nadir/sim/case_io.hpp"
#include "nadir/stl/spec.hpp"
#include "screen_text.hpp"

namespace nadir::engine {

using detail::parse_double;
using detail::parse_long;
using detail::trim;

namespace {


bool is_builtin_preset(const std::string& spec) {
  for (const auto& p : stl::preset_names())
    if (p == spec) return true;
  return false;
}

std::string file_identity(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "unreadable:" + path;
  const std::string bytes = core::read_text_input(in, path);
  return "fnv1a64:" + core::hex16(fnv1a64(bytes)) + " bytes:" + std::to_string(bytes.size());
}

std::string csv_field(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';  // one row is one line: resume and merge read lines
  const bool quote = s.find_first_of(",\"") != std::string::npos ||
                     (!s.empty() && (s.front() == ' ' || s.back() == ' '));
  if (!quote) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

}  // namespace

// ---- Configuration hash --------------------------------------------------------------------

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::string config_text(const ProblemOptions& o, const PointSet& points, const BisectOptions& b,
                        std::string_view build) {
  std::ostringstream s;
  auto line = [&](const std::string& key, const std::string& value) { s << key << "=" << value << "\n"; };
  auto num = [](double x) { return format_number(x); };
  line("format", "nadir-screen-1");
  line("nadir", std::string(build));
  {
    const sim::Case kase = sim::load_case(o.case_name, o.sidecar);
    if (kase.source.rfind("builtin:", 0) == 0) line("case", kase.source);
    else line("case", "file " + file_identity(o.case_name));
    if (!o.sidecar.empty()) line("sidecar", file_identity(o.sidecar));
  }
  for (const auto& [name, value] : o.settings) line("set", name + "=" + num(value));
  line("dt", num(o.dt));
  line("horizon", num(o.horizon));
  line("allow_unstable", o.allow_unstable ? "1" : "0");
  const std::string spec = o.spec.empty() ? default_spec_name(o) : o.spec;
  line("spec", is_builtin_preset(spec) ? "preset:" + spec : "file " + file_identity(spec));
  line("zbar", o.zbar ? num(*o.zbar) : "default");
  line("round_bounds", o.round_bounds ? "1" : "0");
  line("eps", num(o.eps));
  line("integrator", to_string(o.integrator));
  if (o.integrator == Integrator::kCvode) line("cvode_tolerances", num(o.rtol) + " " + num(o.atol));
  switch (o.scenario_kind) {
    case ScenarioKind::kRandom:
      line("scenarios", "random Q=" + std::to_string(o.scenarios) + " seed=" + std::to_string(o.seed));
      break;
    case ScenarioKind::kFile: {
      std::error_code ec;
      const auto size = std::filesystem::file_size(o.scenarios_file, ec);
      line("scenarios", "file " + o.scenarios_file + " bytes:" + (ec ? std::string("?") : std::to_string(size)) +
                            " allow_unbounded=" + (o.allow_unbounded ? "1" : "0"));
      break;
    }
    case ScenarioKind::kProfile:
      line("scenarios", "profile " + o.profile + " seed=" + std::to_string(o.seed));
      break;
  }
  line("hold", num(o.hold));
  {
    std::string buses;
    for (int bus : o.buses) buses += (buses.empty() ? "" : ",") + std::to_string(bus);
    line("buses", buses.empty() ? "all" : buses);
  }
  line("bisect", "tol=" + num(b.tol) + " mu_max=" + num(b.mu_max) + " beta=" + num(b.beta) +
                     " discard=" + std::to_string(b.discard) + " curve=" + std::to_string(b.curve) +
                     " audit_points=" + std::to_string(b.audit_points) + " validate=" + std::to_string(b.validation_scenarios) +
                     " round_size=" + std::to_string(b.round_size) + " all=" + (b.naive ? "1" : "0") +
                     " refinement=" + to_string(b.refinement) + " refine_lanes=" +
                     std::to_string(b.refine_lanes));
  {
    std::string names;
    for (const auto& n : points.names) names += (names.empty() ? "" : ",") + n;
    line("points.names", names);
    line("points.count", std::to_string(points.size()));
    std::string all;
    for (const auto& row : points.values) {
      for (std::size_t j = 0; j < row.size(); ++j) all += (j ? "," : "") + format_number(row[j]);
      all += ";";
    }
    line("points.values", "fnv1a64:" + core::hex16(fnv1a64(all)));
    for (std::size_t j = 0; j < points.names.size(); ++j) {
      if (!points.categorical(j)) continue;
      std::string specs;
      for (const auto& sp : points.levels[j])
        specs += (specs.empty() ? "" : ",") + (is_builtin_preset(sp) ? "preset:" + sp : "file " + file_identity(sp));
      line("points.levels." + points.names[j], specs);
    }
  }
  return s.str();
}

std::string config_hash(const ProblemOptions& base, const PointSet& points, const BisectOptions& options,
                        std::string_view build) {
  return core::hex16(fnv1a64(config_text(base, points, options, build)));
}

// ---- Table ---------------------------------------------------------------------------------

std::string format_number(double x) { return core::shortest(x); }

std::vector<std::string> table_columns(const PointSet& points, const BisectOptions& options) {
  std::vector<std::string> c{"point"};
  c.insert(c.end(), points.names.begin(), points.names.end());
  for (const char* n : {"status", "mu_star", "mu_star_mw", "grid_step", "critical_scenario", "support_size",
                        "eps_nonconvex", "eps_convex", "binding_subformula", "binding_bus", "binding_time",
                        "binding_rho", "audit", "refinements", "simulations", "scenario_steps", "wall_seconds"})
    c.emplace_back(n);
  if (options.validation_scenarios > 0)
    for (const char* n : {"validation_scenarios", "validation_violations", "validation_rate", "validation_upper"})
      c.emplace_back(n);
  if (options.curve >= 0) c.emplace_back("curve_mu_star");
  for (const char* n : {"message", "config", "points"}) c.emplace_back(n);
  return c;
}

std::string table_header(const PointSet& points, const BisectOptions& options) {
  std::string h;
  for (const auto& c : table_columns(points, options)) h += (h.empty() ? "" : ",") + csv_field(c);
  return h;
}

std::string format_row(const PointResult& r, const BisectOptions& options, const std::string& config_hash,
                       long total_points) {
  std::vector<std::string> f;
  const bool answered = r.status == PointStatus::kOk || r.status == PointStatus::kNotBinding ||
                        r.status == PointStatus::kInfeasibleAtZero;
  const bool risk = r.status == PointStatus::kOk || r.status == PointStatus::kNotBinding;
  auto opt = [](const auto& o) { return o ? format_number(static_cast<double>(*o)) : std::string(); };
  f.push_back(std::to_string(r.point));
  for (std::size_t j = 0; j < r.values.size(); ++j)
    f.push_back(j < r.texts.size() ? r.texts[j] : format_number(r.values[j]));
  f.emplace_back(to_string(r.status));
  f.push_back(answered ? format_number(r.mu_star) : "");
  f.push_back(answered ? format_number(r.mu_star_mw) : "");
  f.push_back(answered ? format_number(r.grid_step) : "");
  f.push_back(r.critical_scenario >= 0 ? std::to_string(r.critical_scenario) : "");
  f.push_back(risk ? std::to_string(r.support_size) : "");
  f.push_back(risk ? format_number(r.eps_nonconvex) : "");
  f.push_back(risk && r.eps_convex ? format_number(*r.eps_convex) : "");
  f.push_back(r.binding_subformula);
  f.push_back(r.binding_bus ? std::to_string(*r.binding_bus) : "");
  f.push_back(opt(r.binding_time));
  f.push_back(opt(r.binding_rho));
  f.push_back(!answered ? "" : !r.audit_ran ? "not_run" : r.audit_passed ? "passed" : "failed");
  f.push_back(std::to_string(r.refinements));
  f.push_back(std::to_string(r.simulations));
  f.push_back(std::to_string(r.scenario_steps));
  {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", r.wall_seconds);
    f.emplace_back(buf);
  }
  if (options.validation_scenarios > 0) {
    const bool ran = r.validation.ran;
    f.push_back(ran ? std::to_string(r.validation.scenarios) : "");
    f.push_back(ran ? std::to_string(r.validation.violations) : "");
    f.push_back(ran ? format_number(r.validation.rate) : "");
    f.push_back(ran ? format_number(r.validation.clopper_pearson_upper) : "");
  }
  if (options.curve >= 0) {
    std::string c;
    for (double m : r.curve_mu_star) c += (c.empty() ? "" : ";") + format_number(m);
    f.push_back(c);
  }
  f.push_back(r.message);
  f.push_back(config_hash);
  f.push_back(std::to_string(total_points));
  std::string line;
  for (std::size_t k = 0; k < f.size(); ++k) line += (k ? "," : "") + csv_field(f[k]);
  return line;
}

TableRow table_row(const PointResult& r, const BisectOptions& options, const std::string& config_hash,
                   long total_points) {
  TableRow row;
  row.point = r.point;
  row.config = config_hash;
  row.points = total_points;
  row.line = format_row(r, options, config_hash, total_points);
  return row;
}

std::vector<std::string> split_csv(std::string_view line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(std::move(cur));
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(std::move(cur));
  return out;
}

Table read_table(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read '" + path + "': no such file or not readable");
  const std::string text = core::read_text_input(in, path);
  Table t;
  std::size_t pos = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;  // a UTF-8 byte-order mark
  long lineno = 0;
  std::size_t fields = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      // A writer killed in the middle of a row leaves a last line without its newline.
      t.dropped_partial_line = true;
      break;
    }
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = path + ":" + std::to_string(lineno) + ": ";
    if (lineno == 1) {
      const auto cols = split_csv(line);
      if (cols.size() < 4 || cols.front() != "point" || cols[cols.size() - 2] != "config" || cols.back() != "points")
        throw InputError(where + "not a table written by nadir screen (the header must start with 'point' and "
                         "end with 'config,points')");
      t.header = line;
      fields = cols.size();
      continue;
    }
    if (line.empty()) continue;
    const auto f = split_csv(line);
    if (f.size() != fields)
      throw InputError(where + std::to_string(f.size()) + " field(s), the header has " + std::to_string(fields) +
                       ": the file is damaged");
    TableRow row;
    const auto point = parse_long(f.front()), points = parse_long(f.back());
    if (!point || *point < 0) throw InputError(where + "point = '" + f.front() + "' is not a point index");
    if (!points || *points < 1 || *point >= *points)
      throw InputError(where + "points = '" + f.back() + "' is not the size of a screen containing point " + f.front());
    row.point = *point;
    row.points = *points;
    row.config = f[f.size() - 2];
    row.line = line;
    t.rows.push_back(std::move(row));
  }
  if (t.header.empty()) throw InputError("'" + path + "' is empty: no header row");
  return t;
}

ResumedRows resume_rows(const std::string& path, const std::string& header, const std::string& hash,
                        long points, const Shard& shard) {
  const Table old = read_table(path);
  if (old.header != header)
    throw InputError("--resume: '" + path + "' has other columns than this screen (it screens other "
                     "parameters or options): remove it or use the flags it was written with");
  ResumedRows out;
  std::set<long> done;
  for (const auto& r : old.rows) {
    if (r.config != hash || r.points != points)
      throw InputError("--resume: '" + path + "' was written by a different configuration (config " + r.config +
                       ", this run " + hash + "): case, settings, spec, scenarios, bisection "
                       "options, points or nadir build differ; remove it or re-run with the same flags");
    if (r.point % shard.count != shard.index)
      throw InputError("--resume: '" + path + "' holds point " + std::to_string(r.point) +
                       ", which is not in shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count));
    if (done.insert(r.point).second) out.rows.push_back(r);
  }
  out.dropped_partial_line = old.dropped_partial_line;
  return out;
}

Table merge_tables(const std::vector<std::pair<std::string, Table>>& files) {
  if (files.empty()) throw InputError("nothing to merge: give the shards' table files");
  Table out;
  out.header = files.front().second.header;
  std::string config, config_file;
  long total = 0;
  std::map<long, std::string> owner;  // point → file
  for (const auto& [name, t] : files) {
    if (t.header != out.header)
      throw InputError("'" + name + "' has other columns than '" + files.front().first +
                       "': the shards screen different parameters or options (header '" + t.header + "' vs '" +
                       out.header + "')");
    for (const auto& r : t.rows) {
      if (config.empty()) {
        config = r.config;
        config_file = name;
        total = r.points;
      }
      if (r.config != config)
        throw InputError("'" + name + "' (point " + std::to_string(r.point) + ", config " + r.config +
                         ") comes from a different configuration than '" + config_file + "' (config " + config +
                         "): case, settings, spec, scenarios, bisection options, points or nadir build differ; "
                         "compare the 'config' lines of their --json outputs and re-run with identical flags");
      if (r.points != total)
        throw InputError("'" + name + "' belongs to a screen of " + std::to_string(r.points) + " points, '" +
                         config_file + "' to one of " + std::to_string(total));
      const auto [it, fresh] = owner.emplace(r.point, name);
      if (!fresh)
        throw InputError("point " + std::to_string(r.point) + " appears twice: in '" + it->second + "' and in '" +
                         name + "' (the same shard merged twice, or overlapping shards)");
      out.rows.push_back(r);
    }
  }
  if (out.rows.empty()) throw InputError("the files hold no rows: nothing to merge");
  const long missing = total - static_cast<long>(owner.size());
  if (missing > 0) {
    std::string list;
    int shown = 0;
    for (long p = 0; p < total && shown < 10; ++p)
      if (!owner.count(p)) {
        list += (shown ? ", " : "") + std::to_string(p);
        ++shown;
      }
    throw InputError(std::to_string(missing) + " of " + std::to_string(total) + " points are missing (first: " +
                     list + (missing > shown ? ", …" : "") +
                     "): a shard is absent or unfinished; run it (with --resume) and merge again");
  }
  std::sort(out.rows.begin(), out.rows.end(), [](const TableRow& a, const TableRow& b) { return a.point < b.point; });
  return out;
}

std::string table_text(const Table& table) {
  std::vector<const TableRow*> rows;
  for (const auto& r : table.rows) rows.push_back(&r);
  std::stable_sort(rows.begin(), rows.end(), [](const TableRow* a, const TableRow* b) { return a->point < b->point; });
  std::string s = table.header + "\n";
  for (const auto* r : rows) s += r->line + "\n";
  return s;
}

}  // namespace nadir::engine
