#include "common.hpp"

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "nadir/core/error.hpp"
#include "nadir/engine/error.hpp"

namespace nadir::python {

PyObject* g_input_error = nullptr;
PyObject* g_warning = nullptr;

void throw_input_error(const std::string& message) { throw engine::InputError(message); }

py::object to_python(const nlohmann::ordered_json& j) {
  using T = nlohmann::ordered_json::value_t;
  switch (j.type()) {
    case T::null:
    case T::discarded:
      return py::none();
    case T::boolean:
      return py::bool_(j.get<bool>());
    case T::number_integer:
      return py::int_(j.get<long long>());
    case T::number_unsigned:
      return py::int_(j.get<unsigned long long>());
    case T::number_float:
      return py::float_(j.get<double>());
    case T::string:
      return py::str(j.get_ref<const std::string&>());
    case T::array: {
      py::list out(j.size());
      std::size_t i = 0;
      for (const auto& v : j) out[i++] = to_python(v);
      return out;
    }
    case T::object: {
      py::dict out;
      for (const auto& [k, v] : j.items()) out[py::str(k)] = to_python(v);
      return out;
    }
    case T::binary:
      break;
  }
  throw std::logic_error("to_python: JSON binary values are not produced by nadir's reports");
}

py::array_t<double> view(const double* data, std::vector<py::ssize_t> shape, py::handle owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(double);
  for (std::size_t d = shape.size(); d-- > 0;) {
    strides[d] = stride;
    stride *= shape[d];
  }
  py::array_t<double> a(shape, strides, data, owner);
  // The engine's results are immutable: a write through the view would change what later calls
  // of the same result (the figure, the JSON) report.
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array_t<double> copy_array(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

std::vector<std::pair<std::string, double>> settings_from(const py::handle& obj, const char* what) {
  std::vector<std::pair<std::string, double>> out;
  if (obj.is_none()) return out;
  py::object items = py::isinstance<py::dict>(obj) ? obj.attr("items")() : py::reinterpret_borrow<py::object>(obj);
  for (const py::handle item : items) {
    py::tuple t;
    try {
      t = py::reinterpret_borrow<py::sequence>(item).cast<py::tuple>();
    } catch (const py::cast_error&) {
      t = py::tuple();
    }
    if (t.size() != 2 || !py::isinstance<py::str>(t[0]))
      throw py::type_error(std::string(what) + ": expected a dict {name: value} or (name, value) pairs, got " +
                           py::repr(item).cast<std::string>());
    const std::string name = t[0].cast<std::string>();
    double value = 0.0;
    try {
      value = py::float_(t[1]).cast<double>();
    } catch (const py::error_already_set&) {
      throw py::type_error(std::string(what) + " " + name + ": " + py::repr(t[1]).cast<std::string>() +
                           " is not a number");
    }
    out.emplace_back(name, value);
  }
  return out;
}

OnInterrupt on_interrupt_from_string(const std::string& text) {
  if (text == "return") return OnInterrupt::kReturn;
  if (text == "raise") return OnInterrupt::kRaise;
  throw_input_error("on_interrupt = '" + text + "': must be 'return' (the partial result, status "
                    "'interrupted') or 'raise' (KeyboardInterrupt)");
}

bool run_released(const std::function<void()>& work, std::atomic<bool>* stop,
                  const std::function<void()>& tick, OnInterrupt on_interrupt) {
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  std::exception_ptr failure;
  // The first Python exception seen while waiting (KeyboardInterrupt, or one the tick raised);
  // error_already_set has fetched it, so the thread's error indicator is clear meanwhile.
  std::optional<py::error_already_set> caught;
  std::exception_ptr tick_failure;  // a C++ exception of the tick (a failed cast, say)
  std::thread worker;
  {
    py::gil_scoped_release release;
    worker = std::thread([&] {
      try {
        work();
      } catch (...) {
        failure = std::current_exception();
      }
      {
        const std::lock_guard<std::mutex> lock(mu);
        done = true;
      }
      cv.notify_all();
    });
    std::unique_lock<std::mutex> lock(mu);
    while (!cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) {
      lock.unlock();
      {
        const py::gil_scoped_acquire acquire;
        if (!caught && !tick_failure) {
          try {
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
            if (tick) tick();
          } catch (py::error_already_set& e) {
            caught.emplace(std::move(e));
            if (stop) stop->store(true);
          } catch (...) {
            tick_failure = std::current_exception();
            if (stop) stop->store(true);
          }
        }
      }
      lock.lock();
    }
  }
  worker.join();
  if (failure && caught) {
    // The stop flag this exception set ended work that has no partial result (make_problem's
    // integrator probes, a simulation): the KeyboardInterrupt is the outcome, in either mode.
    bool stopped = false;
    try {
      std::rethrow_exception(failure);
    } catch (const core::Interrupted&) {
      stopped = true;
    } catch (...) {
    }
    if (stopped) throw std::move(*caught);
  }
  if (failure) std::rethrow_exception(failure);
  if (tick_failure) std::rethrow_exception(tick_failure);
  if (caught) {
    const bool keyboard = caught->matches(PyExc_KeyboardInterrupt);
    if (!keyboard || on_interrupt == OnInterrupt::kRaise || stop == nullptr) throw std::move(*caught);
    return true;
  }
  // A signal that arrived in the last few milliseconds: seen now, after the work finished.
  if (PyErr_CheckSignals() != 0) {
    py::error_already_set e;
    if (!e.matches(PyExc_KeyboardInterrupt) || on_interrupt == OnInterrupt::kRaise || stop == nullptr) throw e;
    return true;
  }
  return false;
}

void warn_all(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings)
    if (PyErr_WarnEx(g_warning, w.c_str(), 2) != 0) throw py::error_already_set();
}

}  // namespace nadir::python
