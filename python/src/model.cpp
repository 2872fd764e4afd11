// Model files and the metric (model_file.hpp, network.hpp, imitation.hpp's
// metric_distance): Model.load, embed, distance.
#include <string>

#include "common.hpp"
#include "model.hpp"
#include "spatialrel/imitation.hpp"

namespace spatialrel::python {

namespace {

std::string bundled_model_path() {
  return py::module_::import("spatialrel._paths").attr("bundled_model_path")().cast<std::string>();
}

// Embeddings (N, E) of an (N, 6, H, H) or (6, H, H) float32 image array, or
// of a Scene / sequence of Scenes projected with the model's settings.
py::array_t<float> embed(const Model& model, const py::object& input, const py::object& precision_arg) {
  const Precision precision = precision_from(precision_arg);
  const Network& network = model.file->network;
  const std::ptrdiff_t size = network.architecture().input_size();
  if (py::isinstance<py::array>(input)) {
    auto images = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(input);
    const py::ssize_t n = images.ndim() == 3 ? 1 : images.ndim() == 4 ? images.shape(0) : -1;
    if (n < 0 || images.size() != n * size) {
      const int h = network.architecture().resolution;
      throw DataError("embed: expected projections of shape (N, 6, " + std::to_string(h) + ", " +
                      std::to_string(h) + ") or (6, " + std::to_string(h) + ", " + std::to_string(h) +
                      ") for this model");
    }
    Eigen::MatrixXf e;
    {
      py::gil_scoped_release release;
      // C-ordered (N, 6, H, H) is the memory of the network's input_size x N
      // column-major batch: no copy.
      e = network.embed(Eigen::Map<const Eigen::MatrixXf>(images.data(), size, n), precision);
    }
    if (images.ndim() == 3) return vector_to_array(std::vector<float>(e.data(), e.data() + e.size()), {e.rows()});
    return columns_to_rows(std::move(e));
  }
  bool single = false;
  const std::vector<const Scene*> scenes = borrow_scenes(input, &single);
  Eigen::MatrixXf e;
  {
    py::gil_scoped_release release;
    const Projector projector(model.file->projection);
    Eigen::MatrixXf batch(size, static_cast<Eigen::Index>(scenes.size()));
    project_scenes(projector, scenes, batch.data());
    e = network.embed(batch, precision);
  }
  if (single) return vector_to_array(std::vector<float>(e.data(), e.data() + e.size()), {e.rows()});
  return columns_to_rows(std::move(e));
}

}  // namespace

void bind_model(py::module_& m) {
  py::class_<Model>(m, "Model",
                    "A trained metric network with its projection settings (a model file). Immutable; "
                    "safe to use from several threads at once.")
      .def_static(
          "load",
          [](const py::object& path) {
            Model model;
            model.path = path.is_none() ? bundled_model_path() : path_from(path);
            py::gil_scoped_release release;
            model.file = std::make_shared<const ModelFile>(load_model(model.path));
            return model;
          },
          py::arg("path") = py::none(),
          "Reads a model file; without a path the bundled model (data/models/default.srm).")
      .def_readonly("path", &Model::path)
      .def_property_readonly("resolution", [](const Model& m) { return m.file->network.architecture().resolution; })
      .def_property_readonly("embedding_size",
                             [](const Model& m) { return m.file->network.architecture().embedding_size(); })
      .def_property_readonly("parameter_count", [](const Model& m) { return m.file->network.parameter_count(); })
      .def_property_readonly("distance_mean", [](const Model& m) { return m.file->network.distance_mean(); },
                             "The moving mean of training distances that distance() divides by.")
      .def_property_readonly("projection", [](const Model& m) { return m.file->projection; },
                             "The ProjectionOptions the network was trained with (a copy).")
      .def_property_readonly("settings", [](const Model& m) { return m.file->settings; })
      .def_property_readonly("training",
                             [](const Model& m) {
                               py::dict d;
                               d["dataset"] = m.file->training.dataset;
                               d["iterations"] = m.file->training.iterations;
                               d["seed"] = m.file->training.seed;
                               return d;
                             })
      .def("describe", [](const Model& m) { return m.file->network.architecture().Describe(); },
           "The network's layers, one per line.")
      .def("embed", &embed, py::arg("scenes"), py::arg("precision") = py::none(),
           "Embeddings: (E,) float32 for a Scene, (N, E) for a sequence of Scenes (projected with the "
           "model's settings, in parallel) or for an (N, 6, H, H) array of projections. Runs without the GIL.")
      .def(
          "distance",
          [](const Model& m, const py::object& a, const py::object& b, const py::object& precision) {
            if (py::isinstance<Scene>(a) && py::isinstance<Scene>(b)) {
              const Scene& sa = a.cast<const Scene&>();
              const Scene& sb = b.cast<const Scene&>();
              const Precision p = precision_from(precision);
              py::gil_scoped_release release;
              return metric_distance(*m.file, sa, sb, p);
            }
            auto ea = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
            auto eb = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(b);
            const int size = m.file->network.architecture().embedding_size();
            if (!ea || !eb || ea.size() != size || eb.size() != size) {
              throw DataError("distance: expected two Scenes or two embeddings of " + std::to_string(size) +
                              " values");
            }
            return m.file->network.normalized_distance(Eigen::Map<const Eigen::VectorXf>(ea.data(), size),
                                                       Eigen::Map<const Eigen::VectorXf>(eb.data(), size));
          },
          py::arg("a"), py::arg("b"), py::arg("precision") = py::none(),
          "The normalised metric distance |G(a) - G(b)| / distance_mean (what imitate minimises), of two "
          "Scenes or of two embeddings.")
      .def("__repr__", [](const Model& m) {
        return "Model('" + m.path + "', " + std::to_string(m.file->network.architecture().resolution) + " px, " +
               std::to_string(m.file->network.architecture().embedding_size()) + "-d embedding)";
      });
}

}  // namespace spatialrel::python
