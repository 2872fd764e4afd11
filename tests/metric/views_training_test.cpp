// Single views in training (TrainingOptions::view_share) and kNN on views
// (evaluate_views, neighbour_stats_against): the mixing is deterministic
// for a seed and the thread count, a share of 0 feeds the scenes of a run
// without views, a share of 1 views every scene, and the other scenes of a
// step do not change with the share.
#include <omp.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "metric/tiny_dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/evaluation.hpp"
#include "spatialrel/training.hpp"

namespace spatialrel {
namespace {

using ::testing::HasSubstr;
using testing::box_surface;

// The tiny dataset with its boxes sampled every 3 mm (a camera at 0.8 m
// images about 2.8 mm per pixel): views hold fewer points than the clouds.
Dataset tiny_dataset() {
  Dataset d = testing::tiny_dataset();
  for (ObjectCloud& o : d.objects) {
    const Eigen::Vector3f lo = o.points.rowwise().minCoeff(), hi = o.points.rowwise().maxCoeff();
    o.points = box_surface(lo, hi, 0.003f);
  }
  return d;
}

TrainingOptions view_options(double share) {
  TrainingOptions o;
  o.batch_triplets = 6;
  o.projection.resolution = 32;
  o.seed = 4;
  // Randomised negatives may leave the camera's field: none here, so that
  // every scene drawn can be viewed.
  o.augmentation.random_negative_probability = 0.0;
  o.view_share = share;
  o.views.camera.noise = DepthNoise::None();
  return o;
}

// Of the six faces of a box (the axis-aligned bounds of `box`, its
// complete cloud), how many hold more than 8 % of `points` (object frame;
// a splat at a silhouette reaches a little past the face's edge).
int faces_shown(const Eigen::Matrix3Xf& box, const Eigen::Matrix3Xf& points) {
  const Eigen::Vector3f lo = box.rowwise().minCoeff(), hi = box.rowwise().maxCoeff();
  int count[6] = {0, 0, 0, 0, 0, 0};
  for (Eigen::Index j = 0; j < points.cols(); ++j) {
    int best = 0;
    float nearest = 1e9f;
    for (int a = 0; a < 3; ++a) {
      const float d[2] = {std::abs(points(a, j) - lo[a]), std::abs(points(a, j) - hi[a])};
      for (int side = 0; side < 2; ++side) {
        if (d[side] < nearest) {
          nearest = d[side];
          best = 2 * a + side;
        }
      }
    }
    ++count[best];
  }
  int shown = 0;
  for (int c : count) shown += c > 0.08 * static_cast<double>(points.cols());
  return shown;
}

bool same_points(const Scene& a, const Scene& b) {
  return a.objects[0].points == b.objects[0].points && a.objects[1].points == b.objects[1].points &&
         a.poses == b.poses;
}

TEST(TrainingViews, ShareZeroFeedsTheScenesOfARunWithoutViews) {
  const Dataset d = tiny_dataset();
  TrainingOptions plain = view_options(0.0);
  plain.views = TrainingOptions{}.views;
  TrainingOptions zero = view_options(0.0);
  zero.views.camera.min_distance = zero.views.camera.max_distance = 0.9;  // ignored at share 0
  std::vector<bool> viewed;
  std::vector<int> la, lb;
  const std::vector<Scene> a = sample_triplets(d, d.splits[0].train, plain, 3, &la);
  const std::vector<Scene> b = sample_triplets(d, d.splits[0].train, zero, 3, &lb, &viewed);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(la, lb);
  for (std::size_t c = 0; c < a.size(); ++c) {
    EXPECT_TRUE(same_points(a[c], b[c])) << c;
    EXPECT_FALSE(viewed[c]);
    // Complete: the dataset object's own cloud.
    for (const ObjectCloud& o : d.objects) {
      if (o.name == b[c].objects[0].name) EXPECT_EQ(b[c].objects[0].size(), o.size());
    }
  }
}

TEST(TrainingViews, ShareOneViewsEverySceneInItsPoses) {
  const Dataset d = tiny_dataset();
  std::vector<bool> viewed;
  std::vector<int> labels_complete, labels_viewed;
  const std::vector<Scene> complete = sample_triplets(d, d.splits[0].train, view_options(0.0), 3, &labels_complete);
  const std::vector<Scene> views = sample_triplets(d, d.splits[0].train, view_options(1.0), 3, &labels_viewed, &viewed);
  ASSERT_EQ(complete.size(), views.size());
  EXPECT_EQ(labels_complete, labels_viewed);
  for (std::size_t c = 0; c < views.size(); ++c) {
    EXPECT_TRUE(viewed[c]) << c;
    EXPECT_EQ(views[c].poses, complete[c].poses);
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(views[c].objects[k].name, complete[c].objects[k].name);
      EXPECT_GE(views[c].objects[k].size(), 50);
      // A box seen from one point shows at most three of its six faces.
      EXPECT_EQ(faces_shown(complete[c].objects[k].points, complete[c].objects[k].points), 6);
      EXPECT_LE(faces_shown(complete[c].objects[k].points, views[c].objects[k].points), 3) << c << " " << k;
      EXPECT_LT(views[c].objects[k].size(), complete[c].objects[k].size() * 2 / 3) << c << " " << k;
    }
  }
}

TEST(TrainingViews, MixingIsDeterministicForASeedAndTheThreadsAndLeavesTheOtherScenes) {
  const Dataset d = tiny_dataset();
  const TrainingOptions half = view_options(0.5);
  std::vector<bool> v1, v2, v3;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const std::vector<Scene> a = sample_triplets(d, d.splits[0].train, half, 5, nullptr, &v1);
  omp_set_num_threads(std::max(2, threads));
  const std::vector<Scene> b = sample_triplets(d, d.splits[0].train, half, 5, nullptr, &v2);
  omp_set_num_threads(threads);
  ASSERT_EQ(v1, v2);
  int count = 0;
  for (std::size_t c = 0; c < a.size(); ++c) {
    EXPECT_TRUE(same_points(a[c], b[c])) << c;
    count += v1[c];
  }
  EXPECT_GT(count, 0);
  EXPECT_LT(count, static_cast<int>(a.size()));
  // The scenes not viewed are those of share 0, the viewed ones differ.
  const std::vector<Scene> complete = sample_triplets(d, d.splits[0].train, view_options(0.0), 5);
  for (std::size_t c = 0; c < a.size(); ++c) {
    EXPECT_EQ(same_points(a[c], complete[c]), !v1[c]) << c;
  }
  // Another step draws other cameras and other choices.
  const std::vector<Scene> next = sample_triplets(d, d.splits[0].train, half, 6, nullptr, &v3);
  EXPECT_NE(v1, v3);
}

TEST(TrainingViews, BadSharesAndCamerasAreRefused) {
  TrainingOptions o = view_options(1.5);
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("view_share"));
  o = view_options(0.5);
  o.views.camera.min_elevation_deg = -5;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("views: camera: elevation"));
  o.view_share = 0.0;  // the camera is not used
  EXPECT_TRUE(o.IsValid(&why)) << why;
}

