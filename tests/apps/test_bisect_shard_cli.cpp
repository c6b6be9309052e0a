// `nadir bisect --shard I/N` + `nadir merge`: the merged JSON is the unsharded run's, every field
// except the cost counters and the wall time; refusals of shards that are not one run.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using nadir::testing::run_nadir;
using nadir::testing::slurp;
using nlohmann::json;

// The answer of a bisect JSON: everything but the cost (simulations, scenario-steps, refinement
// counts), the wall time and the command name.
json answer(json j) {
  for (const char* k : {"wall_seconds", "simulations", "scenario_steps", "refinements", "refinement_levels"})
    j.erase(k);
  return j;
}

struct Folder {
  fs::path dir;
  explicit Folder(const std::string& name) : dir(nadir::testing::temp_path(name)) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Folder() { fs::remove_all(dir); }
  std::string operator/(const std::string& f) const { return "'" + (dir / f).string() + "'"; }
};

TEST(BisectShardCli, ShardsMergedByNadirMergeGiveTheUnshardedJson) {
  const std::string problems[] = {
      "--case smib --scenarios 200 --horizon 60 --curve 2 --validate 40",
      "--case ieee9 --scenarios 24 --horizon 3 --discard 1",
  };
  for (const std::string& p : problems) {
    Folder d("bisect_shard");
    const auto whole = run_nadir("bisect " + p + " --quiet --json " + (d / "whole.json"));
    ASSERT_EQ(whole.code, 0) << whole.err;
    const json want = answer(json::parse(slurp(d.dir / "whole.json")));
    for (int n : {1, 3, 8}) {
      std::string files;
      for (int i = 0; i < n; ++i) {
        const auto r = run_nadir("bisect " + p + " --quiet --shard " + std::to_string(i) + "/" + std::to_string(n) +
                                 " --json " + (d / ("s{shard}of" + std::to_string(n) + ".json")));
        ASSERT_EQ(r.code, 0) << r.err;
        files += " " + (d / ("s" + std::to_string(i) + "of" + std::to_string(n) + ".json"));
      }
      const auto m = run_nadir("merge" + files + " --quiet --json " + (d / "merged.json"));
      ASSERT_EQ(m.code, 0) << m.err;
      EXPECT_EQ(answer(json::parse(slurp(d.dir / "merged.json"))), want) << p << ", " << n << " shards";
    }
  }
}

TEST(BisectShardCli, SharedBoundFileGivesTheSameJsonForFewerScenarioSteps) {
  const std::string p = "--case ieee9 --scenarios 400 --horizon 10";
  Folder d("bisect_shared_bound");
  const auto whole = run_nadir("bisect " + p + " --quiet --json " + (d / "whole.json"));
  ASSERT_EQ(whole.code, 0) << whole.err;
  const json want = answer(json::parse(slurp(d.dir / "whole.json")));
  long long steps[2] = {0, 0};
  for (int with = 0; with < 2; ++with) {
    const std::string tag = with ? "with" : "without";
    std::string files;
    // One shard after the other (an array with one slot): each later shard reads the bound the
    // earlier ones wrote.
    for (int i = 0; i < 4; ++i) {
      const auto r = run_nadir("bisect " + p + " --quiet --shard " + std::to_string(i) + "/4 --json " +
                               (d / (tag + "{shard}.json")) + (with ? " --shared-bound " + (d / "bound.json") : ""));
      ASSERT_EQ(r.code, 0) << r.err;
      const std::string f = tag + std::to_string(i) + ".json";
      const json shard = json::parse(slurp(d.dir / f));
      steps[with] += shard.at("scenario_steps").get<long long>();
      if (!with) {
        EXPECT_EQ(shard.at("shared_bound_rounds"), 0);
      }
      files += " " + (d / f);
    }
    const auto m = run_nadir("merge" + files + " --quiet --json " + (d / (tag + "-merged.json")));
    ASSERT_EQ(m.code, 0) << m.err;
    EXPECT_EQ(answer(json::parse(slurp(d.dir / (tag + "-merged.json")))), want) << tag;
  }
  EXPECT_LT(steps[1], steps[0]);  // measured 1 677 848 against 2 302 320 scenario-steps
  const json bound = json::parse(slurp(d.dir / "bound.json"));
  EXPECT_EQ(bound.at("kind"), "nadir-bisect-bound");
  EXPECT_GE(bound.at("threshold").get<double>(), want.at("mu_star").get<double>());
}

TEST(BisectShardCli, MergeNamesTheMissingTheRepeatedAndTheForeignShard) {
  Folder d("bisect_shard_bad");
  const std::string p = "--case smib --scenarios 30 --horizon 30 --quiet";
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(run_nadir("bisect " + p + " --shard " + std::to_string(i) + "/3 --json " + (d / "s.json")).code, 0);
  ASSERT_EQ(run_nadir("bisect " + p + " --seed 2 --shard 1/3 --json " + (d / "other.json")).code, 0);
  const std::string s0 = d / "s.shard-0-of-3.json", s1 = d / "s.shard-1-of-3.json", s2 = d / "s.shard-2-of-3.json";
  auto missing = run_nadir("merge " + s0 + " " + s2);
  EXPECT_EQ(missing.code, 3);
  EXPECT_NE(missing.err.find("1 of 3 shards missing (1/3)"), std::string::npos) << missing.err;
  auto twice = run_nadir("merge " + s0 + " " + s1 + " " + s1 + " " + s2);
  EXPECT_EQ(twice.code, 3);
  EXPECT_NE(twice.err.find("shard 1/3 is given twice"), std::string::npos) << twice.err;
  auto foreign = run_nadir("merge " + s0 + " " + (d / "other.shard-1-of-3.json") + " " + s2);
  EXPECT_EQ(foreign.code, 3);
  EXPECT_NE(foreign.err.find("different bisect commands"), std::string::npos) << foreign.err;
  auto direct = run_nadir("bisect " + p + " --seed 2 --merge " + s0 + " " + s1 + " " + s2);
  EXPECT_EQ(direct.code, 3);
  EXPECT_NE(direct.err.find("a shard of another configuration"), std::string::npos) << direct.err;
}

TEST(BisectShardCli, AShardNeedsAJsonPath) {
  const auto r = run_nadir("bisect --case smib --scenarios 30 --horizon 30 --shard 0/2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("a bisect shard needs --json PATH"), std::string::npos) << r.err;
}

}  // namespace
