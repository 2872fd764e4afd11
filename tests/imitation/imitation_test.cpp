// The imitator (include/spatialrel/imitation.hpp): the quality of the
// gradient it follows, the cost's gradient against finite differences of the
// distance, a short imitation with the bundled model, its options and
// freedoms.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "imitation/metric_cost.hpp"
#include "imitation/box_scenes.hpp"
#include "imitation/bundled_scenes.hpp"
#include "projection/projection_test_util.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/relation.hpp"
#include "support/fixtures.hpp"

namespace spatialrel {
namespace {

using testing::box_surface;
using testing::inside;
using testing::side_by_side;
using testing::stacked;
using testing::bundled_model;
using testing::bundled_pair;
using testing::imitation_projector;
using testing::scene_from_world;

double cosine(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const double n = a.norm() * b.norm();
  return n > 0 ? a.dot(b) / n : 0.0;
}

// With L = |P(s) - P(s with object 1 moved by 3 px)|^2, the descent direction
// of object 1's translation must point along the move: mean cosine over the
// three axes and both signs >= 0.95 for every kind of scene, none below 0.6.
TEST(ImitationGradient, DefaultSettingsPointAlongAKnownMove) {
  const Projector projector = imitation_projector();
  double sum = 0, worst = 1;
  int n = 0;
  for (const auto& [name, scene] :
       {std::pair{"side by side", side_by_side()}, std::pair{"stacked", stacked()},
        std::pair{"inside", inside()}}) {
    const Projection p = projector.project(scene);
    const double pixel = 1.0 / p.scale();
    for (int axis = 0; axis < 3; ++axis) {
      for (double sign : {1.0, -1.0}) {
        Scene target = scene;
        const Eigen::Vector3d move = sign * 3 * pixel * Eigen::Vector3d::Unit(axis);
        target.poses[1].translation += move;
        const Projection goal = projector.project(target);
        Eigen::VectorXf g(static_cast<Eigen::Index>(projector.image_size()));
        for (Eigen::Index k = 0; k < g.size(); ++k)
          g[k] = 2.0f * (p.images()[static_cast<std::size_t>(k)] - goal.images()[static_cast<std::size_t>(k)]);
        const Eigen::Vector3d descent = -projector.backward(scene, p, g).translation[1];
        const double c = cosine(descent, move);
        EXPECT_GT(c, 0.6) << name << " axis " << axis << " sign " << sign;
        sum += c;
        worst = std::min(worst, c);
        ++n;
      }
    }
  }
  EXPECT_GE(sum / n, 0.95) << "worst " << worst;
}

// The analytic gradient of the imitation cost against central differences
// of the distance itself, at a step of a few pixels (the distance is
// piecewise constant below a pixel).
TEST(ImitationGradient, CostGradientAgreesWithCentralDifferences) {
  const ModelFile& model = bundled_model();
  const Projector projector = imitation_projector();
  const Scene reference = stacked();
  const Scene test = side_by_side();
  imitation::MetricCost cost(model.network, projector,
                             model.network.embed(projector.project(reference)), test);
  imitation::PoseGradient g;
  const double d0 = cost.evaluate(test.poses, &g);
  EXPECT_GT(d0, 0.0);
  const double step = 3.0 / projector.project(test).scale();
  // Central differences of d in object 1's translation.
  auto central = [&](imitation::MetricCost* c) {
    Eigen::Vector3d numeric;
    for (int a = 0; a < 3; ++a) {
      std::array<Pose, 2> plus = test.poses, minus = test.poses;
      plus[1].translation[a] += step;
      minus[1].translation[a] -= step;
      numeric[a] = (c->evaluate(plus, nullptr) - c->evaluate(minus, nullptr)) / (2 * step);
    }
    return numeric;
  };
  Eigen::Vector3d numeric = central(&cost);
  EXPECT_GT(cosine(g.translation[1], numeric), 0.7)
      << "analytic " << g.translation[1].transpose() << " numeric " << numeric.transpose();
  EXPECT_EQ(cost.cost_evaluations(), 7);
  EXPECT_EQ(cost.gradient_evaluations(), 1);

  // With three references the distance is the mean of the three, and its
  // gradient the mean of theirs.
  Eigen::MatrixXf three(model.network.architecture().embedding_size(), 3);
  three.col(0) = model.network.embed(projector.project(reference));
  three.col(1) = model.network.embed(projector.project(bundled_pair("bowl", "can", {0.01, 0, 0.006})));
  three.col(2) = model.network.embed(projector.project(bundled_pair("bowl", "can", {0.16, 0.02, 0})));
  imitation::MetricCost mean_cost(model.network, projector, three, test);
  double mean = 0;
  Eigen::Vector3d mean_gradient = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    imitation::MetricCost one(model.network, projector, three.col(k), test);
    imitation::PoseGradient gk;
    mean += one.evaluate(test.poses, &gk) / 3;
    mean_gradient += gk.translation[1] / 3;
  }
  imitation::PoseGradient gm;
  EXPECT_NEAR(mean_cost.evaluate(test.poses, &gm), mean, 1e-6 * mean);
  EXPECT_LT((gm.translation[1] - mean_gradient).norm(), 1e-5 * mean_gradient.norm());
  numeric = central(&mean_cost);
  EXPECT_GT(cosine(gm.translation[1], numeric), 0.7)
      << "analytic " << gm.translation[1].transpose() << " numeric " << numeric.transpose();
}

// With reference_turns = T the imitation's distance is the mean of the
// plain distances to the reference turned about the vertical by 360 k / T
// degrees (about any vertical axis: the projection does not see where the
// scene lies).
TEST(ImitationGradient, ReferenceTurnsAverageTheTurnedReferences) {
  const ModelFile& model = bundled_model();
  const Scene reference = bundled_pair("bowl", "can", {0.01, 0, 0.006});
  const Scene test = bundled_pair("bowl", "can", {0.16, 0.02, 0});
  EXPECT_EQ(metric_distance(model, reference, reference, Precision::kFp32, 1), 0.0);
  // Turned about the vertical through the centre of the two objects'
  // boxes, as the imitator turns it (a turn about another axis differs by
  // a shift, which moves the points by fractions of a pixel).
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix3Xf p = reference.world_points(i);
    centre += ((p.rowwise().minCoeff() + p.rowwise().maxCoeff()) / 4).cast<double>();
  }
  for (int turns : {2, 4}) {
    double mean = 0;
    for (int k = 0; k < turns; ++k) {
      Scene turned = reference;
      const Eigen::Isometry3d about = Eigen::Translation3d(centre) *
                                      Eigen::AngleAxisd(2 * M_PI * k / turns, Eigen::Vector3d::UnitZ()) *
                                      Eigen::Translation3d(-centre);
      for (Pose& p : turned.poses) p = Pose::FromIsometry(about * p.isometry());
      mean += metric_distance(model, turned, test, Precision::kFp32, 1) / turns;
    }
    EXPECT_NEAR(metric_distance(model, reference, test, Precision::kFp32, turns), mean, 1e-5 * mean) << turns;
  }
  // A turned copy is not the scene.
  EXPECT_GT(metric_distance(model, reference, reference, Precision::kFp32, 4), 0.0);
  EXPECT_THROW(metric_distance(model, reference, test, Precision::kFp32, 0), OptionsError);
  EXPECT_THROW(metric_distance(model, reference, test, Precision::kFp32, 37), OptionsError);
  ImitationOptions o;
  o.ranking.reference_turns = 0;
  EXPECT_THROW(imitate(model, reference, test, o), OptionsError);
}

