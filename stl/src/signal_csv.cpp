// Signal CSV reader: header row of names (an optional `t` column), one numeric row per sample.
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "nadir/core/text_input.hpp"
#include "nadir/stl/error.hpp"
#include "nadir/stl/signal_csv.hpp"

namespace nadir::stl {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

bool blank(std::string_view line) { return trim(line).empty(); }

// A number, "inf"/"-inf"/"+inf"/"infinity"; sets `nan` for NaN spellings.
bool number(std::string_view cell, double& v, bool& nan) {
  nan = false;
  if (cell.empty()) return false;
  if (cell.front() == '+') cell.remove_prefix(1);
  auto [p, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (ec == std::errc::result_out_of_range) return false;
  if (ec != std::errc() || p != cell.data() + cell.size()) return false;
  nan = std::isnan(v);
  return true;
}

}  // namespace

SignalTable parse_signal_csv(std::string_view text, std::string_view source_name) {
  const std::string src(source_name);
  SignalTable table;
  std::size_t pos = 0;
  long line_no = 0;
  auto next_line = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    const std::size_t nl = text.find('\n', pos);
    line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    return true;
  };
  std::string_view line;
  bool have_header = false;
  while (next_line(line)) {
    if (!blank(line)) {
      have_header = true;
      break;
    }
  }
  if (!have_header) throw InputError(src + ": empty signal file (expected a header row naming the signals)");
  if (line_no == 1 && line.size() >= 3 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // BOM
  const std::vector<std::string_view> header = split(line);
  int t_col = -1;
  std::set<std::string_view> seen;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string_view h = header[c];
    if (h.empty())
      throw InputError(src + ":" + std::to_string(line_no) + ": column " + std::to_string(c + 1) +
                       " of the header has no name");
    if (!seen.insert(h).second)
      throw InputError(src + ":" + std::to_string(line_no) + ": column name '" + std::string(h) +
                       "' appears twice in the header");
    if (h == "t") {
      t_col = static_cast<int>(c);
    } else {
      table.names.emplace_back(h);
    }
  }
  if (table.names.empty())
    throw InputError(src + ":" + std::to_string(line_no) + ": the header names no signal column");
  while (next_line(line)) {
    if (blank(line)) continue;
    const std::vector<std::string_view> cells = split(line);
    if (cells.size() != header.size())
      throw InputError(src + ":" + std::to_string(line_no) + ": ragged row: " + std::to_string(cells.size()) +
                       " cells, the header has " + std::to_string(header.size()));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double v = 0;
      bool nan = false;
      if (!number(cells[c], v, nan))
        throw InputError(src + ":" + std::to_string(line_no) + ": column '" + std::string(header[c]) +
                         "': '" + std::string(cells[c]) + "' is not a number");
      if (nan)
        throw InputError(src + ":" + std::to_string(line_no) + ": column '" + std::string(header[c]) +
                         "' is NaN: a signal must be a number at every sample");
      if (static_cast<int>(c) == t_col) {
        table.t.push_back(v);
      } else {
        table.values.push_back(v);
      }
    }
    ++table.num_samples;
  }
  if (table.num_samples == 0) throw InputError(src + ": no data rows after the header");
  return table;
}

SignalTable read_signal_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read signal file '" + path + "'");
  return parse_signal_csv(core::read_text_input(in, path), path);
}

double dt_from_time_column(const SignalTable& table, std::string_view source_name) {
  const std::string src(source_name);
  if (table.t.empty()) throw InputError(src + ": no t column to take the sample period from");
  if (table.t.size() < 2) throw InputError(src + ": one sample: the t column gives no sample period");
  const double dt = table.t[1] - table.t[0];
  if (!(dt > 0) || !std::isfinite(dt))
    throw InputError(src + ": the t column does not increase (t[1] - t[0] = " + std::to_string(dt) + ")");
  for (std::size_t k = 1; k < table.t.size(); ++k) {
    const double step = table.t[k] - table.t[k - 1];
    if (std::fabs(step - dt) > 1e-6 * dt)
      throw InputError(src + ": the t column is not uniformly spaced (data row " + std::to_string(k + 1) +
                       ": step " + std::to_string(step) + " s, first step " + std::to_string(dt) +
                       " s); give --dt");
  }
  return dt;
}

}  // namespace nadir::stl
