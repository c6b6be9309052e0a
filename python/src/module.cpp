// nadir._nadir: the compiled part of the Python package `nadir` (python/nadir/__init__.py wraps it;
// docs/python.md documents the API). It parses arguments, calls the libraries and returns their
// results and the report library's JSON: no numerics of its own.
#include <exception>

#include "common.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/report/common.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/stl/error.hpp"
#include "nadir/version.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_nadir, m) {
  using namespace nadir::python;
  m.doc() = "The compiled core of nadir (use the package `nadir`, not this module).";

  // nadir.InputError: bad input, with the message the CLI prints after "nadir: error: ".
  g_input_error = PyErr_NewExceptionWithDoc(
      "nadir.InputError",
      "Bad input: a case, sidecar, spec, signal, scenario set or option that breaks a rule. The "
      "message is the one the nadir command line prints (file and line, or field, value, rule "
      "and a hint).",
      PyExc_ValueError, nullptr);
  if (g_input_error == nullptr) throw py::error_already_set();
  m.add_object("InputError", py::handle(g_input_error));
  g_warning = PyErr_NewExceptionWithDoc(
      "nadir.NadirWarning",
      "A remark about the input the command line prints as 'nadir: warning: …' (defaults taken, "
      "clipped windows, an unstable step, …).",
      PyExc_UserWarning, nullptr);
  if (g_warning == nullptr) throw py::error_already_set();
  m.add_object("NadirWarning", py::handle(g_warning));
  // add_object takes a reference of its own; the one PyErr_NewExceptionWithDoc returned stays ours
  // (g_input_error, g_warning) for the life of the interpreter.

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const nadir::sim::InputError& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const nadir::stl::InputError& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const nadir::engine::InputError& e) {
      PyErr_SetString(g_input_error, e.what());
    }
  });

  m.attr("__version__") = nadir::kVersion;
  m.attr("version_string") = nadir::report::version_string();

  bind_case(m);
  bind_runs(m);
  bind_stl(m);
  bind_risk(m);
}