// The bundled objects (data/objects), each frame at its cloud's centroid.
TEST(Imitation, PutsTheCanIntoTheBowlLikeTheReference) {
  const ModelFile& model = bundled_model();
  // The README's demo scene: a can standing in a bowl.
  const Scene reference = bundled_pair("bowl", "can", {0.01, 0, 0.006});
  ASSERT_EQ(judge_relation(reference).relation, Relation::kInside);
  // The same objects, side by side.
  const Scene test = bundled_pair("bowl", "can", {0.16, 0.02, 0});
  ASSERT_EQ(judge_relation(test).relation, Relation::kNextTo);
  int calls = 0;
  ImitationOptions o;
  o.execution.callback = [&](const ImitationIteration& it) {
    EXPECT_TRUE(std::isfinite(it.distance));
    ++calls;
    return CallbackResult::kContinue;
  };
  const ImitationSummary s = imitate(model, reference, test, o);
  EXPECT_LT(s.final_distance, 0.5 * s.initial_distance) << s.FullReport();
  const RelationSummary r = judge_relation(s.result);
  EXPECT_EQ(r.relation, Relation::kInside) << s.FullReport() << r.FullReport();
  EXPECT_EQ(s.starts.size(), 1u);
  EXPECT_GT(calls, 0);
  EXPECT_GT(s.cost_evaluations, s.gradient_evaluations);
  EXPECT_EQ(s.distances.size(), s.trajectory.size());
  // The stages' times are parts of the whole; with no refinement (the
  // default) its stage is only the bookkeeping of the start.
  EXPECT_GT(s.ranking_seconds, 0);
  EXPECT_GT(s.settling_seconds, 0);
  EXPECT_GE(s.refinement_seconds, 0);
  EXPECT_LE(s.ranking_seconds + s.refinement_seconds + s.settling_seconds, s.seconds);
  EXPECT_NE(s.FullReport().find("stages: ranking"), std::string::npos);
  // The best placements by score, best first; the settling starts with the best.
  ASSERT_FALSE(s.ranked.empty());
  EXPECT_LE(s.ranked.size(), 10u);
  for (std::size_t k = 1; k < s.ranked.size(); ++k) EXPECT_LE(s.ranked[k - 1].score, s.ranked[k].score);
  ASSERT_FALSE(s.settled.empty());
  EXPECT_EQ(s.settled[0].name, s.ranked[0].name);
  EXPECT_FALSE(s.ranked[0].family.empty());
  EXPECT_NE(s.FullReport().find("ranked 1 '" + s.ranked[0].name + "'"), std::string::npos) << s.FullReport();
  EXPECT_NEAR(s.final_distance, metric_distance(model, reference, s.result, kDefaultPrecision, o.ranking.reference_turns), 1e-6);
  // The motions take every initial pose to its final pose.
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix3Xf before = test.world_points(i);
    const Eigen::Matrix3Xf after = s.result.world_points(i);
    const Eigen::Matrix3f R = s.motions[i].rotation_matrix().cast<float>();
    const Eigen::Vector3f t = s.motions[i].translation.cast<float>();
    EXPECT_LT((((R * before).colwise() + t) - after).cwiseAbs().maxCoeff(), 1e-4f);
  }
}

