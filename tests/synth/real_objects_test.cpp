// The oracle on objects nobody on this project modelled (the shared robosuite
// and pybullet meshes): the scenes are composed with the generator's
// placement (drop onto, slide against) and sampled like user data.
#include <iostream>

#include <gtest/gtest.h>

#include "spatialrel/io.hpp"
#include "spatialrel/relation.hpp"
#include "support/fixtures.hpp"
#include "synth/placement.hpp"

namespace spatialrel::synth {
namespace {


// A mesh file as an object: scaled so that its largest side is `fit` (0: as
// is, metres), origin at its bounding-box centre.
ObjectModel real_object(const std::string& name, const std::string& file, double fit = 0.0) {
  TriangleMesh mesh = load_mesh(spatialrel::testing::real_mesh(file));
  const Eigen::Vector3d lo = mesh.vertices.rowwise().minCoeff(), hi = mesh.vertices.rowwise().maxCoeff();
  const double scale = fit > 0 ? fit / (hi - lo).maxCoeff() : 1.0;
  mesh.vertices = (mesh.vertices.colwise() - (lo + hi) / 2) * scale;
  ObjectModel m;
  m.name = name;
  m.parts.push_back(mesh);
  m.half_extent = (hi - lo) / 2 * scale;
  return m;
}

class RealObjects : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    models_ = new std::vector<ObjectModel>{
        real_object("can", "can.obj"),          real_object("cereal", "cereal.obj"),
        real_object("milk", "milk.obj"),        real_object("bottle", "bottle.obj"),
        real_object("mug", "mug.obj"),          real_object("tray", "tray.obj", 0.40),
    };
    sampler_ = new SceneSampler(*models_, PlacementOptions{});
  }
  static void TearDownTestSuite() {
    delete sampler_;
    delete models_;
  }
  static int id(const std::string& name) {
    for (int i = 0; i < static_cast<int>(models_->size()); ++i) {
      if ((*models_)[i].name == name) return i;
    }
    return -1;
  }
  static const PreparedObject& obj(int i) { return sampler_->object(i); }
  // Pose with rotation r, lowest point on z = 0, origin at xy.
  static Eigen::Isometry3d on_ground(int i, const Eigen::Matrix3d& r, const Eigen::Vector2d& xy) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = r;
    t.translation() << xy, -(r.row(2) * obj(i).vertices).minCoeff();
    return t;
  }
  // Drops `upper` from above at xy onto `lower` (at its pose), 0.5 mm short.
  static Eigen::Isometry3d drop_onto(int lower, const Eigen::Isometry3d& lower_pose, int upper,
                                     const Eigen::Vector2d& xy) {
    Eigen::Isometry3d t = on_ground(upper, Eigen::Matrix3d::Identity(), xy);
    t.translation().z() += 0.5;
    const double d = sampler_->travel(obj(lower), lower_pose, obj(upper), t, -Eigen::Vector3d::UnitZ());
    EXPECT_TRUE(std::isfinite(d));
    t.translation().z() -= d - 0.0005;
    return t;
  }
  // Slides `moving` from far out along +x towards `fixed` until `gap` remains.
  static Eigen::Isometry3d slide_to(int fixed, const Eigen::Isometry3d& fixed_pose, int moving,
                                    const Eigen::Matrix3d& r, double gap) {
    Eigen::Isometry3d t = on_ground(moving, r, {1.0, 0.0});
    const double d = sampler_->travel(obj(fixed), fixed_pose, obj(moving), t, -Eigen::Vector3d::UnitX());
    EXPECT_TRUE(std::isfinite(d));
    t.translation().x() -= d - gap;
    return t;
  }
  static RelationSummary judge(int a, const Eigen::Isometry3d& pa, int b, const Eigen::Isometry3d& pb,
                              const std::string& what) {
    auto cloud = [](int i, const Eigen::Isometry3d& p) -> Eigen::Matrix3Xf {
      const Eigen::Matrix3Xf local = sample_surface(obj(i).model->parts[0], 0.002, 5);
      return (p.linear().cast<float>() * local).colwise() + p.translation().cast<float>();
    };
    const RelationSummary r = judge_relation(cloud(a, pa), cloud(b, pb));
    std::cout << what << ": " << r.BriefReport() << "\n";
    return r;
  }
  static std::vector<ObjectModel>* models_;
  static SceneSampler* sampler_;
};
std::vector<ObjectModel>* RealObjects::models_ = nullptr;
SceneSampler* RealObjects::sampler_ = nullptr;

const Eigen::Matrix3d kI = Eigen::Matrix3d::Identity();

