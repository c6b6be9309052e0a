#pragma once
// The one checked JSON parser of nadir's files (the case format, the sidecar, bisect shard files,
// shared-bound files): nlohmann's parser with what it accepts silently turned into errors.
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace nadir::sim {

/// Parses the JSON `text` read from `source` (its name in messages, e.g. "bisect shard 'PATH'").
/// Throws sim::InputError: a syntax error names line:column; a key repeated in one object names
/// the key, its JSON path and the line of the repeat (nlohmann alone keeps the last value without
/// a word); nesting deeper than 64 levels names the JSON path; a number that overflows a double
/// is refused.
nlohmann::ordered_json parse_checked_json(std::string_view text, const std::string& source);

}  // namespace nadir::sim