// ImitationOptions::precision reaches the network: an fp32 imitation's
// distances are fp32 distances, and bf16 ones differ from them by its
// rounding only (or not at all where the CPU has no AMX and bf16 runs fp32).
TEST(Imitation, PrecisionOptionReachesTheNetwork) {
  const ModelFile& model = bundled_model();
  const Scene reference = bundled_pair("bowl", "can", {0.01, 0, 0.006});
  const Scene test = bundled_pair("bowl", "can", {0.16, 0.02, 0});
  const double fp32 = metric_distance(model, reference, test, Precision::kFp32);
  const double bf16 = metric_distance(model, reference, test, Precision::kBf16);
  if (Network::effective_precision(Precision::kBf16) == Precision::kBf16) {
    EXPECT_NE(fp32, bf16);
  } else {
    EXPECT_EQ(fp32, bf16);
  }
  EXPECT_NEAR(bf16, fp32, 0.05 * fp32);
  for (Precision p : {Precision::kFp32, Precision::kBf16}) {
    SCOPED_TRACE(to_string(p));
    ImitationOptions o;
    o.execution.precision = p;
    o.candidates.enabled = false;  // one candidate: the given scene
    const ImitationSummary s = imitate(model, reference, test, o);
    EXPECT_DOUBLE_EQ(s.initial_distance, metric_distance(model, reference, test, p, o.ranking.reference_turns));
    EXPECT_NEAR(s.final_distance, metric_distance(model, reference, s.result, p, o.ranking.reference_turns), 1e-6);
  }
}

