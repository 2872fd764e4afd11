// The projection rho and its backward pass (projection.hpp).
//
// Images are (6, H, H) float32 arrays in the C++ layout (channel = 2 * view
// + object, rows, columns): the library's buffer is handed to numpy without
// a copy. Batches of scenes are projected in parallel without the GIL.
#include <string>
#include <vector>

#include "common.hpp"
#include "spatialrel/projection.hpp"

namespace spatialrel::python {

namespace {

// Collects the scenes of a Scene or a sequence of Scenes (borrowed: the
// Python objects outlive the call).
std::vector<const Scene*> scene_pointers(const py::handle& scenes, bool* single) {
  std::vector<const Scene*> out;
  if (py::isinstance<Scene>(scenes)) {
    *single = true;
    out.push_back(&scenes.cast<const Scene&>());
    return out;
  }
  *single = false;
  if (!py::isinstance<py::sequence>(scenes)) throw DataError("expected a Scene or a sequence of Scenes");
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(scenes);
  out.reserve(py::len(seq));
  for (std::size_t i = 0; i < py::len(seq); ++i) {
    py::object item = seq[i];
    if (!py::isinstance<Scene>(item)) {
      throw DataError("item " + std::to_string(i) + " of the scenes is a " +
                      py::str(py::type::of(item).attr("__name__")).cast<std::string>() + ", not a Scene");
    }
    out.push_back(&item.cast<const Scene&>());
  }
  return out;
}

py::array_t<float> project_array(const Projector& projector, const py::handle& scenes) {
  bool single = false;
  const std::vector<const Scene*> list = scene_pointers(scenes, &single);
  const py::ssize_t h = projector.resolution();
  std::vector<float> images(list.size() * projector.image_size());
  {
    py::gil_scoped_release release;
    project_scenes(projector, list, images.data());
  }
  if (single) return vector_to_array(std::move(images), {6, h, h});
  return vector_to_array(std::move(images), {static_cast<py::ssize_t>(list.size()), 6, h, h});
}

Eigen::Map<const Eigen::VectorXf> image_gradient(const py::array_t<float, py::array::c_style | py::array::forcecast>& g) {
  return Eigen::Map<const Eigen::VectorXf>(g.data(), g.size());
}

py::object gradient_to_python(ProjectionGradient&& g) {
  Eigen::Matrix<double, 3, 2> t;
  t << g.translation[0], g.translation[1];
  Eigen::Matrix<double, 4, 2> q;
  q << g.rotation[0], g.rotation[1];
  py::object types = py::module_::import("types");
  return types.attr("SimpleNamespace")(py::arg("translation") = columns_to_rows(Eigen::Matrix3Xd(t)),
                                       py::arg("rotation") = columns_to_rows(Eigen::Matrix4Xd(q)),
                                       py::arg("world_points") = columns_to_rows(std::move(g.world_points)));
}

}  // namespace

void project_scenes(const Projector& projector, const std::vector<const Scene*>& scenes, float* out) {
  // As Projector::project_batch (same schedule, same error), on borrowed
  // scenes: a std::vector<Scene> would copy every cloud.
  const long count = static_cast<long>(scenes.size());
  const std::size_t stride = projector.image_size();
  std::string first_error;
  long failed_scene = -1;
#pragma omp parallel for schedule(dynamic, 1)
  for (long k = 0; k < count; ++k) {
    try {
      projector.project_images(*scenes[static_cast<std::size_t>(k)], out + static_cast<std::size_t>(k) * stride);
    } catch (const std::exception& e) {
#pragma omp critical(spatialrel_python_project)
      if (failed_scene < 0 || k < failed_scene) {
        failed_scene = k;
        first_error = e.what();
      }
    }
  }
  if (failed_scene >= 0) {
    if (count == 1) throw DataError(first_error);
    throw DataError("scene " + std::to_string(failed_scene) + " of the batch: " + first_error);
  }
}

std::vector<const Scene*> borrow_scenes(const py::handle& scenes, bool* single) {
  return scene_pointers(scenes, single);
}

void bind_projection(py::module_& m) {
  py::enum_<GradientKernel>(m, "GradientKernel")
      .value("inverse_distance", GradientKernel::kInverseDistance)
      .value("sobel", GradientKernel::kSobel);
  {
    OptionsClass<ProjectionOptions> o(m, "ProjectionOptions",
                                      "The forward projection (resolution, depth bias, extent quantum) and "
                                      "its backward pass (gradient kernel, gain, normalisation).");
    o.def_field("resolution", &ProjectionOptions::resolution)
        .def_field("depth_bias", &ProjectionOptions::depth_bias)
        .def_field("extent_quantum", &ProjectionOptions::extent_quantum)
        .def_field("metric_span", &ProjectionOptions::metric_span)
        .def_field("gradient_kernel", &ProjectionOptions::gradient_kernel)
        .def_field("gradient_kernel_size", &ProjectionOptions::gradient_kernel_size)
        .def_field("empty_threshold", &ProjectionOptions::empty_threshold)
        .def_field("image_axis_gain", &ProjectionOptions::image_axis_gain)
        .def_field("differentiate_normalization", &ProjectionOptions::differentiate_normalization);
  }

  py::class_<Projection>(m, "Projection",
                         "A forward projection with the tape its backward pass needs (Projector.project).")
      .def_property_readonly("resolution", &Projection::resolution)
      .def_property_readonly(
          "images",
          [](py::object self) {
            const Projection& p = self.cast<const Projection&>();
            const py::ssize_t h = p.resolution();
            py::array_t<float> a({py::ssize_t{6}, h, h}, p.images().data(), self);
            a.attr("setflags")(py::arg("write") = false);
            return a;
          },
          "(6, H, H) float32, a read-only view")
      .def_property_readonly("scale", &Projection::scale, "The normalisation p' = scale * p + shift.")
      .def_property_readonly("shift", [](const Projection& p) -> Eigen::Vector3f { return p.shift(); })
      .def_property_readonly(
          "world_points", [](py::object self) { return cloud_view(self.cast<const Projection&>().world_points(), self); },
          "(N0 + N1, 3) float32, object 0 first")
      .def_property_readonly("object_sizes", [](const Projection& p) {
        return py::make_tuple(p.object_sizes()[0], p.object_sizes()[1]);
      })
      .def("__array__", [](py::object self, const py::args&, const py::kwargs&) { return self.attr("images"); });

  py::class_<Projector>(m, "Projector", "Projects scenes; stateless apart from its options, thread-safe.")
      .def(py::init([](const py::object& options, const py::kwargs& kwargs) {
             return Projector(options_from<ProjectionOptions>(options, kwargs, "Projector"));
           }),
           py::arg("options") = py::none(), "Keyword arguments set ProjectionOptions fields.")
      .def_property_readonly("options", &Projector::options)
      .def_property_readonly("resolution", &Projector::resolution)
      .def("project", [](const Projector& p, const Scene& s) {
             py::gil_scoped_release release;
             return p.project(s);
           },
           py::arg("scene"), "The forward pass with its tape: a Projection.")
      .def("project_images", &project_array, py::arg("scenes"),
           "(6, H, H) for a Scene, (N, 6, H, H) for a sequence (in parallel, without the GIL).")
      .def(
          "backward",
          [](const Projector& p, const Scene& s, const Projection& projection,
             const py::array_t<float, py::array::c_style | py::array::forcecast>& grad) {
            ProjectionGradient g;
            {
              py::gil_scoped_release release;
              g = p.backward(s, projection, image_gradient(grad));
            }
            return gradient_to_python(std::move(g));
          },
          py::arg("scene"), py::arg("projection"), py::arg("grad"),
          "dL/d(pose) from dL/d(images) (any shape with 6 H H values): an object with translation "
          "(2, 3) = dL/dt and rotation (2, 4) = dL/dq (w, x, y, z) per object, and world_points "
          "(N0 + N1, 3) = dL/d(points).");

  m.def(
      "project",
      [](const py::object& scenes, const py::object& options, bool tape, const py::kwargs& kwargs) -> py::object {
        const Projector projector(options_from<ProjectionOptions>(options, kwargs, "project"));
        if (tape) {
          const Scene& s = scenes.cast<const Scene&>();
          py::gil_scoped_release release;
          return py::cast(projector.project(s));
        }
        return project_array(projector, scenes);
      },
      py::arg("scenes"), py::arg("options") = py::none(), py::kw_only(), py::arg("tape") = false,
      "The three depth views of a scene as a (6, H, H) float32 array (channel = 2 * view + object), or "
      "(N, 6, H, H) for a sequence of scenes. Keyword arguments set ProjectionOptions fields "
      "(resolution=100, ...). tape=True returns the Projection that project_backward needs.");
  m.def(
      "project_backward",
      [](const Scene& s, const Projection& projection,
         const py::array_t<float, py::array::c_style | py::array::forcecast>& grad, const py::object& options,
         const py::kwargs& kwargs) {
        ProjectionOptions o;
        o.resolution = projection.resolution();
        const Projector projector(options_from<ProjectionOptions>(options.is_none() ? py::cast(o) : options,
                                                                  kwargs, "project_backward"));
        ProjectionGradient g;
        {
          py::gil_scoped_release release;
          g = projector.backward(s, projection, image_gradient(grad));
        }
        return gradient_to_python(std::move(g));
      },
      py::arg("scene"), py::arg("projection"), py::arg("grad"), py::arg("options") = py::none(),
      "The backward pass: dL/d(pose) of both objects from dL/d(images). `projection` comes from "
      "project(scene, tape=True) or Projector.project(scene); keyword arguments set the backward "
      "settings (gradient_kernel, gradient_kernel_size, image_axis_gain, differentiate_normalization). "
      "Returns an object with translation (2, 3), rotation (2, 4) and world_points (N0 + N1, 3).");
}

}  // namespace spatialrel::python
