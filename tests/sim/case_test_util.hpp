#pragma once
// Helpers of the case-reading tests (JSON cases, MATPOWER import): the message of the InputError
// a call throws, and a check that a message names something.
#include <exception>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "nadir/sim/error.hpp"

namespace nadir::sim::testing {

/// The InputError message f throws; a marked text when it throws something else or nothing.
inline std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("(not an InputError) ") + e.what();
  }
  return "(no exception)";
}

}  // namespace nadir::sim::testing

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "message: " << (haystack)
