#pragma once
// README.md as the tests that pin its numbers read it (tests/apps/test_readme_numbers.cpp, label
// unit, and tests/apps/slow_readme_numbers.cpp, label slow): the file, the fenced block after a
// command line, and one regex capture from either, so both files read the README the same way.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>

#include "cli_runner.hpp"

namespace nadir::testing {

/// README.md of the source tree ($NADIR_SOURCE_DIR, set by CTest and tests/test_env.cpp).
inline std::string readme() {
  const char* s = std::getenv("NADIR_SOURCE_DIR");
  return slurp(std::filesystem::path(s ? s : ".") / "README.md");
}

/// The first capture of `re` in `text`; fails the test, naming `what`, when there is none.
inline std::string grab(const std::string& text, const std::string& re, const std::string& what) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(re))) {
    ADD_FAILURE() << what << ": no match for " << re;
    return "<missing>";
  }
  return m[1].str();
}

/// The fenced block of README.md that follows the line containing `marker`.
inline std::string block_after(const std::string& text, const std::string& marker) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos) {
    ADD_FAILURE() << "README.md lacks '" << marker << "'";
    return "";
  }
  const std::size_t end = text.find("```", at);
  return text.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

}  // namespace nadir::testing
