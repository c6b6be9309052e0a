#pragma once
// Shared by `nadir screen` and `nadir merge`: the table as JSON rows and the human summaries.
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nadir/engine/screen.hpp"

namespace nadir::app {

/// One JSON object per row, keyed by column: empty fields are null, numeric columns numbers
/// (non-finite ones the strings "inf", "-inf", "nan"), status/binding/audit/message/config strings.
nlohmann::ordered_json table_rows_json(const engine::Table& table);

/// "inertia_scale × load_scale".
std::string point_names_text(const engine::PointSet& points);

/// For a screen of one or two --vary axes (no points file): μ* per point as a list or a matrix
/// (first axis down, second across); a status name where no μ* was found, '·' where the row is
/// not in the table (another shard, or not computed yet). Nothing otherwise.
void print_pivot(std::ostream& out, const engine::PointSet& points, const std::vector<engine::VaryAxis>& axes,
                 const engine::Table& table);

/// The --plot figure of a screen of one or two --vary axes: μ* against the first axis, one line per
/// value of the second (or, with heat_map, a heat map over both); points without a μ* (other
/// statuses, other shards) are gaps. Empty string when the points are not such a grid.
std::string screen_plot(const engine::PointSet& points, const std::vector<engine::VaryAxis>& axes,
                        const engine::Table& table, const std::string& title, bool heat_map);

}  // namespace nadir::app
