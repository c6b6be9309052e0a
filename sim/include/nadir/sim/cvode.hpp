#pragma once
// The CVODE reference simulator (docs/method.md §3): the continuous-time Lur'e ODE
//
//   ẋ = A x + B_v v(z) + B_u μ w(t),   z = C_z x,   v = sin(φ* + z) − sin φ* − diag(cos φ*) z,
//   x(0) = 0,
//
// integrated by CVODE (SUNDIALS 6.4, BDF, Newton iteration with a sparse (KLU), dense or band
// direct linear solver and the analytic Jacobian J(x) = A + B_v diag(cos(φ* + z) − cos φ*) C_z). The
// disturbance w is piecewise constant, w(t) = w_k on [t_k, t_{k+1}), t_k = k·dt; the integrator
// stops exactly at every change of w and restarts there (CVodeReInit), so it never integrates
// across a discontinuity. The state is reported at every grid point t_k, k = 0..N, by CVODE's
// own interpolation (CV_NORMAL with tout = t_k), whose error is of the order of the local error
// the tolerances control. See docs/cvode.md.
//
// Units: t and dt in seconds; x in the units of LureModel (rad, rad/s, per unit); w is
// dimensionless in [−1, 1] and scaled by μ (per unit of the case base, docs/method.md §2).
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Dense>

#include "nadir/sim/lure.hpp"

namespace nadir::sim {

/// CVODE's linear solver for the Newton iteration. kSparse (the default): SUNSparseMatrix (CSC)
/// on the structural pattern of A + B_v C_z + I with SuiteSparse's KLU (SUNLinSol_KLU: one
/// symbolic analysis, then numeric refactorisations): the network Jacobians are very sparse
/// (ieee39: 191 of 59² entries), and on ieee39 it takes the same CVODE steps as kDense at a third
/// of the CPU (docs/cvode.md "Cost"). kDense: SUNDenseMatrix + SUNLinSol_Dense (LU, O(nx³) per
/// factorisation). kBand: SUNBandMatrix + SUNLinSol_Band with the bandwidths of the structural
/// pattern of A + B_v C_z (O(nx·mu·ml)); pays off only for band-like orderings.
enum class CvodeLinearSolver { kDense, kBand, kSparse };

/// "dense" / "band" / "sparse".
std::string_view to_string(CvodeLinearSolver solver);
/// Inverse of to_string (exact, lower case); throws InputError naming the valid values.
CvodeLinearSolver cvode_linear_solver_from_string(std::string_view text);

struct CvodeOptions {
  /// Relative tolerance of CVODE's local error test (scalar), in [1e-14, 1e-2]. Tight by default:
  /// this is the reference against which forward Euler is judged.
  double rtol = 1e-10;
  /// Absolute tolerance (same for every state, in the state's units), in (0, 1]. States start at
  /// 0, so atol sets the error scale until |x| grows past atol/rtol.
  double atol = 1e-12;
  /// CVODE's mxstep: the most internal steps CVODE may take to reach one output sample t_k
  /// (per CVode call, not per run). Exceeding it is a kFailed result (CV_TOO_MUCH_WORK).
  long max_num_steps = 1000000;
  CvodeLinearSolver linear_solver = CvodeLinearSolver::kSparse;
  /// v ≡ 0: integrate the linear part ẋ = A x + B_u μ w only (tests, certificates on the
  /// linearised model). The Jacobian is then A.
  bool linear_only = false;

