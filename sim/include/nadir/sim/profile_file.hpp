#pragma once
// A deterministic disturbance profile written by hand (`--profile FILE.csv`): the levels of the
// disturbed buses as a piecewise-constant function of time, the way an engineer describes a
// staged event ("lose 1.0 at t = 0, recover to 0.4 at 10 s, to 0 at 30 s"):
//
//   t,30,16          header: "t", then the external bus ids (or w_<bus>, as `simulate --csv`)
//   0,-1,0           from t = 0 s: bus 30 at −1 (a loss of μ·base_mva MW), bus 16 at 0
//   10,-0.4,0.5      from t = 10 s on
//   30,0,0           from t = 30 s to the end of the horizon
//
// Row times are in seconds, strictly increasing, the first 0; a level holds from its row's time
// to the next row's (a change at time T takes effect from the first step k with k·Δt ≥ T, 1e-9
// relative guard, as the named profiles); levels lie in [−1, 1] (scaled by μ); buses not named
// stay 0. Blank lines and lines starting with '#' are skipped. The source has one scenario.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "nadir/sim/scenarios.hpp"

namespace nadir::sim {

struct ProfileFile {
  std::vector<int> buses;                 ///< external bus ids of the columns, in file order
  std::vector<double> times;              ///< row times, s (times[0] = 0)
  std::vector<std::vector<double>> levels;  ///< levels[row][column], in [−1, 1]
  std::string path;
};

/// Parses the CSV text; InputError naming path:line and the rule broken (header, a bus twice,
/// a malformed number, a time not increasing, a level outside [−1, 1], a short row).
ProfileFile parse_profile_file(std::string_view text, const std::string& path);
ProfileFile read_profile_file(const std::string& path);

/// The profile as a scenario source on the case's channels ([G; L]: gen_buses then
/// load_buses), N steps of Δt. A bus that is not in the case is an InputError listing them.
std::unique_ptr<ScenarioSource> make_profile_source(const ProfileFile& file, double dt, long steps,
                                                    std::span<const int> gen_buses,
                                                    std::span<const int> load_buses);

/// True when `name` names a profile file rather than a built-in profile (it contains a '/' or
/// a '.', e.g. "loss.csv").
bool is_profile_file(std::string_view name);

}  // namespace nadir::sim
