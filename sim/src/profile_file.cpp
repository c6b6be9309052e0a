// Hand-written piecewise-constant disturbance profiles (profile_file.hpp).
#include "nadir/sim/profile_file.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "nadir/core/text_input.hpp"
#include "nadir/sim/error.hpp"

namespace nadir::sim {

namespace {

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool to_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = b + s.size();
  if (*b == '+') ++b;
  const auto [p, ec] = std::from_chars(b, e, v);
  return ec == std::errc() && p == e;
}

// First step k with k·Δt ≥ t (the guard of the named profiles, scenarios.cpp).
long first_step_at(double t_s, double dt) {
  const double x = t_s / dt;
  const double k = std::ceil(x - 1e-9 * std::max(1.0, std::fabs(x)));
  if (k <= 0) return 0;
  if (k >= static_cast<double>(std::numeric_limits<long>::max() / 2))
    return std::numeric_limits<long>::max() / 2;
  return static_cast<long>(k);
}

class FileProfileSource final : public ScenarioSource {
 public:
  FileProfileSource(const ProfileFile& f, std::vector<int> channels, double dt, long steps,
                    int nc)
      : channels_(std::move(channels)), levels_(f.levels), steps_(steps), nc_(nc) {
    for (double t : f.times) starts_.push_back(first_step_at(t, dt));
  }
  long count() const override { return 1; }
  int channels() const override { return nc_; }
  long steps() const override { return steps_; }
  void fill(long i, long k0, long len, std::span<double> out) const override {
    if (i != 0 || k0 < 0 || len < 0 || k0 + len > steps_ ||
        out.size() < static_cast<std::size_t>(len) * static_cast<std::size_t>(nc_))
      throw std::out_of_range("profile file source: fill outside its one scenario / steps");
    std::fill(out.begin(), out.begin() + len * nc_, 0.0);
    // Row r holds on [starts_[r], starts_[r + 1]); rows whose start rounds to the same step as
    // the next one's are overridden by it.
    std::size_t r = 0;
    for (long k = k0; k < k0 + len; ++k) {
      while (r + 1 < starts_.size() && k >= starts_[r + 1]) ++r;
      if (r == 0 && k < starts_[0]) continue;
      for (std::size_t c = 0; c < channels_.size(); ++c)
        out[static_cast<std::size_t>((k - k0) * nc_ + channels_[c])] = levels_[r][c];
    }
  }

 private:
  std::vector<int> channels_;
  std::vector<std::vector<double>> levels_;
  std::vector<long> starts_;
  long steps_;
  int nc_;
};

}  // namespace

bool is_profile_file(std::string_view name) {
  return name.find('/') != std::string_view::npos || name.find('.') != std::string_view::npos;
}

ProfileFile parse_profile_file(std::string_view text, const std::string& path) {
  ProfileFile f;
  f.path = path;
  std::stringstream in{std::string(text)};
  std::string line;
  int lineno = 0;
  bool header = false;
  auto fail = [&](const std::string& what) -> void {
    throw InputError(path + ":" + std::to_string(lineno) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> cells = split(t);
    if (!header) {
      if (cells.size() < 2 || cells[0] != "t")
        fail("expected the header 't,<bus>,<bus>,…' (a time column named t, then one column per "
             "disturbed bus), got '" + t + "'");
      std::set<int> seen;
      for (std::size_t c = 1; c < cells.size(); ++c) {
        std::string name = cells[c];
        if (name.rfind("w_", 0) == 0) name = name.substr(2);
        int bus = 0;
        const auto [p, ec] = std::from_chars(name.data(), name.data() + name.size(), bus);
        if (ec != std::errc() || p != name.data() + name.size() || bus <= 0)
          fail("header column " + std::to_string(c + 1) + " '" + cells[c] +
               "' is not a bus number (expected e.g. 30 or w_30)");
        if (!seen.insert(bus).second) fail("bus " + std::to_string(bus) + " appears twice in the header");
        f.buses.push_back(bus);
      }
      header = true;
      continue;
    }
    if (cells.size() != f.buses.size() + 1)
      fail("row has " + std::to_string(cells.size()) + " values; expected " +
           std::to_string(f.buses.size() + 1) + " (t and one level per bus of the header)");
    double time = 0.0;
    if (!to_double(cells[0], time) || !std::isfinite(time)) fail("time '" + cells[0] + "' is not a number of seconds");
    if (f.times.empty() && time != 0.0)
      fail("the first row is at t = " + cells[0] + " s; the profile must start at t = 0 (a row of "
           "zeros if nothing happens at first)");
    if (!f.times.empty() && !(time > f.times.back()))
      fail("time " + cells[0] + " s is not after the previous row's; row times must increase");
    std::vector<double> row;
    for (std::size_t c = 1; c < cells.size(); ++c) {
      double v = 0.0;
      if (!to_double(cells[c], v) || !std::isfinite(v))
        fail("level '" + cells[c] + "' of bus " + std::to_string(f.buses[c - 1]) + " is not a number");
      if (v < -1.0 || v > 1.0)
        fail("level " + cells[c] + " of bus " + std::to_string(f.buses[c - 1]) +
             " is outside [-1, 1] (levels are scaled by mu; -1 is a loss of mu*base_mva MW)");
      row.push_back(v);
    }
    f.times.push_back(time);
    f.levels.push_back(std::move(row));
  }
  if (!header) throw InputError(path + ": empty profile; expected the header 't,<bus>,…' and rows");
  if (f.times.empty()) throw InputError(path + ": no rows after the header; expected at least 't = 0' levels");
  return f;
}

ProfileFile read_profile_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read profile file '" + path + "': " + std::strerror(errno));
  return parse_profile_file(core::read_text_input(in, path), path);
}

std::unique_ptr<ScenarioSource> make_profile_source(const ProfileFile& file, double dt, long steps,
                                                    std::span<const int> gen_buses,
                                                    std::span<const int> load_buses) {
  if (!(dt > 0.0) || steps < 1) throw InputError("profile file: dt > 0 and at least one step are needed");
  const std::vector<int> chans = channels_from_buses(file.buses, gen_buses, load_buses);
  // channels_from_buses sorts; keep the file's column order.
  std::vector<int> by_column;
  for (int bus : file.buses) {
    const int one[] = {bus};
    by_column.push_back(channels_from_buses(one, gen_buses, load_buses).front());
  }
  (void)chans;  // validated every bus (unknown or repeated -> InputError listing the buses)
  const int nc = static_cast<int>(gen_buses.size() + load_buses.size());
  return std::make_unique<FileProfileSource>(file, std::move(by_column), dt, steps, nc);
}

}  // namespace nadir::sim
