// BatchMonitor, the façade of the incremental monitor (monitor.hpp has the contract; the state
// and its algorithms are in monitor_impl.hpp and the monitor_*.cpp files it lists).
#include <algorithm>
#include <stdexcept>
#include <string>

#include "monitor_impl.hpp"
#include "nadir/stl/error.hpp"

namespace nadir::stl {

BatchMonitor::BatchMonitor(const Program& program, int instances, int lanes)
    : program_(program), instances_(instances), lanes_(lanes) {
  if (instances < 1) throw InputError("BatchMonitor: instances = " + std::to_string(instances) + ", need ≥ 1");
  if (lanes < 1) throw InputError("BatchMonitor: lanes = " + std::to_string(lanes) + ", need ≥ 1");
  impl_ = std::make_unique<Impl>();
  impl_->build(program_.data(), instances, lanes);
  lower_.assign(static_cast<std::size_t>(lanes), -detail::kInf);
  upper_.assign(static_cast<std::size_t>(lanes), detail::kInf);
  reset(lanes);
}

BatchMonitor::BatchMonitor(BatchMonitor&&) noexcept = default;
BatchMonitor& BatchMonitor::operator=(BatchMonitor&&) noexcept = default;
BatchMonitor::~BatchMonitor() = default;

void BatchMonitor::reset(int active_lanes) {
  if (active_lanes < 0 || active_lanes > lanes_)
    throw std::invalid_argument("BatchMonitor::reset: active_lanes out of range");
  pushed_ = 0;
  finished_ = false;
  impl_->reset(active_lanes);
  impl_->lane_bounds(lower_, upper_, active_lanes);
}

void BatchMonitor::push(const double* data, long lane_stride, int active_lanes) {
  if (finished_) throw std::logic_error("BatchMonitor::push after finish (call reset first)");
  impl_->push(data, lane_stride, active_lanes, pushed_);
  if (impl_->root_dirty) impl_->lane_bounds(lower_, upper_, active_lanes);
  ++pushed_;
}

void BatchMonitor::finish(int active_lanes) {
  if (finished_) return;
  const auto& d = program_.data();
  const long N = pushed_;
  if (N < 1) throw InputError("the signal has no samples: push at least one before finish()");
  if (d.options.end == EndMode::kStrict && N < d.horizon + 1)
    throw InputError("the signal has " + std::to_string(N) + " samples but the spec needs " +
                     std::to_string(d.horizon + 1) + " (horizon " + std::to_string(d.horizon) +
                     " samples): simulate longer, or clip the windows with end = truncate");
  if (N < d.horizon + 1) impl_->flush(N, active_lanes);
  impl_->finished = true;
  finished_ = true;
  impl_->recompute_all(active_lanes);
  impl_->lane_bounds(lower_, upper_, active_lanes);
}

std::vector<std::pair<double, double>> BatchMonitor::subformula_bounds(int lane) const {
  std::vector<std::pair<double, double>> out;
  for (std::size_t r = 1; r < impl_->probe_node.size(); ++r) {
    const auto lv = impl_->probe_view(r, false), uv = impl_->probe_view(r, true);
    double lo = detail::kInf, hi = detail::kInf;
    for (int g = 0; g < instances_; ++g) {
      const std::size_t c = static_cast<std::size_t>(g) * lanes_ + lane;
      lo = std::min(lo, lv.v ? lv.v[c] : lv.u);
      hi = std::min(hi, uv.v ? uv.v[c] : uv.u);
    }
    out.emplace_back(lo, hi);
  }
  return out;
}

std::vector<double> BatchMonitor::subformula_values(int lane) const {
  std::vector<double> out;
  for (const auto& [lo, hi] : subformula_bounds(lane)) out.push_back(hi);
  return out;
}

void BatchMonitor::move_lane(int src, int dst) {
  if (src == dst) return;
  impl_->move_lane(src, dst);
  lower_[static_cast<std::size_t>(dst)] = lower_[static_cast<std::size_t>(src)];
  upper_[static_cast<std::size_t>(dst)] = upper_[static_cast<std::size_t>(src)];
}

std::size_t BatchMonitor::state_bytes() const { return impl_->bytes(); }

}  // namespace nadir::stl