  /// Throws InputError naming the field, its value, the rule broken and a hint.
  void validate() const;
};

enum class CvodeStatus {
  kOk,             ///< all N + 1 samples delivered
  kStoppedBySink,  ///< the sink returned false (e.g. the verdict became certain)
  kFailed          ///< CVODE failed (too much work, convergence, NaN/Inf): see message
};

/// "ok" / "stopped-by-sink" / "failed".
std::string_view to_string(CvodeStatus status);

struct CvodeResult {
  CvodeStatus status = CvodeStatus::kOk;
  /// Empty when kOk. kStoppedBySink: the sample at which the sink stopped. kFailed: the CVODE
  /// return flag name (e.g. CV_TOO_MUCH_WORK), the time reached and CVODE's own error text.
  std::string message;
  long samples = 0;    ///< sink calls made (k = 0 included); N + 1 when kOk
  long rhs_evals = 0;  ///< right-hand-side evaluations by CVODE, whole run
  long steps = 0;      ///< CVODE internal steps, whole run
  long jac_evals = 0;  ///< Jacobian evaluations, whole run
  long segments = 0;   ///< constant-w segments integrated = CVODE (re)initialisations
  long newton_iters = 0;         ///< Newton iterations (CVodeGetNumNonlinSolvIters), whole run
  long newton_failures = 0;      ///< Newton convergence failures (…NonlinSolvConvFails)
  long error_test_failures = 0;  ///< local error test failures (CVodeGetNumErrTestFails)
  long lsetups = 0;              ///< linear solver setups = factorisations of I − γJ
};

/// One CVODE instance, reused across runs; one per worker thread (not thread-safe, no shared
/// state between instances: each owns its SUNContext). Owns the SUNContext, the N_Vector, the
/// SUNMatrix, the SUNLinearSolver and the CVODE memory through RAII. Construction may throw
/// (InputError for inconsistent model dimensions or bad options, std::runtime_error if SUNDIALS
/// cannot allocate); run() never throws on a numerical failure.
class CvodeIntegrator {
 public:
  /// The model must outlive the integrator (it is referenced, not copied). Checks the model's
  /// dimensions (A nx×nx, B_v nx×lines, B_u nx×(m+n), C_z lines×nx, φ* lines) and options.
  CvodeIntegrator(const LureModel& model, const CvodeOptions& options);
  /// A temporary model would dangle: refused at compile time.
  CvodeIntegrator(LureModel&& model, const CvodeOptions& options) = delete;
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;
  CvodeIntegrator(CvodeIntegrator&&) noexcept;
  CvodeIntegrator& operator=(CvodeIntegrator&&) noexcept;

  using Sink = std::function<bool(long k, std::span<const double> x)>;

  /// Integrates from x(0) = 0 on [0, N·dt] and calls sink(k, x(t_k)) at t_k = k·dt, k = 0..N
  /// (x has nx entries and is only valid during the call). Returning false stops the run after
  /// that sample (kStoppedBySink).
  ///   dt > 0 (s), N ≥ 0, μ finite; w: N × (m+n) row-major, w_k applied on [t_k, t_{k+1}).
  ///   hold_steps ≥ 1: the caller's promise that w changes only at multiples of it. It is a
  ///   hint only: segment ends are found by comparing consecutive rows of w, so a wrong hint can
  ///   never make CVODE integrate across a change (and equal consecutive rows need no restart).
  /// Bad arguments (sizes, dt ≤ 0, hold_steps < 1) throw InputError. A non-finite w or μ, and
  /// every CVODE failure, give kFailed with a message; they never throw. Exceptions thrown by
  /// the sink propagate (CVODE is not on the stack when the sink runs); the integrator stays
  /// usable.
  CvodeResult run(double dt, long N, double mu, std::span<const double> w, long hold_steps,
                  const Sink& sink);

  /// The right-hand side exactly as CVODE sees it: f = A x + B_v v(C_z x) + b, with b the
  /// constant input B_u μ w (nx entries); v ≡ 0 when options.linear_only. For tests.
  void evaluate_rhs(std::span<const double> x, std::span<const double> b,
                    std::span<double> f) const;
  /// The analytic Jacobian ∂f/∂x at x (nx × nx), computed by the same code as CVODE's Jacobian
  /// callback for options().linear_solver (kSparse: the CSC values scattered into J, zero off
  /// the pattern; kDense and kBand: the dense callback). For tests.
  void evaluate_jacobian(std::span<const double> x, Eigen::Ref<Eigen::MatrixXd> J) const;

  /// Entries of the structural pattern of A + B_v C_z + I (what kSparse stores and factorises).
  long jacobian_nonzeros() const;
  /// Upper / lower bandwidth of the structural pattern of A + B_v C_z (what kBand uses).
  int upper_bandwidth() const;
  int lower_bandwidth() const;

  const CvodeOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nadir::sim
