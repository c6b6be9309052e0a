#pragma once
// Screening many operating points (`nadir screen`, `nadir merge`): for every point of a grid of
// case or spec parameters, the model is rebuilt (equilibrium, Lur'e form, Euler stability) and
// μ*_Q is found by exactly the bisection of bisect.hpp, with the same Q scenarios for every point
// (common random numbers: scenario i depends only on the seed and i, never on the point).
//
// Points. `--vary NAME=LO:HI:COUNT` axes form a product grid (the first axis varies slowest);
// a points CSV gives one point per row; both together give every row × every grid point. Point
// p (0-based, in that order) is applied as `--set` settings after the base settings, so point p
// is the same problem as `nadir bisect` with the base flags plus `--set NAME=VALUE` for each of
// its parameters. The categorical axis `--vary spec=uk,ce,nordic` (or a `spec` column of names in
// the points CSV) gives each point its spec: point p is then `nadir bisect --spec S`.
//
// Shards. Shard I of N holds the points p with p mod N = I (round robin, so neighbouring points —
// of similar cost — are spread over the shards). A point's row depends on the point alone, so a
// table is the same for any number of shards and threads (up to the wall_seconds column).
//
// Warm start. μ̂ is NOT warm-started from a neighbouring point: bisection's answer is the minimum
// of the thresholds T(i) over the scenarios it refines, and which scenarios it refines depends on
// the μ̂ at which each is checked. Feasible sets need not be intervals (the audit exists because
// of that), so checking at a lower warm μ̂₀ can skip a scenario that cold bisection refines and
// change μ*; even with interval sets a warm μ̂₀ must be strictly above the unknown μ*_Q and a tie
// with the seeding scenario changes the critical index. See docs/screen.md.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "nadir/engine/bisect.hpp"
#include "nadir/engine/problem.hpp"

