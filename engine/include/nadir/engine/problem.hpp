#pragma once
// A resilience problem assembled from user-level options: the case (built-in or file, with
// settings), its Lur'e model, the STL spec compiled for the step Δt, the horizon, the scenario
// set and the check options. Every command (simulate, bisect, compare, screen) builds one.
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nadir/engine/check.hpp"
#include "nadir/sim/model.hpp"
#include "nadir/sim/network.hpp"
#include "nadir/sim/stability.hpp"
#include "nadir/sim/scenarios.hpp"
#include "nadir/stl/monitor.hpp"
#include "nadir/stl/program.hpp"
#include "nadir/stl/spec.hpp"

namespace nadir::engine {

/// Where the disturbances come from.
enum class ScenarioKind { kRandom, kFile, kProfile };

struct ProblemOptions {
  // Case.
  std::string case_name = "ieee9";        ///< smib | ieee9 | FILE.json | FILE.m
  std::string sidecar;                    ///< dynamic data for a MATPOWER file
  std::vector<std::pair<std::string, double>> settings;  ///< --set NAME=VALUE (case or spec)
  // Discretisation.
  double dt = 0.0;                        ///< s; 0 = the case's recommended step
  double horizon = 0.0;                   ///< s; 0 = the spec's horizon
  bool allow_unstable = false;
  // Spec.
  /// Preset name or file; empty = the preset written for the case's nominal frequency
  /// (default_spec_name: "uk" for a 50 Hz case).
  std::string spec;
  std::optional<double> zbar;             ///< line-angle limit z̄ (rad), the spec's `zbar`
  bool round_bounds = true;               ///< docs/method.md §5 window rounding when Δt does not divide a bound
  double eps = 0.0;                       ///< robustness margin ε ∈ [0, 1): feasible means ρ ≥ ε
  // Integrator (kAuto: resolved by make_problem with choose_integrator; the CLI passes it for
  // --integrator auto and for a case that names no integrator).
  Integrator integrator = Integrator::kEuler;
  double rtol = 1e-10, atol = 1e-12;      ///< CVODE tolerances
  int batch_size = 64;                    ///< Euler lanes per block
  // Scenarios.
  ScenarioKind scenario_kind = ScenarioKind::kRandom;
  long scenarios = 1000;                  ///< Q for random scenarios
  std::uint64_t seed = 1;
  double hold = 0.0;                      ///< s; 0 = Δt
  std::vector<int> buses;                 ///< disturbed buses; empty = all m + n
  std::string scenarios_file;
  /// Fresh scenarios for validating a file run (--validate-file): they must come from the same
  /// process as scenarios_file, which nadir cannot draw from itself.
  std::string validation_file;
  /// kFile with the scenarios already in memory (the Python module's numpy array), read in place
  /// instead of scenarios_file, which then only names them in reports (sim::scenarios_from_array).
  std::shared_ptr<const sim::ScenarioArray> scenario_array;
  bool allow_unbounded = false;
  std::string profile;                    ///< profile name for kProfile
  /// Polled by make_problem's CVODE probes (--integrator auto's step advice): once set,
  /// make_problem throws core::Interrupted. Used during make_problem only (Problem::options
  /// keeps null). Null: never stopped.
  const std::atomic<bool>* stop = nullptr;
  void validate() const;
};

struct Problem {
  ProblemOptions options;
  sim::Case kase;
  sim::ModelBuild build;
  stl::Spec spec;
  std::string spec_label;                 ///< preset name or file path
  std::unique_ptr<stl::Program> program;
  double dt = 0.0;
  long steps = 0;                         ///< N
  double horizon = 0.0;                   ///< N·Δt, s
  long hold_steps = 1;
  std::vector<int> channels;              ///< active channels
  std::unique_ptr<sim::ScenarioSource> scenarios;
  long Q = 0;
  CheckOptions check;
  std::vector<std::string> clipped;       ///< operators clipped by a horizon shorter than the spec's
  std::vector<std::string> warnings;
  /// Plain statements every report of this problem prints (not warnings): the scaling note of a
  /// case with f_s ≠ f_nominal (sim::scaling_note), …
  std::vector<std::string> notes;
  sim::EulerStability stability;
  /// Why options.integrator was chosen when kAuto was asked for ("" otherwise): the reason of
  /// choose_integrator, e.g. "forward Euler is stable only below 0.153 ms (stiff: below 1 ms); …".
  /// The full sentence is also one of `notes`.
  std::string integrator_reason;

  /// The checker for this problem (scenarios as given).
  std::unique_ptr<Checker> make_checker() const;
  /// Disturbed channels (all m + n when `channels` is empty), [G; L] order.
  std::vector<int> active_channels() const;
  /// External bus ids of active_channels().
  std::vector<int> disturbed_buses() const;
  /// Signals names of the monitor: f, rocof, zmax.
  static std::vector<std::string> signal_names();
};

/// The preset a problem uses when no spec is named: the first of stl::preset_names() whose
/// parameter F_ref (the nominal frequency it was written for, Hz) equals f_nominal, e.g. "uk"
/// for 50 Hz. InputError listing the presets and their frequencies when none fits.
std::string default_spec_name(double f_nominal);
/// default_spec_name for the case of `options` (loaded, with its settings applied).
std::string default_spec_name(const ProblemOptions& options);

/// The integrator the case of `options` recommends (sim::Case::recommended_integrator, checked:
/// InputError naming the case and the valid names for an unknown one); kAuto for a case that names
/// none ("auto"), which make_problem resolves with choose_integrator.
Integrator recommended_integrator(const ProblemOptions& options);

/// "slowest-decaying mode λ = a ± bi s⁻¹: Euler keeps X % of its decay per step (…)".
std::string euler_decay_text(const sim::EulerStability& st);
/// The warning of a stable Euler step that keeps less than half the slowest mode's decay, with
/// the Δt that keeps 90 %.
std::string euler_decay_warning(const sim::EulerStability& st);

/// The nominal-frequency check of docs/method.md §2 (revised): a spec with a parameter F_ref was
/// written for that nominal frequency; running it on a case of another f_nominal throws
/// InputError naming both values and the fix. A spec without F_ref states no frequency and
/// passes (its limits are taken as absolute Hz).
void check_nominal_frequency(const stl::Spec& spec, std::string_view spec_label,
                             const sim::Case& kase);

/// Builds the problem; InputError for bad input (case, spec, scenarios, options).
Problem make_problem(const ProblemOptions& options);

/// Scenario `scenario` of the problem at disturbance scale `mu`, simulated to the end
/// (simulate_trajectory). InputError when the scenario set has no such scenario.
/// `stop` (may be null) is polled every few samples: once set, core::Interrupted is thrown.
TrajectoryResult simulate(const Problem& problem, long scenario, double mu,
                          const std::atomic<bool>* stop = nullptr);

/// Fresh scenarios for validation. Random scenarios: a random source on a disjoint part of the
/// counter space (another stream), same hold and channels as the problem's. Scenarios from a file:
/// the first `count` scenarios of options.validation_file, which is required (the generator's
/// i.i.d. uniform draws are not the file's distribution, so validating against them would test
/// another question) and must not be the scenarios file itself. Throws InputError.
std::unique_ptr<sim::ScenarioSource> make_validation_scenarios(const Problem& problem, long count);

}  // namespace nadir::engine
