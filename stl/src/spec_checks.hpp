#pragma once
// Checks of a parsed Spec that need the whole tree or the parameter overrides (internal to
// nadir::stl): reserved names, overrides, windows re-checked with overridden values, tree depth.
#include <map>
#include <set>
#include <string>
#include <string_view>

#include "nadir/stl/spec.hpp"

namespace nadir::stl::detail {

/// Names a spec may not define (`dt`, the built-in sample period).
const std::set<std::string_view>& reserved_names();

/// Replaces declared parameters by the overrides (durations take seconds). define_missing: an
/// override naming no parameter declares it (bare formulas); otherwise that is an error.
void apply_overrides(Spec& spec, const std::map<std::string, double>& overrides,
                     bool define_missing);

/// Window checks again, with the parameter values after the overrides (a bound written as a
/// parameter): bounds ≥ 0, whole numbers of samples, lower ≤ upper.
void recheck_windows(const Spec& spec);

/// Later passes (printer, compiler) recurse over the tree: refuse trees deeper than
/// kMaxTreeDepth levels here, with a caret, instead of overflowing the stack there.
inline constexpr int kMaxTreeDepth = 1000;
void check_tree_depth(const Spec& spec);

}  // namespace nadir::stl::detail
