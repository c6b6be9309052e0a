// Nothing allocates per step in a check (the guide's rule 3), the STL monitor included: a check
// allocates its workers' workspaces and monitors and TBB's tasks, a number set by the blocks,
// never by the horizon. So four times the steps must give exactly the same count of operator new
// calls.
#include "alloc_counter.hpp"

#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "nadir/engine/check.hpp"
#include "nadir/engine/problem.hpp"

namespace nadir::engine {
namespace {

using nadir::testing::AllocationCount;
using nadir::testing::kAllocationCounting;

// Allocations of the second of two identical checks (the first warms up TBB's lazily created
// internals), one thread so that the number of workers — and so of workspaces — is fixed.
long allocations_of_a_check(double horizon, long long& steps) {
  ProblemOptions o;
  o.case_name = "ieee9";
  o.horizon = horizon;
  o.scenarios = 100;
  const Problem pb = make_problem(o);
  const auto checker = pb.make_checker();
  std::vector<sim::LaneJob> jobs;
  // μ small enough that no scenario is decided early: every lane runs the whole horizon.
  for (long i = 0; i < pb.Q; ++i) jobs.push_back({i, 0.05});
  std::vector<CheckResult> res(jobs.size());
  checker->check(jobs, res);
  AllocationCount c;
  steps = checker->check(jobs, res).scenario_steps;
  return c.count();
}

TEST(CheckAllocations, DoNotGrowWithTheHorizon) {
  if (!kAllocationCounting) GTEST_SKIP() << "sanitizer build: operator new is the sanitizer's";
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  long long short_steps = 0, long_steps = 0;
  const long short_run = allocations_of_a_check(5.0, short_steps);
  const long long_run = allocations_of_a_check(20.0, long_steps);
  EXPECT_EQ(long_steps, 4 * short_steps);  // the runs did cover four times the steps
  EXPECT_GT(short_run, 0);                 // the counter works: workspaces are allocated
  EXPECT_EQ(long_run, short_run) << "allocations per check: " << short_run << " for " << short_steps
                                 << " scenario-steps, " << long_run << " for " << long_steps;
}

}  // namespace
}  // namespace nadir::engine
