// The spec language's enums as text (units, relations) and the Spec's parameter look-ups.
#include <map>
#include <string>
#include <string_view>

#include "nadir/stl/spec.hpp"

namespace nadir::stl {

std::string_view to_string(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kSamples: return "";
    case TimeUnit::kMilliseconds: return "ms";
    case TimeUnit::kSeconds: return "s";
    case TimeUnit::kMinutes: return "min";
  }
  return "";
}

double seconds_per(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kSamples: return 0.0;
    case TimeUnit::kMilliseconds: return 1e-3;
    case TimeUnit::kSeconds: return 1.0;
    case TimeUnit::kMinutes: return 60.0;
  }
  return 0.0;
}

std::string_view to_string(Relation rel) {
  switch (rel) {
    case Relation::kLess: return "<";
    case Relation::kLessEqual: return "<=";
    case Relation::kGreater: return ">";
    case Relation::kGreaterEqual: return ">=";
  }
  return "?";
}

std::string_view to_string(ExprFunction fn) {
  return fn == ExprFunction::kPast ? "past" : "rocof_window";
}

const Param* Spec::find_param(std::string_view name) const {
  for (const auto& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

std::map<std::string, double> Spec::param_values() const {
  std::map<std::string, double> out;
  for (const auto& p : params)
    out[p.name] = p.unit == TimeUnit::kSamples ? p.value : p.value * seconds_per(p.unit);
  return out;
}

}  // namespace nadir::stl