namespace nadir::engine {

/// One axis of a grid, `NAME=LO:HI:COUNT`: COUNT values from LO to HI, equally spaced; or the
/// categorical axis `spec=A,B,C` (presets or spec files): one point per spec.
struct VaryAxis {
  std::string name;
  double lo = 0.0, hi = 0.0;
  long count = 1;
  std::vector<std::string> levels;  ///< non-empty: a categorical axis (only `spec`); values 0 … n−1
  /// lo + (hi − lo)·k/(count − 1), k = 0 … count−1, each rounded to 12 significant digits (so
  /// 0.2:1.0:9 gives 0.3, not 0.30000000000000004); the last value is hi exactly. A categorical
  /// axis: the level indices 0 … count−1.
  std::vector<double> values() const;
  /// The k-th value as text: the level, or the number's shortest form.
  std::string text(long k) const;
};
/// Parses NAME=LO:HI:COUNT, or spec=NAME,NAME,… (each a preset or a spec file, none twice);
/// InputError naming the text, the rule and a hint (empty name, not a number, COUNT < 1, HI < LO,
/// LO = HI with COUNT > 1, an empty or repeated spec).
VaryAxis parse_vary(std::string_view text);

/// The operating points: parameter names (the table's columns) and one value per name per point.
/// A categorical column (only `spec`: the point's spec) holds level indices, levels[j] the names.
struct PointSet {
  std::vector<std::string> names;
  std::vector<std::vector<double>> values;  ///< points × names
  std::vector<std::vector<std::string>> levels;  ///< per column; empty for a numeric column
  long size() const { return static_cast<long>(values.size()); }
  /// The (name, value) settings of point p, in column order (categorical columns left out).
  std::vector<std::pair<std::string, double>> settings(long p) const;
  /// The spec of point p: its `spec` column's level, or `fallback` without such a column.
  std::string spec(long p, const std::string& fallback) const;
  /// Point p's value of column j as text: the level, or the number's shortest form.
  std::string text(long p, std::size_t j) const;
  bool categorical(std::size_t j) const { return j < levels.size() && !levels[j].empty(); }
};
/// The product of the axes, first axis slowest. InputError on a repeated name or more than
/// kMaxPoints points.
PointSet grid_points(const std::vector<VaryAxis>& axes);
/// A CSV file with a header row of parameter names and one point per row ('#' lines and blank
/// lines skipped); InputError naming file and line for a bad header, a missing or extra field,
/// a value that is not a number, no rows.
PointSet read_points_csv(const std::string& path);
/// Every point of `rows` combined with every point of `grid` (rows slowest); either may be empty
/// (no names). InputError when a name appears in both.
PointSet combine_points(const PointSet& rows, const PointSet& grid);
inline constexpr long kMaxPoints = 10'000'000;

/// Checks, before anything is simulated, that every parameter name is a case setting or a spec
/// parameter, that no name is repeated or also given in base.settings, and that every value lies
/// in its parameter's domain (e.g. inertia_scale > 0). InputError naming the point, the
/// parameter, the value and the rule.
void validate_points(const ProblemOptions& base, const PointSet& points);

/// Shard I of N (0-based I).
struct Shard {
  long index = 0;
  long count = 1;
  void validate() const;  ///< InputError unless 1 ≤ count and 0 ≤ index < count
};
/// "I/N" (0 ≤ I < N); InputError naming the text and the rule.
Shard parse_shard(std::string_view text);
/// The points of the shard among `total`, ascending: p with p mod count = index.
std::vector<long> shard_points(long total, const Shard& shard);

/// A Slurm job array's variables ("" when unset).
struct SlurmArray {
  std::string task_id;     ///< SLURM_ARRAY_TASK_ID
  std::string task_count;  ///< SLURM_ARRAY_TASK_COUNT
  std::string task_min;    ///< SLURM_ARRAY_TASK_MIN
  static SlurmArray from_environment();
};
/// The shard a run screens and where it came from.
struct ShardChoice {
  Shard shard;
  std::string origin;  ///< "--shard I/N", or the Slurm variables; "" for the whole screen
};
/// `flag` ("I/N") when not empty, else the Slurm job array (SLURM_ARRAY_TASK_ID −
/// SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT, which needs a contiguous --array), else the
/// whole screen. InputError naming the text or the variable and the rule.
ShardChoice resolve_shard(std::string_view flag, const SlurmArray& slurm);
/// The file a shard writes: PATH with {shard} replaced by I, or PATH.shard-I-of-N.ext; PATH
/// itself when it is "" or "-" or there is one shard.
std::string shard_path(const std::string& path, const Shard& shard);

struct ScreenOptions {
  BisectOptions bisect;  ///< exactly as `nadir bisect`
  Shard shard;
  void validate(long Q) const;  ///< bisect.validate(Q) and shard.validate()
};

/// What happened at one point. The first three are the bisection's answers; the others are
/// properties of the operating point, recorded in the table while the screen goes on.
enum class PointStatus {
  kOk,                ///< μ* found (a threshold binds below mu_max)
  kNotBinding,        ///< no scenario is violated below mu_max
  kInfeasibleAtZero,  ///< the undisturbed system violates the spec
  kNoEquilibrium,     ///< no stable equilibrium (load too high, |φ*| ≥ π/2) or no AC power flow
  kUnstableStep,      ///< forward Euler is unstable at Δt (and --allow-unstable was not given)
  kFailed,            ///< an unexpected error at this point (message recorded); the screen goes on
  kInterrupted        ///< stopped by the stop flag: never written to a table
};
const char* to_string(PointStatus status);

/// One row of the table.
struct PointResult {
  long point = -1;
  std::vector<double> values;           ///< the point's parameter values, PointSet column order
  std::vector<std::string> texts;       ///< the same as table text (a categorical column's level)
  PointStatus status = PointStatus::kFailed;
  std::string message;                  ///< why, for kNoEquilibrium / kUnstableStep / kFailed; for an
                                        ///< answer, the diverged and failed simulations it counted as violations
  double mu_star = 0.0;                 ///< μ* (p.u.); μ_max when not binding; 0 infeasible at zero
  double mu_star_mw = 0.0;              ///< μ*·base_mva (MW per disturbed bus)
  double grid_step = 0.0;               ///< h: μ*_Q ∈ [mu_star, mu_star + h]
  long critical_scenario = -1;          ///< −1 when nothing binds
  int support_size = 0;
  double eps_nonconvex = 1.0;           ///< ε(s*; Q, β)
  std::optional<double> eps_convex;     ///< only when the audit ran and passed
  std::string binding_subformula;       ///< sub-formula binding at μ* (at μ = 0 when infeasible there)
  std::optional<int> binding_bus;       ///< its generator bus
  std::optional<double> binding_time;   ///< s
  std::optional<double> binding_rho;
  bool audit_ran = false, audit_passed = false;
  ValidationResult validation;
  std::vector<double> curve_mu_star;    ///< μ* for r = 0 … R with --curve R
  long refinements = 0;
  long long simulations = 0;
  long long scenario_steps = 0;
  double wall_seconds = 0.0;            ///< building the model and the bisection at this point
  std::vector<std::string> warnings;    ///< the point's problem warnings (not in the table)
};

/// The problem of point p: base with the point's settings appended. Throws what make_problem
/// throws (sim::NoEquilibriumError when there is no equilibrium; core::Interrupted when `stop`,
/// polled by the integrator probes, is set).
Problem make_point_problem(const ProblemOptions& base, const PointSet& points, long p,
                           const std::atomic<bool>* stop = nullptr);

/// The problem of the first point whose model builds (an equilibrium exists): its scenarios are
/// those every point shares. nullopt when no point has an equilibrium.
std::optional<Problem> first_point_problem(const ProblemOptions& base, const PointSet& points);

/// Builds the point's problem and bisects it (one point; parallel inside). Never throws for a
/// property of the point: statuses kNoEquilibrium / kUnstableStep / kFailed. Rethrows an
/// InputError raised after the model was built (a spec or scenario-file problem that every point
/// shares: the screen must stop with that error rather than fill the table with it).
PointResult screen_point(const ProblemOptions& base, const PointSet& points, long p,
                         const BisectOptions& options, const std::atomic<bool>* stop = nullptr);

enum class ScreenStatus { kOk, kInterrupted };
const char* to_string(ScreenStatus status);

struct ScreenSummary {
  ScreenStatus status = ScreenStatus::kOk;
  long computed = 0;      ///< rows delivered to on_row
  long interrupted = 0;   ///< points started but stopped (not delivered)
  long not_started = 0;   ///< points never started because of the stop flag
  std::map<std::string, long> by_status;  ///< rows delivered, by status name
  double wall_seconds = 0.0;
};

/// Screens the points `todo` (indices into points), in parallel over points (oneTBB; each
/// point's bisection is also parallel over scenarios, isolated so that a waiting thread never
/// starts another point). on_row is called once per finished point, serialised (never two at
/// once), in completion order; an exception from it stops the screen and is rethrown. stop is
/// polled between bisection rounds and before each point.
ScreenSummary screen(const ProblemOptions& base, const PointSet& points, std::span<const long> todo,
                     const ScreenOptions& options, const std::atomic<bool>* stop,
                     const std::function<void(const PointResult&)>& on_row);

// ---- Configuration hash -------------------------------------------------------------------

/// The canonical text of everything a row depends on, one `key=value` line each (documented in
/// docs/screen.md): format, nadir version and git commit, case (built-in name, or FNV-1a of the
/// case file's and sidecar's bytes), base settings in order, Δt, horizon, allow_unstable, spec
/// (preset name or FNV-1a of the file), zbar, window rounding, ε, integrator and CVODE
/// tolerances, scenarios (kind, Q, seed, hold, buses; a file by path and size), every bisection
/// option, and the points (names, count and FNV-1a of every value's shortest text). Not in it:
/// threads, batch size, shard, output paths (results do not depend on them).
/// `build` identifies the binary (the app passes its version and git commit).
std::string config_text(const ProblemOptions& base, const PointSet& points, const BisectOptions& options,
                        std::string_view build);
/// FNV-1a 64-bit of bytes (offset basis 14695981039346656037, prime 1099511628211).
std::uint64_t fnv1a64(std::string_view bytes);
/// 16 lower-case hex digits of fnv1a64(config_text(...)).
std::string config_hash(const ProblemOptions& base, const PointSet& points, const BisectOptions& options,
                        std::string_view build);

// ---- The table (CSV) --------------------------------------------------------------------

/// Shortest text that reads back as the same double ("inf", "-inf", "nan" when non-finite).
std::string format_number(double x);

/// Column names: point, the parameter names, status, mu_star, mu_star_mw, grid_step,
/// critical_scenario, support_size, eps_nonconvex, eps_convex, binding_subformula, binding_bus,
/// binding_time, binding_rho, audit, refinements, simulations, scenario_steps, wall_seconds,
/// [validation_scenarios, validation_violations, validation_rate, validation_upper with
/// --validate], [curve_mu_star with --curve], message, config, points.
std::vector<std::string> table_columns(const PointSet& points, const BisectOptions& options);
/// The header line (no newline).
std::string table_header(const PointSet& points, const BisectOptions& options);
/// One row (no newline): RFC 4180 quoting where needed; empty fields for absent values.
std::string format_row(const PointResult& r, const BisectOptions& options, const std::string& config_hash,
                       long total_points);
/// Splits one CSV line (RFC 4180 quotes; no newlines inside fields).
std::vector<std::string> split_csv(std::string_view line);

struct TableRow {
  long point = -1;
  std::string config;  ///< the config column
  long points = 0;     ///< the points column (size of the whole screen)
  std::string line;    ///< the row as written (no newline)
};
/// The row of a point's result (format_row and its key columns).
TableRow table_row(const PointResult& r, const BisectOptions& options, const std::string& config_hash,
                   long total_points);
struct Table {
  std::string header;
  std::vector<TableRow> rows;        ///< in file order
  bool dropped_partial_line = false; ///< a last line without its newline (a killed writer) was ignored
};
/// Reads a table written by `nadir screen` or `nadir merge`. InputError naming file and line for
/// a missing header, a row with the wrong number of fields or a bad point/points column (a last
/// line cut short by a kill is dropped, not an error).
Table read_table(const std::string& path);

/// The rows of the table at `path` that `--resume` keeps (one per point, first occurrence), after
/// checking that it was written by this screen: same header, same configuration hash and point
/// count in every row, every point in this shard. InputError naming the file and what differs.
struct ResumedRows {
  std::vector<TableRow> rows;
  bool dropped_partial_line = false;  ///< the last row was cut short (a killed run): recomputed
};
ResumedRows resume_rows(const std::string& path, const std::string& header, const std::string& config_hash,
                        long points, const Shard& shard);

/// Combines the tables of shards: same header, same config and points in every row (InputError
/// naming both files otherwise), no point twice (naming the files), no point missing (naming the
/// count and the first missing points). Rows sorted by point.
Table merge_tables(const std::vector<std::pair<std::string, Table>>& files);

/// The text of a table: header, then rows sorted by point, each line ending in '\n'.
std::string table_text(const Table& table);

}  // namespace nadir::engine
