#pragma once
// Error kinds of nadir::engine.
#include <stdexcept>
#include <string>

namespace nadir::engine {

/// An Options struct whose validate() failed: names the field, the value, the rule and a hint.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An option value outside its documented range (a usage error: the CLI exits with code 2).
class OptionError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace nadir::engine
