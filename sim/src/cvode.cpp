// The CVODE reference simulator: see nadir/sim/cvode.hpp and docs/cvode.md.
#include "nadir/sim/cvode.hpp"

#include "sparse_lists.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "nadir/sim/error.hpp"

namespace nadir::sim {

std::string_view to_string(CvodeLinearSolver solver) {
  switch (solver) {
    case CvodeLinearSolver::kDense: return "dense";
    case CvodeLinearSolver::kBand: return "band";
    case CvodeLinearSolver::kSparse: return "sparse";
  }
  return "unknown";
}

CvodeLinearSolver cvode_linear_solver_from_string(std::string_view text) {
  if (text == "dense") return CvodeLinearSolver::kDense;
  if (text == "band") return CvodeLinearSolver::kBand;
  if (text == "sparse") return CvodeLinearSolver::kSparse;
  throw InputError("unknown CVODE linear solver '" + std::string(text) +
                   "': expected one of dense, band, sparse");
}

std::string_view to_string(CvodeStatus status) {
  switch (status) {
    case CvodeStatus::kOk: return "ok";
    case CvodeStatus::kStoppedBySink: return "stopped-by-sink";
    case CvodeStatus::kFailed: return "failed";
  }
  return "unknown";
}

namespace {

std::string format_double(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

[[noreturn]] void option_error(const char* field, double value, const char* rule,
                               const char* hint) {
  throw InputError(std::string("CvodeOptions.") + field + " = " + format_double(value) +
                   " breaks the rule " + rule + ": " + hint);
}

}  // namespace

void CvodeOptions::validate() const {
  // The lower limit keeps CVODE away from CV_TOO_MUCH_ACC: with ewt = 1/(rtol|x| + atol) the
  // weighted norm of one rounding error, uround·|x|·ewt ≈ 2.2e-16/rtol, must stay well below 1.
  if (!(rtol >= 1e-14 && rtol <= 1e-2))
    option_error("rtol", rtol, "1e-14 <= rtol <= 1e-2",
                 "use e.g. 1e-10 for a reference run, 1e-6 for a quick look (--rtol)");
  if (!(atol > 0.0 && atol <= 1.0))
    option_error("atol", atol, "0 < atol <= 1",
                 "the state starts at 0, so atol must be positive; e.g. 1e-12 (--atol)");
  if (max_num_steps < 1)
    option_error("max_num_steps", static_cast<double>(max_num_steps), "max_num_steps >= 1",
                 "it bounds CVODE's internal steps per output sample; the default is 1000000");
  if (linear_solver != CvodeLinearSolver::kDense && linear_solver != CvodeLinearSolver::kBand &&
      linear_solver != CvodeLinearSolver::kSparse)
    option_error("linear_solver", static_cast<double>(static_cast<int>(linear_solver)),
                 "linear_solver in {dense, band, sparse}",
                 "use sparse (the default) unless you compare the solvers");
}

namespace {

// RAII around every SUNDIALS handle. Each deleter is the matching SUNDIALS free function.
struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver ls) const { SUNLinSolFree(ls); }
};
struct CvodeMemDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using CvodeMemPtr = std::unique_ptr<void, CvodeMemDeleter>;

/// CVODE's name for a return flag (the string is malloc'ed by SUNDIALS: freed here).
std::string flag_name(int flag) {
  std::unique_ptr<char, decltype(&std::free)> name(CVodeGetReturnFlagName(flag), &std::free);
  return name ? std::string(name.get()) : "flag " + std::to_string(flag);
}

/// Setup calls in the constructor: a failure there is a bug or an allocation failure.
void check_setup(int flag, const char* call) {
  if (flag < 0)
    throw std::runtime_error(std::string("CVODE setup failed in ") + call + ": " +
                             flag_name(flag));
}

using detail::by_columns;
using detail::by_rows;
using detail::SparseLists;

void check_shape(const char* name, const Eigen::MatrixXd& M, Eigen::Index rows,
                 Eigen::Index cols, const std::string& model_name) {
  if (M.rows() != rows || M.cols() != cols)
    throw InputError("LureModel '" + model_name + "': " + name + " is " +
                     std::to_string(M.rows()) + "×" + std::to_string(M.cols()) +
                     ", expected " + std::to_string(rows) + "×" + std::to_string(cols) +
                     " (nx, lines, m + n from the model)");
}

}  // namespace

