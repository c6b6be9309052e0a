#pragma once
// Expects a call to throw a given exception type whose message names every given fragment.
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace nadir::testing {

template <class E, class F>
void expect_error_containing(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "expected an exception containing '" << (parts.empty() ? "" : parts.front()) << "'";
  } catch (const E& e) {
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
          << "message '" << e.what() << "' lacks '" << p << "'";
  }
}

}  // namespace nadir::testing
