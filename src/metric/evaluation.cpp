#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include <Eigen/Eigenvalues>

#include "metric/embed_scenes.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/evaluation.hpp"

namespace spatialrel {

Eigen::MatrixXf metric::embed_scenes(const Network& network, const Projector& projector,
                                     const std::vector<Scene>& scenes, Precision precision) {
  const Eigen::Index chunk = 64, n = static_cast<Eigen::Index>(scenes.size());
  Eigen::MatrixXf e(network.architecture().embedding_size(), n);
  Eigen::MatrixXf images(network.architecture().input_size(), chunk);
  for (Eigen::Index b = 0; b < n; b += chunk) {
    const Eigen::Index m = std::min(chunk, n - b);
    const std::vector<Scene> part(scenes.begin() + b, scenes.begin() + b + m);
    projector.project_batch(part, images.data());
    e.middleCols(b, m) = network.embed(images.leftCols(m), precision);
  }
  return e;
}

namespace {

// Smallest angle (degrees) between z and the principal axes of a cloud.
double tilt_deg(const Eigen::Matrix3Xf& pts) {
  const Eigen::Vector3d mean = pts.cast<double>().rowwise().mean();
  const Eigen::Matrix3Xd centred = pts.cast<double>().colwise() - mean;
  const Eigen::Matrix3d cov = centred * centred.transpose() / std::max<double>(1, pts.cols());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  double best = 90;
  for (int k = 0; k < 3; ++k) {
    const double c = std::min(1.0, std::abs(es.eigenvectors().col(k).z()));
    best = std::min(best, std::acos(c) * 180.0 / M_PI);
  }
  return best;
}

}  // namespace

namespace {

// The kNN statistics of `queries` among `references`; with `paired`, query
// i and reference i are one scene and never neighbours of each other
// (neighbour_stats: the same points, a scene is not its own neighbour).
NeighbourStats knn_stats(const Eigen::MatrixXd& queries, const Eigen::MatrixXd& references,
                         const std::vector<int>& labels, int num_labels, const char* what) {
  const Eigen::Index n = queries.cols();
  if (static_cast<std::size_t>(n) != labels.size() || references.cols() != n) {
    throw OptionsError(std::string(what) + ": " + std::to_string(n) + " queries, " +
                       std::to_string(references.cols()) + " references but " + std::to_string(labels.size()) +
                       " labels");
  }
  if (queries.rows() != references.rows()) throw OptionsError(std::string(what) + ": queries and references differ in size");
  NeighbourStats s;
  s.scenes = static_cast<int>(n);
  s.confusion.assign(static_cast<std::size_t>(num_labels), std::vector<int>(num_labels, 0));
  if (n < 2) return s;
  const int k = static_cast<int>(std::min<Eigen::Index>(5, n - 1));
  const Eigen::VectorXd sq = queries.colwise().squaredNorm();
  const Eigen::VectorXd sr = references.colwise().squaredNorm();
  const Eigen::MatrixXd gram = queries.transpose() * references;
  int three = 0, five = 0;
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const int li = labels[static_cast<std::size_t>(i)];
    if (li < 0 || li >= num_labels) throw OptionsError(std::string("label out of range in ") + what);
    order.resize(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), Eigen::Index(0));
    auto dist = [&](Eigen::Index j) { return sq[i] + sr[j] - 2 * gram(i, j); };
    order.erase(order.begin() + i);
    std::partial_sort(order.begin(), order.begin() + k, order.end(),
                      [&](Eigen::Index a, Eigen::Index b) {
                        const double da = dist(a), db = dist(b);
                        return da != db ? da < db : a < b;
                      });
    std::vector<int> votes(static_cast<std::size_t>(num_labels), 0);
    int same = 0;
    for (int r = 0; r < k; ++r) {
      const int lj = labels[static_cast<std::size_t>(order[static_cast<std::size_t>(r)])];
      same += lj == li;
      ++votes[static_cast<std::size_t>(lj)];
    }
    three += same >= std::min(3, k);
    five += same >= k;
    // Majority; a tie goes to the label met first (the nearer neighbour).
    int predicted = labels[static_cast<std::size_t>(order[0])];
    for (int r = 0; r < k; ++r) {
      const int lj = labels[static_cast<std::size_t>(order[static_cast<std::size_t>(r)])];
      if (votes[static_cast<std::size_t>(lj)] > votes[static_cast<std::size_t>(predicted)]) predicted = lj;
    }
    ++s.confusion[static_cast<std::size_t>(li)][static_cast<std::size_t>(predicted)];
  }
  s.three_of_five = static_cast<double>(three) / static_cast<double>(n);
  s.five_of_five = static_cast<double>(five) / static_cast<double>(n);
  return s;
}

}  // namespace

