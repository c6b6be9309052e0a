// End to end: `--plot FILE.svg` on simulate and bisect writes a well-formed SVG whose panels,
// series and bands match the case and the spec, which rsvg-convert renders.
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "nadir/stl/spec.hpp"
#include "plot/svg_checks.hpp"

namespace {

using nadir::testing::check_svg;
using nadir::testing::CliRun;
using nadir::testing::PanelInfo;
using nadir::testing::parse_number;
using nadir::testing::run_nadir;
using nadir::testing::slurp;
using nadir::testing::temp_path;

std::vector<const PanelInfo*> panels_titled(const std::vector<PanelInfo>& ps, const std::string& prefix) {
  std::vector<const PanelInfo*> out;
  for (const auto& p : ps)
    if (p.title.rfind(prefix, 0) == 0) out.push_back(&p);
  return out;
}

/// rsvg-convert (Debian librsvg2-bin, in scripts/install-deps.sh) renders the file; skipped only
/// when the tool is missing.
void expect_renders(const std::filesystem::path& svg) {
  if (std::system("command -v rsvg-convert > /dev/null 2>&1") != 0) GTEST_SKIP() << "rsvg-convert not installed";
  const auto png = temp_path("render.png");
  const std::string cmd = "rsvg-convert -w 600 '" + svg.string() + "' -o '" + png.string() + "' 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  std::filesystem::remove(png);
}

TEST(PlotCli, SimulateDrawsEveryGeneratorWithTheSpecsBandsWhereItsWindowsAre) {
  const auto svg = temp_path("sim.svg");
  const CliRun r = run_nadir("simulate --case ieee9 --horizon 40 --mu 0.5 --scenario 2 --quiet --plot " + svg.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = slurp(svg);
  const auto info = check_svg(text);
  ASSERT_TRUE(info.root);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  // The uk spec's windows on f (its own parameters as the oracle): nadir [T_event, T_inertia] and
  // steady [T_PFC, T_STD] overlap a 40 s horizon, recovery [T_STD, T_SFC] does not.
  const auto p = nadir::stl::load_spec("uk").param_values();
  ASSERT_LT(p.at("T_PFC"), 40.0);
  ASSERT_GT(p.at("T_STD"), 40.0);
  const auto f = panels_titled(info.panels, "Frequency");
  ASSERT_FALSE(f.empty());
  for (const PanelInfo* fp : f) {
    EXPECT_EQ(fp->series, 3) << fp->title;  // ieee9 has 3 generators
    EXPECT_GE(fp->bands, 1) << fp->title;
  }
  const PanelInfo* whole = f.back();
  EXPECT_EQ(whole->bands, 2);
  // The nadir band's left and right edges sit at T_event and T_inertia on the 0 … 40 s axis.
  const auto b = whole->node->by_class("band");
  ASSERT_EQ(b.size(), 2u);
  const double x = parse_number(b[0]->attr("x")), w = parse_number(b[0]->attr("width"));
  EXPECT_NEAR(x, whole->left + p.at("T_event") / 40.0 * whole->width, 0.05);
  EXPECT_NEAR(x + w, whole->left + p.at("T_inertia") / 40.0 * whole->width, 0.05);
  EXPECT_EQ(panels_titled(info.panels, "RoCoF").size(), 1u);
  EXPECT_EQ(panels_titled(info.panels, "Largest line-angle").size(), 1u);
  EXPECT_EQ(panels_titled(info.panels, "Disturbance").size(), 1u);
  // The title names case, spec and μ.
  const std::string all = info.root->all_text();
  EXPECT_NE(all.find("ieee9, spec uk"), std::string::npos);
  EXPECT_NE(all.find("μ = 0.5 p.u."), std::string::npos);
  EXPECT_NE(all.find("Not drawn: recovery"), std::string::npos);
  expect_renders(svg);
  std::filesystem::remove(svg);
}

TEST(PlotCli, SpecParametersMoveTheBands) {
  const auto svg = temp_path("sim_set.svg");
  const CliRun r = run_nadir("simulate --case smib --horizon 100 --mu 0.3 --set F_nadir=49.05 --quiet --plot " + svg.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto info = check_svg(slurp(svg));
  ASSERT_TRUE(info.root);
  EXPECT_NE(info.root->all_text().find("nadir: 49.05 … "), std::string::npos);
  for (const PanelInfo* fp : panels_titled(info.panels, "Frequency")) EXPECT_EQ(fp->series, 1);  // smib: one machine
  std::filesystem::remove(svg);
}

TEST(PlotCli, BisectDrawsTheCriticalResponseTheThresholdsAndTheCurve) {
  const auto svg = temp_path("bisect.svg");
  const CliRun r = run_nadir("bisect --case smib --scenarios 40 --horizon 100 --curve 2 --quiet --plot " + svg.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto info = check_svg(slurp(svg));
  ASSERT_TRUE(info.root);
  const auto e = panels_titled(info.panels, "Empirical distribution");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0]->series, 1);
  EXPECT_EQ(e[0]->rules, 1);  // μ*
  const auto c = panels_titled(info.panels, "Resilience");
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0]->series, 2);
  EXPECT_FALSE(panels_titled(info.panels, "Frequency").empty());
  EXPECT_NE(info.root->all_text().find("critical scenario"), std::string::npos);
  EXPECT_NE(info.root->all_text().find("refined thresholds"), std::string::npos);
  expect_renders(svg);
  std::filesystem::remove(svg);
}

