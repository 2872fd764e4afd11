// The extension module spatialrel._core: the exceptions, the helpers of
// common.hpp, and the module definition that calls every area's binder.
// The Python package spatialrel (python/spatialrel/__init__.py) re-exports it.
#include <string>

#include "common.hpp"

namespace spatialrel::python {

namespace {

// The exception classes, created once at import (module attributes keep them
// alive for the interpreter's lifetime).
struct ErrorClasses {
  py::handle error, io, format, data, options, internal;
};
ErrorClasses g_errors;

py::handle new_error_class(py::module_& m, const char* name, const char* doc, py::tuple bases) {
  const std::string qualified = std::string("spatialrel.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (cls == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(cls));  // steals the new reference
  return py::handle(cls);
}

// Raises `cls(e.what())` with the attributes path, problem and kind.
void raise_error(py::handle cls, const Error& e) {
  py::object instance = py::reinterpret_borrow<py::object>(cls)(py::str(e.what()));
  instance.attr("path") = e.path().empty() ? py::object(py::none()) : py::object(py::str(e.path()));
  instance.attr("problem") = py::str(e.problem());
  PyErr_SetObject(cls.ptr(), instance.ptr());
}

}  // namespace

void bind_errors(py::module_& m) {
  const py::handle exception(PyExc_Exception);
  g_errors.error = new_error_class(
      m, "Error",
      "Base of spatialrel's errors. str(e) is the C++ message, 'file: problem' when a file is "
      "concerned; e.path is that file (or None) and e.problem the problem alone.",
      py::make_tuple(exception));
  g_errors.io = new_error_class(m, "IoError",
                                "The file system refused: missing file, a directory, no permission, "
                                "disk full. Also an OSError.",
                                py::make_tuple(g_errors.error, py::handle(PyExc_OSError)));
  g_errors.format = new_error_class(
      m, "FormatError",
      "The bytes are there but do not form a valid file of the expected kind. Also a ValueError.",
      py::make_tuple(g_errors.error, py::handle(PyExc_ValueError)));
  g_errors.data = new_error_class(
      m, "DataError",
      "The data is readable but unusable (empty object, NaN, zero extent, wrong shape). Also a "
      "ValueError.",
      py::make_tuple(g_errors.error, py::handle(PyExc_ValueError)));
  g_errors.options = new_error_class(
      m, "OptionsError",
      "An option or argument outside its documented range (the C++ IsValid message). Also a "
      "ValueError.",
      py::make_tuple(g_errors.error, py::handle(PyExc_ValueError)));
  g_errors.internal = new_error_class(
      m, "InternalError", "A broken invariant inside spatialrel (a bug). Also a RuntimeError.",
      py::make_tuple(g_errors.error, py::handle(PyExc_RuntimeError)));

  py::register_exception_translator([](std::exception_ptr p) {
    if (!p) return;
    try {
      std::rethrow_exception(p);
    } catch (const IoError& e) {
      raise_error(g_errors.io, e);
    } catch (const FormatError& e) {
      raise_error(g_errors.format, e);
    } catch (const DataError& e) {
      raise_error(g_errors.data, e);
    } catch (const OptionsError& e) {
      raise_error(g_errors.options, e);
    } catch (const InternalError& e) {
      raise_error(g_errors.internal, e);
    } catch (const Error& e) {
      raise_error(g_errors.error, e);
    }
  });
}

// ------------------------------------------------------------------ numpy

namespace {

template <typename T, typename Matrix>
Matrix n_by_3(const py::handle& array, const std::string& what) {
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!a) {
    throw DataError(what + ": expected an (N, 3) array of numbers, got " +
                    std::string(py::str(py::type::of(array).attr("__name__"))));
  }
  if (a.ndim() != 2 || a.shape(1) != 3) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    throw DataError(what + ": expected an (N, 3) array, got shape " + shape + (a.ndim() == 1 ? ",)" : ")"));
  }
  // C-ordered (N, 3) is the memory of a column-major 3 x N matrix.
  return Eigen::Map<const Matrix>(a.data(), 3, a.shape(0));
}

}  // namespace

