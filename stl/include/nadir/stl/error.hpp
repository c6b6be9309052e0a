#pragma once
// Error kinds of nadir::stl.
#include <stdexcept>
#include <string>

namespace nadir::stl {

/// Bad input: a spec that does not parse or type-check, a signal file that is malformed, a signal
/// too short for the formula's horizon. Parse errors carry the line, the column and a caret line.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace nadir::stl
