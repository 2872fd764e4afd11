// Datasets: the synthetic generator (synth.hpp), the Freiburg-layout reader
// (dataset.hpp) and the kNN evaluation of Table I (evaluation.hpp).
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "common.hpp"
#include "model.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/evaluation.hpp"
#include "spatialrel/synth.hpp"

namespace spatialrel::python {

namespace {

std::vector<int> int_list(const py::handle& v, const char* what) {
  try {
    return v.cast<std::vector<int>>();
  } catch (const py::cast_error&) {
    auto a = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(v);
    if (!a || a.ndim() != 1) throw DataError(std::string(what) + ": expected a sequence of integers");
    return std::vector<int>(a.data(), a.data() + a.size());
  }
}

// The splits a dataset has of one kind: k for split1 .. splitk, each with
// its _train.txt and _test.txt (load_dataset reads split1 .. splitN, so the
// count stops at the first missing one); 0 without the kind's folder.
int splits_present(const std::string& root, SplitKind kind) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(root) / split_folder(kind);
  std::error_code ec;
  int k = 0;
  while (k < 1000) {
    const std::string stem = "split" + std::to_string(k + 1) + "_";
    if (!fs::is_regular_file(folder / (stem + "train.txt"), ec) ||
        !fs::is_regular_file(folder / (stem + "test.txt"), ec)) {
      break;
    }
    ++k;
  }
  return k;
}

}  // namespace

