// python/src/module.cc: the `_modelview` extension (docs/python.md); the `modelview`
// package (python/modelview/__init__.py) re-exports it.
//
// Errors: ModelView's InputError becomes modelview.InputError, a ValueError whose
// message is the same "file: key: problem" text the command line prints, with the
// parts as .file, .key and .problem. Wrong argument types are TypeErrors (pybind11's),
// wrong shapes and values ValueErrors; nothing a caller passes ends the interpreter.
#include "geometry/error.h"
#include "py_common.h"

namespace {
namespace pyb = pybind11;
}

PYBIND11_MODULE(_modelview, m) {
  m.doc() =
      "ModelView: multisensor model-based object recognition and its displays.\n"
      "Frames and units: x_in_b = b_from_a * x_in_a (metres); sensor frames +Z forward, +X right, +Y down;\n"
      "the model (world) frame W +x nose, +y up, +z right; pixels (u, v) = (column, row), angles radians\n"
      "unless a name says _deg.";
  static pyb::exception<mv::InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error.doc() =
      "Bad input (a file, an option, an argument): the message names the file (or '<argument>') and the "
      "problem, as the command line prints it. Attributes: file, key, problem.";
  pyb::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const mv::InputError& e) {
      pyb::object error = pyb::reinterpret_borrow<pyb::object>(input_error.ptr())(e.what());
      error.attr("file") = e.file();
      error.attr("key") = e.key();
      error.attr("problem") = e.problem();
      PyErr_SetObject(input_error.ptr(), error.ptr());
    }
  });
  mv::py::bind_geometry(m);
  mv::py::bind_model(m);
  mv::py::bind_scene(m);
  mv::py::bind_sim(m);
  mv::py::bind_predict(m);
  mv::py::bind_match(m);
  mv::py::bind_recognize(m);
  mv::py::bind_render(m);
  mv::py::bind_io(m);
}
