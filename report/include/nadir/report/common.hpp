#pragma once
// Pieces every report shares: the problem (case, step, spec, scenarios) as a paragraph and as
// JSON, where a requirement binds, JSON numbers that may be non-finite, the version string.
//
// Layout of nadir::report (one header and one source per command):
//   common.hpp    problem_text/json, binding_text/json, json_number, json_text, version_string
//   bisect.hpp    `nadir bisect`   (engine::BisectSummary, with --with-worst the WorstSummary)
//   simulate.hpp  `nadir simulate` (engine::TrajectoryResult): text, JSON, trajectory CSV, figure
//   worst.hpp     `nadir worst`    (engine::WorstSummary): the bracket table, JSON, replay line
//   compare.hpp   `nadir compare`  (engine::CompareSummary): tables, JSON, CSV, figure
//   screen.hpp    `nadir screen`, `nadir merge` (engine::PointResult, Table): rows, pivot, JSON, figure
//   case.hpp      `nadir case`     (engine::CaseSummary)
//   risk.hpp      `nadir risk`     (engine::RiskSummary)
//   signal.hpp    `nadir stl`      (engine::SignalSummary)
// To add a field to a command's output: add it to the engine's Summary (the number is computed
// there), then print it in that command's <command>_text and <command>_json here, regenerate the
// golden outputs (tests/golden/README.md) and document it where the README or docs/ list the
// fields. Text functions return whole lines ending in '\n' unless their comment says otherwise.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nadir/engine/check.hpp"
#include "nadir/engine/disturbance.hpp"
#include "nadir/engine/metrics.hpp"
#include "nadir/engine/problem.hpp"

namespace nadir::report {

using Json = nlohmann::ordered_json;

/// A JSON number, or the strings "inf" / "-inf" / "nan" for non-finite values.
Json json_number(double x);
/// Pretty JSON text (2-space indent) with a trailing newline.
std::string json_text(const Json& j);
/// j with a "warnings" array holding its own entries (if any) and then each of `warnings` not
/// already there, in order: every command's JSON record (and the Python module's json()) ends
/// with the warnings its run printed.
Json with_warnings(Json j, const std::vector<std::string>& warnings);
/// "0.1.0 (git 1234abcdef12)": the version and commit of this build.
std::string version_string();

/// External bus id of generator `index` (0-based model order), or nullopt when a binding names no
/// generator (index −1, or out of range).
std::optional<int> generator_bus(const engine::Problem& pb, int index);
/// The same for JSON: the bus id, or null.
Json generator_bus_json(const engine::Problem& pb, int index);
/// {subformula, generator_bus, time, sample, rho} of a monitor decision.
Json binding_json(const engine::Problem& pb, const stl::Decision& d);
/// "sub-formula 'nadir' at generator bus 2, t = 3.215 s (ρ = …)" (no newline).
std::string binding_text(const engine::Problem& pb, const stl::Decision& d);
/// Case, step, horizon, spec and scenario set, for the JSON of every command.
Json problem_json(const engine::Problem& pb);
/// Three lines without the last newline: case, Δt (and Euler stability) and horizon, spec.
std::string problem_text(const engine::Problem& pb);
/// "bus 5", "buses 1,3" or "all 9 buses": where the disturbance acts.
std::string buses_text(const engine::Problem& pb);
/// "w i.i.d. uniform on [−1, 1] per hold interval of 0.005 s on all 9 buses" (or the file, or the
/// profile and its buses).
std::string distribution_text(const engine::Problem& pb);
/// disturbance {kind, deterministic, buses, mw_per_bus, max_imbalance_mw, max_imbalance_time,
/// max_net_imbalance_mw}: the size of a disturbance in MW beside μ in p.u.
Json disturbance_json(const engine::Problem& pb, const engine::DisturbanceSize& d);
/// "disturbance at μ*: a sustained loss of 163.2 MW at bus 5" (no newline).
std::string disturbance_text(const engine::Problem& pb, const engine::DisturbanceSize& d);
/// metrics {dt, samples, rocof_definition, rocof_window_s, per_generator[] {bus, nadir_hz, t_nadir,
/// zenith_hz, t_zenith, max_abs_rocof, t_max_abs_rocof, f_end_hz, max_abs_rocof_window,
/// t_max_abs_rocof_window}}.
Json metrics_json(const engine::Metrics& m);
/// A table, one generator per row: nadir and its time, zenith, largest |RoCoF| (forward difference
/// and rolling window), f at the end; then a line defining both RoCoFs.
std::string metrics_text(const engine::Metrics& m);

/// The confidence 1 − β as `shown` (the caller's text of 1 − β in its own format), unless that
/// text reads as the certainty 1 (β below its precision, e.g. --beta 1e-300): then "1 − β" with β
/// itself ("1 − 1e-300"; `minus` is "−" for human text, "-" for the ASCII texts).
std::string confidence_text(double beta, const std::string& shown, const std::string& minus = "−");

}  // namespace nadir::report
