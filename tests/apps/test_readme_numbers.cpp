// The numbers the README shows are read from README.md itself and compared with
// what the built binary prints, so the docs and the code cannot drift apart. Covered: the STL
// example, the main job (run with a 60 s horizon: its binding requirement is RoCoF within the
// first 0.5 s, and the README says which numbers the shorter run must reproduce), the SMIB worked
// example, the SMIB row of the worst-case table and the risk bounds. The ieee9 worst-case row and
// the main job's counts line (half a minute each on an idle machine at 1800 s) are checked by
// tests/apps/slow_readme_numbers.cpp (label slow).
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

TEST(ReadmeNumbers, TheStlExamplePrintsWhatTheReadmeShows) {
  const std::string block = block_after(readme(), "$ printf 't,f\\n0,50");
  const fs::path d = nadir::testing::temp_path("readme_stl");
  fs::create_directories(d);
  const std::string sig = (d / "sig.csv").string();
  ASSERT_EQ(std::system(("printf 't,f\\n0,50\\n0.5,49.7\\n1.0,49.4\\n1.5,49.6\\n2.0,49.9\\n' > " + sig).c_str()), 0);
  const CliRun r = nadir::testing::run_nadir(
      "stl --formula 'always[0s,2s](f >= 49.2) and eventually[1s,2s](f >= 49.8)' --signal " + sig);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(grab(block, R"(rho0 = (\S+))", "rho0 of the STL example"), grab(r.out, R"(rho0 = (\S+))", "rho0"));
  fs::remove_all(d);
}

TEST(ReadmeNumbers, TheMainJobGivesTheReadmesAnswerRiskAndBinding) {
  const std::string block = block_after(readme(), "$ build/bin/nadir bisect --case ieee9\n");
  const CliRun r = nadir::testing::run_nadir("bisect --case ieee9 --horizon 60");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& [re, what] : std::vector<std::pair<std::string, std::string>>{
           {R"(μ\*_Q = (\S+) p\.u\.)", "μ*_Q"},
           {R"(critical scenario: (\d+))", "critical scenario"},
           {R"(binding requirement: sub-formula '(\w+)' at generator bus (\d+))", "binding requirement"},
           {R"(ε = (\S+)  non-convex)", "non-convex ε"},
           {R"(ε = (\S+)  one-variable convex)", "convex ε"}})
    EXPECT_EQ(grab(block, re, what), grab(r.out, re, what)) << what << "\n" << r.out;
  // The binding time too: the README's run has the same critical scenario, binding at t < 0.5 s.
  EXPECT_EQ(grab(block, R"(generator bus \d+, t = (\S+) s)", "binding time"),
            grab(r.out, R"(generator bus \d+, t = (\S+) s)", "binding time"));
}

TEST(ReadmeNumbers, TheSmibWorkedExampleGivesTheReadmesNumbers) {
  const std::string text = readme();
  const std::string mu = grab(text, R"(The first prints μ\*_Q = (\S+) p\.u\.)", "the worked example's μ*_Q");
  const std::string scenario = grab(text, R"(The first prints μ\*_Q = \S+ p\.u\. with critical scenario (\d+))",
                                    "the worked example's critical scenario");
  const std::string t = grab(text, R"(line-angle limit `angle` at t = (\S+) s)", "the worked example's binding time");
  const CliRun r = nadir::testing::run_nadir("bisect --case smib --scenarios 1000 --seed 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(mu, grab(r.out, R"(μ\*_Q = (\S+) p\.u\.)", "μ*_Q"));
  EXPECT_EQ(scenario, grab(r.out, R"(critical scenario: (\d+))", "critical scenario"));
  EXPECT_EQ(t, grab(r.out, R"(sub-formula 'angle' at generator bus \d+, t = (\S+) s)", "binding time"));
  // The replay command of the README uses the same numbers.
  EXPECT_NE(text.find("simulate --case smib --scenario " + scenario + " --mu " + mu), std::string::npos);
}

TEST(ReadmeNumbers, TheSmibWorstCaseRowMatches) {
  const std::string row = grab(readme(), R"((\| `worst --case smib --dt 0\.5 --zbar 1 --scenarios 1000` \|[^\n]*))",
                               "the smib row of the worst-case table");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(row, m, std::regex(R"(\| (\S+) \| (\S+) \| (\S+) \| (\S+) \|)"))) << row;
  const CliRun r = nadir::testing::run_nadir("worst --case smib --dt 0.5 --zbar 1 --scenarios 1000");
  ASSERT_EQ(r.code, 0) << r.err;
  // Each figure of the row is one of the report's numbers at the 7 significant digits the table
  // shows (the table pads 0.529908 to 0.5299080; the report drops the trailing zero).
  auto seven = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.7g", x);
    return std::string(buf);
  };
  std::vector<std::string> printed;
  const std::regex number(R"([0-9]+\.[0-9]+)");
  for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), number); it != std::sregex_iterator(); ++it)
    printed.push_back(seven(std::stod(it->str())));
  for (int k = 1; k <= 4; ++k)
    EXPECT_NE(std::find(printed.begin(), printed.end(), seven(std::stod(m[k].str()))), printed.end())
        << m[k] << "\n" << r.out;
}

TEST(ReadmeNumbers, TheRiskBoundsOfTheMainJobAreNadirRisks) {
  const std::string block = block_after(readme(), "$ build/bin/nadir bisect --case ieee9\n");
  const CliRun nonconvex = nadir::testing::run_nadir("risk --Q 1000 --json");
  const CliRun convex = nadir::testing::run_nadir("risk --Q 1000 --bound convex --json");
  ASSERT_EQ(nonconvex.code, 0);
  ASSERT_EQ(convex.code, 0);
  // README shows 7 significant digits (the report's precision); compare at that precision.
  auto seven = [](const std::string& json) {
    const double eps = std::stod(grab(json, R"("eps": ([0-9.e-]+))", "eps"));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.7g", eps);
    return std::string(buf);
  };
  EXPECT_EQ(grab(block, R"(ε = (\S+)  non-convex)", "non-convex ε"), seven(nonconvex.out));
  EXPECT_EQ(grab(block, R"(ε = (\S+)  one-variable convex)", "convex ε"), seven(convex.out));
}

}  // namespace
