#pragma once
// Reading and writing cases: the JSON case format (docs/case-format.md), the JSON sidecar with
// the dynamic data a MATPOWER file does not carry, the built-in cases (cases/*.json embedded in
// the library at build time: they never read a file) and load_case, which every command uses.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "nadir/sim/network.hpp"

namespace nadir::sim {

/// The JSON case format, version 1 ("format": "nadir-case"). Every field is written, numbers
/// in the shortest form that reads back to the same double: read(write(c)) == c exactly.
nlohmann::ordered_json to_json(const Case& c);
/// Parses a JSON case; InputError names `source` and the JSON path of the offending value
/// (missing field, wrong type, unknown key, value outside its domain) and what is expected.
Case case_from_json(const nlohmann::json& j, const std::string& source);

/// The JSON text nadir writes: one element per line, 2-space indent, trailing newline.
std::string case_to_json_text(const Case& c);
/// Parses JSON text; a syntax error reports `source:line:column`.
Case parse_case_json(std::string_view text, const std::string& source);
Case read_case_json(const std::string& path);
void write_case_json(const Case& c, const std::string& path);

/// Dynamic data for a network case (the sidecar, "format": "nadir-dynamics"): case-wide values,
/// sidecar-wide defaults and per-element values; anything absent stays unset.
struct DynamicData {
  struct Gen {
    int bus = 0;                       ///< applies to every generator at this bus
    std::optional<double> H, D_G, T, R;
    std::string origin;                ///< "file.json: /generators/0"
  };
  struct BusData {
    int id = 0;
    std::optional<double> D_L;
    std::string origin;
  };
  std::optional<std::string> name, description, recommended_integrator;
  std::optional<double> f_s, f_nominal, recommended_dt;
  std::optional<bool> governor;
  std::optional<double> H, D_G, T, R, D_L;  ///< "defaults": for every element not listed
  /// "defaults": load damping per pu load (D_L = D_load·Pd/base_mva where no D_L is given) and
  /// the floor of D_L at buses without a generator (DynamicDefaults::D_load, D_L_floor).
  std::optional<double> D_load, D_L_floor;
  std::vector<Gen> generators;
  std::vector<BusData> buses;
  std::string source;
};
DynamicData read_sidecar(const std::string& path);
DynamicData parse_sidecar(std::string_view text, const std::string& source);

/// nadir's stated defaults for dynamic data nobody gave (a MATPOWER import). User cases are
/// physical (docs/method.md §2, revised): f_s = f_nominal, droop on the machine base, load damping
/// proportional to each bus's load (docs/case-format.md gives the sources).
struct DynamicDefaults {
  /// Hz: Lee et al.'s scaling frequency, which the built-in ieee9 keeps; imports use f_nominal.
  static constexpr double f_s = 10.0;
  static constexpr double f_nominal = 50.0;       ///< Hz (a MATPOWER file does not state it)
  static constexpr double recommended_dt = 0.005; ///< s
  static constexpr double H_machine = 5.0;        ///< s on the machine base: H = 5·mbase/base_mva
  /// pu on the case base: machine damping (damper windings, friction) is not modelled; the
  /// frequency dependence of the bus's own load is added on top (D_L of the generator bus).
  static constexpr double D_G = 0.0;
  static constexpr double T = 0.5;                ///< s (Lee et al. 2019; TGOV1's T1 ≈ 0.5 s)
  static constexpr double R_machine = 0.05;       ///< pu on the machine base: R = 0.05·base/mbase
  /// Load damping, pu load change per pu frequency change (Kundur 1994, §11.1: typical values
  /// 1–2 % per %; we take the low end): D_L = D_load · Pd/base_mva at every bus.
  static constexpr double D_load = 1.0;
  /// pu on the case base: the smallest D_L of a bus without a generator (no or negative load),
  /// which keeps its angle dynamic (D_L > 0); docs/model.md measures what it does to the stiffness.
  static constexpr double D_L_floor = 0.01;
};

/// Applies a sidecar to a network case. Values the sidecar gives override the case's. With
/// `fill_missing` (MATPOWER import, where the dynamic fields arrive as NaN = "not given") every
/// value neither the case file nor the sidecar gave is taken from DynamicDefaults, and one
/// warning per quantity, naming every defaulted element and the value used, is appended to
/// c.warnings.
void apply_dynamic_data(Case& c, const DynamicData& d, bool fill_missing);

/// Names of the built-in cases: "ieee9", "smib".
std::vector<std::string> builtin_case_names();
/// A built-in case (source "builtin:<name>"); InputError listing the names if unknown.
Case builtin_case(std::string_view name);

/// Dispatch: a built-in name, a .json case (a sidecar, if given, overrides its dynamic data) or
/// a MATPOWER .m file (imported with the sidecar, defaults warned about). Warnings end up in
/// the returned case's `warnings`. The case is validated (validate_case) before it is returned.
Case load_case(std::string_view name_or_path, const std::string& sidecar = "");

}  // namespace nadir::sim