TEST(PlotCli, BisectWithAllShowsEveryThreshold) {
  const auto svg = temp_path("bisect_all.svg");
  const CliRun r = run_nadir("bisect --case smib --scenarios 20 --horizon 100 --all --quiet --plot " + svg.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto info = check_svg(slurp(svg));
  ASSERT_TRUE(info.root);
  EXPECT_NE(info.root->all_text().find("all Q = 20 thresholds"), std::string::npos);
  EXPECT_TRUE(panels_titled(info.panels, "Resilience").empty());
  std::filesystem::remove(svg);
}

TEST(PlotCli, UnwritablePlotPathIsBadInput) {
  const CliRun r = run_nadir("simulate --case smib --horizon 10 --mu 0.1 --quiet --plot /nonexistent-dir/x.svg");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("/nonexistent-dir/x.svg"), std::string::npos) << r.err;
}

TEST(PlotCli, CompareDrawsMuStarAndTheErrorAgainstDtWithTheReferenceLine) {
  const auto svg = temp_path("compare.svg");
  const CliRun r = run_nadir("compare --case smib --horizon 20 --scenarios 2 --dt-list 0.5,0.25,0.1 --rtol-list 1e-8 "
                             "--quiet --plot " + svg.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = slurp(svg);
  const auto info = check_svg(text);
  ASSERT_TRUE(info.root);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  const auto m = panels_titled(info.panels, "μ*_Q versus the Euler step");
  ASSERT_EQ(m.size(), 1u);
  EXPECT_GE(m[0]->series, 1);
  EXPECT_EQ(m[0]->rules, 1);  // the CVODE reference line
  ASSERT_EQ(panels_titled(info.panels, "Trajectory error versus the Euler step").size(), 1u);
  expect_renders(svg);
  std::filesystem::remove(svg);
}

TEST(PlotCli, ScreenDrawsOneLinePerValueOfTheSecondAxisOrAHeatMap) {
  const auto svg = temp_path("screen.svg");
  const std::string grid = "screen --case smib --horizon 20 --scenarios 8 --vary inertia_scale=0.5:1.0:3 "
                           "--vary damping_scale=0.5:1.0:2 --quiet --plot " + svg.string();
  CliRun r = run_nadir(grid);
  ASSERT_EQ(r.code, 0) << r.err;
  auto info = check_svg(slurp(svg));
  ASSERT_TRUE(info.root);
  const auto lines = panels_titled(info.panels, "μ*_Q against inertia_scale");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]->series, 2);  // one line per damping_scale value
  r = run_nadir(grid + " --plot-heatmap");
  ASSERT_EQ(r.code, 0) << r.err;
  info = check_svg(slurp(svg));
  ASSERT_TRUE(info.root);
  const auto heat = panels_titled(info.panels, "μ*_Q over inertia_scale × damping_scale");
  ASSERT_EQ(heat.size(), 1u);
  EXPECT_EQ(heat[0]->cells, 6);
  expect_renders(svg);
  std::filesystem::remove(svg);
}

}  // namespace