NeighbourStats neighbour_stats(const Eigen::MatrixXd& points, const std::vector<int>& labels,
                               int num_labels) {
  return knn_stats(points, points, labels, num_labels, "neighbour_stats");
}

NeighbourStats neighbour_stats_against(const Eigen::MatrixXd& queries, const Eigen::MatrixXd& references,
                                       const std::vector<int>& labels, int num_labels) {
  return knn_stats(queries, references, labels, num_labels, "neighbour_stats_against");
}

std::vector<std::string> baseline_feature_names() {
  return {"horizontal offset / size", "vertical offset / size", "gap above / size",
          "gap below / size",         "overlap x",              "overlap y",
          "overlap z",                "larger tilt / 90 deg",   "smaller tilt / 90 deg"};
}

Eigen::VectorXd baseline_features(const Scene& scene) {
  Eigen::Vector3d lo[2], hi[2], c[2];
  double tilt[2];
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix3Xf w = scene.world_points(i);
    if (w.cols() == 0) throw DataError("baseline features: object " + std::to_string(i) + " is empty");
    lo[i] = w.rowwise().minCoeff().cast<double>();
    hi[i] = w.rowwise().maxCoeff().cast<double>();
    c[i] = w.cast<double>().rowwise().mean();
    tilt[i] = tilt_deg(w);
  }
  const double size = 0.5 * ((hi[0] - lo[0]).norm() + (hi[1] - lo[1]).norm()) + 1e-12;
  const Eigen::Vector3d d = c[1] - c[0];
  Eigen::VectorXd f(9);
  f[0] = d.head<2>().norm() / size;
  f[1] = std::abs(d.z()) / size;
  // Vertical gaps: how far the higher object's bottom is above the lower
  // object's top (negative when they overlap in z), order-free.
  const int upper = c[1].z() >= c[0].z() ? 1 : 0;
  f[2] = (lo[upper].z() - hi[1 - upper].z()) / size;
  f[3] = (lo[1 - upper].z() - hi[upper].z()) / size;
  for (int a = 0; a < 3; ++a) {
    const double overlap = std::min(hi[0][a], hi[1][a]) - std::max(lo[0][a], lo[1][a]);
    const double shorter = std::min(hi[0][a] - lo[0][a], hi[1][a] - lo[1][a]) + 1e-12;
    f[4 + a] = overlap / shorter;
  }
  f[7] = std::max(tilt[0], tilt[1]) / 90.0;
  f[8] = std::min(tilt[0], tilt[1]) / 90.0;
  return f;
}

SplitEvaluation evaluate_scenes(const Dataset& dataset, const std::vector<int>& test,
                                const Network& network, const Projector& projector,
                                Precision precision) {
  if (network.architecture().resolution != projector.resolution()) {
    throw OptionsError("the network takes " + std::to_string(network.architecture().resolution) +
                       " px views but the projection makes " +
                       std::to_string(projector.resolution()));
  }
  SplitEvaluation e;
  const Eigen::Index n = static_cast<Eigen::Index>(test.size());
  if (n < 2) throw DataError(dataset.root, "evaluation needs at least two test scenes");
  std::vector<Scene> scenes;
  scenes.reserve(test.size());
  Eigen::MatrixXd features(9, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const int i = test[static_cast<std::size_t>(k)];
    scenes.push_back(dataset.make_scene(static_cast<std::size_t>(i)));
    e.labels.push_back(dataset.scenes[static_cast<std::size_t>(i)].label);
    features.col(k) = baseline_features(scenes.back());
  }
  e.embeddings = metric::embed_scenes(network, projector, scenes, precision);
  const int labels = std::max(dataset.num_labels(),
                              *std::max_element(e.labels.begin(), e.labels.end()) + 1);
  e.learned = neighbour_stats(e.embeddings.cast<double>(), e.labels, labels);
  // The baseline's features have different units: standardise each.
  for (Eigen::Index r = 0; r < features.rows(); ++r) {
    const double mean = features.row(r).mean();
    const double sd = std::sqrt((features.row(r).array() - mean).square().mean());
    features.row(r) = (features.row(r).array() - mean) / (sd > 1e-12 ? sd : 1.0);
  }
  e.baseline = neighbour_stats(features, e.labels, labels);
  std::vector<int> roles;
  for (int i : test) {
    const DatasetScene& d = dataset.scenes[static_cast<std::size_t>(i)];
    e.has_roles = e.has_roles || d.base >= 0;
    roles.push_back(3 * d.label + d.base + 1);
  }
  if (e.has_roles) {
    e.learned_roles = neighbour_stats(e.embeddings.cast<double>(), roles, 3 * labels);
    e.baseline_roles = neighbour_stats(features, roles, 3 * labels);
  }
  double same = 0, diff = 0;
  long n_same = 0, n_diff = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const double d = network.normalized_distance(e.embeddings.col(i), e.embeddings.col(j));
      if (e.labels[static_cast<std::size_t>(i)] == e.labels[static_cast<std::size_t>(j)]) {
        same += d;
        ++n_same;
      } else {
        diff += d;
        ++n_diff;
      }
    }
  e.mean_similar = n_same ? same / n_same : 0;
  e.mean_dissimilar = n_diff ? diff / n_diff : 0;
  return e;
}

