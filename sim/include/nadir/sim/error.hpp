#pragma once
// Error kinds of nadir::sim. Bad input (a case file, a sidecar, a scenario file, an option that
// breaks a rule) throws InputError with an actionable message; expected outcomes of a computation
// (a diverging scenario, a CVODE failure on one scenario) are status values, never exceptions.
#include <stdexcept>
#include <string>

namespace nadir::sim {

/// Bad input data. The message names the file (and line or JSON path), the offending value,
/// and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace nadir::sim