Eigen::Matrix3Xf cloud_from_array(const py::handle& array, const std::string& what) {
  return n_by_3<float, Eigen::Matrix3Xf>(array, what);
}
Eigen::Matrix3Xd matrix3xd_from_array(const py::handle& array, const std::string& what) {
  return n_by_3<double, Eigen::Matrix3Xd>(array, what);
}
Eigen::Matrix3Xi matrix3xi_from_array(const py::handle& array, const std::string& what) {
  return n_by_3<int, Eigen::Matrix3Xi>(array, what);
}

// ----------------------------------------------------------------- options

void apply_kwargs(py::object target, const py::dict& kwargs, const std::string& what) {
  if (kwargs.empty()) return;
  const py::tuple fields = target.attr("_fields");
  auto field_list = [&] {
    std::string names;
    for (py::handle f : fields) names += (names.empty() ? "" : ", ") + f.cast<std::string>();
    return names;
  };
  for (auto item : kwargs) {
    const std::string name = py::str(item.first);
    bool known = false;
    for (py::handle f : fields) known = known || f.cast<std::string>() == name;
    if (!known) {
      throw py::type_error(what + ": unknown option '" + name + "'; the options are " + field_list());
    }
    py::object value = py::reinterpret_borrow<py::object>(item.second);
    py::object current = target.attr(name.c_str());
    if (py::isinstance<py::dict>(value) && py::hasattr(current, "_fields")) {
      // A nested struct: the getter returns a reference into `target`.
      apply_kwargs(current, value.cast<py::dict>(), what + "." + name);
      continue;
    }
    const py::object type = py::type::of(current);
    if (py::isinstance<py::str>(value) && py::hasattr(type, "__members__")) {
      const py::dict members = type.attr("__members__");
      if (!members.contains(value)) {
        std::string names;
        for (auto m : members) names += (names.empty() ? "" : ", ") + py::str(m.first).cast<std::string>();
        throw OptionsError(what + "." + name + ": '" + value.cast<std::string>() + "' is not one of " + names);
      }
      value = members[value];
    }
    try {
      target.attr(name.c_str()) = value;
    } catch (py::error_already_set& e) {
      if (!e.matches(PyExc_TypeError)) throw;
      throw py::type_error(what + "." + name + ": expected " +
                           py::str(type.attr("__name__")).cast<std::string>() + " (like " +
                           py::repr(current).cast<std::string>() + "), got " +
                           py::str(py::type::of(value).attr("__name__")).cast<std::string>() + " " +
                           py::repr(value).cast<std::string>());
    }
  }
}

Precision precision_from(const py::object& value) {
  if (value.is_none()) return kDefaultPrecision;
  if (py::isinstance<py::str>(value)) {
    Precision p = kDefaultPrecision;
    const std::string text = value.cast<std::string>();
    if (!parse_precision(text, &p)) throw OptionsError("precision: '" + text + "' is neither fp32 nor bf16");
    return p;
  }
  return value.cast<Precision>();
}

std::string path_from(const py::object& value) {
  py::object fs = py::module_::import("os").attr("fspath")(value);
  if (py::isinstance<py::bytes>(fs)) return fs.cast<std::string>();
  return py::str(fs).cast<std::string>();
}

}  // namespace spatialrel::python

PYBIND11_MODULE(_core, m) {
  using namespace spatialrel::python;
  m.doc() = "spatialrel's C++ library (see the package spatialrel for the documented API).";
  m.attr("__version__") = SPATIALREL_VERSION;
  bind_errors(m);
  py::enum_<spatialrel::Precision>(m, "Precision",
                                   "The network's arithmetic: fp32, or bf16 on the CPU's AMX tiles "
                                   "(fp32 where the CPU has none).")
      .value("fp32", spatialrel::Precision::kFp32)
      .value("bf16", spatialrel::Precision::kBf16);
  m.attr("DEFAULT_PRECISION") = py::cast(spatialrel::kDefaultPrecision);
  m.def(
      "kernel_isa",
      [](const py::object& precision) { return std::string(spatialrel::Network::kernel_isa(precision_from(precision))); },
      py::arg("precision") = py::none(),
      "The kernel set the network runs on for a precision (avx512, avx2, generic, amx-bf16).");
  m.def(
      "effective_precision",
      [](const py::object& precision) { return spatialrel::Network::effective_precision(precision_from(precision)); },
      py::arg("precision") = py::none(), "What a requested precision runs as on this machine.");
  bind_scene(m);
  bind_projection(m);
  bind_model(m);
  bind_relation(m);
  bind_imitation(m);
  bind_data(m);
}
