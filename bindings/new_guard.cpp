// `Cls.__new__(Cls)` refused for every class of the module. pybind11 gives an instance made that way, whose
// __init__ never ran, to the first method called on it as freshly allocated, unconstructed memory (its "lazy
// allocation"): `repr()` of such a CameraModel read garbage vectors and crashed the interpreter. Normal
// construction is untouched: `Cls(...)` calls the type's tp_new slot directly, and only the `__new__` entry of
// the class dictionary (what `Cls.__new__` finds) is replaced, without a slot update. Pickling goes through
// `__reduce__` and a factory function, never `__new__` (CameraModel in camera.cpp).
#include <pybind11/pybind11.h>

#include <stdexcept>
#include <string>

#include "modules.h"

namespace py = pybind11;

namespace stereorig::py_bindings {
namespace {

PyObject* RefuseNew(PyObject* self, PyObject* args, PyObject* /*kwargs*/) {
  // `self` is the class the guard was installed on; args[0] the class asked for (a subclass, maybe).
  PyObject* asked = PyTuple_GET_SIZE(args) > 0 ? PyTuple_GET_ITEM(args, 0) : self;
  const char* name = PyType_Check(asked) ? reinterpret_cast<PyTypeObject*>(asked)->tp_name : "this class";
  PyErr_Format(PyExc_TypeError,
               "%s.__new__: a stereorig object must be made by calling its class (%s(...)), which runs "
               "__init__; an object without __init__ would have no valid state",
               name, name);
  return nullptr;
}

PyMethodDef kRefuseNewDef = {"__new__", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(RefuseNew)),
                             METH_VARARGS | METH_KEYWORDS, "Refused: call the class instead."};

// pybind11's allocation, shared by all its classes. Every bound class gets `Allocate` as its own tp_new slot, a
// function distinct from its base's: CPython then refuses `pybind11_object.__new__(Cls)` and `object.__new__(Cls)`
// ("is not safe, use Cls.__new__()") as it does for any class whose allocation differs from the base's.
newfunc pybind11_allocate = nullptr;

PyObject* Allocate(PyTypeObject* type, PyObject* args, PyObject* kwargs) {
  return pybind11_allocate(type, args, kwargs);
}

bool IsBoundClass(py::handle cls) {
  return PyType_Check(cls.ptr()) && py::detail::get_type_info(reinterpret_cast<PyTypeObject*>(cls.ptr())) != nullptr;
}

// Unpickling without `__new__`: the instance is made by the type's own tp_new slot and handed out only once
// `__setstate__` (pybind11's py::pickle, or an enum's) has constructed it.
py::object Reconstruct(const py::handle& cls, const py::object& state) {
  if (!IsBoundClass(cls) || !py::hasattr(cls, "__setstate__"))
    throw py::type_error("_reconstruct: expected a stereorig class that supports pickling");
  auto* type = reinterpret_cast<PyTypeObject*>(cls.ptr());
  py::tuple no_args;
  py::object obj = py::reinterpret_steal<py::object>(type->tp_new(type, no_args.ptr(), nullptr));
  if (!obj) throw py::error_already_set();
  obj.attr("__setstate__")(state);
  return obj;
}

}  // namespace

void guard_new_without_init(py::module_& m) {
  m.def("_reconstruct", &Reconstruct, py::arg("cls"), py::arg("state"),
        "Unpickles a stereorig object (its __reduce__ names this function).");
  py::object reconstruct = m.attr("_reconstruct");
  const py::object classmethod = py::module_::import("builtins").attr("classmethod");
  for (auto item : m.attr("__dict__").cast<py::dict>()) {
    py::handle cls = item.second;
    if (!IsBoundClass(cls)) continue;  // exceptions, functions, constants
    auto* type = reinterpret_cast<PyTypeObject*>(cls.ptr());
    if (py::hasattr(cls, "__setstate__") && py::hasattr(cls, "__getstate__")) {
      py::setattr(cls, "__reduce__",
                  py::cpp_function(
                      [reconstruct](const py::object& self) {
                        return py::make_tuple(reconstruct,
                                              py::make_tuple(py::type::of(self), self.attr("__getstate__")()));
                      },
                      py::name("__reduce__"), py::is_method(cls)));
    }
    if (pybind11_allocate == nullptr) pybind11_allocate = type->tp_new;
    if (type->tp_new != pybind11_allocate && type->tp_new != &Allocate)
      throw std::runtime_error(std::string(type->tp_name) + ": not allocated by pybind11, cannot guard __new__");
    type->tp_new = &Allocate;
    py::object guard = py::reinterpret_steal<py::object>(PyCFunction_NewEx(&kRefuseNewDef, cls.ptr(), nullptr));
    if (!guard || PyDict_SetItemString(type->tp_dict, "__new__", guard.ptr()) != 0) throw py::error_already_set();
    PyType_Modified(type);
    // A Python subclass would find the guard when CPython fills its tp_new slot (class creation looks `__new__`
    // up), so `Mine()` would be refused too: its slot gets the guarded allocation back once it exists.
    py::setattr(cls, "__init_subclass__",
                classmethod(py::cpp_function(
                    [](const py::handle& subclass, const py::kwargs&) {
                      reinterpret_cast<PyTypeObject*>(subclass.ptr())->tp_new = &Allocate;
                      PyType_Modified(reinterpret_cast<PyTypeObject*>(subclass.ptr()));
                    },
                    py::name("__init_subclass__"))));
  }
}

}  // namespace stereorig::py_bindings