struct CvodeIntegrator::Impl {
  const LureModel& model;
  CvodeOptions options;
  int nx = 0;
  int lines = 0;
  int channels = 0;
  int mu_band = 0;  // upper bandwidth of pattern(A + B_v C_z)
  int ml_band = 0;  // lower bandwidth

  SparseLists a_rows;   // A by rows
  SparseLists bv_cols;  // B_v by columns: line ℓ -> states it drives
  SparseLists cz_rows;  // C_z by rows: line ℓ -> states it reads
  // kSparse: the CSC pattern of A + B_v C_z + I (rows sorted within each column), A's value at
  // each entry, and the nonlinear part as terms J[entry] += (B_v(i, ℓ)·gain_ℓ)·C_z(ℓ, j), so the
  // Jacobian callback writes only the pattern's entries. The products and their order are the
  // dense callback's, so both give the same J bit for bit.
  struct NonlinearTerm {
    sunindextype entry;
    int line;
    double bv;
    double cz;
  };
  std::vector<sunindextype> jac_colptr;  // nx + 1
  std::vector<sunindextype> jac_rowind;  // nnz
  std::vector<double> jac_a;             // nnz: A(row, col)
  std::vector<NonlinearTerm> jac_terms;
  std::vector<double> sin_phi;  // sin φ*_ℓ
  std::vector<double> cos_phi;  // cos φ*_ℓ

  // Workspace of the callbacks (sized once: nothing allocates while CVODE runs).
  mutable std::vector<double> z;     // lines
  mutable std::vector<double> gain;  // lines: ∂v_ℓ/∂z_ℓ
  std::vector<double> b;             // nx: B_u μ w_k of the current segment

  std::string last_error;  // CVODE's text of the last error (from the error handler)

  // Declaration order = reverse destruction order: CVODE memory goes first, the context last.
  ContextPtr ctx;
  VectorPtr y;
  MatrixPtr jac_matrix;
  LinearSolverPtr linear_solver;
  CvodeMemPtr mem;

  Impl(const LureModel& m, const CvodeOptions& o) : model(m), options(o) {}

  /// z = C_z x and, unless linear_only, the gains ∂v/∂z = cos(φ*+z) − cos φ*.
  void line_angles(const double* x) const {
    for (int l = 0; l < lines; ++l) {
      double s = 0.0;
      for (int p = cz_rows.ptr[l]; p < cz_rows.ptr[l + 1]; ++p) s += cz_rows.value[p] * x[cz_rows.index[p]];
      z[l] = s;
    }
  }

  /// f = A x + B_v v(z) + bvec. The half-angle forms below avoid the cancellation in
  /// sin(φ*+z) − sin φ* − cos φ*·z for small z (the quadratic term −2 sin φ* sin²(z/2) keeps
  /// full relative accuracy): v = −2 sin φ*·s² + cos φ*·(2sc − z), s = sin(z/2), c = cos(z/2).
  void rhs(const double* x, const double* bvec, double* f) const {
    for (int i = 0; i < nx; ++i) {
      double s = bvec[i];
      for (int p = a_rows.ptr[i]; p < a_rows.ptr[i + 1]; ++p) s += a_rows.value[p] * x[a_rows.index[p]];
      f[i] = s;
    }
    if (options.linear_only) return;
    line_angles(x);
    for (int l = 0; l < lines; ++l) {
      const double h = 0.5 * z[l];
      const double s = std::sin(h);
      const double c = std::cos(h);
      const double v = -2.0 * sin_phi[l] * s * s + cos_phi[l] * (2.0 * s * c - z[l]);
      for (int p = bv_cols.ptr[l]; p < bv_cols.ptr[l + 1]; ++p) f[bv_cols.index[p]] += bv_cols.value[p] * v;
    }
  }

  /// gain_ℓ = cos(φ*+z) − cos φ* = −2 cos φ*·s² − 2 sin φ*·s c (same half-angle form as v).
  void gains(const double* x) const {
    line_angles(x);
    for (int l = 0; l < lines; ++l) {
      const double h = 0.5 * z[l];
      const double s = std::sin(h);
      const double c = std::cos(h);
      gain[l] = -2.0 * cos_phi[l] * s * s - 2.0 * sin_phi[l] * s * c;
    }
  }

