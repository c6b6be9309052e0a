// nadir.stl: the robustness of signals given as numpy arrays against a formula or a spec
// (engine::evaluate_signal on a table in memory, `nadir stl`), and the list of presets.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/stl.h>

#include "common.hpp"
#include "nadir/engine/signal.hpp"
#include "nadir/report/signal.hpp"
#include "nadir/stl/spec.hpp"

namespace nadir::python {

namespace {

struct PyRobustness {
  engine::SignalOptions o;
  engine::SignalSummary s;
};

// columns: 1-D float64 arrays of one length (the wrapper converts them); t: the same, or None.
PyRobustness robustness(const std::string& formula, const std::string& spec, const std::vector<std::string>& names,
                        const std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>>& columns,
                        const py::object& t, double dt, const std::string& end, const py::object& params,
                        bool round_bounds, bool every_sample, const std::string& signal_name) {
  if (formula.empty() == spec.empty())
    throw_input_error("give exactly one of formula or spec");
  if (names.size() != columns.size()) throw py::value_error("internal: one name per column");
  if (!(dt >= 0.0)) throw_input_error("dt = " + std::to_string(dt) + ": must be > 0 seconds per sample (0 or None: "
                                      "the spacing of t, else 1 s)");
  PyRobustness r;
  r.o.formula = formula;
  r.o.spec = spec;
  r.o.signal = signal_name;
  r.o.dt = dt;
  r.o.end = stl::end_mode_from_string(end);
  for (const auto& [k, v] : settings_from(params, "params")) r.o.overrides[k] = v;
  r.o.round_bounds = round_bounds;
  r.o.all = every_sample;

  stl::SignalTable table;
  table.names = names;
  const py::ssize_t n = columns.empty() ? 0 : columns.front().size();
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c].ndim() != 1 || columns[c].size() != n)
      throw_input_error("signal '" + names[c] + "' has " + std::to_string(columns[c].size()) + " samples, signal '" +
                        names.front() + "' " + std::to_string(n) + ": every signal needs one value per sample");
  if (n == 0) throw_input_error(signal_name + ": no samples");
  table.num_samples = static_cast<long>(n);
  // The evaluator reads the table row-major ([sample][signal]): one interleaving copy.
  table.values.resize(static_cast<std::size_t>(n) * columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const double* col = columns[c].data();
    for (py::ssize_t k = 0; k < n; ++k) table.values[static_cast<std::size_t>(k) * columns.size() + c] = col[k];
  }
  if (!t.is_none()) {
    const auto tt = t.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
    if (tt.ndim() != 1 || tt.size() != n)
      throw_input_error("t has " + std::to_string(tt.size()) + " values but the signals " + std::to_string(n) +
                        " samples");
    table.t.assign(tt.data(), tt.data() + n);
  }
  {
    const py::gil_scoped_release release;
    r.s = engine::evaluate_signal(r.o, std::move(table));
  }
  warn_all(r.s.warnings);
  return r;
}

}  // namespace

void bind_stl(py::module_& m) {
  py::class_<PyRobustness>(m, "Robustness",
                           "The robustness of a signal against a formula or spec (nadir.stl.robustness).")
      .def_property_readonly("rho0", [](const PyRobustness& r) { return r.s.result.rho0; }, "ρ(Ψ, 0)")
      .def_property_readonly("satisfied", [](const PyRobustness& r) { return r.s.result.rho0 >= 0; })
      .def_property_readonly("rho", [](const PyRobustness& r) -> py::object {
        if (!r.o.all) return py::none();
        return copy_array(r.s.result.rho);
      }, "with every_sample=True: ρ(Ψ, k) per sample (strict: the samples whose windows are complete)")
      .def_property_readonly("subformulas", [](const PyRobustness& r) {
        py::dict d;
        for (std::size_t i = 0; i < r.s.subformula_names.size(); ++i)
          d[py::str(r.s.subformula_names[i])] = r.s.result.subformula_rho0[i];
        return d;
      }, "{name: ρ at sample 0} of every named sub-formula")
      .def_property_readonly("dt", [](const PyRobustness& r) { return r.s.dt; }, "seconds per sample used")
      .def_property_readonly("horizon", [](const PyRobustness& r) { return r.s.horizon; },
                             "the spec's horizon in samples")
      .def_property_readonly("num_samples", [](const PyRobustness& r) { return r.s.table.num_samples; })
      .def_property_readonly("warnings", [](const PyRobustness& r) { return r.s.warnings; })
      .def("json", [](const PyRobustness& r) { return to_python(report::signal_json(r.o, r.s)); },
           "The record `nadir stl --json` writes.")
      .def("text", [](const PyRobustness& r) { return report::signal_text(r.o, r.s); },
           "The report `nadir stl` prints.")
      .def("__repr__", [](const PyRobustness& r) {
        return "<nadir.stl.Robustness " + r.s.source + " rho0=" + std::to_string(r.s.result.rho0) + ">";
      });
  m.def("_robustness", &robustness, py::arg("formula"), py::arg("spec"), py::arg("names"), py::arg("columns"),
        py::arg("t"), py::arg("dt"), py::arg("end"), py::arg("params"), py::arg("round_bounds"),
        py::arg("every_sample"), py::arg("signal_name"));
  m.def("_presets", [] { return to_python(report::preset_list_json(stl::preset_infos())); },
        "The record `nadir stl --list --json` writes.");
  m.def("_is_preset", [](const std::string& name) {
    for (const auto& p : stl::preset_names())
      if (p == name) return true;
    return false;
  });
}

}  // namespace nadir::python
