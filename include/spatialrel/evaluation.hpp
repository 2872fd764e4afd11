// Evaluating a metric the way Table I of the paper does (docs/method.md §9): for each
// test scene its k nearest test scenes in the metric; "x-out-of-k" is the
// share of test scenes with at least x neighbours of their own label. A
// hand-made geometric baseline is measured on the same scenes.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/dataset.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/network.hpp"
#include "spatialrel/projection.hpp"

namespace spatialrel {

struct NeighbourStats {
  int scenes = 0;
  double three_of_five = 0;  // share with >= 3 same-label among the 5 nearest
  double five_of_five = 0;   // all 5
  // confusion[true][predicted], predicted = majority label of the 5 nearest
  // (ties: the label of the nearer neighbour).
  std::vector<std::vector<int>> confusion;
};

// kNN statistics of points (one column per scene) with `labels` (0..L-1),
// Euclidean distance, k = 5 (fewer when there are not enough scenes).
NeighbourStats neighbour_stats(const Eigen::MatrixXd& points, const std::vector<int>& labels,
                               int num_labels);
// The same for `queries` among `references` (one column per scene each):
// the k nearest references of every query. Query i and reference i are the
// same scene (seen otherwise) and so never neighbours of each other; the
// two sets must have the same size.
NeighbourStats neighbour_stats_against(const Eigen::MatrixXd& queries, const Eigen::MatrixXd& references,
                                       const std::vector<int>& labels, int num_labels);

// Hand-made features of a scene's relation, invariant to the object order
// and to rotations about z (up to the axis-aligned box overlaps):
// horizontal and vertical centroid offset in units of the objects' size,
// the gaps between the objects' vertical extents, the overlaps of their
// bounding boxes per axis, and the tilt of each object's principal axes.
Eigen::VectorXd baseline_features(const Scene& scene);
// Names of the entries of baseline_features, in order.
std::vector<std::string> baseline_feature_names();

struct SplitEvaluation {
  int split = 0;
  NeighbourStats learned;
  NeighbourStats baseline;
  // Mean embedding distance between test scenes of the same label and of
  // different labels, divided by the network's moving mean.
  double mean_similar = 0;
  double mean_dissimilar = 0;
  Eigen::MatrixXf embeddings;  // of the test scenes, in `test` order
  std::vector<int> labels;
  // When the dataset names base objects (DatasetScene::base): the same
  // statistics where a neighbour counts only with the same relation and the
  // same base (3 * label + base + 1 as the class; the confusion table is of
  // those classes). The scenes are taken in the dataset's object order.
  bool has_roles = false;
  NeighbourStats learned_roles;
  NeighbourStats baseline_roles;
};

// Embeds the scenes `test` of `dataset` (no augmentation) in `precision`
// and evaluates the learned metric and the baseline on them.
SplitEvaluation evaluate_scenes(const Dataset& dataset, const std::vector<int>& test,
                                const Network& network, const Projector& projector,
                                Precision precision = kDefaultPrecision);
// The same with the model's own projection settings (ModelFile::projection),
// the way a model is meant to be evaluated.
SplitEvaluation evaluate_scenes(const Dataset& dataset, const std::vector<int>& test,
                                const ModelFile& model, Precision precision = kDefaultPrecision);

// kNN on single views (dataset.hpp, Dataset::views): the test scenes that
// have a view, each embedded complete and as its camera saw it.
struct ViewEvaluation {
  int scenes = 0;        // test scenes with a view
  int without_view = 0;  // test scenes without one (left out)
  NeighbourStats complete;           // complete scenes among complete scenes
  NeighbourStats views;              // views among views
  NeighbourStats views_to_complete;  // views among the complete scenes (the query's own excluded)
  NeighbourStats baseline_complete;  // the hand-made baseline, complete among complete
  NeighbourStats baseline_views;     // and views among views
  // With base objects (as SplitEvaluation): views among views by relation and base.
  bool has_roles = false;
  NeighbourStats views_roles;
  Eigen::MatrixXf complete_embeddings, view_embeddings;  // in the order of `labels`
  std::vector<int> labels;
};

// Embeds the scenes `test` of `dataset` that have a view, complete and
// viewed, with the model's own projection. Throws DataError when fewer than
// two of them have a view.
ViewEvaluation evaluate_views(const Dataset& dataset, const std::vector<int>& test, const ModelFile& model,
                              Precision precision = kDefaultPrecision);

}  // namespace spatialrel
