// The problem options and the two runs on them: one simulation (engine::simulate, `nadir simulate`)
// and the bisection (engine::bisect, `nadir bisect`), their results with the report library's
// text, JSON and figures. The Python wrappers (python/nadir/_api.py) fill the options.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/stl.h>
#include <tbb/global_control.h>

#include "common.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/check.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/report/bisect.hpp"
#include "nadir/report/common.hpp"
#include "nadir/report/simulate.hpp"
#include "nadir/sim/scenarios.hpp"
#include "nadir/stl/spec.hpp"

namespace nadir::python {

namespace {

using ProblemPtr = std::shared_ptr<const engine::Problem>;

const char* kind_name(engine::ScenarioKind k) {
  switch (k) {
    case engine::ScenarioKind::kRandom:
      return "random";
    case engine::ScenarioKind::kFile:
      return "file";
    case engine::ScenarioKind::kProfile:
      return "profile";
  }
  return "?";
}

engine::ScenarioKind kind_from(const std::string& s) {
  if (s == "random") return engine::ScenarioKind::kRandom;
  if (s == "file") return engine::ScenarioKind::kFile;
  if (s == "profile") return engine::ScenarioKind::kProfile;
  throw_input_error("scenario_kind = '" + s + "': must be 'random', 'file' or 'profile'");
}

// The scenarios of a numpy array, read in place: the wrapper has already made it float64, C
// order, aligned and 3-D (one copy when the caller's array was not), so this only checks.
void attach_array(engine::ProblemOptions& o, const py::array& a, const std::string& name) {
  const auto flags = py::detail::array_proxy(a.ptr())->flags;
  if (!a.dtype().is(py::dtype::of<double>()) || a.ndim() != 3 ||
      !(flags & py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_) || !(flags & py::detail::npy_api::NPY_ARRAY_ALIGNED_))
    throw py::type_error("internal: the scenario array must be float64, C-contiguous, aligned, 3-D");
  auto arr = std::make_shared<sim::ScenarioArray>();
  // The array's reference is dropped with the GIL held, whichever thread frees the problem.
  arr->owner = std::shared_ptr<const void>(new py::object(a), [](const void* p) {
    const py::gil_scoped_acquire gil;
    delete static_cast<const py::object*>(p);
  });
  arr->data = static_cast<const double*>(a.data());
  arr->count = static_cast<long>(a.shape(0));
  arr->steps = static_cast<long>(a.shape(1));
  arr->channels = static_cast<int>(a.shape(2));
  arr->name = name;
  o.scenario_kind = engine::ScenarioKind::kFile;
  o.scenarios_file = name;
  o.scenario_array = std::move(arr);
}

std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads < 0) throw_input_error("threads = " + std::to_string(threads) + ": must be ≥ 1 (0 or None: all cores)");
  if (threads == 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               static_cast<std::size_t>(threads));
}

// ---------------------------------------------------------------------------------------------
// simulate

struct PySimulation {
  ProblemPtr pb;
  engine::TrajectoryResult tr;
  long scenario = 0;
  double mu = 0.0;
};

PySimulation run_simulate(engine::ProblemOptions o, long scenario, double mu, int threads,
                          const py::object& array, const std::string& array_name) {
  if (!(mu >= 0.0) || !std::isfinite(mu)) throw_input_error("mu = " + std::to_string(mu) + ": must be a finite scale ≥ 0 (p.u.)");
  if (scenario < 0) throw_input_error("scenario = " + std::to_string(scenario) + ": must be ≥ 0");
  if (!array.is_none()) attach_array(o, array.cast<py::array>(), array_name);
  // As `nadir simulate`: random scenario i is drawn from a set of i + 1.
  if (o.scenario_kind == engine::ScenarioKind::kRandom) o.scenarios = scenario + 1;
  const auto limit = limit_threads(threads);
  PySimulation r;
  r.scenario = scenario;
  r.mu = mu;
  // Ctrl-C sets the flag the integrator probes and the simulation poll (every few samples): the
  // run ends at once and the KeyboardInterrupt is raised (a cut trajectory is no result).
  std::atomic<bool> stop{false};
  o.stop = &stop;
  run_released(
      [&] {
        auto pb = std::make_shared<engine::Problem>(engine::make_problem(o));
        r.tr = engine::simulate(*pb, scenario, mu, &stop);
        r.pb = std::move(pb);
      },
      &stop, {}, OnInterrupt::kRaise);
  warn_all(r.pb->warnings);
  return r;
}

