// Built-in presets: the specs/*.stl files, embedded at build time (stl/cmake/embed_specs.cmake).
#include <string>

#include "nadir/stl/error.hpp"
#include "nadir/stl/spec.hpp"
#include "nadir_stl_presets.hpp"

namespace nadir::stl {

std::vector<std::string> preset_names() {
  std::vector<std::string> out;
  for (const auto& e : presets::kPresets) out.emplace_back(e.name);
  return out;
}

std::string_view preset_text(std::string_view name) {
  for (const auto& e : presets::kPresets)
    if (name == e.name) return e.text;
  std::string names;
  for (const auto& e : presets::kPresets) names += (names.empty() ? "" : ", ") + std::string(e.name);
  throw InputError("no preset named '" + std::string(name) + "' (presets: " + names + ")");
}

}  // namespace nadir::stl
