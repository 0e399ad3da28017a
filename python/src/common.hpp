#pragma once
// What both extension modules of the Python package share: the scene they pass between them,
// the translation of gearvib's errors into the package's exceptions, progress callbacks that
// take the GIL, and warnings.
#include <functional>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "gearvib/core/error.hpp"
#include "gearvib/core/status.hpp"
#include "gearvib/lumped/scene.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::python {

namespace py = pybind11;

/// A scene as Python holds it: the validated scene and the file it came from (messages name it).
struct PyScene {
  lumped::Scene scene;
  std::string path;
};

/// `value` when it is one of `allowed`, else io::InputError "`keyword` = 'value': must be one of …".
inline std::string one_of(const std::string& keyword, const std::string& value, const std::vector<std::string>& allowed) {
  std::string list;
  for (const auto& a : allowed) {
    if (a == value) return value;
    list += (list.empty() ? "" : ", ") + a;
  }
  throw io::InputError(keyword + " = '" + value + "': must be one of " + list);
}

/// The labels of `coordinates`, in order (the rows of a shape matrix).
inline std::vector<std::string> labels(const std::vector<lumped::Coordinate>& coordinates) {
  std::vector<std::string> out;
  out.reserve(coordinates.size());
  for (const auto& c : coordinates) out.push_back(c.label);
  return out;
}

/// Translates io::InputError into `input_error` (gearvib.InputError, a ValueError) with the
/// message the programs print after "gearvib: error: ", in this module.
inline void translate_input_errors(const py::object& input_error) {
  // Both classes outlive every call: kept alive by the module that defines them.
  static PyObject* type = nullptr;
  type = input_error.ptr();
  py::register_local_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::InputError& e) {
      PyErr_SetString(type, e.what());
    }
  });
}

/// Raises gearvib.SolveError (`solve_error`) with the programs' line when `status` is failed;
/// warns (RuntimeWarning) with it when inaccurate.
inline void report_status(const py::object& solve_error, Status status, const std::string& failed_line,
                          const std::string& warning_line) {
  if (status == Status::failed) {
    PyErr_SetString(solve_error.ptr(), failed_line.c_str());
    throw py::error_already_set();
  }
  if (status == Status::inaccurate && PyErr_WarnEx(PyExc_RuntimeWarning, warning_line.c_str(), 1) < 0)
    throw py::error_already_set();
}

/// A C++ progress callback that calls the Python callable `callback` (when not None) with the
/// GIL held, from whichever thread, and stops the run (by the Python exception, rethrown in
/// the caller) when the callable raises or Ctrl-C was pressed.
template <typename... Args>
std::function<void(Args...)> gil_callback(const py::object& callback) {
  if (callback.is_none()) {
    return [](Args...) {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    };
  }
  // The callable is kept by a shared holder released with the GIL held.
  auto held = std::shared_ptr<py::object>(new py::object(callback), [](py::object* o) {
    py::gil_scoped_acquire gil;
    delete o;
  });
  return [held](Args... args) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    (*held)(args...);
  };
}

}  // namespace gearvib::python
