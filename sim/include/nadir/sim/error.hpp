#pragma once
// Errors of nadir::sim: its InputError is a core::InputError (nadir/core/error.hpp: the one type
// callers catch); require() is the one form of an option check (nadir/core/require.hpp). Bad input
// (a case file, a sidecar, a scenario file, an option that breaks a rule) throws with an
// actionable message; expected outcomes of a computation (a diverging scenario, a CVODE failure on
// one scenario) are status values, never exceptions.
#include <string_view>

#include "nadir/core/error.hpp"
#include "nadir/core/require.hpp"

namespace nadir::sim {

/// Bad input found by nadir::sim. The message names the file (and line or JSON path), the
/// offending value, and what was expected.
class InputError : public core::InputError {
 public:
  explicit InputError(const std::string& what, Kind kind = Kind::kBadInput) : core::InputError(what, kind) {}
};

/// Throws InputError("field = value: rule (hint)") unless ok (core::require).
inline void require(bool ok, std::string_view field, std::string_view value, std::string_view rule,
                    std::string_view hint = {}) {
  core::require<InputError>(ok, field, value, rule, hint);
}

}  // namespace nadir::sim
