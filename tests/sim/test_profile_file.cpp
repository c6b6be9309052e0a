// Hand-written piecewise-constant profiles (`--profile FILE.csv`, profile_file.hpp): parsing,
// the levels each step sees, and every malformed file refused with path:line and the rule.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nadir/sim/profile_file.hpp"
#include "sim/case_test_util.hpp"

namespace {

using namespace nadir::sim;
using nadir::sim::testing::message_of;

TEST(ProfileFile, LevelsHoldFromTheirRowTimeToTheNext) {
  const ProfileFile f = parse_profile_file(
      "# staged loss at bus 30, support at bus 16\n"
      "t,30,w_16\n"
      "0,-1,0\n"
      "0.02,-0.4,0.5\n"
      "0.05,0,0\n",
      "p.csv");
  EXPECT_EQ(f.buses, (std::vector<int>{30, 16}));
  ASSERT_EQ(f.times.size(), 3u);
  // Channels [G; L]: generator buses 30, 31, then load buses 16, 17 -> bus 16 is channel 2.
  const std::vector<int> gen = {30, 31}, load = {16, 17};
  const double dt = 0.01;
  const auto src = make_profile_source(f, dt, 8, gen, load);
  EXPECT_EQ(src->count(), 1);
  std::vector<double> w(8 * 4);
  src->fill(0, 0, 8, w);
  // Steps 0, 1: first row; 2, 3, 4: second (0.02 s is step 2 exactly, with the 1e-9 guard);
  // 5 … 7: third.
  const std::vector<double> bus30 = {-1, -1, -0.4, -0.4, -0.4, 0, 0, 0};
  const std::vector<double> bus16 = {0, 0, 0.5, 0.5, 0.5, 0, 0, 0};
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(w[k * 4 + 0], bus30[k]) << k;
    EXPECT_EQ(w[k * 4 + 1], 0.0) << k;  // bus 31: not in the file
    EXPECT_EQ(w[k * 4 + 2], bus16[k]) << k;
    EXPECT_EQ(w[k * 4 + 3], 0.0) << k;
  }
  // A chunk in the middle gives the same values (the simulator fetches in chunks).
  std::vector<double> part(3 * 4);
  src->fill(0, 3, 3, part);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(part[k * 4 + 0], bus30[k + 3]) << k;
}

TEST(ProfileFile, MalformedFilesAreRefusedWithTheLineAndTheRule) {
  auto msg = [](const std::string& text) {
    return message_of([&] { (void)parse_profile_file(text, "bad.csv"); });
  };
  EXPECT_CONTAINS(msg("time,30\n0,-1\n"), "bad.csv:1: expected the header 't,<bus>");
  EXPECT_CONTAINS(msg("t,thirty\n0,-1\n"), "'thirty' is not a bus number");
  EXPECT_CONTAINS(msg("t,30,30\n0,-1,0\n"), "bus 30 appears twice");
  EXPECT_CONTAINS(msg("t,30\n1,-1\n"), "bad.csv:2: the first row is at t = 1 s");
  EXPECT_CONTAINS(msg("t,30\n0,-1\n0,-0.5\n"), "bad.csv:3: time 0 s is not after the previous row's");
  EXPECT_CONTAINS(msg("t,30\n0,-1.5\n"), "outside [-1, 1]");
  EXPECT_CONTAINS(msg("t,30,31\n0,-1\n"), "row has 2 values; expected 3");
  EXPECT_CONTAINS(msg("t,30\n0,minus one\n"), "level 'minus one' of bus 30 is not a number");
  EXPECT_CONTAINS(msg("t,30\n"), "no rows after the header");
  EXPECT_CONTAINS(msg(""), "empty profile");
  const ProfileFile f = parse_profile_file("t,99\n0,-1\n", "p.csv");
  const std::vector<int> gen = {1}, load = {2};
  EXPECT_CONTAINS(message_of([&] { (void)make_profile_source(f, 0.01, 4, gen, load); }), "99");
}

TEST(ProfileFile, NamesWithADotOrASlashAreFiles) {
  EXPECT_TRUE(is_profile_file("loss.csv"));
  EXPECT_TRUE(is_profile_file("dir/loss"));
  EXPECT_FALSE(is_profile_file("step"));
  EXPECT_FALSE(is_profile_file("scenario2"));
}

}  // namespace