namespace {

// Each row of `features` standardised (the baseline's features have
// different units).
void standardise(Eigen::MatrixXd* features) {
  for (Eigen::Index r = 0; r < features->rows(); ++r) {
    const double mean = features->row(r).mean();
    const double sd = std::sqrt((features->row(r).array() - mean).square().mean());
    features->row(r) = (features->row(r).array() - mean) / (sd > 1e-12 ? sd : 1.0);
  }
}

}  // namespace

ViewEvaluation evaluate_views(const Dataset& dataset, const std::vector<int>& test, const ModelFile& model,
                              Precision precision) {
  const std::vector<int> viewed = dataset.scenes_with_views(test);
  ViewEvaluation e;
  e.scenes = static_cast<int>(viewed.size());
  e.without_view = static_cast<int>(test.size() - viewed.size());
  if (viewed.size() < 2) {
    throw DataError(dataset.root, "evaluation on views needs at least two test scenes with a view (" +
                                      std::to_string(viewed.size()) + " of " + std::to_string(test.size()) +
                                      " have one; views.tsv missing?)");
  }
  const Projector projector(model.projection);
  const Eigen::Index n = static_cast<Eigen::Index>(viewed.size());
  std::vector<Scene> complete, views;
  Eigen::MatrixXd fc(9, n), fv(9, n);
  std::vector<int> roles;
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::size_t i = static_cast<std::size_t>(viewed[static_cast<std::size_t>(k)]);
    complete.push_back(dataset.make_scene(i));
    views.push_back(dataset.make_view_scene(i));
    fc.col(k) = baseline_features(complete.back());
    fv.col(k) = baseline_features(views.back());
    const DatasetScene& d = dataset.scenes[i];
    e.labels.push_back(d.label);
    e.has_roles = e.has_roles || d.base >= 0;
    roles.push_back(3 * d.label + d.base + 1);
  }
  e.complete_embeddings = metric::embed_scenes(model.network, projector, complete, precision);
  e.view_embeddings = metric::embed_scenes(model.network, projector, views, precision);
  const int labels = std::max(dataset.num_labels(), *std::max_element(e.labels.begin(), e.labels.end()) + 1);
  const Eigen::MatrixXd c = e.complete_embeddings.cast<double>(), v = e.view_embeddings.cast<double>();
  e.complete = neighbour_stats(c, e.labels, labels);
  e.views = neighbour_stats(v, e.labels, labels);
  e.views_to_complete = neighbour_stats_against(v, c, e.labels, labels);
  standardise(&fc);
  standardise(&fv);
  e.baseline_complete = neighbour_stats(fc, e.labels, labels);
  e.baseline_views = neighbour_stats(fv, e.labels, labels);
  if (e.has_roles) e.views_roles = neighbour_stats(v, roles, 3 * labels);
  return e;
}

SplitEvaluation evaluate_scenes(const Dataset& dataset, const std::vector<int>& test,
                                const ModelFile& model, Precision precision) {
  return evaluate_scenes(dataset, test, model.network, Projector(model.projection), precision);
}

}  // namespace spatialrel
