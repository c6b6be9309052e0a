// End-to-end: the executable reports its version and git commit.
#include <string>

#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "nadir/version.hpp"

TEST(Version, PrintsVersionAndGitCommit) {
  const auto r = nadir::testing::run_nadir("--version");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(std::string("nadir ") + nadir::kVersion), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(std::string("git ") + nadir::kGitCommit), std::string::npos) << r.out;
}
