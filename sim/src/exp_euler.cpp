// Exponential Euler (exp_euler.hpp): Φ and Γ by Van Loan's block exponential, and the step
// x_{k+1} = x_k + Γ (A x_k + B_v v_k + B_u μ w_k); the block loop is lanes.cpp's.
#include "nadir/sim/exp_euler.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include <unsupported/Eigen/MatrixFunctions>

#include "lane_kernels.hpp"
#include "nadir/core/format.hpp"
#include "nadir/sim/error.hpp"

namespace nadir::sim {

namespace {

// Six significant digits, as printf's %g: the precision these messages have always had.
std::string num(double x) { return core::significant(x, 6); }

}  // namespace

void ExpEulerOptions::validate() const {
  require(max_states >= 1 && max_states <= 20000, "exp-euler option max_states", std::to_string(max_states),
          "must be in 1 … 20000", "dense nx × nx matrices; 2000 is the default");
}

ExpEulerMatrices exp_euler_matrices(const LureModel& model, double dt, const ExpEulerOptions& options) {
  options.validate();
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw InputError("exp-euler: dt = " + num(dt) +
                     " s: the step must be a positive finite number of seconds, e.g. --dt 0.005");
  const int nx = model.nx;
  if (nx < 1 || model.A.rows() != nx || model.A.cols() != nx)
    throw InputError("exp-euler: model '" + model.name + "' has inconsistent dimensions");
  if (nx > options.max_states) {
    const double mib = 8.0 * nx * static_cast<double>(nx) / (1024.0 * 1024.0);
    throw InputError("exp-euler: case '" + model.name + "' has " + std::to_string(nx) +
                     " states, more than the limit of " + std::to_string(options.max_states) +
                     " for the dense scheme (each nx × nx matrix takes " + num(mib) +
                     " MiB and the matrix exponential of order 2·nx costs O(nx³)): use "
                     "--integrator euler with a stable --dt, or --integrator cvode");
  }
  // Van Loan: exp([[A, I], [0, 0]]·Δt) = [[e^{AΔt}, ∫₀^Δt e^{As} ds], [0, I]]. The block is
  // exact for any A, singular or not (no A⁻¹, no eigendecomposition); Eigen's Padé-13 with
  // scaling and squaring picks the number of squarings from ‖·‖₁.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * nx, 2 * nx);
  M.topLeftCorner(nx, nx) = model.A * dt;
  M.topRightCorner(nx, nx) = Eigen::MatrixXd::Identity(nx, nx) * dt;
  const Eigen::MatrixXd E = M.exp();
  ExpEulerMatrices out;
  out.dt = dt;
  out.Phi = E.topLeftCorner(nx, nx);
  out.Gamma = E.topRightCorner(nx, nx);
  if (!out.Phi.allFinite() || !out.Gamma.allFinite())
    throw InputError("exp-euler: e^{A·dt} is not finite for case '" + model.name + "' at dt = " + num(dt) +
                     " s (the linearised system has a growing mode that overflows over one step): "
                     "use a smaller --dt");
  out.Gamma_v = out.Gamma * model.B_v;
  out.Gamma_u = out.Gamma * model.B_u;
  return out;
}

ExpEulerSimulator::ExpEulerSimulator(const LureModel& model, const EulerOptions& options,
                                     const ExpEulerOptions& exp_options)
    : LaneSimulator(model, options, "exp-euler simulator") {
  const EulerOptions& o = this->options();
  matrices_ = exp_euler_matrices(model, o.dt, exp_options);
  const int nx = model.nx, nl = model.lines, nc = model.channels();
  Eigen::MatrixXd rhs(nx, nx + nl + nc);
  rhs.leftCols(nx) = model.A;
  rhs.middleCols(nx, nl) = o.linear_only ? Eigen::MatrixXd::Zero(nx, nl) : model.B_v;
  rhs.rightCols(nc) = model.B_u;
  rhs_ = std::make_unique<detail::SparseRows>(detail::SparseRows::from_dense(rhs));
  gamma_ = std::make_unique<detail::DenseRows>(detail::DenseRows::from_dense(matrices_.Gamma));
}

ExpEulerSimulator::~ExpEulerSimulator() = default;
ExpEulerSimulator::ExpEulerSimulator(ExpEulerSimulator&&) noexcept = default;
ExpEulerSimulator& ExpEulerSimulator::operator=(ExpEulerSimulator&&) noexcept = default;

long ExpEulerSimulator::step_scratch_rows() const { return model().nx; }

void ExpEulerSimulator::advance(const double* cur, double* next, EulerWorkspace& ws, int lanes) const {
  double* xdot = ws.step_scratch.data();
  rhs_->apply(cur, xdot, ws.stride, lanes);             // ẋ_k = A x_k + B_v v_k + B_u μ w_k
  gamma_->apply(xdot, cur, next, ws.stride, lanes);     // x_{k+1} = x_k + Γ ẋ_k
}

}  // namespace nadir::sim
