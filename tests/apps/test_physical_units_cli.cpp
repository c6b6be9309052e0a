// The engineer's questions end to end, in physical units: deterministic disturbances in
// `bisect` (no risk statement, and the output says why), the per-bus table of the largest
// sustained loss, the disturbance in MW, the per-generator frequency metrics, and the warnings
// of an inaccurate or process-changing Δt.
#include <cmath>
#include <cstdlib>
#include <regex>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "apps/readme_text.hpp"
#include "cli_runner.hpp"
#include "test_data.hpp"

namespace {

using nadir::testing::run_nadir;
using nlohmann::json;

// ieee9 over 60 s: every uk requirement but the recovery band and the angle limit is inside it.
const std::string kIeee9 = "--case ieee9 --horizon 60";

TEST(DeterministicBisect, StepAtOneBusGivesMuWithoutRiskAndSaysWhy) {
  const auto r = run_nadir("bisect " + kIeee9 + " --profile step --buses 5 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_TRUE(j["risk"].is_null());
  EXPECT_NE(j["risk_note"].get<std::string>().find("no risk statement"), std::string::npos);
  const double mu = j["mu_star"];
  EXPECT_GT(mu, 0.0);
  const json& d = j["disturbance"];
  EXPECT_TRUE(d["deterministic"].get<bool>());
  EXPECT_EQ(d["buses"], json::array({5}));
  EXPECT_DOUBLE_EQ(d["mw_per_bus"].get<double>(), mu * 100.0);
  // A step on one bus: the total imbalance is that bus's loss, from t = 0.
  EXPECT_DOUBLE_EQ(d["max_imbalance_mw"].get<double>(), mu * 100.0);
  EXPECT_EQ(d["max_imbalance_time"].get<double>(), 0.0);
  // Metrics of the response at μ*: one row per generator, the nadir below 50 Hz after a loss.
  const json& m = j["metrics"];
  EXPECT_EQ(m["rocof_window_s"], 0.5);
  ASSERT_EQ(m["per_generator"].size(), 3u);
  for (const auto& g : m["per_generator"]) {
    EXPECT_LT(g["nadir_hz"].get<double>(), 50.0);
    EXPECT_LE(g["nadir_hz"].get<double>(), g["f_end_hz"].get<double>());
    EXPECT_GE(g["zenith_hz"].get<double>(), g["f_end_hz"].get<double>());
    EXPECT_GT(g["max_abs_rocof"].get<double>(), 0.0);
    // The 500 ms rolling RoCoF averages the first swing: never above the 5 ms forward difference.
    EXPECT_GT(g["max_abs_rocof_window"].get<double>(), 0.0);
    EXPECT_LE(g["max_abs_rocof_window"].get<double>(), g["max_abs_rocof"].get<double>() + 1e-12);
  }
  // The human summary states the loss in MW and why there is no risk statement.
  const auto t = run_nadir("bisect " + kIeee9 + " --profile step --buses 5");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("a sustained loss of"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("no risk statement: deterministic disturbance"), std::string::npos) << t.out;
  EXPECT_EQ(t.out.find("critical scenario"), std::string::npos) << t.out;
}

// The windowed RoCoF of the metrics is the STL language's rocof_window(f, 500ms): a spec whose
// robustness is minus its largest absolute value over the run and the generators is an
// independent evaluation of the same number (the monitor, not the metrics' ring).
TEST(Metrics, WindowedRocofIsTheStlRocofWindow) {
  const auto spec = nadir::testing::temp_path("rw.stl");
  std::ofstream(spec) << "spec := always[0s, 20s] (abs(rocof_window(f, 500ms)) <= 0)\n";
  const auto r = run_nadir("simulate --case ieee9 --profile step --buses 5 --mu 1 --horizon 20 --spec " +
                           spec.string() + " --json -");
  std::filesystem::remove(spec);
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  double largest = 0.0;
  for (const auto& g : j["metrics"]["per_generator"])
    largest = std::max(largest, g["max_abs_rocof_window"].get<double>());
  EXPECT_GT(largest, 0.01);
  EXPECT_NEAR(-j["rho"].get<double>(), largest, 1e-12 * largest);
}

TEST(DeterministicBisect, AProfileFileEqualToTheStepGivesTheSameMu) {
  const auto step = run_nadir("bisect " + kIeee9 + " --profile step --buses 7 --json -");
  ASSERT_EQ(step.code, 0) << step.err;
  const auto p = nadir::testing::temp_path("step7.csv");
  std::ofstream(p) << "t,7\n0,-1\n";
  const auto file = run_nadir("bisect " + kIeee9 + " --profile " + p.string() + " --json -");
  std::filesystem::remove(p);
  ASSERT_EQ(file.code, 0) << file.err;
  EXPECT_EQ(json::parse(file.out)["mu_star"], json::parse(step.out)["mu_star"]);
  EXPECT_TRUE(json::parse(file.out)["risk"].is_null());
}

TEST(DeterministicBisect, Scenario2FamilyCarriesTheRiskBound) {
  const auto r = run_nadir("bisect " + kIeee9 + " --profile scenario2 --scenarios 20 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["Q"], 20);
  ASSERT_TRUE(j["risk"].is_object());
  EXPECT_GT(j["risk"]["eps_nonconvex"].get<double>(), 0.0);
  EXPECT_FALSE(j["disturbance"]["deterministic"].get<bool>());
  EXPECT_NE(j["risk"]["assumption"].get<std::string>().find("Scenario 2"), std::string::npos);
}

TEST(DeterministicBisect, ValidationOfADeterministicProfileIsAUsageError) {
  const auto r = run_nadir("bisect " + kIeee9 + " --profile step --buses 5 --validate 10");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("no distribution"), std::string::npos) << r.err;
}

TEST(PerBus, TableRowsAreTheStepBisectionOfEachBus) {
  const auto r = run_nadir("bisect " + kIeee9 + " --per-bus --buses 5,7 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["mode"], "per_bus");
  EXPECT_TRUE(j["risk"].is_null());
  ASSERT_EQ(j["rows"].size(), 2u);
  for (const auto& row : j["rows"]) {
    const int bus = row["bus"];
    const auto one = run_nadir("bisect " + kIeee9 + " --profile step --buses " + std::to_string(bus) + " --json -");
    ASSERT_EQ(one.code, 0) << one.err;
    const json o = json::parse(one.out);
    EXPECT_EQ(row["mu_star"], o["mu_star"]) << bus;
    EXPECT_DOUBLE_EQ(row["largest_loss_mw"].get<double>(), o["mu_star"].get<double>() * 100.0) << bus;
    EXPECT_EQ(row["binding"]["subformula"], o["binding"]["subformula"]) << bus;
  }
  const auto t = run_nadir("bisect " + kIeee9 + " --per-bus --buses 5,7");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("largest loss (MW)"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("binding requirement, time"), std::string::npos) << t.out;
}

TEST(Discretisation, InaccurateEulerStepIsWarnedWithTheStepForNinetyPercent) {
  // ieee9 at the paper's 5 ms keeps 88 % of its slowest mode's decay (no warning); smib at
  // Δt = 1 s (stable below 1.55 s) keeps 46 %: the warning names the Δt that keeps 90 %.
  const auto ok = run_nadir("case --case ieee9");
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("slowest-decaying mode"), std::string::npos) << ok.out;
  EXPECT_EQ(ok.err.find("stable but not accurate"), std::string::npos) << ok.err;
  const auto bad = run_nadir("case --case smib --dt 1");
  ASSERT_EQ(bad.code, 0) << bad.err;
  EXPECT_NE(bad.err.find("stable but not accurate"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("keeps 90 %"), std::string::npos) << bad.err;
}

TEST(Discretisation, DtOtherThanRecommendedWithoutHoldIsWarned) {
  const auto r = run_nadir("simulate --case ieee9 --mu 0.1 --horizon 1 --dt 0.001");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("a different disturbance process"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--hold 0.005"), std::string::npos) << r.err;
  const auto h = run_nadir("simulate --case ieee9 --mu 0.1 --horizon 1 --dt 0.001 --hold 0.005");
  ASSERT_EQ(h.code, 0) << h.err;
  EXPECT_EQ(h.err.find("a different disturbance process"), std::string::npos) << h.err;
}

// A MATPOWER import states no integrator ("auto"): physically scaled, case14's load-bus modes make
// forward Euler unstable at the 5 ms default (largest stable step 2.87 µs), and exp-euler is
// accurate there, so the rule of --integrator auto (engine::choose_integrator) takes exp-euler;
// at Δt = 1 µs Euler is stable, but only below 1 ms (stiff), so it is exp-euler again. Every
// report says which and why.
TEST(Discretisation, ImportWithoutIntegratorGetsExpEulerWhereEulerIsStiffOrUnstable) {
  const std::string c14 = "--case " + nadir::test::matpower_case("case14.m");
  const auto c = run_nadir("case " + c14);
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("integrator exp-euler (the case states none"), std::string::npos) << c.out;
  EXPECT_NE(c.err.find("recommended integrator is exp-euler"), std::string::npos) << c.err;
  const auto r = run_nadir("simulate " + c14 + " --profile step --buses 4 --mu 0.1 --horizon 1 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["problem"]["integrator"], "exp-euler");
  ASSERT_EQ(j["problem"]["notes"].size(), 1u);
  EXPECT_NE(j["problem"]["notes"][0].get<std::string>().find(
                "integrator auto: exp-euler at dt = 0.005 s, since forward Euler is unstable"),
            std::string::npos)
      << j["problem"]["notes"][0];
  EXPECT_NE(j["problem"]["integrator_reason"].get<std::string>().find("exp-euler meets 1 % accuracy"),
            std::string::npos);
  const auto e = run_nadir("simulate " + c14 + " --profile step --buses 4 --mu 0.1 --dt 1e-6 --horizon 0.001 --json -");
  ASSERT_EQ(e.code, 0) << e.err;
  const json k = json::parse(e.out);
  EXPECT_EQ(k["problem"]["integrator"], "exp-euler");
  EXPECT_NE(k["problem"]["notes"][0].get<std::string>().find("forward Euler is stable only below"),
            std::string::npos)
      << k["problem"]["notes"][0];
  // An explicit --integrator is obeyed: Euler at 5 ms is then refused as unstable.
  const auto x = run_nadir("simulate " + c14 + " --profile step --buses 4 --mu 0.1 --horizon 1 --integrator euler");
  EXPECT_EQ(x.code, 3) << x.err;
  EXPECT_NE(x.err.find("unstable"), std::string::npos) << x.err;
}

// The README's worked example "largest loss of infeed on the 39-bus system" (its bisect takes
// minutes; the response at its μ* takes two seconds). Read from README.md itself:
// - μ* is pinned to the 7 digits shown: the step at the README's μ* meets the spec (ρ ≥ 0), and
//   1e-5 p.u. above it does not (1e-5 exceeds the print rounding 5e-6 plus the grid step 7.5e-7);
// - the MW figure is μ*·base (100 MVA);
// - every row of the metrics table is the simulate metrics at that μ, to the table's printed
//   digits plus what the μ rounding moves them: |∂f/∂μ| ≤ 0.7 Hz / 24.3 p.u., times 5e-6 p.u.,
//   is 1.5e-7 Hz (Hz columns, 6 decimals: tolerance 1e-6) and, for RoCoF up to 2.7 Hz/s,
//   5.5e-7 Hz/s (5 decimals: tolerance 1e-5). Times must match exactly (they are samples).
TEST(ReadmeNumbers, TheIeee39LossOfInfeedExampleIsWhatNadirComputes) {
  const std::string readme = nadir::testing::readme();
  const auto at = readme.find("$ build/bin/nadir bisect --case ieee39 --profile step --buses 30\n");
  ASSERT_NE(at, std::string::npos) << "README.md lacks the ieee39 example";
  const std::string block = readme.substr(at, readme.find("```", at) - at);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(block, m, std::regex(R"(μ\* = (\S+) p\.u\. \((\S+) MW per disturbed bus\))")));
  const std::string mu = m[1].str();
  EXPECT_NEAR(std::stod(m[2].str()), std::stod(mu) * 100.0, 1e-9 * std::stod(mu) * 100.0);
  EXPECT_NE(block.find("binding requirement: sub-formula 'ufls' at generator bus 38, t = 1.655 s"), std::string::npos);

  const std::string run = "simulate --case ieee39 --profile step --buses 30 --json - --mu ";
  const auto r = run_nadir(run + mu);
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_GE(j["rho"].get<double>(), 0.0);
  EXPECT_EQ(j["problem"]["integrator"], "exp-euler");  // ieee39's recommended integrator
  char above[32];
  std::snprintf(above, sizeof above, "%.7f", std::stod(mu) + 1e-5);
  const auto a = run_nadir(run + above);
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_LT(json::parse(a.out)["rho"].get<double>(), 0.0) << above;

  // The table: bus, nadir, t, zenith, |RoCoF|, t, window, f end.
  const std::regex row(R"(\n  (\d+) +(\S+) +(\S+) +(\S+) +(\S+) +(\S+) +(\S+) +(\S+))");
  int rows = 0;
  for (auto it = std::sregex_iterator(block.begin(), block.end(), row); it != std::sregex_iterator(); ++it) {
    const std::smatch& x = *it;
    const int bus = std::stoi(x[1].str());
    const json* g = nullptr;
    for (const auto& e : j["metrics"]["per_generator"])
      if (e["bus"] == bus) g = &e;
    ASSERT_NE(g, nullptr) << bus;
    auto num = [&](int k) { return std::stod(x[k].str()); };
    EXPECT_NEAR(num(2), (*g)["nadir_hz"].get<double>(), 1e-6) << bus;
    EXPECT_NEAR(num(3), (*g)["t_nadir"].get<double>(), 1e-9) << bus;
    EXPECT_NEAR(num(4), (*g)["zenith_hz"].get<double>(), 1e-6) << bus;
    EXPECT_NEAR(num(5), (*g)["max_abs_rocof"].get<double>(), 1e-5) << bus;
    EXPECT_NEAR(num(6), (*g)["t_max_abs_rocof"].get<double>(), 1e-9) << bus;
    EXPECT_NEAR(num(7), (*g)["max_abs_rocof_window"].get<double>(), 1e-5) << bus;
    EXPECT_NEAR(num(8), (*g)["f_end_hz"].get<double>(), 1e-6) << bus;
    ++rows;
  }
  EXPECT_EQ(rows, 10);
}

// The README's main job (ieee9, 1800 s, Q = 1000; its bisection takes minutes) prints the critical
// scenario in MW and its metrics; they are the response of that scenario at μ*, which `simulate`
// replays in a fraction of a second. Read from README.md. Tolerances: the README's μ* has 7
// digits (rounding ≤ 5e-8 p.u., 6e-8 relative), which moves the MW figures (linear in μ, ≤ 661 MW)
// by ≤ 4e-5 MW and the Hz columns (|Δf| ≤ 0.08 Hz at μ = 0.8, i.e. ≤ 0.1 Hz per p.u.) by ≤ 5e-9 Hz,
// RoCoF (≤ 1.1 Hz/s) by ≤ 7e-8 Hz/s: so the printed digits plus one unit of the last one.
TEST(ReadmeNumbers, TheMainJobsCriticalScenarioInMwAndItsMetricsAreItsResponseAtMuStar) {
  const std::string readme = nadir::testing::readme();
  const auto at = readme.find("$ build/bin/nadir bisect --case ieee9\n");
  ASSERT_NE(at, std::string::npos) << "README.md lacks the main job";
  const std::string block = readme.substr(at, readme.find("```", at) - at);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(block, m, std::regex(R"(μ\*_Q = (\S+) p\.u\.)")));
  const std::string mu = m[1].str();
  ASSERT_TRUE(std::regex_search(block, m, std::regex(R"(critical scenario: (\d+))")));
  const std::string scenario = m[1].str();
  ASSERT_TRUE(std::regex_search(
      block, m, std::regex(R"(Σ\|u\| = (\S+) MW \(t = (\S+) s\), largest net imbalance \|Σu\| = (\S+) MW)")));
  const auto r = run_nadir("simulate --case ieee9 --scenario " + scenario + " --mu " + mu + " --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(std::stod(m[1].str()), j["disturbance"]["max_imbalance_mw"].get<double>(), 1e-4);
  EXPECT_NEAR(std::stod(m[2].str()), j["disturbance"]["max_imbalance_time"].get<double>(), 1e-9);
  EXPECT_NEAR(std::stod(m[3].str()), j["disturbance"]["max_net_imbalance_mw"].get<double>(), 1e-4);
  const std::regex row(R"(\n  (\d+) +(\S+) +(\S+) +(\S+) +(\S+) +(\S+) +(\S+) +(\S+))");
  int rows = 0;
  for (auto it = std::sregex_iterator(block.begin(), block.end(), row); it != std::sregex_iterator(); ++it) {
    const std::smatch& x = *it;
    const int bus = std::stoi(x[1].str());
    const json* g = nullptr;
    for (const auto& e : j["metrics"]["per_generator"])
      if (e["bus"] == bus) g = &e;
    ASSERT_NE(g, nullptr) << bus;
    auto num = [&](int k) { return std::stod(x[k].str()); };
    EXPECT_NEAR(num(2), (*g)["nadir_hz"].get<double>(), 1e-6) << bus;
    EXPECT_NEAR(num(3), (*g)["t_nadir"].get<double>(), 1e-9) << bus;
    EXPECT_NEAR(num(4), (*g)["zenith_hz"].get<double>(), 1e-6) << bus;
    EXPECT_NEAR(num(5), (*g)["max_abs_rocof"].get<double>(), 1e-5) << bus;
    EXPECT_NEAR(num(6), (*g)["t_max_abs_rocof"].get<double>(), 1e-9) << bus;
    EXPECT_NEAR(num(7), (*g)["max_abs_rocof_window"].get<double>(), 1e-5) << bus;
    EXPECT_NEAR(num(8), (*g)["f_end_hz"].get<double>(), 1e-6) << bus;
    ++rows;
  }
  EXPECT_EQ(rows, 3);
}

}  // namespace
