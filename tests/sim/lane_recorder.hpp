#pragma once
// Test helpers for the fixed-step lane simulators (forward and exponential Euler, lanes.hpp): an
// observer recording every sample of every job, a run over all jobs, a random source and a
// bitwise comparison.
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include <gtest/gtest.h>

#include "nadir/sim/lanes.hpp"
#include "nadir/sim/scenarios.hpp"

namespace nadir::sim::testing {

// Records, per job, every observed sample's signals, x and w; can decide lanes at given samples.
struct Record {
  std::vector<double> signals, x, w;
  LaneEnd end = LaneEnd::kCompleted;
  long samples = 0;
};

class RecordingObserver final : public StepObserver {
 public:
  RecordingObserver(const LureModel& md, std::map<long, Record>& out, std::mutex& mu,
                    std::function<long(long)> stop_at = {})
      : md_(md), out_(out), mu_(mu), stop_at_(std::move(stop_at)) {}
  void begin_block(long first_job, std::span<const LaneJob> jobs) override {
    lanes_.clear();
    for (std::size_t l = 0; l < jobs.size(); ++l) lanes_.push_back({first_job + static_cast<long>(l), {}});
  }
  void on_sample(const SampleBlock& b) override {
    for (int l = 0; l < b.active; ++l) {
      Record& r = lanes_[l].second;
      for (int s = 0; s < kNumSignals * b.m; ++s) r.signals.push_back(b.signals[s * b.stride + l]);
      for (int s = 0; s < md_.nx; ++s) r.x.push_back(b.x[s * b.stride + l]);
      if (b.w)
        for (int c = 0; c < md_.channels(); ++c) r.w.push_back(b.w[c * b.stride + l]);
      r.samples = b.k + 1;
    }
  }
  bool lane_decided(int lane) const override {
    if (!stop_at_) return false;
    const long job = lanes_[lane].first;
    return lanes_[lane].second.samples >= stop_at_(job);
  }
  void end_lane(int lane, long job, LaneEnd how, long samples) override {
    EXPECT_EQ(job, lanes_[lane].first);
    Record r = lanes_[lane].second;
    r.end = how;
    EXPECT_EQ(samples, r.samples);
    std::lock_guard<std::mutex> lock(mu_);
    out_[job] = std::move(r);
  }
  void move_lane(int src, int dst) override { lanes_[dst] = lanes_[src]; }
  void finish(int) override {}

 private:
  const LureModel& md_;
  std::map<long, Record>& out_;
  std::mutex& mu_;
  std::function<long(long)> stop_at_;
  std::vector<std::pair<long, Record>> lanes_;
};

inline std::map<long, Record> run_all(const LaneSimulator& sim, const ScenarioSource& src,
                                      const std::vector<LaneJob>& jobs,
                                      std::function<long(long)> stop_at = {}) {
  const LureModel& md = sim.model();
  std::map<long, Record> out;
  std::mutex mu;
  sim.run(src, jobs, [&] { return std::make_unique<RecordingObserver>(md, out, mu, stop_at); });
  return out;
}

inline std::unique_ptr<ScenarioSource> random_source(const LureModel& md, long steps, long count,
                                              long hold = 1) {
  RandomScenarioOptions ro;
  ro.seed = 7;
  ro.channels = md.channels();
  ro.steps = steps;
  ro.hold_steps = hold;
  return make_random_scenarios(ro, count);
}

inline bool bit_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace nadir::sim::testing