py::dict subformulas(const engine::Problem& pb, const std::vector<double>& rho) {
  py::dict d;
  const auto& names = pb.program->subformula_names();
  for (std::size_t i = 0; i < names.size() && i < rho.size(); ++i) d[py::str(names[i])] = rho[i];
  return d;
}

void bind_simulation(py::module_& m) {
  py::class_<PySimulation>(m, "Simulation",
                           "One scenario at one μ (nadir.simulate): the trajectory as numpy arrays "
                           "(read-only views), the verdict and every named sub-formula's robustness.")
      .def_property_readonly("t", [](const PySimulation& r) {
        const long n = r.tr.trajectory.samples();
        py::array_t<double> t(n);
        for (long k = 0; k < n; ++k) t.mutable_at(k) = static_cast<double>(k) * r.pb->dt;
        return t;
      }, "sample times k·Δt, k = 0 … N (s)")
      .def_property_readonly("f", [](py::object self) {
        const auto& r = self.cast<const PySimulation&>();
        return view(r.tr.trajectory.f.data(), {r.tr.trajectory.samples(), r.pb->build.model.m}, self);
      }, "frequency (Hz) at every sample, one column per generator bus: shape (N + 1, m)")
      .def_property_readonly("rocof", [](py::object self) {
        const auto& r = self.cast<const PySimulation&>();
        return view(r.tr.trajectory.rocof.data(), {r.tr.trajectory.samples(), r.pb->build.model.m}, self);
      }, "RoCoF (Hz/s), shape (N + 1, m): forward difference, backward at the last sample")
      .def_property_readonly("zmax", [](py::object self) {
        const auto& r = self.cast<const PySimulation&>();
        return view(r.tr.trajectory.zmax.data(), {r.tr.trajectory.samples()}, self);
      }, "largest line-angle deviation max_l |z_l| (rad), shape (N + 1,)")
      .def_property_readonly("w", [](py::object self) {
        const auto& r = self.cast<const PySimulation&>();
        const int nc = r.pb->build.model.channels();
        return view(r.tr.trajectory.w.data(), {static_cast<py::ssize_t>(r.tr.trajectory.w.size()) / nc, nc}, self);
      }, "normalised disturbance w_k (unscaled by μ), shape (N, m + n), channels [G; L] (channel_buses)")
      .def_property_readonly("gen_buses", [](const PySimulation& r) { return r.pb->build.model.gen_buses; },
                             "bus ids of the columns of f and rocof")
      .def_property_readonly("channel_buses", [](const PySimulation& r) {
        std::vector<int> b = r.pb->build.model.gen_buses;
        for (int x : r.pb->build.model.load_buses) b.push_back(x);
        return b;
      }, "bus ids of the columns of w")
      .def_property_readonly("disturbed_buses", [](const PySimulation& r) { return r.pb->disturbed_buses(); })
      .def_property_readonly("dt", [](const PySimulation& r) { return r.pb->dt; })
      .def_property_readonly("mu", [](const PySimulation& r) { return r.mu; })
      .def_property_readonly("scenario", [](const PySimulation& r) { return r.scenario; })
      .def_property_readonly("rho", [](const PySimulation& r) { return r.tr.verdict.rho_lower; },
                             "robustness ρ(Ψ, 0) of the whole spec")
      .def_property_readonly("feasible", [](const PySimulation& r) { return r.tr.verdict.feasible; },
                             "ρ ≥ ε (and the simulation ran to the end)")
      .def_property_readonly("status", [](const PySimulation& r) { return r.tr.verdict.status_text(); },
                             "'ok', 'diverged' or 'cvode_failed: …'")
      .def_property_readonly("subformulas", [](const PySimulation& r) { return subformulas(*r.pb, r.tr.subformula_rho); },
                             "{name: ρ at sample 0} of every named sub-formula of the spec")
      .def_property_readonly("tightest", [](const PySimulation& r) {
        return to_python(report::binding_json(*r.pb, r.tr.verdict.decision));
      }, "where the spec is tightest: {subformula, generator_bus, time, sample, rho}")
      .def_property_readonly("warnings", [](const PySimulation& r) { return r.pb->warnings; })
      .def("json", [](const PySimulation& r) {
        return to_python(report::with_warnings(report::simulate_json(*r.pb, r.scenario, r.mu, r.tr), r.pb->warnings));
      }, "The record `nadir simulate --json` writes.")
      .def("text", [](const PySimulation& r) { return report::simulate_text(*r.pb, r.scenario, r.mu, r.tr); },
           "The report `nadir simulate` prints.")
      .def("csv", [](const PySimulation& r) { return report::trajectory_csv(*r.pb, r.tr.trajectory); },
           "The trajectory as `nadir simulate --csv` writes it (t, f_<bus>, rocof_<bus>, zmax, w_<bus>).")
      .def("svg", [](const PySimulation& r) { return report::simulate_svg(*r.pb, r.scenario, r.mu, r.tr); },
           "The figure `nadir simulate --plot` draws (SVG text).")
      .def("__repr__", [](const PySimulation& r) {
        return "<nadir.Simulation " + report::disturbance_name(*r.pb, r.scenario) + ", mu=" + std::to_string(r.mu) +
               ", rho=" + std::to_string(r.tr.verdict.rho_lower) + ">";
      });
  m.def("_simulate", &run_simulate, py::arg("options"), py::arg("scenario"), py::arg("mu"), py::arg("threads"),
        py::arg("array"), py::arg("array_name"));
}

