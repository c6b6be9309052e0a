#pragma once
// Errors of nadir::stl: its InputError is a core::InputError (nadir/core/error.hpp: the one type
// callers catch); require() is the one form of an option check (nadir/core/require.hpp).
#include <string_view>

#include "nadir/core/error.hpp"
#include "nadir/core/require.hpp"

namespace nadir::stl {

/// Bad input found by nadir::stl: a spec that does not parse or type-check, a signal file that is
/// malformed, a signal too short for the formula's horizon. Parse errors carry the line, the
/// column and a caret line.
class InputError : public core::InputError {
 public:
  explicit InputError(const std::string& what) : core::InputError(what) {}
};

/// Throws InputError("field = value: rule (hint)") unless ok (core::require).
inline void require(bool ok, std::string_view field, std::string_view value, std::string_view rule,
                    std::string_view hint = {}) {
  core::require<InputError>(ok, field, value, rule, hint);
}

}  // namespace nadir::stl
