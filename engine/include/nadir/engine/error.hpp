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

}  // namespace nadir::engine