// ---------------------------------------------------------------------------------------------
// bisect

struct PyBisect {
  ProblemPtr pb;
  engine::BisectOptions bo;
  engine::BisectSummary s;
  bool thresholds = false;
  report::BisectExtras extras() const { return report::BisectExtras{nullptr, thresholds}; }
};

// The problem's warnings and, after diverged or failed simulations, the one that says μ* may be
// lowered by them: what `nadir bisect` logs and puts in its JSON.
std::vector<std::string> bisect_warnings(const PyBisect& r) {
  std::vector<std::string> w = r.pb->warnings;
  if (auto solver = report::solver_failure_warning(r.s)) w.push_back(*solver);
  return w;
}

// The engine's progress, handed from its thread to the Python callback on the calling thread.
struct Progress {
  std::atomic<long> done{-1}, total{0};
  std::atomic<double> mu_hat{0.0};
  long shown = -1;        // the (done, μ̂) last passed to the callback
  double shown_mu = -1.0;
};

PyBisect run_bisect(engine::ProblemOptions o, engine::BisectOptions bo, bool thresholds, int threads,
                    const py::object& array, const std::string& array_name, const py::object& progress,
                    const std::string& on_interrupt) {
  const OnInterrupt mode = on_interrupt_from_string(on_interrupt);
  if (!array.is_none()) attach_array(o, array.cast<py::array>(), array_name);
  bo.naive = thresholds;
  const auto limit = limit_threads(threads);
  PyBisect r;
  r.thresholds = thresholds;
  std::atomic<bool> stop{false};
  o.stop = &stop;  // make_problem's integrator probes too (a stop there raises KeyboardInterrupt)
  Progress prog;
  std::function<void()> tick;
  if (!progress.is_none())
    tick = [&] {
      // The engine's last report can repeat the count with a lower μ̂ (refinements finished).
      const long d = prog.done.load();
      const double mu = prog.mu_hat.load();
      if (d < 0) return;  // the engine has reported nothing yet (no (−1, 0, 0) to the callback)
      if (d != prog.shown || mu != prog.shown_mu) {
        progress(d, prog.total.load(), mu);
        // Marked shown only once the callback returned: a Ctrl-C raised inside it (before it
        // recorded the count) gets the same report again from the last tick after the stop.
        prog.shown = d;
        prog.shown_mu = mu;
      }
    };
  run_released(
      [&] {
        auto pb = std::make_shared<engine::Problem>(engine::make_problem(o));
        r.pb = pb;
        r.s = engine::bisect(*pb, bo, &stop, [&](long done, long total, double mu_hat) {
          prog.total.store(total);
          prog.mu_hat.store(mu_hat);
          prog.done.store(done);
        });
      },
      &stop, tick, mode);
  r.bo = bo;
  // The last progress update (the run may end between two polls); after an interruption it tells
  // how many scenarios were checked (the engine ends with a report of the checked prefix).
  if (tick) tick();
  warn_all(bisect_warnings(r));
  return r;
}

