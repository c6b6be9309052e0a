// `nadir worst` end to end: the bracket in the JSON, the witness file replayed by
// `nadir simulate` really violates the spec at μ_fals, `bisect --with-worst`, bad input.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace nadir::testing {
namespace {

TEST(WorstCli, BracketJsonAndWitnessReplayViolates) {
  const auto witness = temp_path("witness.npy");
  const std::string common = "--case smib --zbar 1 --horizon 300";
  const CliRun r = run_nadir("worst " + common + " --budget 90 --seed 2 --json - --write-witness " + witness.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& w = j["worst"];
  const double lin = w["mu_cert_linear"]["mu"], nl = w["mu_cert_lure"]["mu"];
  ASSERT_TRUE(w["mu_fals"]["found"].get<bool>());
  const double fals = w["mu_fals"]["mu"];
  EXPECT_GT(nl, 0.0);
  EXPECT_LE(nl, lin);
  EXPECT_LE(nl, fals);
  EXPECT_TRUE(w["mu_cert_linear"]["exact"].get<bool>());
  EXPECT_EQ(j["witness_file"], witness.string());
  ASSERT_TRUE(std::filesystem::exists(witness));
  const std::string mu = w["mu_fals"]["mu_exact"];
  const CliRun s = run_nadir("simulate " + common + " --scenarios-file " + witness.string() + " --scenario 0 --mu " + mu +
                             " --json -");
  ASSERT_EQ(s.code, 0) << s.err;
  const auto sj = nlohmann::json::parse(s.out);
  EXPECT_FALSE(sj["feasible"].get<bool>());
  // At the certified μ the same witness meets the spec.
  std::ostringstream cm;
  cm << std::setprecision(17) << nl;
  const CliRun c = run_nadir("simulate " + common + " --scenarios-file " + witness.string() + " --scenario 0 --mu " +
                             cm.str() + " --json -");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_TRUE(nlohmann::json::parse(c.out)["feasible"].get<bool>());
  std::filesystem::remove(witness);
}

TEST(WorstCli, HumanTableNamesEveryNumberAndScenarioAnswer) {
  const CliRun r = run_nadir("worst --case smib --zbar 1 --horizon 200 --budget 80 --scenarios 20");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* s : {"μ_cert(linear)", "μ_cert(Lur'e)", "μ_fals", "μ*_Q (Q = 20)", "falsifier:", "replay: nadir simulate"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
}

TEST(WorstCli, BisectWithWorstAddsTheBracket) {
  const CliRun r = run_nadir("bisect --case smib --zbar 1 --horizon 200 --scenarios 20 --with-worst --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("worst"));
  EXPECT_LE(j["worst"]["mu_cert_lure"]["mu"].get<double>(), j["worst"]["mu_fals"]["mu"].get<double>());
  // The scenario answer of random disturbances is never below a certified worst-case bound.
  EXPECT_GE(j["mu_star"].get<double>(), j["worst"]["mu_cert_lure"]["mu"].get<double>());
}

TEST(WorstCli, BadBudgetIsBadInputNamingTheField) {
  const CliRun r = run_nadir("worst --case smib --horizon 50 --budget 3");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("budget"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace nadir::testing
