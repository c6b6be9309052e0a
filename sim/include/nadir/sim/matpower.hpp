#pragma once
// MATPOWER case files (format version 2: mpc.version = '2', mpc.baseMVA, mpc.bus, mpc.gen,
// mpc.branch; everything else, e.g. mpc.gencost or mpc.bus_name, is read past and ignored).
// Only the text form is read (no MATLAB evaluation): assignments of numbers, strings, matrices
// [..] and cell arrays {..}; `%` comments. Every problem names the file and line.
#include <string>
#include <string_view>
#include <vector>

#include "nadir/sim/network.hpp"

namespace nadir::sim {

/// One numeric matrix of the file, rows as read, with the file line of every row.
struct MatpowerMatrix {
  std::vector<std::vector<double>> rows;
  std::vector<int> row_lines;  ///< 1-based line of the first entry of each row
  int line = 0;                ///< line of the assignment (0: absent)
};

struct MatpowerFile {
  std::string path;
  std::string version;         ///< mpc.version, must be "2"
  double base_mva = 0.0;
  int base_mva_line = 0;
  MatpowerMatrix bus, gen, branch;
};

/// Parses the text of a MATPOWER case file; InputError "path:line: …" on a syntax error, a
/// non-numeric matrix entry, a missing or unsupported version, a missing baseMVA/bus/gen/branch.
MatpowerFile parse_matpower(std::string_view text, const std::string& path);

/// Turns the tables into a network case: out-of-service generators and branches and isolated
/// buses (type 4) are dropped (with a warning), parallel branches stay separate lines, a zero
/// tap ratio means 1, phase shifts are kept for the AC power flow and warned about (the lossless
/// model ignores them). Dynamic data comes from the sidecar (may be empty: no sidecar); whatever
/// is still missing takes DynamicDefaults with a warning naming every defaulted value. Element
/// origins are "path:line". Warnings are in the returned case's `warnings`.
Case matpower_to_case(const MatpowerFile& file, const std::string& sidecar_path = "");

/// read + parse_matpower + matpower_to_case.
Case import_matpower(const std::string& path, const std::string& sidecar_path = "");

}  // namespace nadir::sim