  /// Adds B_v diag(gain(x)) C_z to the Jacobian through entry(i, j) (a reference to J(i, j)), so
  /// the dense and the band storage share one loop over the lines' sparse lists.
  template <class Entry>
  void add_nonlinear_part(const double* x, Entry&& entry) const {
    gains(x);
    for (int l = 0; l < lines; ++l) {
      for (int p = bv_cols.ptr[l]; p < bv_cols.ptr[l + 1]; ++p) {
        const double bg = bv_cols.value[p] * gain[l];
        const int i = bv_cols.index[p];
        for (int q = cz_rows.ptr[l]; q < cz_rows.ptr[l + 1]; ++q) entry(i, cz_rows.index[q]) += bg * cz_rows.value[q];
      }
    }
  }

  /// Dense column-major J = A + B_v diag(gain) C_z with leading dimension ld.
  void jacobian_dense(const double* x, double* J, Eigen::Index ld) const {
    for (int j = 0; j < nx; ++j)
      for (int i = 0; i < nx; ++i) J[i + j * ld] = model.A(i, j);
    if (options.linear_only) return;
    add_nonlinear_part(x, [&](int i, int j) -> double& { return J[i + j * ld]; });
  }

  /// CSC J on the pattern. The pattern is rewritten every time: CVODE zeroes the matrix with
  /// SUNMatZero before it asks for J, and SUNMatZero_Sparse clears the index arrays too.
  void jacobian_sparse(const double* x, SUNMatrix J) const {
    sunindextype* colptr = SUNSparseMatrix_IndexPointers(J);
    sunindextype* rowind = SUNSparseMatrix_IndexValues(J);
    double* value = SUNSparseMatrix_Data(J);
    std::copy(jac_colptr.begin(), jac_colptr.end(), colptr);
    std::copy(jac_rowind.begin(), jac_rowind.end(), rowind);
    sparse_values(x, value);
  }

  /// The values of the CSC J on the pattern (nnz entries).
  void sparse_values(const double* x, double* value) const {
    std::copy(jac_a.begin(), jac_a.end(), value);
    if (options.linear_only) return;
    gains(x);
    for (const NonlinearTerm& t : jac_terms) value[t.entry] += (t.bv * gain[t.line]) * t.cz;
  }

  /// Builds jac_colptr/rowind/a/terms from the sparse lists (construction only).
  void build_sparse_pattern() {
    std::vector<std::vector<sunindextype>> rows_of(static_cast<std::size_t>(nx));
    for (int i = 0; i < nx; ++i) {
      rows_of[i].push_back(i);  // the diagonal: I − γJ is formed in place on this pattern
      for (int p = a_rows.ptr[i]; p < a_rows.ptr[i + 1]; ++p) rows_of[a_rows.index[p]].push_back(i);
    }
    for (int l = 0; l < lines; ++l)
      for (int p = bv_cols.ptr[l]; p < bv_cols.ptr[l + 1]; ++p)
        for (int q = cz_rows.ptr[l]; q < cz_rows.ptr[l + 1]; ++q)
          rows_of[cz_rows.index[q]].push_back(bv_cols.index[p]);
    jac_colptr.assign(1, 0);
    for (auto& rows : rows_of) {
      std::sort(rows.begin(), rows.end());
      rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
      jac_rowind.insert(jac_rowind.end(), rows.begin(), rows.end());
      jac_colptr.push_back(static_cast<sunindextype>(jac_rowind.size()));
    }
    auto entry = [&](int i, int j) {
      const auto first = jac_rowind.begin() + jac_colptr[j];
      const auto last = jac_rowind.begin() + jac_colptr[j + 1];
      return static_cast<sunindextype>(std::lower_bound(first, last, i) - jac_rowind.begin());
    };
    jac_a.assign(jac_rowind.size(), 0.0);
    for (int i = 0; i < nx; ++i)
      for (int p = a_rows.ptr[i]; p < a_rows.ptr[i + 1]; ++p)
        jac_a[entry(i, a_rows.index[p])] = a_rows.value[p];
    for (int l = 0; l < lines; ++l)
      for (int p = bv_cols.ptr[l]; p < bv_cols.ptr[l + 1]; ++p)
        for (int q = cz_rows.ptr[l]; q < cz_rows.ptr[l + 1]; ++q)
          jac_terms.push_back({entry(bv_cols.index[p], cz_rows.index[q]), l, bv_cols.value[p],
                               cz_rows.value[q]});
  }