TEST_F(RealObjects, CanOnTopOfCerealBox) {
  // Lying on its 10 x 15 cm face the box carries the 5 cm can fully.
  const Eigen::Matrix3d lying = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).matrix();
  const Eigen::Isometry3d cereal = on_ground(id("cereal"), lying, {0, 0});
  const Eigen::Isometry3d can = drop_onto(id("cereal"), cereal, id("can"), {0.01, -0.02});
  const RelationSummary r = judge(id("cereal"), cereal, id("can"), can, "can on top of the lying cereal box");
  EXPECT_EQ(r.relation, Relation::kOnTop);
  EXPECT_EQ(r.base, 0);
  // Standing, its top is only 3 cm deep: the same can overhangs both long
  // edges, which the oracle calls "on top at the corner/edge".
  const Eigen::Isometry3d standing = on_ground(id("cereal"), kI, {0, 0});
  const Eigen::Isometry3d can2 = drop_onto(id("cereal"), standing, id("can"), {0.0, 0.0});
  EXPECT_EQ(judge(id("cereal"), standing, id("can"), can2, "can on top of the standing cereal box").relation,
            Relation::kOnTopCorner);
}

TEST_F(RealObjects, CanOnTheCerealBoxEdge) {
  // The cereal box is 10 x 3 cm on top; the can (5 cm) with its centre
  // 1 cm inside the short edge overhangs on three sides.
  const Eigen::Isometry3d cereal = on_ground(id("cereal"), kI, {0, 0});
  const Eigen::Isometry3d can = drop_onto(id("cereal"), cereal, id("can"), {0.04, 0.0});
  EXPECT_EQ(judge(id("cereal"), cereal, id("can"), can, "can at the cereal box's edge").relation,
            Relation::kOnTopCorner);
}

TEST_F(RealObjects, CanInsideTray) {
  const Eigen::Isometry3d tray = on_ground(id("tray"), kI, {0, 0});
  const Eigen::Isometry3d can = drop_onto(id("tray"), tray, id("can"), {0.05, -0.03});
  const RelationSummary r = judge(id("tray"), tray, id("can"), can, "can inside the tray");
  EXPECT_EQ(r.relation, Relation::kInside);
  EXPECT_EQ(r.base, 0);
}

TEST_F(RealObjects, MugNextToMilkCarton) {
  const Eigen::Isometry3d milk = on_ground(id("milk"), kI, {0, 0});
  const Eigen::Isometry3d mug = slide_to(id("milk"), milk, id("mug"), kI, 0.05);
  EXPECT_EQ(judge(id("milk"), milk, id("mug"), mug, "mug next to the milk carton").relation, Relation::kNextTo);
  const Eigen::Isometry3d touching = slide_to(id("milk"), milk, id("mug"), kI, 0.0005);
  EXPECT_EQ(judge(id("milk"), milk, id("mug"), touching, "mug touching the milk carton").relation,
            Relation::kTouching);
}

TEST_F(RealObjects, BottleLeaningOnMilkCarton) {
  const Eigen::Isometry3d milk = on_ground(id("milk"), kI, {0, 0});
  // Tipped 25 degrees towards -x (the carton), bottom on the ground.
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(-25 * M_PI / 180, Eigen::Vector3d::UnitY()).matrix();
  const Eigen::Isometry3d bottle = slide_to(id("milk"), milk, id("bottle"), tilt, 0.0005);
  const RelationSummary r = judge(id("milk"), milk, id("bottle"), bottle, "bottle leaning on the milk carton");
  EXPECT_EQ(r.relation, Relation::kInclined);
  EXPECT_EQ(r.base, 0);
}

TEST_F(RealObjects, MilkCartonInclinedInsideTray) {
  const Eigen::Isometry3d tray = on_ground(id("tray"), kI, {0, 0});
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitY()).matrix();
  // Lowest point on the tray's floor, then slid towards +x until the tray's
  // rim holds it.
  Eigen::Isometry3d milk = on_ground(id("milk"), tilt, {0.0, 0.0});
  milk.translation().z() += 0.5;
  const double d = sampler_->travel(obj(id("tray")), tray, obj(id("milk")), milk, -Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(std::isfinite(d));
  milk.translation().z() -= d - 0.0005;
  const double s = sampler_->travel(obj(id("tray")), tray, obj(id("milk")), milk, Eigen::Vector3d::UnitX());
  ASSERT_TRUE(std::isfinite(s));
  milk.translation().x() += s - 0.0005;
  EXPECT_EQ(judge(id("tray"), tray, id("milk"), milk, "milk carton leaning inside the tray").relation,
            Relation::kInsideInclined);
}

}  // namespace
}  // namespace spatialrel::synth
