// End-to-end: `nadir case` through the built executable ($NADIR_BIN): the model summary and
// JSON of the built-in cases and the exit codes of bad input.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "test_data.hpp"

namespace {

using nadir::testing::CliRun;
using nadir::testing::slurp;

std::filesystem::path tmp(const std::string& name) { return nadir::testing::temp_path("case_" + name); }

CliRun nadir(const std::string& args) { return nadir::testing::run_nadir(args); }

TEST(CaseCli, Ieee9JsonHas15States9LinesGeneratorBuses123AndAStableStep) {
  const CliRun r = nadir("case --case ieee9 --dt 0.005 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["nx"], 15);
  EXPECT_EQ(j["lines"], 9);
  EXPECT_EQ(j["gen_buses"], nlohmann::json::array({1, 2, 3}));
  EXPECT_LT(j["equilibrium_residual"].get<double>(), 1e-10);
  EXPECT_TRUE(j["euler_stable"].get<bool>());
  EXPECT_LT(j["euler_spectral_radius"].get<double>(), 1.0);
  EXPECT_GT(j["max_stable_dt"].get<double>(), 0.005);
  // Every part of the model is there, matrices as row-major nested arrays.
  for (const char* key : {"delta_star", "phi_star", "P", "load_buses", "parameters", "case"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["A"].size(), 15u);
  EXPECT_EQ(j["A"][0].size(), 15u);
  EXPECT_EQ(j["B_v"].size(), 15u);
  EXPECT_EQ(j["B_v"][0].size(), 9u);
  EXPECT_EQ(j["C_z"].size(), 9u);
  EXPECT_EQ(j["C_y"].size(), 3u);
  EXPECT_EQ(j["B_u"][0].size(), 9u);
  // The summary went to stderr so that stdout stays JSON.
  EXPECT_NE(r.err.find("states 15"), std::string::npos) << r.err;
}

TEST(CaseCli, Fs50ReportsTheStepUnstableAndTheLargestStableStep) {
  const CliRun r = nadir("case --case ieee9 --dt 0.005 --set f_s=50 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["euler_stable"].get<bool>());
  EXPECT_NEAR(j["euler_spectral_radius"].get<double>(), 1.7, 0.01);
  const double dtmax = j["max_stable_dt"].get<double>();
  EXPECT_LT(dtmax, 0.005);
  EXPECT_GT(dtmax, 0.001);
  EXPECT_NE(r.err.find("unstable"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("largest stable dt"), std::string::npos) << r.err;
}

TEST(CaseCli, HumanSummaryNamesEveryFigure) {
  const CliRun r = nadir("case --case ieee9");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* s : {"buses 9", "generators 3", "lines 9", "states 15", "equilibrium residual",
                        "max |phi*|", "spectral radius", "largest stable dt"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
}

TEST(CaseCli, NoEquilibriumExitsWithBadInputAndTheLargestLoadScaling) {
  const CliRun r = nadir("case --case ieee9 --set load_scale=5");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("no "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("largest load scaling"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("load_scale"), std::string::npos) << r.err;  // in terms of the loaded case
  const CliRun s = nadir("case --case smib --set p=0.9");
  EXPECT_EQ(s.code, 3);
  EXPECT_NE(s.err.find("no equilibrium"), std::string::npos) << s.err;
}

TEST(CaseCli, UnknownSettingAndBadFilesExitWithBadInput) {
  const CliRun r = nadir("case --case ieee9 --set bogus=1");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("inertia_scale"), std::string::npos) << r.err;
  const CliRun m = nadir("case --case /nonexistent/x.m");
  EXPECT_EQ(m.code, 3);
  EXPECT_NE(m.err.find("/nonexistent/x.m"), std::string::npos) << m.err;
  const auto bad = tmp("bad.json");
  std::ofstream(bad) << "{\n  \"format\": \"nadir-case\",\n  oops\n}\n";
  const CliRun j = nadir("case --case " + bad.string());
  std::filesystem::remove(bad);
  EXPECT_EQ(j.code, 3);
  EXPECT_NE(j.err.find(bad.string() + ":3:"), std::string::npos) << j.err;
}

TEST(CaseCli, WrittenCaseReadsBackToTheSameModel) {
  const auto p = tmp("written.json");
  const CliRun w = nadir("case --case ieee9 --set f_s=50 --set H@2=4 --write-case " + p.string() +
                      " --json -");
  ASSERT_EQ(w.code, 0) << w.err;
  const CliRun r = nadir("case --case " + p.string() + " --json -");
  std::filesystem::remove(p);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto a = nlohmann::json::parse(w.out), b = nlohmann::json::parse(r.out);
  EXPECT_EQ(a["A"], b["A"]);
  EXPECT_EQ(a["case"]["generators"], b["case"]["generators"]);
  EXPECT_EQ(b["f_s"], 50.0);
}

TEST(CaseCli, MatpowerImportWarnsAboutEveryDefault) {
  const std::string p = nadir::test::matpower_case("case14.m");
  const CliRun r = nadir("case --case " + p);
  ASSERT_EQ(r.code, 0) << r.err;
  // D_L follows each bus's load (1 % per %), so it is listed per element with its values.
  for (const char* q : {"H = ", "D_G = ", "T = ", "R = ", "D_L per element", "f_nominal = ", "f_s = "})
    EXPECT_NE(r.err.find(q), std::string::npos) << q << "\n" << r.err;
}

}  // namespace
