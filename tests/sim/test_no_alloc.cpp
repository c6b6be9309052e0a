// Nothing allocates in the step loop of forward or exponential Euler (the guide's rule 3): once a
// worker's workspace is
// sized, a whole block — fills of the disturbance chunks, lanes stopping early and the block
// compacting — makes no call of operator new, for the lane-major random generator and for a
// source without a lane-major path (a profile).
#include "alloc_counter.hpp"

#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "nadir/sim/euler.hpp"
#include "nadir/sim/exp_euler.hpp"
#include "nadir/sim/scenarios.hpp"
#include "sim/test_cvode_models.hpp"

namespace nadir::sim {
namespace {

using nadir::testing::AllocationCount;
using nadir::testing::kAllocationCounting;

// Decides lane l after 100·(l + 1) samples, so lanes leave one by one and the block compacts
// (and its padded width shrinks through every tile width of the sparse product).
class StoppingObserver final : public StepObserver {
 public:
  void begin_block(long, std::span<const LaneJob> jobs) override {
    for (std::size_t l = 0; l < jobs.size(); ++l) lane_job_[l] = static_cast<long>(l);
  }
  void on_sample(const SampleBlock& b) override { samples_ = b.k + 1; }
  bool lane_decided(int lane) const override { return samples_ >= 100 * (lane_job_[lane] + 1); }
  void end_lane(int, long, LaneEnd, long) override { ++ended_; }
  void move_lane(int src, int dst) override { lane_job_[dst] = lane_job_[src]; }
  void finish(int) override {}
  long ended() const { return ended_; }

 private:
  long lane_job_[64] = {};
  long samples_ = 0;
  long ended_ = 0;
};

TEST(EulerStepLoop, AllocatesNothingOnceTheWorkspaceIsSized) {
  if (!kAllocationCounting) GTEST_SKIP() << "sanitizer build: operator new is the sanitizer's";
  {
    // The counter must see an allocation, or the zeros below would prove nothing.
    AllocationCount c;
    auto v = std::make_unique<std::vector<double>>(10);
    EXPECT_GE(c.count(), 2);
  }
  const LureModel md = testing::generator_ring(4);
  EulerOptions opt;
  opt.dt = 0.001;
  opt.steps = 3000;  // ~94 chunks of 32 steps: the fills inside the loop are exercised
  opt.batch_size = 24;
  const EulerSimulator euler(md, opt);
  const ExpEulerSimulator exp_euler(md, opt);
  RandomScenarioOptions ro;
  ro.seed = 3;
  ro.channels = md.channels();
  ro.steps = opt.steps;
  const auto random = make_random_scenarios(ro, 100);
  ProfileOptions po;
  po.dt = opt.dt;
  po.steps = opt.steps;
  po.channels = md.channels();
  po.recovery_s = {0.5, 1.0};
  po.compensation_s = 1.5;
  po.compensation_end_s = 2.5;
  const auto profile = make_profile("scenario2", po);
  std::vector<LaneJob> jobs;
  for (long i = 0; i < 20; ++i) jobs.push_back({i, 0.5 + 0.05 * i});
  const std::vector<std::pair<const LaneSimulator*, const ScenarioSource*>> runs = {
      {&euler, random.get()}, {&euler, profile.get()}, {&exp_euler, random.get()}, {&exp_euler, profile.get()}};
  for (const auto& [simp, src] : runs) {
    const LaneSimulator& sim = *simp;
    const auto ws = sim.make_workspace();
    StoppingObserver warm;
    sim.run_block(*ws, *src, 0, jobs, warm);  // sizes w_lane for the profile
    StoppingObserver obs;
    EulerCounters counters;
    long allocations = 0;
    {
      AllocationCount c;
      counters = sim.run_block(*ws, *src, 0, jobs, obs);
      allocations = c.count();
    }
    EXPECT_EQ(allocations, 0) << sim.scheme() << ", " << (src == random.get() ? "random source" : "profile source");
    // Lane l stops at the first decision check (every check_interval = 8 samples) at or after
    // 100·(l + 1) samples, having run that many steps.
    long long expected = 0;
    for (long l = 0; l < 20; ++l) expected += (100 * (l + 1) + 7) / 8 * 8;
    EXPECT_EQ(counters.lane_steps, expected);
    EXPECT_EQ(obs.ended(), 20);
  }
}

}  // namespace
}  // namespace nadir::sim