void bind_data(py::module_& m) {
  // --------------------------------------------------------- the generator
  {
    OptionsClass<SynthOptions> o(m, "SynthOptions", "The procedural household-scene generator (synth.hpp).");
    py::enum_<SynthOptions::FeasibilityCheck>(o.cls(), "Feasibility")
        .value("off", SynthOptions::FeasibilityCheck::kOff)
        .value("report", SynthOptions::FeasibilityCheck::kReport)
        .value("require", SynthOptions::FeasibilityCheck::kRequire);
    o.def_field("seed", &SynthOptions::seed)
        .def_field("num_scenes", &SynthOptions::num_scenes)
        .def_field("num_splits", &SynthOptions::num_splits)
        .def_field("test_share", &SynthOptions::test_share)
        .def_field("held_out_object_share", &SynthOptions::held_out_object_share)
        .def_field("min_object_disjoint_test_scenes", &SynthOptions::min_object_disjoint_test_scenes)
        .def_field("point_spacing", &SynthOptions::point_spacing)
        .def_field("max_points_per_object", &SynthOptions::max_points_per_object)
        .def_field("max_attempts_per_scene", &SynthOptions::max_attempts_per_scene)
        .def_field("write_examples", &SynthOptions::write_examples)
        .def_field("feasibility", &SynthOptions::feasibility);
  }

  py::class_<SynthSummary>(m, "SynthSummary")
      .def_readonly("num_objects", &SynthSummary::num_objects)
      .def_readonly("num_scenes", &SynthSummary::num_scenes)
      .def_readonly("scenes_per_label", &SynthSummary::scenes_per_label)
      .def_readonly("label_names", &SynthSummary::label_names)
      .def_readonly("total_points", &SynthSummary::total_points)
      .def_readonly("min_points_per_object", &SynthSummary::min_points_per_object)
      .def_readonly("max_points_per_object", &SynthSummary::max_points_per_object)
      .def_readonly("placement_attempts", &SynthSummary::placement_attempts)
      .def_readonly("seconds", &SynthSummary::seconds)
      .def_readonly("object_disjoint_min_class_test_scenes", &SynthSummary::object_disjoint_min_class_test_scenes)
      .def_readonly("feasible_per_label", &SynthSummary::feasible_per_label)
      .def_readonly("infeasible_placements", &SynthSummary::infeasible_placements)
      .def("brief_report", &SynthSummary::BriefReport)
      .def("__repr__", [](const SynthSummary& s) { return "<SynthSummary: " + s.BriefReport() + ">"; });

  m.def(
      "generate_dataset",
      [](const py::object& out_dir, const py::object& options, const py::kwargs& kwargs) {
        const SynthOptions o = options_from<SynthOptions>(options, kwargs, "generate_dataset");
        const std::string dir = path_from(out_dir);
        py::gil_scoped_release release;
        return generate_dataset(dir, o);
      },
      py::arg("out_dir"), py::arg("options") = py::none(),
      "Writes a generated dataset (the Freiburg layout) into out_dir; runs without the GIL. Keyword "
      "arguments set SynthOptions fields (seed, num_scenes, num_splits, ...).");

  // -------------------------------------------------------------- datasets
  py::enum_<SplitKind>(m, "SplitKind")
      .value("random", SplitKind::kRandom)
      .value("object_disjoint", SplitKind::kObjectDisjoint);
  {
    OptionsClass<DatasetLoadOptions> o(m, "DatasetLoadOptions", "What load_dataset reads.");
    o.def_field("splits", &DatasetLoadOptions::splits)
        .def_field("num_splits", &DatasetLoadOptions::num_splits)
        .def_field("load_clouds", &DatasetLoadOptions::load_clouds)
        .def_field("max_points_per_object", &DatasetLoadOptions::max_points_per_object);
  }
  py::class_<DatasetScene>(m, "DatasetScene")
      .def_readonly("name", &DatasetScene::name)
      .def_property_readonly("object_names", [](const DatasetScene& s) { return py::make_tuple(s.object_names[0], s.object_names[1]); })
      .def_property_readonly("object_ids", [](const DatasetScene& s) { return py::make_tuple(s.object_ids[0], s.object_ids[1]); })
      .def_property_readonly("poses", [](const DatasetScene& s) { return poses_to_python(s.poses); })
      .def_readonly("label", &DatasetScene::label)
      .def_readonly("base", &DatasetScene::base)
      .def("__repr__", [](const DatasetScene& s) { return "<DatasetScene " + s.name + " label " + std::to_string(s.label) + ">"; });
  py::class_<DatasetSplit>(m, "DatasetSplit")
      .def_readonly("train", &DatasetSplit::train)
      .def_readonly("test", &DatasetSplit::test);
  py::class_<Dataset, std::shared_ptr<Dataset>>(m, "Dataset", "A dataset in the Freiburg layout (load_dataset).")
      .def_readonly("root", &Dataset::root)
      .def_property_readonly("objects",
                             [](py::object self) {
                               Dataset& d = self.cast<Dataset&>();
                               py::list out;
                               for (ObjectCloud& o : d.objects) out.append(py::cast(&o, py::return_value_policy::reference_internal, self));
                               return out;
                             })
      .def_readonly("object_paths", &Dataset::object_paths)
      .def_readonly("object_spacings", &Dataset::object_spacings)
      .def_readonly("scenes", &Dataset::scenes)
      .def_readonly("label_names", &Dataset::label_names)
      .def_readonly("splits", &Dataset::splits)
      .def_readonly("warnings", &Dataset::warnings)
      .def_property_readonly("num_labels", &Dataset::num_labels)
      .def("label_counts", &Dataset::label_counts)
      .def("object_index", &Dataset::object_index, py::arg("name"))
      .def("scene_index", &Dataset::scene_index, py::arg("name"))
      .def("make_scene", [](const Dataset& d, std::size_t i) {
             if (i >= d.scenes.size()) throw DataError("scene index " + std::to_string(i) + " of " + std::to_string(d.scenes.size()));
             return d.make_scene(i);
           }, py::arg("i"), "Scene i: its two objects in their poses.")
      .def("__len__", [](const Dataset& d) { return d.scenes.size(); })
      .def("__repr__", [](const Dataset& d) {
        return "<Dataset " + d.root + ": " + std::to_string(d.scenes.size()) + " scenes, " +
               std::to_string(d.objects.size()) + " objects, " + std::to_string(d.splits.size()) + " splits>";
      });
  m.def(
      "load_dataset",
      [](const py::object& root, const py::object& options, const py::kwargs& kwargs) {
        DatasetLoadOptions o = options_from<DatasetLoadOptions>(options, kwargs, "load_dataset");
        const std::string r = path_from(root);
        // Not told how many: the splits the dataset has (spatialrel_synth
        // --splits K writes K; the Freiburg set has 15).
        const bool count_splits = options.is_none() && !kwargs.contains("num_splits");
        std::shared_ptr<Dataset> d;
        {
          py::gil_scoped_release release;
          if (count_splits) o.num_splits = splits_present(r, o.splits);
          d = std::make_shared<Dataset>(load_dataset(r, o));
        }
        return d;
      },
      py::arg("root"), py::arg("options") = py::none(),
      "Reads a dataset (objects, labels.tsv, scenes.txt, splits). Keyword arguments set "
      "DatasetLoadOptions fields (splits='random'|'object_disjoint', num_splits, load_clouds, ...). "
      "Without num_splits (and without options) it reads the splits the dataset has: split1 .. splitK "
      "of the kind asked for, each with its train and test list (none without the kind's folder).");
  m.def(
      "merge_datasets",
      [](const std::vector<std::shared_ptr<Dataset>>& parts) {
        std::vector<Dataset> copies;
        for (const auto& p : parts) {
          if (!p) throw OptionsError("merge_datasets: None among the datasets");
          copies.push_back(*p);
        }
        std::shared_ptr<Dataset> d;
        {
          py::gil_scoped_release release;
          d = std::make_shared<Dataset>(merge_datasets(std::move(copies)));
        }
        return d;
      },
      py::arg("datasets"),
      "One dataset of the given ones' scenes, in their order, and all their objects (sorted by name); no "
      "splits. The datasets are left as they are. DataError names a dataset whose object names or label "
      "names clash with an earlier one's.");

  // ------------------------------------------------------------ evaluation
  py::class_<NeighbourStats>(m, "NeighbourStats", "kNN statistics (k = 5) of Table I.")
      .def_readonly("scenes", &NeighbourStats::scenes)
      .def_readonly("three_of_five", &NeighbourStats::three_of_five)
      .def_readonly("five_of_five", &NeighbourStats::five_of_five)
      .def_property_readonly("confusion", [](const NeighbourStats& s) {
        const py::ssize_t n = static_cast<py::ssize_t>(s.confusion.size());
        py::array_t<int> a({n, n});
        for (py::ssize_t i = 0; i < n; ++i)
          for (py::ssize_t j = 0; j < n; ++j) a.mutable_at(i, j) = s.confusion[i][static_cast<std::size_t>(j)];
        return a;
      }, "confusion[true, predicted] (int array)")
      .def("__repr__", [](const NeighbourStats& s) {
        return "<NeighbourStats " + std::to_string(s.scenes) + " scenes: 3-of-5 " + std::to_string(s.three_of_five) +
               ", 5-of-5 " + std::to_string(s.five_of_five) + ">";
      });
  py::class_<SplitEvaluation>(m, "SplitEvaluation")
      .def_readonly("split", &SplitEvaluation::split)
      .def_readonly("learned", &SplitEvaluation::learned)
      .def_readonly("baseline", &SplitEvaluation::baseline)
      .def_readonly("mean_similar", &SplitEvaluation::mean_similar)
      .def_readonly("mean_dissimilar", &SplitEvaluation::mean_dissimilar)
      .def_property_readonly("embeddings", [](const SplitEvaluation& e) { return columns_to_rows(Eigen::MatrixXf(e.embeddings)); },
                             "(N, E) float32, in the order of the test scenes")
      .def_readonly("labels", &SplitEvaluation::labels)
      .def_readonly("has_roles", &SplitEvaluation::has_roles,
                    "The dataset names base objects: learned_roles and baseline_roles count a neighbour "
                    "only with the same relation and base.")
      .def_readonly("learned_roles", &SplitEvaluation::learned_roles)
      .def_readonly("baseline_roles", &SplitEvaluation::baseline_roles);

  m.def(
      "neighbour_stats",
      [](const py::object& points, const py::object& labels, int num_labels) {
        auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
        if (!a || a.ndim() != 2) throw DataError("neighbour_stats: points must be an (N, D) array");
        const std::vector<int> l = int_list(labels, "neighbour_stats: labels");
        if (static_cast<py::ssize_t>(l.size()) != a.shape(0)) {
          throw DataError("neighbour_stats: " + std::to_string(a.shape(0)) + " points but " +
                          std::to_string(l.size()) + " labels");
        }
        for (int v : l) {
          if (v < 0 || v >= num_labels) {
            throw DataError("neighbour_stats: label " + std::to_string(v) + " outside 0.." + std::to_string(num_labels - 1));
          }
        }
        // C-ordered (N, D) is the memory of a column-major D x N matrix.
        const Eigen::MatrixXd columns = Eigen::Map<const Eigen::MatrixXd>(a.data(), a.shape(1), a.shape(0));
        py::gil_scoped_release release;
        return neighbour_stats(columns, l, num_labels);
      },
      py::arg("points"), py::arg("labels"), py::arg("num_labels"),
      "kNN statistics of (N, D) points with a label 0..num_labels-1 each (Euclidean, k = 5).");
  m.def("baseline_features", [](const Scene& s) { Eigen::VectorXd f = baseline_features(s); return std::vector<double>(f.data(), f.data() + f.size()); },
        py::arg("scene"), "The hand-made baseline's features of a scene (names: baseline_feature_names()).");
  m.def("baseline_feature_names", &baseline_feature_names);
  m.def(
      "evaluate_scenes",
      [](const Dataset& dataset, const py::object& test, const Model& model, const py::object& precision) {
        const std::vector<int> t = int_list(test, "evaluate_scenes: test");
        for (int i : t) {
          if (i < 0 || i >= static_cast<int>(dataset.scenes.size())) {
            throw DataError("evaluate_scenes: scene index " + std::to_string(i) + " of " + std::to_string(dataset.scenes.size()));
          }
        }
        const Precision p = precision_from(precision);
        py::gil_scoped_release release;
        return evaluate_scenes(dataset, t, *model.file, p);
      },
      py::arg("dataset"), py::arg("test"), py::arg("model"), py::arg("precision") = py::none(),
      "Embeds the scenes `test` (indices) of a dataset with the model's projection and evaluates the "
      "learned metric and the baseline on them (Table I); runs without the GIL.");
}

}  // namespace spatialrel::python
