#pragma once
// What every binding file of the extension nadir._nadir shares: JSON records as Python objects,
// engine vectors as read-only numpy views, and running engine calls with the GIL released while
// the calling thread watches for Ctrl-C (docs/python.md, "Threads, the GIL and Ctrl-C").
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace nadir::python {

namespace py = pybind11;

/// An nlohmann JSON value as the Python object json.loads would give for its text: dict (keys in
/// order), list, str, int, float, bool, None. Non-finite numbers stay the strings the reports use.
py::object to_python(const nlohmann::ordered_json& j);

/// A read-only numpy view of `data` (shape `shape`, C order) that keeps `owner` alive.
py::array_t<double> view(const double* data, std::vector<py::ssize_t> shape, py::handle owner);

/// A numpy copy of a vector (for values the caller does not keep).
py::array_t<double> copy_array(const std::vector<double>& v);

/// Settings given as a dict {name: value} or a sequence of (name, value) pairs, in order.
std::vector<std::pair<std::string, double>> settings_from(const py::handle& obj, const char* what);

/// How a run reacts to Ctrl-C (KeyboardInterrupt) while the engine works.
enum class OnInterrupt {
  kReturn,  ///< stop the engine and return its partial result (status "interrupted")
  kRaise    ///< stop the engine and re-raise KeyboardInterrupt
};
OnInterrupt on_interrupt_from_string(const std::string& text);

/// Runs `work` on a thread of its own with the GIL released. Every ~50 ms the calling thread takes
/// the GIL, runs PyErr_CheckSignals (Python's SIGINT handler raises KeyboardInterrupt there) and
/// `tick` (e.g. a progress callback). The first Python exception of either sets `*stop` (when
/// given: the engine polls it and ends early) and is kept; once `work` has returned, a
/// KeyboardInterrupt is dropped under OnInterrupt::kReturn and re-raised otherwise, any other
/// exception is re-raised. An exception thrown by `work` is re-thrown here (with the GIL held),
/// except core::Interrupted after a KeyboardInterrupt: the work had no partial result, and the
/// KeyboardInterrupt is raised in either mode. Returns true when a KeyboardInterrupt arrived.
bool run_released(const std::function<void()>& work, std::atomic<bool>* stop,
                  const std::function<void()>& tick, OnInterrupt on_interrupt);

/// Emits each warning as a Python warning of category nadir.NadirWarning.
void warn_all(const std::vector<std::string>& warnings);

/// The module's exception and warning types (created once in module.cpp, never freed: they live
/// as long as the interpreter).
extern PyObject* g_input_error;  ///< nadir.InputError (a ValueError)
extern PyObject* g_warning;      ///< nadir.NadirWarning (a UserWarning)

/// Raises nadir.InputError with `message` (a Python argument that breaks a rule).
[[noreturn]] void throw_input_error(const std::string& message);

// Binding functions, one per file.
void bind_case(py::module_& m);
void bind_runs(py::module_& m);
void bind_stl(py::module_& m);
void bind_risk(py::module_& m);

}  // namespace nadir::python
