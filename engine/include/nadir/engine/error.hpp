#pragma once
// Errors of nadir::engine: its InputError is a core::InputError (nadir/core/error.hpp: the one
// type callers catch); require() is the one form of an option check (nadir/core/require.hpp).
#include <string_view>

#include "nadir/core/error.hpp"
#include "nadir/core/require.hpp"

namespace nadir::engine {

/// Bad input found by nadir::engine: an Options struct whose validate() failed (the field, the
/// value, the rule and a hint), or a problem that cannot be assembled from its parts.
class InputError : public core::InputError {
 public:
  explicit InputError(const std::string& what, Kind kind = Kind::kBadInput) : core::InputError(what, kind) {}
};

/// An option value outside its documented range: kind() is kUsage (the CLI exits with code 2).
class OptionError : public InputError {
 public:
  explicit OptionError(const std::string& what) : InputError(what, Kind::kUsage) {}
};

/// Throws E("field = value: rule (hint)") unless ok (core::require); E = OptionError for a range
/// the CLI reports as a usage error.
template <class E = InputError>
void require(bool ok, std::string_view field, std::string_view value, std::string_view rule,
             std::string_view hint = {}) {
  core::require<E>(ok, field, value, rule, hint);
}

}  // namespace nadir::engine