TEST(Imitation, RespectsTheFreedoms) {
  const ModelFile& model = bundled_model();
  ImitationOptions o;
  o.refinement.max_iterations = 4;
  o.objects[0].translate = false;
  o.objects[0].rotation = ObjectFreedom::Rotation::kFixed;
  o.objects[1].rotation = ObjectFreedom::Rotation::kYawOnly;
  const Scene test = side_by_side();
  const ImitationSummary s = imitate(model, stacked(), test, o);
  // Object 0 pinned: not moved at all; object 1 turned about z only.
  EXPECT_EQ(s.final_poses[0].translation, test.poses[0].translation);
  EXPECT_EQ(s.final_poses[0].rotation.coeffs(), test.poses[0].rotation.coeffs());
  const Eigen::Matrix3d R = s.motions[1].rotation_matrix();
  EXPECT_NEAR(R(2, 2), 1.0, 1e-9);
  EXPECT_NEAR(R(0, 2), 0.0, 1e-9);
  EXPECT_NEAR(R(1, 2), 0.0, 1e-9);
}

// Object 1 rests on object 0 in the reference, but object 1 is pinned: no
// placement of it over object 0 is possible, so every kind is tried (object
// 0 moves) and the summary says so.
TEST(Imitation, SaysSoWhenNoPlacementCanKeepTheSupports) {
  ImitationOptions o;
  o.objects[1].translate = false;
  o.objects[1].rotation = ObjectFreedom::Rotation::kFixed;
  const Scene test = side_by_side();
  const ImitationSummary s = imitate(bundled_model(), stacked(), test, o);
  EXPECT_GT(s.placements_ranked, 10);
  EXPECT_EQ(s.final_poses[1].translation, test.poses[1].translation);
  ASSERT_FALSE(s.notes.empty());
  EXPECT_NE(s.notes.front().find("keeps the reference's supports"), std::string::npos) << s.notes.front();
  // Free to move, no such note.
  const ImitationSummary free = imitate(bundled_model(), stacked(), test);
  for (const std::string& n : free.notes) EXPECT_EQ(n.find("supports"), std::string::npos) << n;
}

// The local search around the chosen result (Selection::local_search_rounds)
// keeps a feasible result that keeps the reference's supports, no farther
// from the reference than without it, and says what it did.
TEST(Imitation, TheLocalSearchKeepsTheResultFeasibleAndNoFarther) {
  Scene reference = stacked();
  reference.poses[1].translation += Eigen::Vector3d(0.05, 0.04, 0);  // off the centre of the top
  const Scene test = side_by_side();
  ImitationOptions o;
  o.execution.threads = 2;
  const ImitationSummary plain = imitate(bundled_model(), reference, test, o);
  o.selection.local_search_rounds = 4;
  const ImitationSummary searched = imitate(bundled_model(), reference, test, o);
  ASSERT_NE(searched.selection.find("local search"), std::string::npos) << searched.FullReport();
  EXPECT_EQ(plain.selection.find("local search"), std::string::npos);
  EXPECT_TRUE(searched.feasibility.feasible) << searched.FullReport();
  EXPECT_EQ(judge_relation(searched.result).base, 0) << searched.FullReport();
  EXPECT_LE(searched.final_distance, plain.final_distance + 0.01) << searched.FullReport() << plain.FullReport();
}

