// Nominal frequency and physical per-unit scaling (docs/method.md §2, revised): every case has
// f_nominal; the frequency signal is f = f_nominal + y/2π; user cases are physically scaled
// (f_s = f_nominal) unless their data say otherwise; the built-in ieee9 keeps Lee et al.'s
// f_s = 10 Hz and says so; the built-in ieee39 is the physical 60 Hz reference case.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "nadir/sim/case_io.hpp"
#include "nadir/sim/cvode.hpp"
#include "nadir/sim/euler.hpp"
#include "nadir/sim/matpower.hpp"
#include "nadir/sim/model.hpp"
#include "nadir/sim/network.hpp"
#include "nadir/sim/scenarios.hpp"
#include "sim/case_test_util.hpp"

namespace {

using namespace nadir::sim;
using nadir::sim::testing::message_of;

std::filesystem::path temp_file(const std::string& stem, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() /
                 (stem + "_" + std::to_string(::getpid()) + ".json");
  std::ofstream(p) << text;
  return p;
}

TEST(NominalFrequency, JsonCaseRoundTripsFNominalAndDefaultsTo50) {
  Case c = builtin_case("ieee9");
  EXPECT_EQ(c.f_nominal, 50.0);
  c.f_nominal = 60.0;
  const Case back = parse_case_json(case_to_json_text(c), "x.json");
  EXPECT_EQ(back.f_nominal, 60.0);
  EXPECT_TRUE(back == c);
  // A file without the field is a 50 Hz case (the decision of docs/method.md §2).
  auto j = to_json(builtin_case("ieee9"));
  j.erase("f_nominal");
  EXPECT_EQ(case_from_json(nlohmann::json::parse(j.dump()), "old.json").f_nominal, 50.0);
}

TEST(NominalFrequency, JsonCaseWithoutFsIsPhysicallyScaledAndSaysSo) {
  auto j = to_json(builtin_case("ieee9"));
  j.erase("f_s");
  j["f_nominal"] = 60.0;
  const Case c = case_from_json(nlohmann::json::parse(j.dump()), "user.json");
  EXPECT_EQ(c.f_s, 60.0);
  ASSERT_FALSE(c.warnings.empty());
  EXPECT_CONTAINS(c.warnings.front(), "physical per-unit scaling f_s = f_nominal = 60 Hz");
  EXPECT_EQ(scaling_note(c), "");
}

TEST(NominalFrequency, BadNominalFrequencyIsRefusedWithItsPath) {
  auto j = to_json(builtin_case("ieee9"));
  j["f_nominal"] = -50.0;
  const std::string msg =
      message_of([&] { (void)case_from_json(nlohmann::json::parse(j.dump()), "bad.json"); });
  EXPECT_CONTAINS(msg, "bad.json: /f_nominal");
  EXPECT_CONTAINS(msg, "nominal frequency");
  Case c = builtin_case("ieee9");
  EXPECT_CONTAINS(message_of([&] { apply_setting(c, "f_nominal", 0.0); }), "f_nominal must be > 0");
}

TEST(NominalFrequency, Ieee9KeepsLeeScalingAndItsReportsSaySo) {
  const Case c = builtin_case("ieee9");
  EXPECT_EQ(c.f_s, 10.0);
  EXPECT_EQ(scaling_note(c),
            "model scaling f_s = 10 Hz, as Lee et al. 2019: Hz deviations are f_s/f_nominal = 0.2 "
            "of a physical system's");
  Case d = c;
  apply_setting(d, "f_s", 25.0);
  EXPECT_CONTAINS(scaling_note(d), "f_s = 25 Hz, not the nominal 50 Hz");
  EXPECT_CONTAINS(scaling_note(d), "= 0.5 of a physical system's");
  EXPECT_EQ(scaling_note(builtin_case("smib")), "");  // model units: no Hz scaling to state
}

TEST(NominalFrequency, SettingFNominalKeepsAPhysicalCasePhysical) {
  Case phys = builtin_case("ieee39");
  apply_setting(phys, "f_nominal", 50.0);
  EXPECT_EQ(phys.f_nominal, 50.0);
  EXPECT_EQ(phys.f_s, 50.0);  // was f_s = f_nominal: stays so (documented in network.hpp)
  Case lee = builtin_case("ieee9");
  apply_setting(lee, "f_nominal", 60.0);
  EXPECT_EQ(lee.f_s, 10.0);  // an explicit model scaling is never moved
}

TEST(NominalFrequency, MatpowerSidecarStatesTheNominalFrequencyAndFsFollows) {
  const char* text = R"(mpc.version = '2';
mpc.baseMVA = 100;
mpc.bus = [ 1 3 0 0 0 0 1 1 0 230 1 1.1 0.9; 2 1 50 10 0 0 1 1 0 230 1 1.1 0.9; ];
mpc.gen = [ 1 50 0 100 -100 1 100 1 200 0; ];
mpc.branch = [ 1 2 0.01 0.1 0 0 0 0 0 0 1 -360 360; ];
)";
  const auto side = temp_file("nadir_fnom_side", R"({"f_nominal": 60})");
  const Case c = matpower_to_case(parse_matpower(text, "two.m"), side.string());
  std::filesystem::remove(side);
  EXPECT_EQ(c.f_nominal, 60.0);
  EXPECT_EQ(c.f_s, 60.0);
  std::string all;
  for (const auto& w : c.warnings) all += w + "\n";
  EXPECT_CONTAINS(all, "f_s = f_nominal = 60 Hz (physical per-unit scaling");
  EXPECT_EQ(all.find("f_nominal = 50"), std::string::npos) << all;  // it was given
  // Without the field the import assumes 50 Hz and says how to change it.
  const Case d = matpower_to_case(parse_matpower(text, "two.m"), "");
  std::string alld;
  for (const auto& w : d.warnings) alld += w + "\n";
  EXPECT_CONTAINS(alld, "f_nominal = 50 Hz (a MATPOWER file does not state it");
}

