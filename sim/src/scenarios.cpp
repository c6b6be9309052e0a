// Scenario sources: counter-based random generation (Philox4x64-10), named profiles, and the
// small helpers that map user flags (--hold, --buses) onto generator options. The recipe for the
// random values is documented bit-exactly in docs/scenarios.md; keep the two in step.
#include "nadir/sim/scenarios.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "nadir/sim/error.hpp"

namespace nadir::sim {
namespace {

// Philox4x64 constants (Random123, philox.h): round multipliers and Weyl key increments.
constexpr std::uint64_t kPhiloxM0 = 0xD2E7470EE14C6C93ULL;
constexpr std::uint64_t kPhiloxM1 = 0xCA5A826395121157ULL;
constexpr std::uint64_t kPhiloxW0 = 0x9E3779B97F4A7C15ULL;
constexpr std::uint64_t kPhiloxW1 = 0xBB67AE8584CAA73BULL;

inline void mulhilo(std::uint64_t a, std::uint64_t b, std::uint64_t& hi, std::uint64_t& lo) {
  const unsigned __int128 p = static_cast<unsigned __int128>(a) * b;
  hi = static_cast<std::uint64_t>(p >> 64);
  lo = static_cast<std::uint64_t>(p);
}

// Inlined into the fill loops; the public philox4x64_10 wraps it.
inline void philox(std::uint64_t x0, std::uint64_t x1, std::uint64_t x2, std::uint64_t x3,
                   std::uint64_t k0, std::uint64_t k1, std::uint64_t out[4]) {
#pragma GCC unroll 10
  for (int r = 0; r < 10; ++r) {
    if (r > 0) {
      k0 += kPhiloxW0;
      k1 += kPhiloxW1;
    }
    std::uint64_t hi0, lo0, hi1, lo1;
    mulhilo(kPhiloxM0, x0, hi0, lo0);
    mulhilo(kPhiloxM1, x2, hi1, lo1);
    const std::uint64_t y0 = hi1 ^ x1 ^ k0, y2 = hi0 ^ x3 ^ k1;
    x0 = y0;
    x1 = lo1;
    x2 = y2;
    x3 = lo0;
  }
  out[0] = x0;
  out[1] = x1;
  out[2] = x2;
  out[3] = x3;
}

// The top 53 bits m of a word give w = (m − 2^52)·2^−52: exact (|m − 2^52| ≤ 2^52), uniform on
// the 2^53 points of [−1, 1) spaced 2^−52 apart.
inline double word_to_w(std::uint64_t u) {
  const std::int64_t m = static_cast<std::int64_t>(u >> 11) - (std::int64_t{1} << 52);
  return static_cast<double>(m) * 0x1p-52;
}

constexpr std::uint64_t kStreamScenarios = 0;  // counter word 3 of the random scenarios
constexpr std::uint64_t kStreamProfile2 = 1;   // counter word 3 of scenario2's draws

std::string join_ints(std::span<const int> v) {
  std::string s;
  for (std::size_t a = 0; a < v.size(); ++a) {
    if (a) s += ", ";
    s += std::to_string(v[a]);
  }
  return s;
}

// Shortest text that reads back as v (0.0075, not 0.0074999999999999997).
std::string fmt(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Checks a list of active channel indices; `what` names the options struct in messages.
void validate_active(const std::vector<int>& active, int channels, const char* what) {
  std::vector<int> seen(active);
  std::sort(seen.begin(), seen.end());
  for (std::size_t a = 0; a < seen.size(); ++a) {
    if (seen[a] < 0 || seen[a] >= channels)
      throw InputError(std::string(what) + ".active_channels: channel " + std::to_string(seen[a]) +
                       " is outside [0, channels = " + std::to_string(channels) +
                       "); hint: channels are 0-based indices in [G; L] order (use "
                       "channels_from_buses to map bus ids)");
    if (a > 0 && seen[a] == seen[a - 1])
      throw InputError(std::string(what) + ".active_channels: channel " + std::to_string(seen[a]) +
                       " is listed twice; hint: list each channel once");
  }
}

void check_fill_args(const ScenarioSource& s, long i, long k0, long len, std::size_t out_size) {
  if (i < 0 || i >= s.count())
    throw std::out_of_range("ScenarioSource::fill: scenario " + std::to_string(i) +
                            " outside [0, " + std::to_string(s.count()) + ")");
  if (k0 < 0 || len < 0 || k0 + len > s.steps())
    throw std::out_of_range("ScenarioSource::fill: steps [" + std::to_string(k0) + ", " +
                            std::to_string(k0 + len) + ") outside [0, " +
                            std::to_string(s.steps()) + ")");
  if (out_size < static_cast<std::size_t>(len) * static_cast<std::size_t>(s.channels()))
    throw std::out_of_range("ScenarioSource::fill: output span of " + std::to_string(out_size) +
                            " values is shorter than len*channels = " +
                            std::to_string(len * s.channels()));
}

// Channel groups g = c/4 (one Philox call each) and, per group, the active lanes as a bit mask.
struct ChannelGroups {
  std::vector<std::uint64_t> group;
  std::vector<unsigned> mask;
  bool all_active = true;

  ChannelGroups(int channels, const std::vector<int>& active) {
    std::vector<unsigned> m((channels + 3) / 4, 0u);
    if (active.empty()) {
      for (int c = 0; c < channels; ++c) m[c / 4] |= 1u << (c % 4);
    } else {
      all_active = static_cast<int>(active.size()) == channels;
      for (int c : active) m[c / 4] |= 1u << (c % 4);
    }
    for (std::size_t g = 0; g < m.size(); ++g)
      if (m[g]) {
        group.push_back(g);
        mask.push_back(m[g]);
      }
  }
};

class RandomSource final : public ScenarioSource {
 public:
  RandomSource(const RandomScenarioOptions& o, long count)
      : seed_(o.seed), hold_(o.hold_steps), channels_(o.channels), steps_(o.steps),
        count_(count), groups_(o.channels, o.active_channels) {}

  long count() const override { return count_; }
  int channels() const override { return channels_; }
  long steps() const override { return steps_; }

  void fill(long i, long k0, long len, std::span<double> out) const override {
    check_fill_args(*this, i, k0, len, out.size());
    const long nc = channels_;
    double* const base = out.data();
    if (!groups_.all_active) std::fill(base, base + len * nc, 0.0);
    // Walk the hold intervals j touched by [k0, k0 + len) without a division per step.
    long j = k0 / hold_;
    long pos = k0 - j * hold_;  // position of k0 inside its interval
    long left = len;
    double* row = base;
    while (left > 0) {
      const long run = std::min(left, hold_ - pos);
      write_interval(static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j), row);
      // The rest of the hold interval repeats its first step.
      for (long r = 1; r < run; ++r) std::copy(row, row + nc, row + r * nc);
      row += run * nc;
      left -= run;
      ++j;
      pos = 0;
    }
  }

 private:
  // w of hold interval j on every active channel into row[0 … channels).
  void write_interval(std::uint64_t i, std::uint64_t j, double* row) const {
    const std::size_t ng = groups_.group.size();
    for (std::size_t a = 0; a < ng; ++a) {
      const std::uint64_t g = groups_.group[a];
      std::uint64_t r[4];
      philox(j, g, i, kStreamScenarios, seed_, 0, r);
      double* dst = row + g * 4;
      const unsigned msk = groups_.mask[a];
      if (msk == 0xFu) {
        dst[0] = word_to_w(r[0]);
        dst[1] = word_to_w(r[1]);
        dst[2] = word_to_w(r[2]);
        dst[3] = word_to_w(r[3]);
      } else {
        for (int l = 0; l < 4; ++l)
          if (msk & (1u << l)) dst[l] = word_to_w(r[l]);
      }
    }
  }

  std::uint64_t seed_;
  long hold_;
  int channels_;
  long steps_;
  long count_;
  ChannelGroups groups_;
};

// First step k with k·Δt ≥ T, with the 1e-9 relative guard of METHOD.md §5 so that a time that
// is a multiple of Δt up to rounding lands on that multiple.
long first_step_at(double t_s, double dt) {
  const double x = t_s / dt;
  const double k = std::ceil(x - 1e-9 * std::max(1.0, std::fabs(x)));
  if (k <= 0) return 0;
  if (k >= static_cast<double>(std::numeric_limits<long>::max() / 2))
    return std::numeric_limits<long>::max() / 2;
  return static_cast<long>(k);
}

// Profiles: piecewise-constant levels in time, one column per active channel.
class ProfileSource final : public ScenarioSource {
 public:
  enum class Kind { step, scenario1, scenario2 };

