// End-to-end (the built `nadir`): everything nadir says besides its results takes one voice,
// "nadir: <level>: …" on stderr (apps/log.hpp); --quiet, --verbose and --log-level set what is
// shown on every command; and every warning shown on stderr is also in the command's JSON
// "warnings", whatever the level.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace {

using nadir::testing::CliRun;
using nadir::testing::run_nadir;
using nadir::testing::slurp;
using nadir::testing::temp_path;

std::string bad_inputs_dir() {
  const char* src = std::getenv("NADIR_SOURCE_DIR");
  return std::string(src ? src : ".") + "/tests/bad_inputs/files";
}

// The text after "nadir: warning: " of every such line of stderr.
std::vector<std::string> warning_lines(const std::string& err) {
  std::vector<std::string> out;
  std::istringstream in(err);
  const std::string prefix = "nadir: warning: ";
  for (std::string line; std::getline(in, line);)
    if (line.rfind(prefix, 0) == 0) out.push_back(line.substr(prefix.size()));
  return out;
}

// The JSON's "warnings", sorted (the JSON may list a library's warnings before those the command
// printed first), and the same for a list of printed warnings.
std::vector<std::string> json_warnings(const std::filesystem::path& path) {
  const auto j = nlohmann::json::parse(slurp(path));
  auto w = j.at("warnings").get<std::vector<std::string>>();
  std::sort(w.begin(), w.end());
  return w;
}

std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

// A MATPOWER case without a sidecar: nadir warns once per dynamic default it used.
std::string matpower_case() { return "case --case " + bad_inputs_dir() + "/good3.m"; }

TEST(Logging, EveryWarningOnStderrIsInTheJsonWarnings) {
  const auto json = temp_path("log_case.json");
  const CliRun r = run_nadir(matpower_case() + " --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto shown = warning_lines(r.err);
  ASSERT_GE(shown.size(), 6u) << r.err;  // f_s and recommended_dt, H, D_G, T, R, D_L defaults
  EXPECT_EQ(json_warnings(json), sorted(shown));
  std::filesystem::remove(json);
}

TEST(Logging, QuietKeepsTheWarningsAndLogLevelErrorLeavesThemToTheJson) {
  const auto loud = temp_path("log_loud.json"), quiet = temp_path("log_quiet.json"),
             silent = temp_path("log_silent.json");
  const CliRun a = run_nadir(matpower_case() + " --json " + loud.string());
  const CliRun b = run_nadir(matpower_case() + " --quiet --json " + quiet.string());
  const CliRun c = run_nadir(matpower_case() + " --log-level error --json " + silent.string());
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  ASSERT_EQ(c.code, 0) << c.err;
  // --quiet silences notes and progress, never a warning: stderr holds exactly the warnings.
  EXPECT_FALSE(warning_lines(a.err).empty());
  EXPECT_EQ(warning_lines(b.err), warning_lines(a.err));
  EXPECT_EQ(b.err.find("nadir: info: "), std::string::npos) << b.err;
  // --log-level error shows nothing on stderr, and the JSON still lists every warning.
  EXPECT_EQ(c.err, "");
  EXPECT_FALSE(json_warnings(silent).empty());
  EXPECT_EQ(json_warnings(quiet), json_warnings(loud));
  EXPECT_EQ(json_warnings(silent), json_warnings(loud));
  std::filesystem::remove(loud);
  std::filesystem::remove(quiet);
  std::filesystem::remove(silent);
}

TEST(Logging, VerboseAddsDebugLinesInTheSameVoice) {
  const CliRun plain = run_nadir("simulate --case smib --scenario 0 --mu 0.1 --horizon 10");
  const CliRun verbose = run_nadir("simulate --case smib --scenario 0 --mu 0.1 --horizon 10 --verbose");
  ASSERT_EQ(plain.code, 0) << plain.err;
  ASSERT_EQ(verbose.code, 0) << verbose.err;
  EXPECT_EQ(plain.err.find("nadir: debug: "), std::string::npos) << plain.err;
  EXPECT_NE(verbose.err.find("nadir: debug: problem: case 'smib'"), std::string::npos) << verbose.err;
  EXPECT_EQ(verbose.out, plain.out);  // the results do not depend on the log level
}

TEST(Logging, EveryCommandTakesTheLogFlags) {
  for (const char* command : {"case", "simulate", "bisect", "risk", "stl", "compare", "worst", "screen",
                              "merge"}) {
    const CliRun r = run_nadir(std::string(command) + " --help");
    ASSERT_EQ(r.code, 0) << command;
    for (const char* flag : {"--log-level", "--verbose", "--quiet"})
      EXPECT_NE(r.out.find(flag), std::string::npos) << command << " lacks " << flag;
  }
}

TEST(Logging, AnUnknownLevelOrTwoLevelFlagsAreUsageErrors) {
  const CliRun bad = run_nadir("case --case smib --log-level loud");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("'loud' is not a level: use trace, debug, info, warning, error or off"),
            std::string::npos)
      << bad.err;
  const CliRun both = run_nadir("case --case smib --quiet --verbose");
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.err.find("give one of --log-level, --verbose and --quiet"), std::string::npos) << both.err;
}

TEST(Logging, StlWarningsTakeTheCommonPrefix) {
  const auto csv = temp_path("log_sig.csv");
  {
    std::ofstream f(csv);
    f << "t,f\n0,50\n0.5,49.9\n1,49.95\n";
  }
  const auto json = temp_path("log_stl.json");
  const CliRun r = run_nadir("stl --formula 'always[0s,0.5s](f >= 49)' --signal " + csv.string() +
                             " --dt 0.25 --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto shown = warning_lines(r.err);
  ASSERT_EQ(shown.size(), 1u) << r.err;
  EXPECT_NE(shown[0].find("differs from the spacing of the t column"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("nadir stl:"), std::string::npos) << r.err;
  EXPECT_EQ(json_warnings(json), shown);
  std::filesystem::remove(csv);
  std::filesystem::remove(json);
}

}  // namespace
