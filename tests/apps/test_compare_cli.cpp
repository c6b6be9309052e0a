// `nadir compare` end to end: the table on stdout, the CSV and the JSON agree with each other, bad
// step lists are refused with exit 3 and a JSON status, flag conflicts with exit 2.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace nadir::testing {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) out.push_back(line);
  return out;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

TEST(CompareCli, SmibStudyWritesATableACsvAndAJsonThatAgree) {
  const auto json = temp_path("compare.json"), csv = temp_path("compare.csv");
  const CliRun r = run_nadir("compare --case smib --horizon 20 --scenarios 3 --dt-list 0.5,0.25,0.1 "
                             "--rtol-list 1e-6,1e-8 --json " + json.string() + " --csv " + csv.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("held FIXED"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("what the columns measure"), std::string::npos);
  EXPECT_NE(r.out.find("largest Δt with Euler's μ*_Q within 1 %"), std::string::npos);
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["command"], "compare");
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["mode"], "fixed");
  EXPECT_EQ(j["hold"], 0.5);
  EXPECT_EQ(j["Q"], 3);
  ASSERT_EQ(j["rows"].size(), 3u);
  ASSERT_EQ(j["reference"]["tolerances"].size(), 2u);
  EXPECT_EQ(j["reference"]["dt"], 0.1);
  const auto lines = lines_of(slurp(csv));
  ASSERT_EQ(lines.size(), 4u);  // header + one row per Δt
  const auto header = split(lines[0]);
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  ASSERT_LT(col("mu_star_euler"), header.size());
  ASSERT_LT(col("rel_err_mu_star"), header.size());
  for (std::size_t r2 = 0; r2 < 3; ++r2) {
    const auto f = split(lines[r2 + 1]);
    ASSERT_EQ(f.size(), header.size()) << lines[r2 + 1];
    const auto& row = j["rows"][r2];
    EXPECT_EQ(std::stod(f[col("dt")]), row["dt"].get<double>());
    EXPECT_EQ(std::stod(f[col("mu_star_euler")]), row["euler"]["mu_star"].get<double>());
    EXPECT_EQ(std::stod(f[col("rel_err_mu_star")]), row["rel_err_mu_star"].get<double>());
    // The same scenarios at every Δt (fixed hold).
    EXPECT_EQ(row["scenario_digest"], j["rows"][0]["scenario_digest"]);
  }
  std::filesystem::remove(json);
  std::filesystem::remove(csv);
}

TEST(CompareCli, AStepThatDoesNotDivideTheHoldExitsWithBadInputAndAJsonStatus) {
  const auto json = temp_path("compare_bad.json");
  const CliRun r = run_nadir("compare --case smib --horizon 10 --scenarios 1 --dt-list 0.5,0.2 --json " + json.string());
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("multiple"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["status"], "bad_input");
  std::filesystem::remove(json);
}

TEST(CompareCli, HoldWithHoldFollowsDtIsAUsageError) {
  const CliRun r = run_nadir("compare --case smib --horizon 10 --scenarios 1 --dt-list 0.5 --hold 0.5 --hold-follows-dt");
  EXPECT_EQ(r.code, 2) << r.err;
  const CliRun bad = run_nadir("compare --case smib --dt-list 0.5,x");
  EXPECT_EQ(bad.code, 2) << bad.err;
  const CliRun gone = run_nadir("compare --case smib --integrator cvode");  // the study picks integrators itself
  EXPECT_EQ(gone.code, 2) << gone.err;
}

TEST(CompareCli, HoldFollowsDtSaysWhichEffectEachColumnMeasures) {
  const CliRun r = run_nadir("compare --case smib --horizon 10 --scenarios 2 --dt-list 0.5,0.25 --rtol-list 1e-8 "
                             "--hold-follows-dt");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("FOLLOWS Δt"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("process"), std::string::npos);
  EXPECT_NE(r.out.find("disturbance process itself changes"), std::string::npos);
}

}  // namespace
}  // namespace nadir::testing
