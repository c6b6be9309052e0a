// End-to-end: the executable reports its version and git commit.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "nadir/version.hpp"

namespace {
std::string run(const std::string& args) {
  const char* bin = std::getenv("NADIR_BIN");
  std::string cmd = std::string(bin ? bin : "nadir") + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  while (pipe && fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  return out;
}
}  // namespace

TEST(Version, PrintsVersionAndGitCommit) {
  const std::string out = run("--version");
  EXPECT_NE(out.find(std::string("nadir ") + nadir::kVersion), std::string::npos) << out;
  EXPECT_NE(out.find(std::string("git ") + nadir::kGitCommit), std::string::npos) << out;
}