// Frequency signals are f = f_nominal + y/2π: the same model with f_nominal = 60 gives the same
// deviations, 10 Hz higher (to the rounding of one addition near 60: a few ulp of 60).
TEST(NominalFrequency, EulerSignalsAreNominalPlusDeviation) {
  Case c50 = builtin_case("ieee9"), c60 = builtin_case("ieee9");
  apply_setting(c60, "f_nominal", 60.0);
  const ModelBuild b50 = build_model(c50), b60 = build_model(c60);
  EXPECT_EQ(b60.model.f_nominal, 60.0);
  EXPECT_EQ(b50.model.A, b60.model.A);  // f_s stays 10 Hz: the dynamics are identical

  struct Recorder final : StepObserver {
    std::vector<double> f;
    int m = 0;
    void begin_block(long, std::span<const LaneJob>) override {}
    void on_sample(const SampleBlock& b) override {
      for (int g = 0; g < b.m; ++g) f.push_back(b.signals[g * b.stride]);
    }
    bool lane_decided(int) const override { return false; }
    void end_lane(int, long, LaneEnd, long) override {}
    void move_lane(int, int) override {}
    void finish(int) override {}
  };
  auto run = [](const LureModel& md) {
    EulerOptions eo;
    eo.dt = 0.005;
    eo.steps = 400;
    eo.batch_size = 1;
    const EulerSimulator sim(md, eo);
    ProfileOptions po;
    po.dt = eo.dt;
    po.steps = eo.steps;
    po.channels = md.channels();
    po.active_channels = {4};
    const auto src = make_profile("step", po);
    auto ws = sim.make_workspace();
    Recorder r;
    const LaneJob job{0, 0.5};
    sim.run_block(*ws, *src, 0, std::span<const LaneJob>(&job, 1), r);
    return r.f;
  };
  const std::vector<double> f50 = run(b50.model), f60 = run(b60.model);
  ASSERT_EQ(f50.size(), f60.size());
  double largest_deviation = 0.0;
  for (std::size_t i = 0; i < f50.size(); ++i) {
    EXPECT_NEAR(f60[i] - 10.0, f50[i], 4 * 60.0 * 2.2e-16) << i;
    largest_deviation = std::max(largest_deviation, std::abs(f50[i] - 50.0));
  }
  EXPECT_GT(largest_deviation, 1e-3);  // the step moved the frequency: the check means something
}