// ------------------------------------------------------------ kNN on views

TEST(NeighbourStatsAgainst, AScenesOwnOtherViewIsNotItsNeighbour) {
  // References equal to the queries: against them, each query's nearest is
  // itself unless excluded, so the result must be neighbour_stats'.
  Eigen::MatrixXd p(1, 10);
  std::vector<int> labels;
  for (int i = 0; i < 10; ++i) {
    p(0, i) = i;
    labels.push_back(i < 4 ? 0 : 1);
  }
  const NeighbourStats a = neighbour_stats_against(p, p, labels, 2);
  EXPECT_DOUBLE_EQ(a.three_of_five, 0.9);
  EXPECT_DOUBLE_EQ(a.five_of_five, 0.3);
  // Queries of label 0 at the references of label 1 and the other way:
  // every neighbour has the other label.
  Eigen::MatrixXd q(1, 10), r(1, 10);
  for (int i = 0; i < 10; ++i) {
    r(0, i) = i < 5 ? 0.01 * i : 10 + 0.01 * i;
    q(0, i) = i < 5 ? 10 + 0.01 * i : 0.01 * i;
    labels[static_cast<std::size_t>(i)] = i < 5 ? 0 : 1;
  }
  const NeighbourStats b = neighbour_stats_against(q, r, labels, 2);
  EXPECT_DOUBLE_EQ(b.three_of_five, 0.0);
  EXPECT_THROW(neighbour_stats_against(q, r.leftCols(9), labels, 2), OptionsError);
}

TEST(EvaluateViews, ReportsCompleteAndViewedFiguresForTheScenesWithAView) {
  Dataset d = tiny_dataset();
  ViewOptions v;
  v.camera.noise = DepthNoise::None();
  std::vector<int> all;
  for (std::size_t i = 0; i < d.scenes.size(); ++i) {
    all.push_back(static_cast<int>(i));
    if (i == 5) continue;  // one scene without a view
    SceneView view;
    ASSERT_GT(render_scene_view(d.make_scene(i), v, 40 + i, &view), 0);
    d.scenes[i].view = static_cast<int>(d.views.size());
    d.views.push_back(view);
  }
  NetworkArchitecture a;
  a.resolution = 32;
  a.view_layers = {LayerSpec::Conv(4, 5), LayerSpec::Elu(), LayerSpec::MaxPool(), LayerSpec::Conv(4, 3),
                   LayerSpec::Elu(), LayerSpec::MaxPool()};
  a.fusion_layers = {LayerSpec::Dense(8), LayerSpec::Elu()};
  TrainingOptions o;
  o.projection.resolution = 32;
  const ModelFile model = make_training_model(o, a);
  const ViewEvaluation e = evaluate_views(d, all, model, Precision::kFp32);
  EXPECT_EQ(e.scenes, 15);
  EXPECT_EQ(e.without_view, 1);
  EXPECT_EQ(e.complete.scenes, 15);
  EXPECT_EQ(e.views.scenes, 15);
  EXPECT_EQ(e.views_to_complete.scenes, 15);
  EXPECT_EQ(e.view_embeddings.cols(), 15);
  // The complete figure is evaluate_scenes' on the same scenes.
  std::vector<int> with_view = d.scenes_with_views(all);
  const SplitEvaluation s = evaluate_scenes(d, with_view, model, Precision::kFp32);
  EXPECT_DOUBLE_EQ(e.complete.three_of_five, s.learned.three_of_five);
  EXPECT_TRUE(e.complete_embeddings.isApprox(s.embeddings));
  // Views are other clouds, so other embeddings.
  EXPECT_FALSE(e.view_embeddings.isApprox(e.complete_embeddings, 1e-3f));
  // Fewer than two scenes with a view: a clear error.
  EXPECT_THROW(
      {
        try {
          evaluate_views(d, {5, 0}, model, Precision::kFp32);
        } catch (const DataError& err) {
          EXPECT_THAT(err.what(), HasSubstr("at least two test scenes with a view"));
          throw;
        }
      },
      DataError);
}

}  // namespace
}  // namespace spatialrel
