// Where CVODE's time goes on ieee39 with the default hold (w redrawn every Δt = 5 ms): per
// constant-w segment, CVODE's own counters (steps, Newton iterations, error-test and Newton
// convergence failures, linear-solver setups, Jacobian evaluations), the initial step it chose,
// the order and step at the end of the segment, and the step-size sequence of one segment;
// for the integrator's settings (sparse KLU and dense LU) and for the step-control variants
// docs/cvode.md "Cost on ieee39" discusses. Not a Google Benchmark: one JSON object on stdout.
//
//   build/bin/bench_cvode_segments [--horizon 2] [--mu 1.9] [--scenario 0] [--rtol 1e-6]
//                                  [--atol 1e-8] [--trace 10] > segments.json
//
// The loop is CvodeIntegrator::run's (CVodeReInit + CVodeSetStopTime at every change of w, one
// CV_NORMAL call per sample), written out here so that each variant can set what the integrator
// does not expose; the right-hand side and Jacobian are the integrator's own (evaluate_rhs,
// evaluate_jacobian). CPU seconds are std::clock() of this process: on a shared machine compare
// the variants of one run, not runs.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <stdexcept>
#include <string>
#include <vector>

#include <cvode/cvode.h>
#include <nlohmann/json.hpp>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "nadir/engine/problem.hpp"
#include "nadir/sim/cvode.hpp"

namespace {

using namespace nadir;
using nlohmann::json;

struct Variant {
  std::string name;
  bool sparse = true;
  bool init_step_from_previous = false;  // CVodeSetInitStep(last step of the previous segment)
  int max_order = 5;
  double dgmax_lsetup = 0.0;             // CVodeSetDeltaGammaMaxLSetup (0: default 0.3)
  double eta_max_fixed_step = 0.0;       // CVodeSetEtaFixedStepBounds(0, ·) (0: default 1.5)
  long lsetup_frequency = 0;             // CVodeSetLSetupFrequency (0: default 20)
};

struct Callbacks {
  const sim::CvodeIntegrator* integrator = nullptr;
  int nx = 0;
  std::vector<double> b;
  Eigen::MatrixXd J;
  std::vector<sunindextype> colptr, rowind;  // CSC pattern of A + B_v C_z + I
};

void check(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string(call) + " returned " + std::to_string(flag));
}
template <class T>
T* check_ptr(T* p, const char* call) {
  if (!p) throw std::runtime_error(std::string(call) + " returned null");
  return p;
}

int rhs(sunrealtype, N_Vector y, N_Vector ydot, void* user) {
  auto* c = static_cast<Callbacks*>(user);
  const auto n = static_cast<std::size_t>(c->nx);
  c->integrator->evaluate_rhs({N_VGetArrayPointer(y), n}, c->b, {N_VGetArrayPointer(ydot), n});
  return 0;
}

int jac(sunrealtype, N_Vector y, N_Vector, SUNMatrix Jm, void* user, N_Vector, N_Vector, N_Vector) {
  auto* c = static_cast<Callbacks*>(user);
  c->integrator->evaluate_jacobian({N_VGetArrayPointer(y), static_cast<std::size_t>(c->nx)}, c->J);
  if (SUNMatGetID(Jm) == SUNMATRIX_SPARSE) {
    sunindextype* cp = SUNSparseMatrix_IndexPointers(Jm);
    sunindextype* ri = SUNSparseMatrix_IndexValues(Jm);
    double* v = SUNSparseMatrix_Data(Jm);
    for (std::size_t j = 0; j < c->colptr.size(); ++j) cp[j] = c->colptr[j];
    for (std::size_t p = 0; p < c->rowind.size(); ++p) ri[p] = c->rowind[p];
    for (int j = 0; j < c->nx; ++j)
      for (sunindextype p = cp[j]; p < cp[j + 1]; ++p) v[p] = c->J(ri[p], j);
  } else {
    for (int j = 0; j < c->nx; ++j)
      for (int i = 0; i < c->nx; ++i) SM_ELEMENT_D(Jm, i, j) = c->J(i, j);
  }
  return 0;
}

