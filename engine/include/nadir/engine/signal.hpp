#pragma once
// `nadir stl`: the robustness of a recorded signal (a CSV table) against a formula or a spec.
// The step Δt comes from the option, else the table's `t` column, else 1 s per sample.
#include <map>
#include <string>
#include <vector>

#include "nadir/stl/evaluate.hpp"
#include "nadir/stl/program.hpp"
#include "nadir/stl/signal_csv.hpp"

namespace nadir::engine {

struct SignalOptions {
  std::string formula;                   ///< a formula, or
  std::string spec;                      ///< a preset name or spec file (exactly one of the two)
  std::string signal;                    ///< the CSV file
  double dt = 0.0;                       ///< s per sample; 0 = the `t` column's spacing, else 1 s
  stl::EndMode end = stl::EndMode::kStrict;
  std::map<std::string, double> overrides;  ///< spec parameters (durations in s)
  bool round_bounds = false;             ///< round window bounds that are not whole samples
  bool all = false;                      ///< ρ at every sample, not only at 0
};

struct SignalSummary {
  std::string source;                    ///< the spec's name, or "<formula>"
  stl::SignalTable table;
  double dt = 0.0;                       ///< s per sample used
  long horizon = 0;                      ///< the spec's horizon, samples
  std::vector<std::string> subformula_names;
  stl::OfflineResult result;
  std::vector<std::string> warnings;     ///< --dt against the t column, clipped windows
};

/// Reads the signal, compiles the spec for its step and evaluates it. stl::InputError for a bad
/// signal file or spec, a signal shorter than the spec in strict mode.
SignalSummary evaluate_signal(const SignalOptions& options);

/// The same on a table already in memory (the Python module's arrays): options.signal only names
/// it in messages and reports. stl::InputError as above (a NaN value, a spec signal the table
/// lacks, a table shorter than the horizon in strict mode).
SignalSummary evaluate_signal(const SignalOptions& options, stl::SignalTable table);

}  // namespace nadir::engine