  /// Band J: every entry inside the band is written (those of A outside its pattern are 0).
  void jacobian_band(const double* x, SUNMatrix J) const {
    for (int j = 0; j < nx; ++j) {
      const int i0 = std::max(0, j - mu_band);
      const int i1 = std::min(nx - 1, j + ml_band);
      for (int i = i0; i <= i1; ++i) SM_ELEMENT_B(J, i, j) = model.A(i, j);
    }
    if (options.linear_only) return;
    add_nonlinear_part(x, [&](int i, int j) -> double& { return SM_ELEMENT_B(J, i, j); });
  }

  // ---- C callbacks (no allocation, no exceptions) ----
  static int rhs_callback(sunrealtype /*t*/, N_Vector yv, N_Vector ydot, void* user) {
    const auto* self = static_cast<const Impl*>(user);
    const double* x = N_VGetArrayPointer(yv);
    double* f = N_VGetArrayPointer(ydot);
    self->rhs(x, self->b.data(), f);
    // A non-finite derivative is reported as recoverable (> 0): CVODE then retries with a
    // smaller step, and fails cleanly (CV_REPTD_RHSFUNC_ERR / CV_FIRST_RHSFUNC_ERR) if it
    // persists. Letting a NaN through could pass CVODE's error test (NaN > 1 is false).
    for (int i = 0; i < self->nx; ++i)
      if (!std::isfinite(f[i])) return 1;
    return 0;
  }

  static int jac_callback(sunrealtype /*t*/, N_Vector yv, N_Vector /*fy*/, SUNMatrix J,
                          void* user, N_Vector, N_Vector, N_Vector) {
    const auto* self = static_cast<const Impl*>(user);
    const double* x = N_VGetArrayPointer(yv);
    if (self->options.linear_solver == CvodeLinearSolver::kSparse) {
      self->jacobian_sparse(x, J);
    } else if (self->options.linear_solver == CvodeLinearSolver::kBand) {
      self->jacobian_band(x, J);
    } else {
      self->jacobian_dense(x, SM_DATA_D(J), self->nx);
    }
    return 0;
  }

  static void error_callback(int error_code, const char* module, const char* function,
                             char* msg, void* user) {
    if (error_code >= 0) return;  // warnings (CV_WARNING) are not failures
    auto* self = static_cast<Impl*>(user);
    try {
      self->last_error = std::string(module ? module : "CVODE") + "::" +
                         (function ? function : "?") + ": " + (msg ? msg : "");
    } catch (...) {
      // Never let an exception cross CVODE's C frames; the flag name still reports the error.
    }
  }
};