json run_variant(const Variant& v, const engine::Problem& pb, const std::vector<double>& w,
                 double mu, double rtol, double atol, long trace_segment) {
  const sim::LureModel& md = pb.build.model;
  const int nx = md.nx, nc = md.channels();
  const long N = pb.steps;
  const double dt = pb.dt;
  const sim::CvodeIntegrator integrator(md, sim::CvodeOptions{});  // its rhs and Jacobian only
  Callbacks cb;
  cb.integrator = &integrator;
  cb.nx = nx;
  cb.b.assign(nx, 0.0);
  cb.J.resize(nx, nx);
  const Eigen::MatrixXd pattern = md.A.cwiseAbs() + md.B_v.cwiseAbs() * md.C_z.cwiseAbs() +
                                  Eigen::MatrixXd::Identity(nx, nx);
  cb.colptr.assign(1, 0);
  for (int j = 0; j < nx; ++j) {
    for (int i = 0; i < nx; ++i)
      if (pattern(i, j) != 0.0) cb.rowind.push_back(i);
    cb.colptr.push_back(static_cast<sunindextype>(cb.rowind.size()));
  }

  SUNContext ctx = nullptr;
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  N_Vector y = check_ptr(N_VNew_Serial(nx, ctx), "N_VNew_Serial");
  N_VConst(0.0, y);
  SUNMatrix A = check_ptr(v.sparse ? SUNSparseMatrix(nx, nx, static_cast<sunindextype>(cb.rowind.size()),
                                                     CSC_MAT, ctx)
                                   : SUNDenseMatrix(nx, nx, ctx), "SUNMatrix");
  SUNLinearSolver LS = check_ptr(v.sparse ? SUNLinSol_KLU(y, A, ctx) : SUNLinSol_Dense(y, A, ctx),
                                 "SUNLinearSolver");
  void* mem = check_ptr(CVodeCreate(CV_BDF, ctx), "CVodeCreate");
  check(CVodeInit(mem, rhs, 0.0, y), "CVodeInit");
  check(CVodeSetUserData(mem, &cb), "CVodeSetUserData");
  check(CVodeSStolerances(mem, rtol, atol), "CVodeSStolerances");
  check(CVodeSetMaxNumSteps(mem, 1000000), "CVodeSetMaxNumSteps");
  check(CVodeSetLinearSolver(mem, LS, A), "CVodeSetLinearSolver");
  check(CVodeSetJacFn(mem, jac), "CVodeSetJacFn");
  check(CVodeSetMaxOrd(mem, v.max_order), "CVodeSetMaxOrd");
  if (v.dgmax_lsetup > 0) check(CVodeSetDeltaGammaMaxLSetup(mem, v.dgmax_lsetup), "CVodeSetDeltaGammaMaxLSetup");
  if (v.eta_max_fixed_step > 0)
    check(CVodeSetEtaFixedStepBounds(mem, 0.0, v.eta_max_fixed_step), "CVodeSetEtaFixedStepBounds");
  if (v.lsetup_frequency > 0) check(CVodeSetLSetupFrequency(mem, v.lsetup_frequency), "CVodeSetLSetupFrequency");

  long steps = 0, nni = 0, netf = 0, ncfn = 0, nsetups = 0, nje = 0;
  double h0_sum = 0.0, hlast_sum = 0.0, last_h = 0.0;
  long order5 = 0;
  json trace = json::array();
  const std::clock_t c0 = std::clock();
  for (long k = 0; k < N; ++k) {
    const double* wk = w.data() + k * nc;
    for (int i = 0; i < nx; ++i) {
      double s = 0.0;
      for (int c = 0; c < nc; ++c) s += md.B_u(i, c) * wk[c];
      cb.b[i] = mu * s;
    }
    const double ts = static_cast<double>(k) * dt, te = static_cast<double>(k + 1) * dt;
    check(CVodeReInit(mem, ts, y), "CVodeReInit");
    if (v.init_step_from_previous && k > 0) check(CVodeSetInitStep(mem, last_h), "CVodeSetInitStep");
    check(CVodeSetStopTime(mem, te), "CVodeSetStopTime");
    double tr = ts;
    if (k == trace_segment) {
      int flag = 0;
      do {
        flag = CVode(mem, te, y, &tr, CV_ONE_STEP);
        check(flag, "CVode");
        double h = 0.0;
        int q = 0;
        check(CVodeGetLastStep(mem, &h), "CVodeGetLastStep");
        check(CVodeGetLastOrder(mem, &q), "CVodeGetLastOrder");
        trace.push_back({{"t_minus_tk", tr - ts}, {"h", h}, {"q", q}});
      } while (tr < te);
    } else {
      check(CVode(mem, te, y, &tr, CV_NORMAL), "CVode");
    }
    long a = 0;
    check(CVodeGetNumSteps(mem, &a), "CVodeGetNumSteps"), steps += a;
    check(CVodeGetNumNonlinSolvIters(mem, &a), "CVodeGetNumNonlinSolvIters"), nni += a;
    check(CVodeGetNumErrTestFails(mem, &a), "CVodeGetNumErrTestFails"), netf += a;
    check(CVodeGetNumNonlinSolvConvFails(mem, &a), "CVodeGetNumNonlinSolvConvFails"), ncfn += a;
    check(CVodeGetNumLinSolvSetups(mem, &a), "CVodeGetNumLinSolvSetups"), nsetups += a;
    check(CVodeGetNumJacEvals(mem, &a), "CVodeGetNumJacEvals"), nje += a;
    double h0 = 0.0;
    int q = 0;
    check(CVodeGetActualInitStep(mem, &h0), "CVodeGetActualInitStep");
    check(CVodeGetLastStep(mem, &last_h), "CVodeGetLastStep");
    check(CVodeGetLastOrder(mem, &q), "CVodeGetLastOrder");
    h0_sum += h0;
    hlast_sum += last_h;
    order5 += q == 5;
  }
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::vector<double> x_end(N_VGetArrayPointer(y), N_VGetArrayPointer(y) + nx);
  CVodeFree(&mem);
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  const double n = static_cast<double>(N);
  json out = {{"variant", v.name},
              {"linear_solver", v.sparse ? "sparse (KLU)" : "dense"},
              {"segments", N},
              {"per_segment",
               {{"steps", steps / n}, {"newton_iters", nni / n}, {"error_test_failures", netf / n},
                {"newton_conv_failures", ncfn / n}, {"lsetups", nsetups / n}, {"jac_evals", nje / n}}},
              {"mean_initial_step_s", h0_sum / n},
              {"mean_last_step_s", hlast_sum / n},
              {"share_of_segments_ending_at_order_5", order5 / n},
              {"cpu_seconds", cpu},
              {"x_end_0", x_end[0]}};
  if (!trace.empty()) out["trace_segment"] = {{"k", trace_segment}, {"steps", trace}};
  return out;
}

}  // namespace

