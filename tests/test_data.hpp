#pragma once
// Test data that ships with the repository (tests/data/, provenance in each folder's README),
// found through the source path compiled into the test (NADIR_TEST_DATA_DIR, tests/CMakeLists.txt)
// so that a clone alone runs every test, from ctest or directly, and none skips for want of a file.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace nadir::test {

/// Path of tests/data/matpower/<file> (case9.m, case14.m, case39.m, case118.m). A missing file is
/// reported as a test failure, never as a skip.
inline std::string matpower_case(const std::string& file) {
  const std::filesystem::path p = std::filesystem::path(NADIR_TEST_DATA_DIR) / "matpower" / file;
  if (!std::filesystem::exists(p)) ADD_FAILURE() << "test data missing: " << p.string();
  return p.string();
}

/// Path of tests/data/psse/<file> (PSS/E RAW and DYR files, tests/data/psse/README.md). A missing
/// file is reported as a test failure, never as a skip.
inline std::string psse_case(const std::string& file) {
  const std::filesystem::path p = std::filesystem::path(NADIR_TEST_DATA_DIR) / "psse" / file;
  if (!std::filesystem::exists(p)) ADD_FAILURE() << "test data missing: " << p.string();
  return p.string();
}

/// Number of inputs each fuzz test (tests/*/slow_fuzz_*.cpp) generates: 10^5, unless the
/// environment variable NADIR_FUZZ_INPUTS gives another count in [1000, 10^8]. CI's sanitizer
/// stage (scripts/sanitize.sh) runs 2·10^4 there, because an input costs 10-30× more under
/// ASan+UBSan; the Release stage runs the full 10^5. A malformed or out-of-range value fails the
/// test (it is never silently replaced).
inline long fuzz_inputs() {
  constexpr long kDefault = 100000;
  const char* s = std::getenv("NADIR_FUZZ_INPUTS");
  if (s == nullptr || *s == '\0') return kDefault;
  char* end = nullptr;
  const long n = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || n < 1000 || n > 100000000) {
    ADD_FAILURE() << "NADIR_FUZZ_INPUTS=" << s << ": expected an integer in [1000, 100000000]";
    return 0;
  }
  return n;
}

}  // namespace nadir::test