  ProfileSource(Kind kind, const ProfileOptions& o)
      : kind_(kind), channels_(o.channels), steps_(o.steps), seed_(o.seed),
        stage1_level_(o.stage1_level) {
    if (o.active_channels.empty()) {
      for (int c = 0; c < o.channels; ++c) active_.push_back(c);
    } else {
      active_ = o.active_channels;
      std::sort(active_.begin(), active_.end());
    }
    k1_ = first_step_at(o.stage1_s, o.dt);
    k2_ = first_step_at(o.stage2_s, o.dt);
    for (double t : o.recovery_s) k_recovery_.push_back(first_step_at(t, o.dt));
    k_comp_ = first_step_at(o.compensation_s, o.dt);
    k_comp_end_ = first_step_at(o.compensation_end_s, o.dt);
  }

  long count() const override {
    return kind_ == Kind::scenario2 ? (long{1} << 62) : 1;
  }
  int channels() const override { return channels_; }
  long steps() const override { return steps_; }

  void fill(long i, long k0, long len, std::span<double> out) const override {
    check_fill_args(*this, i, k0, len, out.size());
    const long nc = channels_;
    double* const base = out.data();
    std::fill(base, base + len * nc, 0.0);
    for (int c : active_) {
      double a = 1.0, b = 0.0;  // loss size and compensation size
      if (kind_ == Kind::scenario2) {
        // a = (1 − U)/2 ∈ (0, 1] and b = (U' + 1)/2 ∈ [0, 1), both exact (docs/scenarios.md).
        a = 0.5 * (1.0 - scenario_uniform(seed_, static_cast<std::uint64_t>(i), 0,
                                          static_cast<std::uint64_t>(c), kStreamProfile2));
        b = 0.5 * (scenario_uniform(seed_, static_cast<std::uint64_t>(i), 1,
                                    static_cast<std::uint64_t>(c), kStreamProfile2) + 1.0);
      }
      for (long k = k0; k < k0 + len; ++k) base[(k - k0) * nc + c] = level(k, a, b);
    }
  }