int main(int argc, char** argv) try {
  double horizon = 2.0, mu = 1.9, rtol = 1e-6, atol = 1e-8;
  long scenario = 0, trace = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const double value = std::atof(argv[i + 1]);
    if (a == "--horizon") horizon = value;
    else if (a == "--mu") mu = value;
    else if (a == "--rtol") rtol = value;
    else if (a == "--atol") atol = value;
    else if (a == "--scenario") scenario = static_cast<long>(value);
    else if (a == "--trace") trace = static_cast<long>(value);
    else throw std::runtime_error("unknown option " + a);
  }
  engine::ProblemOptions o;
  o.case_name = "ieee39";
  o.integrator = engine::Integrator::kCvode;
  o.dt = 0.005;
  o.horizon = horizon;
  o.scenarios = scenario + 1;
  const engine::Problem pb = engine::make_problem(o);
  std::vector<double> w(static_cast<std::size_t>(pb.steps) * pb.build.model.channels());
  pb.scenarios->fill(scenario, 0, pb.steps, w);

  std::vector<Variant> variants;
  auto variant = [&variants](const char* name, auto&& set) {
    Variant v;
    v.name = name;
    set(v);
    variants.push_back(v);
  };
  variant("default (sparse KLU)", [](Variant&) {});
  variant("dense LU", [](Variant& v) { v.sparse = false; });
  variant("initial step = previous segment's last step",
          [](Variant& v) { v.init_step_from_previous = true; });
  variant("max order 3", [](Variant& v) { v.max_order = 3; });
  variant("max order 2", [](Variant& v) { v.max_order = 2; });
  variant("setup when gamma changes by 60 % (default 30 %)", [](Variant& v) { v.dgmax_lsetup = 0.6; });
  variant("step changes from eta 1.2 (default 1.5)", [](Variant& v) { v.eta_max_fixed_step = 1.2; });
  variant("setup every 5 steps (default 20)", [](Variant& v) { v.lsetup_frequency = 5; });
  json runs = json::array();
  for (const Variant& var : variants) runs.push_back(run_variant(var, pb, w, mu, rtol, atol, trace));
  json tol_runs = json::array();
  for (double r : {1e-8, 1e-4, 1e-3}) {
    json t = run_variant(variants[0], pb, w, mu, r, r * 1e-2, -1);
    t["rtol"] = r;
    t["atol"] = r * 1e-2;
    tol_runs.push_back(t);
  }
  const json out = {{"case", "ieee39"}, {"dt", pb.dt}, {"hold", pb.dt}, {"horizon", pb.horizon},
                    {"scenario", scenario}, {"mu", mu}, {"rtol", rtol}, {"atol", atol},
                    {"nx", pb.build.model.nx}, {"variants", runs}, {"tolerances", tol_runs}};
  std::printf("%s\n", out.dump(1).c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_cvode_segments: %s\n", e.what());
  return 1;
}
