// What the binding files share: numpy conversions, the mapping of keyword
// arguments onto the library's option structs, and the declarations of the
// per-area binding functions (one .cpp each).
#pragma once

#include <array>
#include <cstddef>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "spatialrel/error.hpp"
#include "spatialrel/network.hpp"
#include "spatialrel/projection.hpp"
#include "spatialrel/scene.hpp"

namespace py = pybind11;

namespace spatialrel::python {

// ------------------------------------------------------------------ numpy

// A numpy array that owns `object` (moved to the heap; freed with the array)
// and views `data` inside it with the given shape, C order. No copy.
template <typename T, typename Owner>
py::array_t<T> owning_array(Owner&& object, const T* (*data)(const Owner&),
                            std::vector<py::ssize_t> shape) {
  auto* heap = new Owner(std::forward<Owner>(object));
  py::capsule owner(heap, [](void* p) { delete static_cast<Owner*>(p); });
  return py::array_t<T>(std::move(shape), data(*heap), owner);
}

inline py::array_t<float> vector_to_array(std::vector<float>&& v, std::vector<py::ssize_t> shape) {
  return owning_array<float, std::vector<float>>(
      std::move(v), [](const std::vector<float>& o) { return o.data(); }, std::move(shape));
}

// A column-major Eigen matrix with one item per column (rows x cols) is, in
// memory, a C-ordered (cols, rows) array: returned as that, without a copy.
template <typename Matrix>
py::array_t<typename Matrix::Scalar> columns_to_rows(Matrix&& m) {
  using T = typename Matrix::Scalar;
  static_assert(!Matrix::IsRowMajor, "column-major matrices only");
  const py::ssize_t rows = m.rows(), cols = m.cols();
  return owning_array<T, Matrix>(
      std::move(m), [](const Matrix& o) -> const T* { return o.data(); }, {cols, rows});
}

// A read-only (N, 3) view of a 3 x N cloud that `base` keeps alive.
inline py::array_t<float> cloud_view(const Eigen::Matrix3Xf& points, py::handle base) {
  py::array_t<float> a({static_cast<py::ssize_t>(points.cols()), py::ssize_t{3}},
                       {static_cast<py::ssize_t>(3 * sizeof(float)), static_cast<py::ssize_t>(sizeof(float))},
                       points.data(), base);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

// (N, 3) real array -> 3 x N cloud: one copy (float32 C-ordered input is
// copied as a block; other dtypes and orders are converted by numpy first).
// Throws DataError naming `what` for another shape.
Eigen::Matrix3Xf cloud_from_array(const py::handle& array, const std::string& what);

// (N, 3) array of doubles -> 3 x N (meshes' vertices) and of ints (faces).
Eigen::Matrix3Xd matrix3xd_from_array(const py::handle& array, const std::string& what);
Eigen::Matrix3Xi matrix3xi_from_array(const py::handle& array, const std::string& what);

// ----------------------------------------------------------------- options

// Sets the attributes named by `kwargs` on `target`, a bound option struct
// (one that lists its fields in `_fields`): a dict for a nested struct is
// applied to it, a string for an enum field is looked up among the enum's
// names. An unknown name or an unusable value is a TypeError (ValueError for
// an unknown enum name) that names `what` and the field.
void apply_kwargs(py::object target, const py::dict& kwargs, const std::string& what);

// Throws OptionsError(why) unless options.IsValid(&why).
template <typename Options>
void validate(const Options& options) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
}

// The options of a call `f(..., options=None, **kwargs)`: a copy of
// `options` (or the defaults) with `kwargs` applied, validated.
template <typename Options>
Options options_from(const py::object& options, const py::dict& kwargs, const std::string& what) {
  if (options.is_none() && kwargs.empty()) {
    Options defaults;
    validate(defaults);
    return defaults;
  }
  if (!options.is_none() && !py::isinstance<Options>(options)) {
    throw py::type_error(what + ": options must be a " +
                         py::str(py::type::of<Options>().attr("__name__")).cast<std::string>() + ", not " +
                         py::str(py::type::of(options).attr("__name__")).cast<std::string>());
  }
  py::object o = options.is_none() ? py::cast(Options()) : py::cast(py::cast<Options>(options));
  apply_kwargs(o, kwargs, what);
  Options result = py::cast<Options>(o);
  validate(result);
  return result;
}

// Binds `Options` as a Python class: a keyword constructor, its fields
// (def_field), validate() raising OptionsError, is_valid() -> (bool, why),
// copy(), a repr listing every field, and the `_fields` tuple apply_kwargs
// uses.
template <typename Options>
class OptionsClass {
 public:
  OptionsClass(py::handle scope, const char* name, const char* doc) : cls_(scope, name, doc) {
    cls_.def(py::init([](const py::kwargs& kwargs) {
               py::object o = py::cast(Options());
               apply_kwargs(o, kwargs, py::str(py::type::of(o).attr("__name__")));
               return py::cast<Options>(o);
             }),
             "Every field may be given by name; the others keep the library's defaults.");
    cls_.def("validate", [](const Options& o) { validate(o); },
             "Raises OptionsError (a ValueError) with the C++ IsValid message unless valid.");
    cls_.def("is_valid", [](const Options& o) {
      std::string why;
      const bool ok = o.IsValid(&why);
      return py::make_tuple(ok, why);
    });
    cls_.def("copy", [](const Options& o) { return Options(o); });
    cls_.def("__copy__", [](const Options& o) { return Options(o); });
    cls_.def("__deepcopy__", [](const Options& o, py::handle) { return Options(o); });
    cls_.def("__repr__", [](py::object self) {
      std::string out = py::str(py::type::of(self).attr("__name__"));
      out += "(";
      bool first = true;
      for (py::handle name : py::tuple(self.attr("_fields"))) {
        if (!first) out += ", ";
        first = false;
        out += py::str(name).cast<std::string>() + "=" +
               py::repr(self.attr(name)).cast<std::string>();
      }
      return out + ")";
    });
  }
  template <typename Member>
  OptionsClass& def_field(const char* name, Member Options::*member, const char* doc = "") {
    cls_.def_readwrite(name, member, doc);
    fields_.push_back(name);
    return *this;
  }
  py::class_<Options>& cls() { return cls_; }
  ~OptionsClass() {
    py::tuple names(fields_.size());
    for (std::size_t i = 0; i < fields_.size(); ++i) names[i] = py::str(fields_[i]);
    cls_.attr("_fields") = names;
  }

