#include "errors.h"

#include <new>

#include <opencv2/core.hpp>

#include "stereorig/core/error.h"

namespace py = pybind11;

namespace stereorig::py_bindings {
namespace {

// A new exception class stereorig.<name> with the given bases, stored on the module.
py::object MakeException(py::module_& m, const char* name, const char* doc, py::tuple bases) {
  const std::string qualified = std::string("stereorig.") + name;
  py::object type =
      py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr));
  if (!type) throw py::error_already_set();
  m.attr(name) = type;
  return type;
}

}  // namespace

void init_errors(py::module_& m) {
  // Kept alive for the life of the process (raw pointers: no destructor runs after interpreter shutdown).
  // Every class derives from stereorig.Error and from the built-in a Python user would catch:
  // argument and file-content problems are ValueErrors, device and I/O faults OSErrors.
  static PyObject* error = MakeException(m, "Error", "Base of every error stereorig raises on purpose.",
                                         py::make_tuple(py::handle(PyExc_Exception)))
                               .release()
                               .ptr();
  static PyObject* invalid =
      MakeException(m, "InvalidArgumentError", "An argument of the wrong size, range or combination.",
                    py::make_tuple(py::handle(PyExc_ValueError), py::handle(error)))
          .release()
          .ptr();
  static PyObject* format_error =
      MakeException(m, "FormatError", "A calibration or image file that cannot be read or written as asked.",
                    py::make_tuple(py::handle(invalid)))
          .release()
          .ptr();
  static PyObject* calibration_error =
      MakeException(m, "CalibrationError", "A calibration problem: too few views, degenerate geometry, ...",
                    py::make_tuple(py::handle(invalid)))
          .release()
          .ptr();
  static PyObject* device_error =
      MakeException(m, "DeviceError", "A device or I/O fault: missing, unplugged, timeout, unwritable path.",
                    py::make_tuple(py::handle(PyExc_OSError), py::handle(error)))
          .release()
          .ptr();

  static PyObject* device_timeout =
      MakeException(m, "DeviceTimeout", "No frame arrived in time (a DeviceError and a TimeoutError).",
                    py::make_tuple(py::handle(device_error), py::handle(PyExc_TimeoutError)))
          .release()
          .ptr();

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FormatError& e) {
      PyErr_SetString(format_error, e.what());
    } catch (const CalibrationError& e) {
      PyErr_SetString(calibration_error, e.what());
    } catch (const InvalidArgument& e) {
      PyErr_SetString(invalid, e.what());
    } catch (const DeviceTimeout& e) {
      PyErr_SetString(device_timeout, e.what());
    } catch (const DeviceError& e) {
      PyErr_SetString(device_error, e.what());
    } catch (const Error& e) {
      PyErr_SetString(error, e.what());
    } catch (const std::bad_alloc&) {
      PyErr_SetString(PyExc_MemoryError, "out of memory: the call needed more memory than this process may allocate");
    } catch (const cv::Exception& e) {
      if (e.code == cv::Error::StsNoMem) {  // OpenCV's allocator: a MemoryError, as Python's own
        PyErr_SetString(PyExc_MemoryError, ("out of memory: " + e.err).c_str());
        return;
      }
      // An OpenCV check we did not pre-empt: still a clean Python error, never an abort.
      PyErr_SetString(invalid, e.what());
    }
  });
}

}  // namespace stereorig::py_bindings