TEST(Imitation, CallbackStopsEarly) {
  ImitationOptions o;
  o.execution.callback = [](const ImitationIteration&) { return CallbackResult::kStop; };
  const ImitationSummary s = imitate(bundled_model(), stacked(), side_by_side(), o);
  EXPECT_EQ(s.termination, ImitationSummary::Termination::kUserStop);
  EXPECT_EQ(s.starts.size(), 1u);
  EXPECT_EQ(s.starts[0].iterations, 0);
}

TEST(Imitation, AdamModeLowersTheDistanceFromTheGivenArrangement) {
  ImitationOptions o;
  o.refinement.solver = ImitationOptions::Refinement::Solver::kAdam;
  o.candidates.enabled = false;
  o.refinement.max_iterations = 30;
  const ImitationSummary s = imitate(bundled_model(), stacked(), side_by_side(), o);
  EXPECT_EQ(s.starts.size(), 1u);
  EXPECT_EQ(s.starts[0].name, "given");
  EXPECT_LT(s.starts[0].optimized_distance, s.starts[0].initial_distance);
}

TEST(Imitation, ConcurrentCallsAgreeWithASequentialOne) {
  ImitationOptions o;
  o.execution.threads = 1;
  o.refinement.max_iterations = 3;
  const ImitationSummary alone = imitate(bundled_model(), stacked(), side_by_side(), o);
  ImitationSummary a, b;
  std::thread t1([&] { a = imitate(bundled_model(), stacked(), side_by_side(), o); });
  std::thread t2([&] { b = imitate(bundled_model(), inside(), side_by_side(), o); });
  t1.join();
  t2.join();
  EXPECT_EQ(a.final_distance, alone.final_distance);
  EXPECT_EQ(a.final_poses[1].translation, alone.final_poses[1].translation);
  EXPECT_TRUE(std::isfinite(b.final_distance));
}

TEST(Imitation, BadInputIsRefused) {
  ImitationOptions o;
  o.objects[0] = {false, ObjectFreedom::Rotation::kFixed};
  o.objects[1] = {false, ObjectFreedom::Rotation::kFixed};
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("nothing to optimise"), std::string::npos);
  EXPECT_THROW(imitate(bundled_model(), stacked(), side_by_side(), o), OptionsError);
  ImitationOptions tilt;
  tilt.candidates.first_lean_deg = {35.0, 90.0};
  EXPECT_FALSE(tilt.IsValid(&why));
  EXPECT_NE(why.find("first_lean_deg"), std::string::npos);
  Scene empty = side_by_side();
  empty.objects[1].points.resize(3, 0);
  EXPECT_THROW(imitate(bundled_model(), stacked(), empty, ImitationOptions()), DataError);
  ModelFile other = bundled_model();
  other.projection.resolution = 100;  // the network takes 64 px
  EXPECT_THROW(imitate(other, stacked(), side_by_side(), ImitationOptions()), DataError);
}

// ------------------------------------------------------------ contact stage

TEST(Imitation, MotionBetweenPoses) {
  const Pose from = Pose::FromAxisAngle({0, 0, 1}, 0.3, {0.1, 0.2, 0.0});
  const Pose to = Pose::FromAxisAngle({1, 0, 0}, 0.5, {-0.2, 0.1, 0.3});
  const Pose m = motion_between(from, to);
  const Eigen::Vector3d x(0.05, -0.02, 0.07);
  const Eigen::Vector3d p_from = from.rotation_matrix() * x + from.translation;
  const Eigen::Vector3d p_to = to.rotation_matrix() * x + to.translation;
  EXPECT_LT((m.rotation_matrix() * p_from + m.translation - p_to).norm(), 1e-12);
}

}  // namespace
}  // namespace spatialrel
