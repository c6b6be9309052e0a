// End-to-end: `nadir simulate` and `nadir bisect` through the built executable: outputs, JSON
// fields, replaying a written scenario file, and clear errors with the documented exit codes.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace {

using nadir::testing::CliRun;
using nadir::testing::run_nadir;
using nadir::testing::temp_path;

TEST(SimulateCli, WritesTrajectoryCsvAndJsonWithEverySubformula) {
  const auto csv = temp_path("traj.csv");
  const CliRun r = run_nadir("simulate --case smib --mu 0.5 --horizon 100 --csv " + csv.string() + " --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  for (const char* name : {"rocof", "nadir", "steady", "recovery", "angle"})
    EXPECT_TRUE(j["subformulas"].contains(name)) << name;
  EXPECT_TRUE(j["tightest"].contains("generator_bus"));
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,f_1,rocof_1,zmax,w_1");
  long rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 201);  // samples 0 … N with N = 100 s / 0.5 s
  std::filesystem::remove(csv);
  // The clipped windows of the 1800 s spec are named in a warning.
  EXPECT_NE(r.err.find("clipped"), std::string::npos) << r.err;
}

TEST(SimulateCli, ReplayingAWrittenScenarioFileGivesTheSameRobustness) {
  for (const char* ext : {".npy", ".csv"}) {
    const auto file = temp_path(std::string("one") + ext);
    const CliRun a = run_nadir("simulate --case ieee9 --horizon 5 --mu 0.7 --scenario 3 --seed 9 --write-scenarios " +
                               file.string() + " --json -");
    ASSERT_EQ(a.code, 0) << a.err;
    const CliRun b = run_nadir("simulate --case ieee9 --horizon 5 --mu 0.7 --scenarios-file " + file.string() + " --json -");
    ASSERT_EQ(b.code, 0) << b.err;
    EXPECT_EQ(nlohmann::json::parse(a.out)["rho"], nlohmann::json::parse(b.out)["rho"]) << ext;
    std::filesystem::remove(file);
  }
}

TEST(SimulateCli, PaperProfilesRun) {
  for (const char* p : {"step", "scenario1", "scenario2"}) {
    const CliRun r = run_nadir(std::string("simulate --case ieee9 --horizon 40 --mu 0.1 --profile ") + p + " --json -");
    EXPECT_EQ(r.code, 0) << p << ": " << r.err;
  }
}

TEST(BisectCli, JsonCarriesTheDocumentedFields) {
  const CliRun r = run_nadir("bisect --case smib --scenarios 50 --horizon 200 --json - --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"mu_star", "critical_scenario", "support_size", "risk", "binding", "Q", "seed", "dt",
                        "horizon", "spec", "audit", "validation", "simulations", "scenario_steps",
                        "wall_seconds", "version", "warnings", "status"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"beta", "eps_nonconvex", "eps_convex", "assumption"}) EXPECT_TRUE(j["risk"].contains(k)) << k;
  for (const char* k : {"subformula", "generator_bus", "time"}) EXPECT_TRUE(j["binding"].contains(k)) << k;
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["support_size"], 1);
}

TEST(BisectCli, ThreadsAndBatchDoNotChangeTheJson) {
  auto strip = [](nlohmann::json j) {
    j.erase("wall_seconds");
    return j;
  };
  const std::string base = "bisect --case ieee9 --scenarios 100 --horizon 10 --json - --quiet";
  const CliRun a = run_nadir(base + " --threads 1 --batch 64");
  const CliRun b = run_nadir(base + " --threads 2 --batch 7");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(strip(nlohmann::json::parse(a.out)), strip(nlohmann::json::parse(b.out)));
}

TEST(BisectCli, InfeasibleAtZeroSaysSoWithStatus) {
  const CliRun r = run_nadir("bisect --case smib --scenarios 5 --horizon 100 --eps 0.5 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "infeasible_at_zero");
  EXPECT_FALSE(j["binding"].is_null());
}

struct BadInput {
  const char* args;
  int code;
  const char* fragment;
};

TEST(CliBadInput, EachGivesAClearMessageAndTheDocumentedExitCode) {
  const BadInput cases[] = {
      {"bisect --case smib --beta 1.5", 2, "beta"},
      {"bisect --case smib --beta 0", 2, "beta"},
      {"bisect --case smib --eps 1.5", 2, "eps"},
      {"bisect --case smib --scenarios 0", 2, "Q"},
      {"bisect --case smib --tol 0 --horizon 10", 2, "tol"},
      {"bisect --case smib --scenarios 10 --discard 10 --horizon 10", 3, "discard"},
      {"simulate --case ieee9 --mu 1 --hold 0.0037", 3, "hold"},
      {"simulate --case ieee9 --mu 1 --buses 1,42", 3, "42"},
      {"simulate --case ieee9 --mu 1 --profile nosuch", 3, "nosuch"},
      {"simulate --case ieee9 --mu 1 --set f_s=50", 3, "unstable"},
      {"simulate --case ieee9 --mu 1 --set nosuch=1", 3, "nosuch"},
      {"simulate --case ieee9 --mu 1 --set f_s", 2, "NAME=VALUE"},
      {"simulate --case ieee9 --mu 1 --horizon 1 --scenarios-file /nonexistent.npy", 3, "nonexistent"},
      {"simulate --case ieee9", 2, "mu"},
      {"simulate --case ieee9 --mu 1 --spec nosuch_spec", 3, "nosuch_spec"},
  };
  for (const auto& c : cases) {
    const CliRun r = run_nadir(c.args);
    EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.err;
    EXPECT_NE((r.err + r.out).find(c.fragment), std::string::npos) << c.args << "\n" << r.err;
  }
}

TEST(CliBadInput, ScenarioFileWithTheWrongShapeNamesTheFile) {
  const auto file = temp_path("short.npy");
  ASSERT_EQ(run_nadir("simulate --case ieee9 --horizon 5 --mu 0.1 --write-scenarios " + file.string()).code, 0);
  const CliRun r = run_nadir("simulate --case ieee9 --horizon 10 --mu 0.1 --scenarios-file " + file.string());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(file.filename().string()), std::string::npos) << r.err;
  std::filesystem::remove(file);
}

}  // namespace

namespace {
TEST(BisectCli, JsonIsWrittenWithAStatusEvenOnBadInput) {
  const auto json = nadir::testing::temp_path("bad.json");
  const auto r = nadir::testing::run_nadir("bisect --case smib --beta 2 --json " + json.string());
  EXPECT_EQ(r.code, 2);
  const auto j = nlohmann::json::parse(nadir::testing::slurp(json));
  EXPECT_EQ(j["status"], "usage_error");
  EXPECT_NE(j["error"].get<std::string>().find("beta"), std::string::npos);
  const auto r2 = nadir::testing::run_nadir("bisect --case nosuch.json --json " + json.string());
  EXPECT_EQ(r2.code, 3);
  EXPECT_EQ(nlohmann::json::parse(nadir::testing::slurp(json))["status"], "bad_input");
  std::filesystem::remove(json);
}
}  // namespace