 private:
  py::class_<Options> cls_;
  std::vector<const char*> fields_;
};

// None (the library's default), "fp32"/"bf16" or a Precision.
Precision precision_from(const py::object& value);

// A path argument: str or os.PathLike.
std::string path_from(const py::object& value);

// ------------------------------------------------------- shared helpers

// Two poses <-> a tuple of two Pose objects (a Pose or a 4 x 4 matrix each).
py::tuple poses_to_python(const std::array<Pose, 2>& poses);
std::array<Pose, 2> poses_from_python(const py::handle& poses);

// The scenes of a Scene (*single = true) or of a sequence of Scenes,
// borrowed from the Python objects (which outlive the call); DataError for
// anything else.
std::vector<const Scene*> borrow_scenes(const py::handle& scenes, bool* single);
// Projector::project_batch on borrowed scenes (no copy of the clouds): in
// parallel with OpenMP, the same schedule and error. Call without the GIL.
void project_scenes(const Projector& projector, const std::vector<const Scene*>& scenes, float* out);

// ---------------------------------------------------------- binding areas

void bind_errors(py::module_& m);
void bind_scene(py::module_& m);       // Pose, ObjectCloud, Scene, files, meshes
void bind_projection(py::module_& m);  // ProjectionOptions, Projector, project*
void bind_model(py::module_& m);       // Model: load, embed, distance
void bind_relation(py::module_& m);    // the oracle, plausibility, feasibility
void bind_imitation(py::module_& m);   // imitate and its summary
void bind_data(py::module_& m);        // synthetic datasets, datasets, kNN evaluation

}  // namespace spatialrel::python