py::object json_key(const PyBisect& r, const char* key) {
  const auto j = report::bisect_json(*r.pb, r.bo, r.s, r.extras());
  return to_python(j.at(key));
}

void bind_bisect(py::module_& m) {
  py::class_<PyBisect>(m, "BisectResult",
                       "μ*_Q and everything `nadir bisect` reports about it (nadir.bisect). The "
                       "attributes are the fields of json(), which is the command line's JSON record.")
      .def_property_readonly("status", [](const PyBisect& r) { return std::string(engine::to_string(r.s.status)); },
                             "'ok', 'not_binding', 'infeasible_at_zero' or 'interrupted'")
      .def_property_readonly("mu_star", [](const PyBisect& r) { return r.s.mu_star; },
                             "μ*_Q (p.u.), a grid point: the scenario solution lies in [mu_star, mu_star + grid_step]")
      .def_property_readonly("mu_star_mw", [](const PyBisect& r) { return r.s.mu_star * r.pb->build.model.base_mva; })
      .def_property_readonly("grid_step", [](const PyBisect& r) { return r.s.grid_step; })
      .def_property_readonly("critical_scenario", [](const PyBisect& r) -> py::object {
        if (r.s.critical_scenario < 0) return py::none();
        return py::int_(r.s.critical_scenario);
      }, "the scenario whose threshold is μ* (0-based), None without one")
      .def_property_readonly("support_size", [](const PyBisect& r) { return r.s.support_size; })
      .def_property_readonly("Q", [](const PyBisect& r) { return r.pb->Q; })
      .def_property_readonly("risk", [](const PyBisect& r) { return json_key(r, "risk"); },
                             "{beta, eps_nonconvex, eps_convex (None when withheld), assumption}")
      .def_property_readonly("binding", [](const PyBisect& r) { return json_key(r, "binding"); },
                             "{subformula, generator_bus, time, sample, rho} at μ*, or None")
      .def_property_readonly("audit", [](const PyBisect& r) { return json_key(r, "audit"); },
                             "{ran, passed, points, infeasible_mu}")
      .def_property_readonly("validation", [](const PyBisect& r) { return json_key(r, "validation"); })
      .def_property_readonly("curve", [](const PyBisect& r) -> py::object {
        const auto j = report::bisect_json(*r.pb, r.bo, r.s, r.extras());
        return j.contains("curve") ? to_python(j["curve"]) : py::none();
      }, "with curve=R: [{discarded, mu_star, scenario, eps_nonconvex, eps_discard}] for r = 0 … R")
      .def_property_readonly("counts", [](const PyBisect& r) {
        const auto j = report::bisect_json(*r.pb, r.bo, r.s, r.extras());
        py::dict d;
        for (const char* k : {"refinements", "simulations", "scenario_steps", "full_pass_steps", "wall_seconds"})
          d[k] = to_python(j.at(k));
        return d;
      }, "{refinements, simulations, scenario_steps, full_pass_steps, wall_seconds}")
      .def_property_readonly("mu_i", [](py::object self) -> py::object {
        const auto& r = self.cast<const PyBisect&>();
        if (!r.thresholds) return py::none();
        return view(r.s.mu_i.data(), {static_cast<py::ssize_t>(r.s.mu_i.size())}, self);
      }, "with thresholds=True: every scenario's threshold T(i) (mu_max where ≥ mu_max), else None")
      .def_property_readonly("problem", [](const PyBisect& r) { return to_python(report::problem_json(*r.pb)); },
                             "case, step, horizon, spec and scenario set (the JSON's `problem`)")
      .def_property_readonly("warnings", [](const PyBisect& r) { return bisect_warnings(r); })
      .def("json", [](const PyBisect& r) {
        return to_python(report::with_warnings(report::bisect_json(*r.pb, r.bo, r.s, r.extras()), bisect_warnings(r)));
      },
           "The record `nadir bisect --json` writes (with thresholds=True, as with --all).")
      .def("text", [](const PyBisect& r) { return report::bisect_text(*r.pb, r.bo, r.s, r.extras()); },
           "The report `nadir bisect` prints.")
      .def("svg", [](const PyBisect& r) {
        if (r.s.status == engine::BisectStatus::kInterrupted)
          throw_input_error("an interrupted bisection has no figure (as `nadir bisect --plot`)");
        engine::CriticalResponse critical;
        {
          const py::gil_scoped_release release;
          critical = engine::critical_response(*r.pb, r.s, r.bo);
        }
        return report::bisect_svg(*r.pb, r.bo, r.s, critical, r.thresholds);
      }, "The figure `nadir bisect --plot` draws (SVG text): the critical response is simulated again.")
      .def("__repr__", [](const PyBisect& r) {
        char mu[32];
        std::snprintf(mu, sizeof mu, "%.17g", r.s.mu_star);
        std::string s = "<nadir.BisectResult " + std::string(engine::to_string(r.s.status)) + " mu_star=" + mu;
        if (r.s.critical_scenario >= 0) s += " critical_scenario=" + std::to_string(r.s.critical_scenario);
        return s + " Q=" + std::to_string(r.pb->Q) + ">";
      });
  m.def("_bisect", &run_bisect, py::arg("options"), py::arg("bisect_options"), py::arg("thresholds"),
        py::arg("threads"), py::arg("array"), py::arg("array_name"), py::arg("progress"), py::arg("on_interrupt"));
}

