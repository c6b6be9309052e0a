// The README numbers whose runs are too long for the unit label (half a minute each on an idle
// 2-core machine): the main job's `counts:` line (the full 1800 s run: its counts depend on every
// refinement, so a shorter horizon would not reproduce them) and the ieee9 row of the worst-case
// table. Read from README.md itself and compared with what the built binary prints, as
// tests/apps/test_readme_numbers.cpp does for the shorter ones.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "apps/readme_text.hpp"
#include "cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using nadir::testing::CliRun;
using nadir::testing::slurp;

using nadir::testing::block_after;
using nadir::testing::grab;
using nadir::testing::readme;

TEST(ReadmeNumbers, TheMainJobsCountsLineIsWhatTheFullRunPrints) {
  const std::string block = block_after(readme(), "$ build/bin/nadir bisect --case ieee9\n");
  const CliRun r = nadir::testing::run_nadir("bisect --case ieee9");
  ASSERT_EQ(r.code, 0) << r.err;
  // Everything of the line but the wall time, which is the machine's.
  const std::string re = R"((counts: \d+ simulations, \d+ scenario-steps \([0-9.]+ × one full pass\), \d+ refinements), wall)";
  EXPECT_EQ(grab(block, re, "README's counts line"), grab(r.out, re, "printed counts line")) << r.out;
  EXPECT_EQ(grab(block, R"(μ\*_Q = (\S+) p\.u\.)", "README's μ*_Q"), grab(r.out, R"(μ\*_Q = (\S+) p\.u\.)", "μ*_Q"));
}

TEST(ReadmeNumbers, TheIeee9WorstCaseRowMatches) {
  const std::string row = grab(readme(), R"((\| `worst --case ieee9 --scenarios 1000` \(Δt 5 ms\) \|[^\n]*))",
                               "the ieee9 row of the worst-case table");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(row, m, std::regex(R"(\| (\S+) \| (\S+) \| (\S+) \| (\S+) \|)"))) << row;
  const CliRun r = nadir::testing::run_nadir("worst --case ieee9 --scenarios 1000");
  ASSERT_EQ(r.code, 0) << r.err;
  // Each figure of the row, in the order μ_cert(Lur'e), μ_cert(linear), μ_fals, μ*_Q, is the
  // report's number on its own line at the 7 significant digits the table shows.
  auto seven = [](const std::string& x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.7g", std::stod(x));
    return std::string(buf);
  };
  const std::vector<std::pair<std::string, std::string>> lines = {
      {R"(μ_cert\(Lur'e\)\s+= (\S+) p\.u\.)", "μ_cert(Lur'e)"},
      {R"(μ_cert\(linear\)\s+= (\S+) p\.u\.)", "μ_cert(linear)"},
      {R"(μ_fals\s+= (\S+) p\.u\.)", "μ_fals"},
      {R"(μ\*_Q \(Q = 1000\)\s+= (\S+) p\.u\.)", "μ*_Q"}};
  for (int k = 0; k < 4; ++k)
    EXPECT_EQ(seven(m[k + 1].str()), seven(grab(r.out, lines[k].first, lines[k].second)))
        << lines[k].second << "\n" << r.out;
}

}  // namespace
