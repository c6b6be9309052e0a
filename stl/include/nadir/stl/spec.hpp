#pragma once
// The STL specification language of nadir: syntax tree, parser, printer and the built-in presets.
//
// A spec file is a list of statements (comments start with `#` or `//`):
//   param NAME = VALUE[unit]          a parameter (unit ms, s or min makes it a duration)
//   NAME := FORMULA                   a named sub-formula (results say which one binds)
//   spec := FORMULA                   the requirement Ψ (exactly one)
// Formulas: predicates on affine expressions of signals and parameters (`f >= F_nadir`,
// `abs(rocof) <= RoCoF_max`, `49.2 <= f <= 50.2`, `abs(rocof_window(f, 500ms)) <= 1`, with
// `past(e, W)` the value W earlier), true, false, not, and, or, implies,
// always[a,b] φ, eventually[a,b] φ, φ until[a,b] ψ (aliases G, F, U). See docs/stl.md.
//
// The tree is stored in two flat arenas (expressions and formulas) whose nodes are std::variant;
// children are indices into the arenas, so a Spec is a plain copyable value.
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace nadir::stl {

/// Where a token sits in the source text: 1-based line and column, 0-based byte offset, length in
/// bytes. offset < 0 means "no location" (a node built in code, or an override from the command line).
struct SourceLoc {
  int line = 0;
  int column = 0;
  int offset = -1;
  int length = 0;
};

/// Unit of a window bound or a duration parameter. kSamples: a plain number of samples.
enum class TimeUnit { kSamples, kMilliseconds, kSeconds, kMinutes };
/// "" (samples), "ms", "s", "min".
std::string_view to_string(TimeUnit unit);
/// Seconds per unit: 1e-3, 1, 60; 0 for kSamples (not a duration).
double seconds_per(TimeUnit unit);

/// A window bound as written: a number with an optional unit, or the name of a parameter.
struct Bound {
  double value = 0;                    ///< the number as written (unused when `param` is set)
  TimeUnit unit = TimeUnit::kSamples;  ///< unit as written (unused when `param` is set)
  std::string param;                   ///< non-empty: the bound is this parameter's value
  SourceLoc loc;
};

// ---- arithmetic expressions (affine in the signals once compiled) ----
struct ENumber { double value = 0; };
struct EName { std::string name; };             ///< a signal, a parameter or the built-in `dt`
struct ENeg { int arg = -1; };                   ///< -(arg)
struct EBinary { char op = '+'; int lhs = -1; int rhs = -1; };  ///< op is one of + - * /
struct EAbs { int arg = -1; };                   ///< abs(arg): only as a whole side of a comparison
/// Functions of an expression over time (docs/stl.md, "Windowed quantities"). With N the window
/// in samples (a duration converted with Δt, or a plain number of samples):
///  kPast         past(e, W):         e at sample k − N; before sample 0, e at sample 0 (the
///                                    pre-event equilibrium a simulation starts from).
///  kRocofWindow  rocof_window(e, W): (e(k) − past(e, W)(k)) / (N·Δt), the average rate of change
///                                    over the last W, as a relay measuring over a rolling window
///                                    reports it; W defaults to 500 ms; N ≥ 1.
enum class ExprFunction { kPast, kRocofWindow };
std::string_view to_string(ExprFunction fn);  // "past", "rocof_window"
struct EFunction {
  ExprFunction fn = ExprFunction::kPast;
  int arg = -1;
  Bound window;
};
struct Expr {
  std::variant<ENumber, EName, ENeg, EBinary, EAbs, EFunction> node;
  SourceLoc loc;
};

// ---- formulas ----
enum class Relation { kLess, kLessEqual, kGreater, kGreaterEqual };
std::string_view to_string(Relation rel);  // "<", "<=", ">", ">="

struct FConst { bool value = true; };                      ///< true (ρ = +∞) / false (ρ = −∞)
struct FPredicate { int lhs = -1; Relation rel = Relation::kLessEqual; int rhs = -1; };  ///< exprs
struct FNot { int arg = -1; };
struct FAnd { int lhs = -1; int rhs = -1; };
struct FOr { int lhs = -1; int rhs = -1; };
struct FImplies { int lhs = -1; int rhs = -1; };
struct FAlways { Bound lo, hi; int arg = -1; };
struct FEventually { Bound lo, hi; int arg = -1; };
struct FUntil { Bound lo, hi; int lhs = -1; int rhs = -1; };
struct FRef { int named = -1; };  ///< a named sub-formula (index into Spec::named)
struct Formula {
  std::variant<FConst, FPredicate, FNot, FAnd, FOr, FImplies, FAlways, FEventually, FUntil, FRef>
      node;
  SourceLoc loc;
};

/// `param NAME = VALUE[unit]`. A duration parameter (unit set) is a window bound in time; a plain
/// one is a number (used in predicates, or as a bound counted in samples).
struct Param {
  std::string name;
  double value = 0;                    ///< as written, in `unit` (seconds after an override)
  TimeUnit unit = TimeUnit::kSamples;  ///< kSamples: a plain number
  bool overridden = false;             ///< value replaced by a parameter override
  SourceLoc loc;
};

struct NamedFormula {
  std::string name;
  int root = -1;  ///< index into Spec::formulas
  SourceLoc loc;
};

/// A parsed specification: parameters, named sub-formulas in file order and the root `spec := …`.
struct Spec {
  std::string source_name;  ///< file name, preset name or "<formula>" (for error messages)
  std::string source_text;  ///< the text parsed (for carets in compile-time errors)
  std::vector<Param> params;
  std::vector<NamedFormula> named;
  std::vector<Expr> exprs;
  std::vector<Formula> formulas;
  int root = -1;  ///< index into formulas

  /// nullptr when there is no parameter of that name.
  const Param* find_param(std::string_view name) const;
  /// name -> value (durations in seconds).
  std::map<std::string, double> param_values() const;
};

/// Parses a spec file. Overrides replace declared parameters (durations take seconds); naming an
/// undeclared parameter is an error. Throws InputError with line, column and a caret.
Spec parse_spec(std::string_view text, std::string_view source_name = "<spec>",
                const std::map<std::string, double>& param_overrides = {});

/// Parses a single formula (no `spec :=`, no param lines); the overrides become its parameters.
Spec parse_formula(std::string_view formula, const std::map<std::string, double>& overrides = {});

/// "uk", "uk-paper" (compiled into the library) or the path of a spec file.
Spec load_spec(std::string_view name_or_path, const std::map<std::string, double>& overrides = {});

/// Names of the built-in presets ("uk" first: the default).
std::vector<std::string> preset_names();
/// Source text of a preset; throws InputError for an unknown name.
std::string_view preset_text(std::string_view name);

/// What `nadir stl --list` shows of a preset, read from its header comment and its parameters.
/// A preset file starts `# NAME — description` and has a `# Source: …` sentence (it may run on
/// over unindented comment lines up to the one ending in '.' or ':').
struct PresetInfo {
  std::string name;
  std::string description;            ///< the first header line after "NAME — "
  std::string source;                 ///< the Source sentence (without "Source:")
  std::optional<double> nominal_hz;   ///< the spec's F_ref (Hz, its nominal frequency) if declared
  double horizon_s = 0;               ///< the spec's horizon in seconds (its longest window reach)
};
/// Every preset, in preset_names() order.
std::vector<PresetInfo> preset_infos();

/// Prints the whole spec (params, named sub-formulas, `spec := …`); parse_spec of the output gives
/// an equivalent() spec. Parentheses only where precedence needs them (so the text never nests
/// deeper than any source of the same tree); numbers print exactly.
std::string print(const Spec& spec);
/// Prints one formula of the spec (named references print as their names).
std::string print_formula(const Spec& spec, int formula);

/// Structural equality: same parameters (name, value, unit), named sub-formulas and trees.
/// Source locations, texts and the `overridden` flags are ignored.
bool equivalent(const Spec& a, const Spec& b);

/// Formats an error at `loc` of `spec`'s source: "name:line:col: message", the line and a caret.
std::string format_error(std::string_view source_name, std::string_view source_text,
                         const SourceLoc& loc, std::string_view message);

}  // namespace nadir::stl
