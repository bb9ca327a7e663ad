// Python bindings of cpp/src/core/atomic_file: the one atomic writer, for the Python side's own outputs
// (reports, plots, JSON) too.
#include "modules.h"
#include "stereorig/core/atomic_file.h"

namespace py = pybind11;

namespace stereorig::py_bindings {

void init_core_files(py::module_& m) {
  m.def(
      "write_file_atomically",
      [](const std::string& path, const py::bytes& data) {
        const std::string_view bytes = data;  // a view of the bytes object, no copy
        py::gil_scoped_release release;
        WriteFileAtomically(path, bytes);
      },
      py::arg("path"), py::arg("data"),
      "Writes ``data`` to ``path`` in full or not at all: a temporary beside it, fsync, rename. OSError "
      "(stereorig.DeviceError) naming the file and the reason on any failure; the old file is then untouched.");
  m.def(
      "check_writable_path",
      [](const std::string& path, const std::string& argument) { CheckWritablePath(path, argument.c_str()); },
      py::arg("path"), py::arg("argument") = "path",
      "Raises unless ``path`` can be created or replaced (not a directory or device, folder exists and is writable).");
}

}  // namespace stereorig::py_bindings