// ---------------------------------------------------------------------------------------------
// the options structs

void bind_options(py::module_& m) {
  using PO = engine::ProblemOptions;
  py::class_<PO>(m, "ProblemOptions", "engine::ProblemOptions: what --case … --scenarios-file set.")
      .def(py::init<>())
      .def_readwrite("case_name", &PO::case_name)
      .def_readwrite("sidecar", &PO::sidecar)
      .def_readwrite("settings", &PO::settings)
      .def_readwrite("dt", &PO::dt)
      .def_readwrite("horizon", &PO::horizon)
      .def_readwrite("allow_unstable", &PO::allow_unstable)
      .def_readwrite("spec", &PO::spec)
      .def_readwrite("zbar", &PO::zbar)
      .def_readwrite("round_bounds", &PO::round_bounds)
      .def_readwrite("eps", &PO::eps)
      .def_property("integrator", [](const PO& o) { return std::string(engine::to_string(o.integrator)); },
                    [](PO& o, const std::string& s) { o.integrator = engine::integrator_from_string(s); })
      .def_readwrite("rtol", &PO::rtol)
      .def_readwrite("atol", &PO::atol)
      .def_readwrite("batch_size", &PO::batch_size)
      .def_property("scenario_kind", [](const PO& o) { return std::string(kind_name(o.scenario_kind)); },
                    [](PO& o, const std::string& s) { o.scenario_kind = kind_from(s); })
      .def_readwrite("scenarios", &PO::scenarios)
      .def_readwrite("seed", &PO::seed)
      .def_readwrite("hold", &PO::hold)
      .def_readwrite("buses", &PO::buses)
      .def_readwrite("scenarios_file", &PO::scenarios_file)
      .def_readwrite("allow_unbounded", &PO::allow_unbounded)
      .def_readwrite("profile", &PO::profile);

  using BO = engine::BisectOptions;
  py::class_<BO>(m, "BisectOptions", "engine::BisectOptions: what --tol … --round-size set.")
      .def(py::init<>())
      .def_readwrite("tol", &BO::tol)
      .def_readwrite("mu_max", &BO::mu_max)
      .def_readwrite("beta", &BO::beta)
      .def_readwrite("discard", &BO::discard)
      .def_readwrite("curve", &BO::curve)
      .def_readwrite("audit_points", &BO::audit_points)
      .def_readwrite("validation_scenarios", &BO::validation_scenarios)
      .def_readwrite("round_size", &BO::round_size);

  m.def("_spec_parameters", [](const std::string& spec) {
    std::vector<std::string> names;
    for (const auto& p : stl::load_spec(spec).params) names.push_back(p.name);
    return names;
  }, py::arg("spec"), "The parameter names of a preset or spec file (InputError for a bad spec).");
  m.def("_default_spec_name", [](const engine::ProblemOptions& o) { return engine::default_spec_name(o); },
        py::arg("options"), "The preset taken when no spec is given: the one for the case's nominal frequency.");
  m.def("_recommended_integrator",
        [](const engine::ProblemOptions& o) { return std::string(engine::to_string(engine::recommended_integrator(o))); },
        py::arg("options"), "The integrator taken when none is given: the case's recommended one (as the command line).");
}

}  // namespace

void bind_runs(py::module_& m) {
  bind_options(m);
  bind_simulation(m);
  bind_bisect(m);
}

}  // namespace nadir::python