 private:
  double level(long k, double a, double b) const {
    switch (kind_) {
      case Kind::step:
        return -1.0;
      case Kind::scenario1:
        if (k < k1_) return -1.0;
        if (k < k2_) return stage1_level_ == 0.0 ? 0.0 : -stage1_level_;
        return 0.0;
      case Kind::scenario2: {
        const long S = static_cast<long>(k_recovery_.size());
        long s = 0;  // stages completed at step k
        while (s < S && k >= k_recovery_[s]) ++s;
        if (s < S) return -a * (static_cast<double>(S - s) / static_cast<double>(S));
        if (k >= k_comp_ && k < k_comp_end_) return b;
        return 0.0;
      }
    }
    return 0.0;
  }

  Kind kind_;
  int channels_;
  long steps_;
  std::uint64_t seed_;
  double stage1_level_;
  std::vector<int> active_;
  long k1_ = 0, k2_ = 0, k_comp_ = 0, k_comp_end_ = 0;
  std::vector<long> k_recovery_;
};

}  // namespace

std::array<std::uint64_t, 4> philox4x64_10(std::array<std::uint64_t, 4> counter,
                                           std::array<std::uint64_t, 2> key) {
  std::array<std::uint64_t, 4> out{};
  philox(counter[0], counter[1], counter[2], counter[3], key[0], key[1], out.data());
  return out;
}

double scenario_uniform(std::uint64_t seed, std::uint64_t i, std::uint64_t j, std::uint64_t c,
                        std::uint64_t stream) {
  std::uint64_t r[4];
  philox(j, c / 4, i, stream, seed, 0, r);
  return word_to_w(r[c % 4]);
}

void RandomScenarioOptions::validate() const {
  if (channels < 1)
    throw InputError("RandomScenarioOptions.channels = " + std::to_string(channels) +
                     ": must be ≥ 1 (m + n of the case)");
  if (steps < 1)
    throw InputError("RandomScenarioOptions.steps = " + std::to_string(steps) +
                     ": must be ≥ 1; hint: N = horizon / dt");
  if (hold_steps < 1)
    throw InputError("RandomScenarioOptions.hold_steps = " + std::to_string(hold_steps) +
                     ": must be ≥ 1; hint: hold_steps = hold / dt, see hold_steps_from_seconds");
  validate_active(active_channels, channels, "RandomScenarioOptions");
}

std::unique_ptr<ScenarioSource> make_random_scenarios(const RandomScenarioOptions& options,
                                                      long count) {
  options.validate();
  if (count < 1)
    throw InputError("number of scenarios Q = " + std::to_string(count) + ": must be ≥ 1");
  return std::make_unique<RandomSource>(options, count);
}

void ProfileOptions::validate() const {
  auto bad = [](const std::string& field, double v, const std::string& rule) {
    return InputError("ProfileOptions." + field + " = " + fmt(v) + ": " + rule);
  };
  if (!(dt > 0.0) || !std::isfinite(dt)) throw bad("dt", dt, "must be a finite time step > 0 s");
  if (steps < 1)
    throw InputError("ProfileOptions.steps = " + std::to_string(steps) +
                     ": must be ≥ 1; hint: N = horizon / dt");
  if (channels < 1)
    throw InputError("ProfileOptions.channels = " + std::to_string(channels) +
                     ": must be ≥ 1 (m + n of the case)");
  validate_active(active_channels, channels, "ProfileOptions");
  if (!(stage1_s > 0.0) || !std::isfinite(stage1_s))
    throw bad("stage1_s", stage1_s, "must be a finite time > 0 s (end of the first stage)");
  if (!(stage2_s >= stage1_s) || !std::isfinite(stage2_s))
    throw bad("stage2_s", stage2_s,
              "must be finite and ≥ stage1_s = " + fmt(stage1_s) + " s (stages come in order)");
  if (!(stage1_level >= 0.0 && stage1_level <= 1.0))
    throw bad("stage1_level", stage1_level,
              "must lie in [0, 1] (fraction of the loss left after stage 1)");
  if (recovery_s.empty())
    throw InputError("ProfileOptions.recovery_s is empty: give at least one recovery time (s)");
  for (std::size_t s = 0; s < recovery_s.size(); ++s) {
    const double t = recovery_s[s];
    const double prev = s ? recovery_s[s - 1] : 0.0;
    if (!std::isfinite(t) || !(t > prev))
      throw bad("recovery_s[" + std::to_string(s) + "]", t,
                "recovery times must be finite, > 0 and strictly increasing");
  }
  if (!std::isfinite(compensation_s) || !(compensation_s >= recovery_s.back()))
    throw bad("compensation_s", compensation_s,
              "must be finite and ≥ the last recovery time " + fmt(recovery_s.back()) +
                  " s (the injection follows the recovery)");
  if (!std::isfinite(compensation_end_s) || !(compensation_end_s > compensation_s))
    throw bad("compensation_end_s", compensation_end_s,
              "must be finite and > compensation_s = " + fmt(compensation_s) + " s");
}

std::vector<std::string> profile_names() { return {"step", "scenario1", "scenario2"}; }

std::unique_ptr<ScenarioSource> make_profile(std::string_view name, const ProfileOptions& options) {
  ProfileSource::Kind kind;
  if (name == "step") {
    kind = ProfileSource::Kind::step;
  } else if (name == "scenario1") {
    kind = ProfileSource::Kind::scenario1;
  } else if (name == "scenario2") {
    kind = ProfileSource::Kind::scenario2;
  } else {
    std::string names;
    for (const auto& n : profile_names()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("unknown profile '" + std::string(name) + "'; known profiles: " + names);
  }
  options.validate();
  return std::make_unique<ProfileSource>(kind, options);
}

long hold_steps_from_seconds(double hold_s, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw InputError("time step dt = " + fmt(dt) + " s: must be a finite number > 0");
  if (!(hold_s > 0.0) || !std::isfinite(hold_s))
    throw InputError("hold = " + fmt(hold_s) + " s: must be a finite time > 0 (a multiple of dt = " +
                     fmt(dt) + " s)");
  const double ratio = hold_s / dt;
  const double k = std::round(ratio);
  if (k < 1.0 || std::fabs(ratio - k) > 1e-9 * ratio) {
    const double lo = std::max(1.0, std::floor(ratio)), hi = std::max(1.0, std::ceil(ratio));
    const std::string hint = lo == hi ? fmt(lo * dt) + " s" : fmt(lo * dt) + " s or " + fmt(hi * dt) + " s";
    throw InputError("hold = " + fmt(hold_s) + " s is not a whole multiple of dt = " + fmt(dt) +
                     " s (hold/dt = " + fmt(ratio) + "); hint: use " + hint);
  }
  if (k > 9.0e15) throw InputError("hold = " + fmt(hold_s) + " s is too long for dt = " + fmt(dt));
  return static_cast<long>(k);
}

std::vector<int> channels_from_buses(std::span<const int> buses, std::span<const int> gen_buses,
                                     std::span<const int> load_buses) {
  std::vector<int> out;
  out.reserve(buses.size());
  for (int b : buses) {
    int c = -1;
    for (std::size_t g = 0; g < gen_buses.size() && c < 0; ++g)
      if (gen_buses[g] == b) c = static_cast<int>(g);
    for (std::size_t l = 0; l < load_buses.size() && c < 0; ++l)
      if (load_buses[l] == b) c = static_cast<int>(gen_buses.size() + l);
    if (c < 0)
      throw InputError("bus " + std::to_string(b) + " is not a bus of this case; valid buses: " +
                       join_ints(gen_buses) + " (generator buses), " + join_ints(load_buses) +
                       " (other buses)");
    if (std::find(out.begin(), out.end(), c) != out.end())
      throw InputError("bus " + std::to_string(b) + " is listed twice in the bus list; hint: list "
                       "each disturbed bus once");
    out.push_back(c);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace nadir::sim