CvodeIntegrator::CvodeIntegrator(const LureModel& model, const CvodeOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {
  options.validate();
  Impl& d = *impl_;
  d.nx = model.nx;
  d.lines = model.lines;
  d.channels = model.channels();
  if (d.nx < 1 || d.lines < 0 || d.channels < 0)
    throw InputError("LureModel '" + model.name + "': nx = " + std::to_string(d.nx) +
                     ", lines = " + std::to_string(d.lines) + ", m + n = " +
                     std::to_string(d.channels) + ": expected nx >= 1, lines >= 0, m + n >= 0");
  check_shape("A", model.A, d.nx, d.nx, model.name);
  check_shape("B_v", model.B_v, d.nx, d.lines, model.name);
  check_shape("B_u", model.B_u, d.nx, d.channels, model.name);
  check_shape("C_z", model.C_z, d.lines, d.nx, model.name);
  if (model.phi_star.size() != d.lines)
    throw InputError("LureModel '" + model.name + "': phi_star has " +
                     std::to_string(model.phi_star.size()) + " entries, expected lines = " +
                     std::to_string(d.lines));

  d.a_rows = by_rows(model.A);
  d.bv_cols = by_columns(model.B_v);
  d.cz_rows = by_rows(model.C_z);
  d.sin_phi.resize(d.lines);
  d.cos_phi.resize(d.lines);
  for (int l = 0; l < d.lines; ++l) {
    d.sin_phi[l] = std::sin(model.phi_star(l));
    d.cos_phi[l] = std::cos(model.phi_star(l));
  }
  d.z.assign(d.lines, 0.0);
  d.gain.assign(d.lines, 0.0);
  d.b.assign(d.nx, 0.0);

  // Bandwidths of the structural pattern of A + B_v C_z (the Jacobian's pattern for any x).
  auto widen = [&d](int i, int j) {
    d.mu_band = std::max(d.mu_band, j - i);
    d.ml_band = std::max(d.ml_band, i - j);
  };
  for (int i = 0; i < d.nx; ++i)
    for (int p = d.a_rows.ptr[i]; p < d.a_rows.ptr[i + 1]; ++p) widen(i, d.a_rows.index[p]);
  for (int l = 0; l < d.lines; ++l)
    for (int p = d.bv_cols.ptr[l]; p < d.bv_cols.ptr[l + 1]; ++p)
      for (int q = d.cz_rows.ptr[l]; q < d.cz_rows.ptr[l + 1]; ++q)
        widen(d.bv_cols.index[p], d.cz_rows.index[q]);
  d.build_sparse_pattern();

  SUNContext ctx = nullptr;
  check_setup(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  d.ctx.reset(ctx);
  d.y.reset(N_VNew_Serial(d.nx, ctx));
  if (!d.y) throw std::runtime_error("CVODE setup failed in N_VNew_Serial (out of memory?)");
  N_VConst(0.0, d.y.get());
  if (options.linear_solver == CvodeLinearSolver::kSparse) {
    d.jac_matrix.reset(SUNSparseMatrix(d.nx, d.nx, static_cast<sunindextype>(d.jac_rowind.size()),
                                       CSC_MAT, ctx));
    if (!d.jac_matrix) throw std::runtime_error("CVODE setup failed in SUNSparseMatrix");
    d.linear_solver.reset(SUNLinSol_KLU(d.y.get(), d.jac_matrix.get(), ctx));
    if (!d.linear_solver) throw std::runtime_error("CVODE setup failed in SUNLinSol_KLU");
  } else if (options.linear_solver == CvodeLinearSolver::kBand) {
    d.jac_matrix.reset(SUNBandMatrix(d.nx, d.mu_band, d.ml_band, ctx));
    if (!d.jac_matrix) throw std::runtime_error("CVODE setup failed in SUNBandMatrix");
    d.linear_solver.reset(SUNLinSol_Band(d.y.get(), d.jac_matrix.get(), ctx));
    if (!d.linear_solver) throw std::runtime_error("CVODE setup failed in SUNLinSol_Band");
  } else {
    d.jac_matrix.reset(SUNDenseMatrix(d.nx, d.nx, ctx));
    if (!d.jac_matrix) throw std::runtime_error("CVODE setup failed in SUNDenseMatrix");
    d.linear_solver.reset(SUNLinSol_Dense(d.y.get(), d.jac_matrix.get(), ctx));
    if (!d.linear_solver) throw std::runtime_error("CVODE setup failed in SUNLinSol_Dense");
  }
  d.mem.reset(CVodeCreate(CV_BDF, ctx));
  if (!d.mem) throw std::runtime_error("CVODE setup failed in CVodeCreate");
  void* mem = d.mem.get();
  // The error handler first, so that any message of the following calls is captured, not
  // printed to stderr.
  check_setup(CVodeSetErrHandlerFn(mem, &Impl::error_callback, &d), "CVodeSetErrHandlerFn");
  check_setup(CVodeInit(mem, &Impl::rhs_callback, 0.0, d.y.get()), "CVodeInit");
  check_setup(CVodeSetUserData(mem, &d), "CVodeSetUserData");
  check_setup(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
  check_setup(CVodeSetMaxNumSteps(mem, options.max_num_steps), "CVodeSetMaxNumSteps");
  check_setup(CVodeSetLinearSolver(mem, d.linear_solver.get(), d.jac_matrix.get()),
              "CVodeSetLinearSolver");
  check_setup(CVodeSetJacFn(mem, &Impl::jac_callback), "CVodeSetJacFn");
}

CvodeIntegrator::~CvodeIntegrator() = default;
CvodeIntegrator::CvodeIntegrator(CvodeIntegrator&&) noexcept = default;
CvodeIntegrator& CvodeIntegrator::operator=(CvodeIntegrator&&) noexcept = default;

const CvodeOptions& CvodeIntegrator::options() const { return impl_->options; }
int CvodeIntegrator::upper_bandwidth() const { return impl_->mu_band; }
long CvodeIntegrator::jacobian_nonzeros() const { return static_cast<long>(impl_->jac_rowind.size()); }
int CvodeIntegrator::lower_bandwidth() const { return impl_->ml_band; }

void CvodeIntegrator::evaluate_rhs(std::span<const double> x, std::span<const double> b,
                                   std::span<double> f) const {
  const auto n = static_cast<std::size_t>(impl_->nx);
  if (x.size() != n || b.size() != n || f.size() != n)
    throw InputError("CvodeIntegrator::evaluate_rhs: x, b, f must have nx = " +
                     std::to_string(n) + " entries (got " + std::to_string(x.size()) + ", " +
                     std::to_string(b.size()) + ", " + std::to_string(f.size()) + ")");
  impl_->rhs(x.data(), b.data(), f.data());
}

void CvodeIntegrator::evaluate_jacobian(std::span<const double> x,
                                        Eigen::Ref<Eigen::MatrixXd> J) const {
  const int n = impl_->nx;
  if (x.size() != static_cast<std::size_t>(n) || J.rows() != n || J.cols() != n)
    throw InputError("CvodeIntegrator::evaluate_jacobian: x must have nx = " +
                     std::to_string(n) + " entries and J be nx × nx");
  const Impl& d = *impl_;
  if (d.options.linear_solver != CvodeLinearSolver::kSparse) {
    d.jacobian_dense(x.data(), J.data(), J.outerStride());
    return;
  }
  // The sparse callback's values, scattered into J (a test path: it may allocate).
  std::vector<double> value(d.jac_rowind.size());
  d.sparse_values(x.data(), value.data());
  J.setZero();
  for (int j = 0; j < n; ++j)
    for (sunindextype p = d.jac_colptr[j]; p < d.jac_colptr[j + 1]; ++p)
      J(d.jac_rowind[p], j) = value[p];
}

CvodeResult CvodeIntegrator::run(double dt, long N, double mu, std::span<const double> w,
                                 long hold_steps, const Sink& sink) {
  Impl& d = *impl_;
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw InputError("CvodeIntegrator::run: dt = " + format_double(dt) +
                     " s, expected a finite dt > 0");
  if (N < 0) throw InputError("CvodeIntegrator::run: N = " + std::to_string(N) + ", expected N >= 0");
  if (hold_steps < 1)
    throw InputError("CvodeIntegrator::run: hold_steps = " + std::to_string(hold_steps) +
                     ", expected >= 1 (the hold time in steps of dt)");
  const auto ch = static_cast<std::size_t>(d.channels);
  if (w.size() != static_cast<std::size_t>(N) * ch)
    throw InputError("CvodeIntegrator::run: w has " + std::to_string(w.size()) +
                     " entries, expected N × (m + n) = " + std::to_string(N) + " × " +
                     std::to_string(ch) + " = " + std::to_string(static_cast<std::size_t>(N) * ch) +
                     " (row-major, w_k applied on [t_k, t_{k+1}))");
  if (!sink) throw InputError("CvodeIntegrator::run: the sink is empty");

  CvodeResult result;
  void* mem = d.mem.get();
  N_Vector y = d.y.get();
  double* x = N_VGetArrayPointer(y);
  const std::span<const double> xs(x, static_cast<std::size_t>(d.nx));

  auto fail = [&](std::string message) {
    result.status = CvodeStatus::kFailed;
    result.message = std::move(message);
    return result;
  };
  if (!std::isfinite(mu)) return fail("mu = " + format_double(mu) + " is not finite");
  for (std::size_t i = 0; i < w.size(); ++i)
    if (!std::isfinite(w[i]))
      return fail("w[step " + std::to_string(i / std::max<std::size_t>(ch, 1)) + "][channel " +
                  std::to_string(i % std::max<std::size_t>(ch, 1)) + "] = " +
                  format_double(w[i]) + " is not finite");

  // CVODE's counters restart at every CVodeReInit: add them up segment by segment.
  auto add_counters = [&]() -> int {
    long nst = 0, nfe = 0, nje = 0, nni = 0, ncfn = 0, netf = 0, nsetups = 0;
    int flag = CVodeGetNumSteps(mem, &nst);
    if (flag >= 0) flag = CVodeGetNumRhsEvals(mem, &nfe);
    if (flag >= 0) flag = CVodeGetNumJacEvals(mem, &nje);
    if (flag >= 0) flag = CVodeGetNumNonlinSolvIters(mem, &nni);
    if (flag >= 0) flag = CVodeGetNumNonlinSolvConvFails(mem, &ncfn);
    if (flag >= 0) flag = CVodeGetNumErrTestFails(mem, &netf);
    if (flag >= 0) flag = CVodeGetNumLinSolvSetups(mem, &nsetups);
    result.steps += nst;
    result.rhs_evals += nfe;
    result.jac_evals += nje;
    result.newton_iters += nni;
    result.newton_failures += ncfn;
    result.error_test_failures += netf;
    result.lsetups += nsetups;
    return flag;
  };
  double segment_start = 0.0, segment_end = 0.0;
  auto cvode_failure = [&](int flag, const char* call, double t) {
    std::string message = std::string(call) + " returned " + flag_name(flag) + " at t = " +
                          format_double(t) + " s (constant-w segment [" +
                          format_double(segment_start) + ", " + format_double(segment_end) +
                          "] s)";
    if (!d.last_error.empty()) message += ": " + d.last_error;
    return fail(std::move(message));
  };

  d.last_error.clear();
  N_VConst(0.0, y);
  result.samples = 1;
  if (!sink(0, xs)) {
    result.status = CvodeStatus::kStoppedBySink;
    result.message = "stopped by the sink at sample 0 (t = 0 s)";
    return result;
  }

  long k = 0;
  while (k < N) {
    // Segment [t_k, t_e]: w_j = w_k for k <= j < e. Found by comparing rows, not trusted from
    // hold_steps, so CVODE is never asked to integrate across a change of w.
    const double* wk = w.data() + static_cast<std::size_t>(k) * ch;
    long e = k + 1;
    while (e < N && std::equal(wk, wk + ch, w.data() + static_cast<std::size_t>(e) * ch)) ++e;

    // b = μ B_u w_k, constant on the segment.
    for (int i = 0; i < d.nx; ++i) {
      double s = 0.0;
      for (std::size_t c = 0; c < ch; ++c) s += d.model.B_u(i, static_cast<Eigen::Index>(c)) * wk[c];
      d.b[i] = mu * s;
    }

    const double t_start = static_cast<double>(k) * dt;
    const double t_end = static_cast<double>(e) * dt;
    segment_start = t_start;
    segment_end = t_end;
    // Restart: BDF's history (and its error estimate) is invalid across the jump in ẋ.
    int flag = CVodeReInit(mem, t_start, y);
    if (flag < 0) return cvode_failure(flag, "CVodeReInit", t_start);
    ++result.segments;
    // CVODE will not step past t_end: it lands on it exactly and returns y(t_end).
    flag = CVodeSetStopTime(mem, t_end);
    if (flag < 0) return cvode_failure(flag, "CVodeSetStopTime", t_start);

    for (long j = k + 1; j <= e; ++j) {
      // t_j computed as j·dt (never accumulated) so that the last tout equals t_end bit for bit.
      const double tout = (j == e) ? t_end : static_cast<double>(j) * dt;
      double t_reached = t_start;
      // CV_NORMAL: CVODE steps until it reaches or passes tout (never past t_end) and returns
      // its interpolant at tout, whose error is of the order of the controlled local error.
      flag = CVode(mem, tout, y, &t_reached, CV_NORMAL);
      if (flag < 0) {
        add_counters();
        return cvode_failure(flag, "CVode", t_reached);
      }
      for (int i = 0; i < d.nx; ++i) {
        if (!std::isfinite(x[i])) {
          add_counters();
          return fail("non-finite state x[" + std::to_string(i) + "] = " + format_double(x[i]) +
                      " at t = " + format_double(tout) + " s (sample " + std::to_string(j) + ")");
        }
      }
      ++result.samples;
      if (!sink(j, xs)) {
        add_counters();
        result.status = CvodeStatus::kStoppedBySink;
        result.message = "stopped by the sink at sample " + std::to_string(j) + " (t = " +
                         format_double(tout) + " s)";
        return result;
      }
    }
    flag = add_counters();
    if (flag < 0) return cvode_failure(flag, "CVode's counters (CVodeGetNum…)", t_end);
    k = e;
  }
  return result;
}

}  // namespace nadir::sim
