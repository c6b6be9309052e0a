#pragma once
// Signal tables from CSV: a header row naming the signals, one row per sample, an optional `t`
// column (seconds) that is not a signal.
#include <string>
#include <string_view>
#include <vector>

namespace nadir::stl {

struct SignalTable {
  std::vector<std::string> names;  ///< signal columns in file order (`t` excluded)
  std::vector<double> values;      ///< [sample][signal], row-major
  long num_samples = 0;
  std::vector<double> t;           ///< the `t` column when present, else empty
};

/// Parses CSV text. Throws InputError naming the line (and column) for a ragged row, a
/// non-numeric cell, a NaN, an empty or duplicate header name, or a table without data rows.
/// "inf" / "-inf" are accepted.
SignalTable parse_signal_csv(std::string_view text, std::string_view source_name = "<csv>");
/// Reads and parses a CSV file (InputError when it cannot be read).
SignalTable read_signal_csv(const std::string& path);
/// Δt from the `t` column: t[1] − t[0], checked uniform within 1e-6 relative; throws InputError
/// when there is no `t` column, fewer than 2 samples or the spacing is not uniform/positive.
double dt_from_time_column(const SignalTable& table, std::string_view source_name = "<csv>");

}  // namespace nadir::stl
