// `nadir risk` end to end: the printed numbers are the library's, --target gives the smallest Q,
// --json is valid JSON with `eps` or `Q`, bad flags exit 2 with the rule in the message.
// Needs the built `nadir` (NADIR_BIN, set by CTest); skipped when it is not there.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "nadir/engine/risk.hpp"

namespace nadir::engine {
namespace {

struct Run {
  int rc = -1;
  std::string out;  // stdout and stderr
};

Run run_nadir(const std::string& args) {
  const char* bin = std::getenv("NADIR_BIN");
  Run r;
  if (!bin || ::access(bin, X_OK) != 0) return r;
  const std::string cmd = std::string(bin) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class RiskCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* bin = std::getenv("NADIR_BIN");
    if (!bin || ::access(bin, X_OK) != 0) GTEST_SKIP() << "NADIR_BIN not set or not executable";
  }
};

TEST_F(RiskCli, JsonEpsIsTheLibraryValueForEachBound) {
  auto r = run_nadir("risk --Q 1000 --k 1 --beta 0.05 --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["bound"], "nonconvex");
  EXPECT_EQ(j["eps"].get<double>(), eps_nonconvex(1, 1000, 0.05));  // JSON round-trips doubles
  r = run_nadir("risk --Q 1000 --bound convex --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["eps"].get<double>(), eps_convex(1000, 0.05));
  r = run_nadir("risk --Q 1000 --discard 3 --beta 0.01 --json");  // --discard implies the bound
  ASSERT_EQ(r.rc, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["bound"], "discard");
  EXPECT_EQ(j["eps"].get<double>(), eps_discard(3, 1000, 0.01));
}

TEST_F(RiskCli, TargetPrintsTheSmallestQ) {
  auto r = run_nadir("risk --target 0.01 --k 1 --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const long q = j["Q"].get<long>();
  EXPECT_EQ(q, min_scenarios_nonconvex(1, 0.05, 0.01));
  EXPECT_LE(j["eps"].get<double>(), 0.01);
  EXPECT_GT(eps_nonconvex(1, q - 1, 0.05), 0.01);
  r = run_nadir("risk --target 0.01 --bound convex");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("Q = 299"), std::string::npos) << r.out;
}

TEST_F(RiskCli, TextOutputStartsWithEpsAndStatesTheAssumption) {
  const auto r = run_nadir("risk --Q 1 --k 0 --beta 0.05");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(r.out.rfind("eps = 0.974358974358974", 0), 0u) << r.out;  // 1 − β/(2 − β)
  EXPECT_NE(r.out.find("Assumption:"), std::string::npos);
}

TEST_F(RiskCli, BadFlagsExitTwoWithTheRule) {
  struct Case {
    const char* args;
    const char* says;
  } cases[] = {
      {"risk --Q 10 --beta 1.5", "beta = 1.5: must lie in (0, 1)"},
      {"risk --Q 10 --beta 0", "beta = 0"},
      {"risk --Q 0", "Q = 0"},
      {"risk --Q 3 --k 4", "k = 4"},
      {"risk --Q 10 --discard 10", "discard = 10"},
      {"risk --target 1.2", "target eps = 1.2"},
      {"risk --k 1", "give --Q N"},
      {"risk --Q 10 --target 0.1", "excludes"},
      {"risk --Q 10 --bound convexx", "unknown risk bound 'convexx'"},
  };
  for (const auto& c : cases) {
    const auto r = run_nadir(c.args);
    EXPECT_EQ(r.rc, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << "\n" << r.out;
  }
}

}  // namespace
}  // namespace nadir::engine
