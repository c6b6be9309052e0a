// nadir.Case and nadir.Model: a case with its settings applied and its Lur'e model, loaded as
// `nadir case` loads it (engine::load_case, engine::summarise_case), reported by report/case.hpp.
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "case.hpp"
#include "common.hpp"
#include "nadir/report/case.hpp"
#include "nadir/sim/case_io.hpp"

namespace nadir::python {

namespace {

// "NAME=VALUE" with 17 significant digits: engine::CaseOptions takes text, and %.17g reads back
// as the same double.
std::string assignment(const std::string& name, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  return name + "=" + buf;
}

PyCase load(const std::string& name, const py::object& dyn, const py::object& settings, double dt) {
  PyCase c;
  c.name = name;
  c.sidecar = dyn.is_none() ? std::string() : py::str(dyn).cast<std::string>();
  c.settings = settings_from(settings, "settings");
  c.dt = dt;
  engine::CaseOptions co;
  co.case_name = c.name;
  co.sidecar = c.sidecar;
  for (const auto& [k, v] : c.settings) co.settings.push_back(assignment(k, v));
  co.dt = dt;
  {
    const py::gil_scoped_release release;  // a MATPOWER file and its power flow may take a while
    sim::Case kase = engine::load_case(co);
    c.summary = std::make_shared<const engine::CaseSummary>(engine::summarise_case(std::move(kase), co));
  }
  std::vector<std::string> warnings = c.summary->kase.warnings;
  for (const auto& w : c.summary->build.warnings) warnings.push_back(w);
  if (const std::string w = report::case_stability_warning(*c.summary); !w.empty()) warnings.push_back(w);
  warn_all(warnings);
  return c;
}

}  // namespace

void bind_case(py::module_& m) {
  py::class_<PyModel>(m, "Model",
                      "The Lur'e model of a case (docs/model.md): x' = A x + B_v v + B_u u, "
                      "v = sin(phi* + z) - sin(phi*) - diag(cos phi*) z, z = C_z x, y = C_y x. "
                      "Arrays are copies; bus lists in model order [G; L].")
      .def_property_readonly("A", [](const PyModel& p) { return p.b->model.A; }, "nx × nx")
      .def_property_readonly("B_v", [](const PyModel& p) { return p.b->model.B_v; }, "nx × lines")
      .def_property_readonly("B_u", [](const PyModel& p) { return p.b->model.B_u; }, "nx × (m + n)")
      .def_property_readonly("C_z", [](const PyModel& p) { return p.b->model.C_z; }, "lines × nx")
      .def_property_readonly("C_y", [](const PyModel& p) { return p.b->model.C_y; }, "m × nx")
      .def_property_readonly("phi_star", [](const PyModel& p) { return p.b->model.phi_star; },
                             "equilibrium line angles φ* (rad), one per line")
      .def_property_readonly("delta_star", [](const PyModel& p) { return p.b->delta_star; },
                             "equilibrium bus angles δ* (rad), [G; L]")
      .def_property_readonly("P", [](const PyModel& p) { return p.b->P; }, "net injections (pu), [G; L]")
      .def_property_readonly("V", [](const PyModel& p) { return p.b->V; }, "voltage magnitudes used (pu), [G; L]")
      .def_property_readonly("M", [](const PyModel& p) { return p.b->M; }, "inertia 2H/ω_s per generator bus")
      .def_property_readonly("D_G", [](const PyModel& p) { return p.b->D_G; }, "damping D_G/ω_s per generator bus")
      .def_property_readonly("T", [](const PyModel& p) { return p.b->T; }, "governor time constants (s)")
      .def_property_readonly("R_inv", [](const PyModel& p) { return p.b->R_inv; }, "1/(R ω_s) per generator bus")
      .def_property_readonly("D_L", [](const PyModel& p) { return p.b->D_L; }, "load damping D_L/ω_s per L-bus")
      .def_property_readonly("Phi", [](const PyModel& p) { return p.b->Phi; }, "line weights b V_i V_j / τ (pu)")
      .def_property_readonly("E", [](const PyModel& p) { return p.b->E; }, "(m + n) × lines incidence, rows [G; L]")
      .def_property_readonly("line_from", [](const PyModel& p) { return p.b->line_from; })
      .def_property_readonly("line_to", [](const PyModel& p) { return p.b->line_to; })
      .def_property_readonly("gen_buses", [](const PyModel& p) { return p.b->model.gen_buses; },
                             "external ids of the generator buses (G), in model order")
      .def_property_readonly("load_buses", [](const PyModel& p) { return p.b->model.load_buses; },
                             "external ids of the other buses (L), in model order")
      .def_property_readonly("m", [](const PyModel& p) { return p.b->model.m; })
      .def_property_readonly("n", [](const PyModel& p) { return p.b->model.n; })
      .def_property_readonly("lines", [](const PyModel& p) { return p.b->model.lines; })
      .def_property_readonly("nx", [](const PyModel& p) { return p.b->model.nx; })
      .def_property_readonly("channels", [](const PyModel& p) { return p.b->model.channels(); })
      .def_property_readonly("governor", [](const PyModel& p) { return p.b->model.governor; })
      .def_property_readonly("base_mva", [](const PyModel& p) { return p.b->model.base_mva; })
      .def_property_readonly("f_s", [](const PyModel& p) { return p.b->model.f_s; })
      .def_property_readonly("recommended_dt", [](const PyModel& p) { return p.b->model.recommended_dt; })
      .def_property_readonly("equilibrium_residual", [](const PyModel& p) { return p.b->equilibrium_residual; })
      .def("__repr__", [](const PyModel& p) {
        const auto& md = p.b->model;
        return "<nadir.Model " + md.name + ": m=" + std::to_string(md.m) + " n=" + std::to_string(md.n) +
               " lines=" + std::to_string(md.lines) + " nx=" + std::to_string(md.nx) + ">";
      });

  py::class_<PyCase>(m, "Case",
                     "A case with its settings applied, as `nadir case` loads it. Create it with "
                     "Case.load(); it is immutable (load again with other settings).")
      .def_static("load", &load, py::arg("case"), py::arg("dyn") = py::none(), py::arg("settings") = py::none(),
                  py::arg("dt") = 0.0,
                  "Case.load(case, dyn=None, settings=None, dt=0): a built-in name ('ieee9', 'smib'), a "
                  "nadir JSON case or a MATPOWER .m file (dyn: its JSON sidecar); settings: {name: value} "
                  "applied in order, as --set (f_s, load_scale, inertia_scale, H@2, …); dt: the Euler step "
                  "whose stability is checked (0: the case's recommended step). Raises nadir.InputError.")
      .def_property_readonly("name", [](const PyCase& c) { return c.summary->kase.name; }, "the case's name")
      .def_property_readonly("argument", [](const PyCase& c) { return c.name; },
                             "what Case.load was given (a built-in name or a path)")
      .def_property_readonly("source", [](const PyCase& c) { return c.summary->kase.source; })
      .def_property_readonly("dyn", [](const PyCase& c) { return c.sidecar; })
      .def_property_readonly("settings", [](const PyCase& c) { return c.settings; },
                             "the settings applied, as (name, value) pairs in order")
      .def_property_readonly("recommended_dt", [](const PyCase& c) { return c.summary->kase.recommended_dt; })
      .def_property_readonly("base_mva", [](const PyCase& c) { return c.summary->kase.base_mva; })
      .def_property_readonly("f_s", [](const PyCase& c) { return c.summary->kase.f_s; })
      .def_property_readonly("gen_buses", [](const PyCase& c) { return c.summary->build.model.gen_buses; })
      .def_property_readonly("load_buses", [](const PyCase& c) { return c.summary->build.model.load_buses; })
      .def_property_readonly("warnings", [](const PyCase& c) {
        std::vector<std::string> w = c.summary->kase.warnings;
        for (const auto& s : c.summary->build.warnings) w.push_back(s);
        return w;
      })
      .def_property_readonly("euler_spectral_radius", [](const PyCase& c) { return c.summary->stability.spectral_radius; })
      .def_property_readonly("max_stable_dt", [](const PyCase& c) { return c.summary->stability.max_stable_dt; })
      .def("model", [](const PyCase& c) { return PyModel{c.summary, &c.summary->build}; },
           "The Lur'e model: matrices A, B_v, B_u, C_z, C_y, φ*, δ*, bus lists (numpy arrays).")
      .def("text", [](const PyCase& c) { return report::case_text(*c.summary); },
           "The summary `nadir case` prints.")
      .def("json", [](const PyCase& c) { return to_python(report::case_json(*c.summary)); },
           "The record `nadir case --json` writes (every matrix as nested lists).")
      .def("__repr__", [](const PyCase& c) {
        std::string s = "<nadir.Case " + c.summary->kase.name;
        for (const auto& [k, v] : c.settings) s += " " + assignment(k, v);
        return s + ">";
      });
}

}  // namespace nadir::python
