// Forward Euler (euler.hpp): the sparse step [I + ΔtA | ΔtB_v | ΔtB_u] and the stability check;
// the block loop is lanes.cpp's.
#include "nadir/sim/euler.hpp"

#include <sstream>

#include "lane_kernels.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/sim/stability.hpp"

namespace nadir::sim {

EulerSimulator::EulerSimulator(const LureModel& model, const EulerOptions& options)
    : LaneSimulator(model, options, "Euler simulator") {
  const EulerOptions& o = this->options();
  if (!o.allow_unstable) {
    const EulerStability st = euler_stability(model, o.dt);
    if (!st.stable) {
      std::ostringstream msg;
      msg.precision(6);
      msg << "forward Euler with dt = " << o.dt << " s is unstable for case '" << model.name
          << "' (spectral radius of I + dt·A = " << st.spectral_radius << " ≥ 1); the largest stable step is "
          << st.max_stable_dt
          << " s: use a smaller --dt, --integrator exp-euler (stable at every step), or --allow-unstable "
             "to simulate anyway";
      throw InputError(msg.str());
    }
  }
  const int nx = model.nx, nl = model.lines, nc = model.channels();
  const double dt = o.dt;
  Eigen::MatrixXd step(nx, nx + nl + nc);
  step.leftCols(nx) = Eigen::MatrixXd::Identity(nx, nx) + dt * model.A;
  step.middleCols(nx, nl) = o.linear_only ? Eigen::MatrixXd::Zero(nx, nl) : Eigen::MatrixXd(dt * model.B_v);
  step.rightCols(nc) = dt * model.B_u;
  step_ = std::make_unique<detail::SparseRows>(detail::SparseRows::from_dense(step));
}

EulerSimulator::~EulerSimulator() = default;
EulerSimulator::EulerSimulator(EulerSimulator&&) noexcept = default;
EulerSimulator& EulerSimulator::operator=(EulerSimulator&&) noexcept = default;

void EulerSimulator::advance(const double* cur, double* next, EulerWorkspace& ws, int lanes) const {
  step_->apply(cur, next, ws.stride, lanes);
}

}  // namespace nadir::sim