TEST(Ieee39, IsThePhysicalSixtyHertzReferenceCase) {
  const Case c = builtin_case("ieee39");
  EXPECT_EQ(c.f_nominal, 60.0);
  EXPECT_EQ(c.f_s, 60.0);
  EXPECT_EQ(scaling_note(c), "");
  EXPECT_EQ(c.buses.size(), 39u);
  ASSERT_EQ(c.generators.size(), 10u);
  EXPECT_EQ(c.lines.size(), 46u);
  // The literature inertias on 100 MVA (cases/dynamics/README.md), bus 39 the equivalent of the
  // rest of the interconnection (500 s, i.e. 25 s on 2000 MVA as in IEEE PES TR-18).
  const std::vector<std::pair<int, double>> H = {{30, 42.0}, {31, 30.3}, {32, 35.8}, {33, 28.6},
                                                 {34, 26.0}, {35, 34.8}, {36, 26.4}, {37, 24.3},
                                                 {38, 34.5}, {39, 500.0}};
  for (const auto& [bus, h] : H) {
    bool found = false;
    for (const auto& g : c.generators)
      if (g.bus == bus) {
        found = true;
        EXPECT_EQ(g.H, h) << bus;
        EXPECT_EQ(g.D_G, 0.0) << bus;
        EXPECT_EQ(g.T, 0.5) << bus;
        EXPECT_NEAR(g.R, 0.05 * 100.0 / g.mbase, 1e-12) << bus;  // 5 % on the rating
      }
    EXPECT_TRUE(found) << bus;
  }
  // Load damping 1 % per %: D_L = Pd/100 on the 100 MVA base, at least 0.01 pu without load.
  for (const auto& b : c.buses) {
    const bool gen = b.id >= 30;
    const double expect = gen ? b.Pd / 100.0 : std::max(b.Pd / 100.0, 0.01);
    EXPECT_NEAR(b.D_L, expect, 1e-12) << b.id;
  }
  EXPECT_EQ(c.recommended_integrator, "exp-euler");  // docs/model.md "Which integrator"
  const ModelBuild m = build_model(c);
  EXPECT_EQ(m.model.f_nominal, 60.0);
  EXPECT_LT(m.equilibrium_residual, 1e-10);
}

// Physical scaling, checked against a closed form. After a sustained step u (pu) the network
// settles at a common speed deviation ω (rad/s). Summing the swing equations of all buses
// (the line flows cancel) at steady state, with the governors at p − p* = −ω/(R ω_s) + u_G:
//   Σ_G D_G/ω_s·ω + Σ_L D_L/ω_s·ω = −Σ_G ω/(R ω_s) + Σ u
// so ω = ω_s·Σu / (ΣD + Σ1/R) (D_G including the load damping of generator buses), i.e.
//   Δf = f_s·Σu / (ΣD + Σ1/R) Hz:
// with f_s = f_nominal this is the textbook Δf/f_nominal = ΔP/(D + 1/R) (Kundur 1994, §11.1).
// CVODE at rtol 1e-10 after 1000 s. The slowest mode is an electromechanical swing that ieee39
// (no machine damping, D_G = 0) barely damps: λ = −0.01506 ± 17.74i s⁻¹ (`nadir case --case
// ieee39 --json -`, euler_slowest_mode), a 2.8 Hz ring with a 66 s time constant. Its amplitude
// is about 0.01 Hz after the step (1e-4 Hz was left at 300 s), so at 1000 s it is about
// 0.01·e^(−15.06) = 3e-9 Hz: agreement to 1e-7 Hz.
TEST(Ieee39, SustainedStepSettlesAtTheClosedFormFrequency) {
  const Case c = builtin_case("ieee39");
  const ModelBuild b = build_model(c);
  const LureModel& md = b.model;
  double sum_d = 0.0, sum_rinv = 0.0;
  for (const auto& g : c.generators) sum_d += g.D_G, sum_rinv += 1.0 / g.R;
  for (const auto& bus : c.buses) sum_d += bus.D_L;
  const double u = -5.0;  // a 500 MW loss at load bus 16
  const double df_expected = c.f_s * u / (sum_d + sum_rinv);

  CvodeOptions co;
  co.rtol = 1e-10;
  co.atol = 1e-12;
  CvodeIntegrator integ(md, co);
  const double dt = 1.0;
  const long N = 1000;
  std::vector<double> w(static_cast<std::size_t>(N) * md.channels(), 0.0);
  int ch = -1;
  for (int l = 0; l < md.n; ++l)
    if (md.load_buses[l] == 16) ch = md.m + l;
  ASSERT_GE(ch, 0);
  for (long k = 0; k < N; ++k) w[static_cast<std::size_t>(k * md.channels() + ch)] = 1.0;
  std::vector<double> x_end;
  const CvodeResult r = integ.run(dt, N, u, w, N, [&](long k, std::span<const double> x) {
    if (k == N) x_end.assign(x.begin(), x.end());
    return true;
  });
  ASSERT_EQ(r.status, CvodeStatus::kOk) << r.message;
  Eigen::Map<const Eigen::VectorXd> x(x_end.data(), md.nx);
  const Eigen::VectorXd y = md.C_y * x;
  for (int g = 0; g < md.m; ++g)
    EXPECT_NEAR(y[g] / (2.0 * std::numbers::pi), df_expected, 1e-7) << md.gen_buses[g];
  EXPECT_LT(df_expected, -0.05);  // about −0.09 Hz: a visible deviation
}

}  // namespace
