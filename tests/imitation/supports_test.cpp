// What rests on what (src/imitation/supports.hpp): on the generator's scenes
// the object that rests on the other is the non-base object of the
// relations that stack or contain (on top, at the corner, inside, inside
// inclined), and no object rests on the other where both stand on the table
// (next to, touching, inclined); with the catalogue's objects and with
// random shapes.
#include <gtest/gtest.h>

#include <vector>

#include <Eigen/Geometry>

#include "imitation/supports.hpp"
#include "projection/projection_test_util.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"
#include "synth/test_util.hpp"

namespace spatialrel {
namespace {

using testing::box_surface;
using testing::scene_from_world;
using testing::TempDir;

int expected_resting(const Dataset& d, const DatasetScene& s) {
  switch (relation_from_name(d.label_names[static_cast<std::size_t>(s.label)])) {
    case Relation::kOnTop:
    case Relation::kOnTopCorner:
    case Relation::kInside:
    case Relation::kInsideInclined: return 1 - s.base;
    default: return -1;
  }
}

void check_generated(int random_objects) {
  TempDir dir("supports");
  SynthOptions o;
  o.seed = 5;
  o.random_objects = random_objects;
  o.num_scenes = 140;
  generate_dataset(dir.path(), o);
  const Dataset d = load_dataset(dir.path());
  int wrong = 0;
  for (std::size_t k = 0; k < d.scenes.size(); ++k) {
    const DatasetScene& s = d.scenes[k];
    const Scene scene = d.make_scene(k);
    const int got = imitation::resting_object(scene);
    if (got != expected_resting(d, s)) {
      ++wrong;
      ADD_FAILURE() << s.name << " (" << d.label_names[static_cast<std::size_t>(s.label)] << ", base " << s.base
                    << "): resting object " << got << ", expected " << expected_resting(d, s);
    }
  }
  EXPECT_EQ(wrong, 0);
  // The leaning object: never where one rests on the other, nor beside or
  // touching, never the base; in most inclined scenes (15 of 20 with seed
  // 5) the non-base object, else either (a box tilted near its balance has
  // its centroid over its edge, within 5 mm of its ground contacts).
  int inclined = 0, named = 0;
  for (std::size_t k = 0; k < d.scenes.size(); ++k) {
    const DatasetScene& s = d.scenes[k];
    const Relation r = relation_from_name(d.label_names[static_cast<std::size_t>(s.label)]);
    const int got = imitation::leaning_object(d.make_scene(k));
    if (r == Relation::kInclined) {
      ++inclined;
      EXPECT_NE(got, s.base) << s.name;
      named += got == 1 - s.base;
    } else {
      EXPECT_EQ(got, -1) << s.name << " (" << relation_name(r) << ")";
    }
  }
  EXPECT_GT(inclined, 10);
  EXPECT_GE(named, inclined * 7 / 10);
}

TEST(Supports, TheGeneratorsScenesRestAsTheirRelationsSay) { check_generated(0); }
TEST(Supports, RandomShapesRestAsTheirRelationsSay) { check_generated(60); }

TEST(Supports, ALiftedObjectRestsOnlyOnWhatIsBelowIt) {
  const Eigen::Matrix3Xf block = box_surface({0, 0, 0}, {0.2f, 0.2f, 0.1f}, 0.005f);
  // A cube on the block rests on it, whichever is object 0.
  const Eigen::Matrix3Xf on = box_surface({0.06f, 0.06f, 0.1f}, {0.14f, 0.14f, 0.18f}, 0.005f);
  EXPECT_EQ(imitation::resting_object(scene_from_world(block, on)), 1);
  EXPECT_EQ(imitation::resting_object(scene_from_world(on, block)), 0);
  // Beside it on the table, and beside it 1 cm up (a warped table, a scan's
  // noise): neither rests on the other.
  const Eigen::Matrix3Xf beside = box_surface({0.25f, 0, 0}, {0.33f, 0.08f, 0.08f}, 0.005f);
  EXPECT_EQ(imitation::resting_object(scene_from_world(block, beside)), -1);
  const Eigen::Matrix3Xf raised = box_surface({0.25f, 0, 0.01f}, {0.33f, 0.08f, 0.09f}, 0.005f);
  EXPECT_EQ(imitation::resting_object(scene_from_world(block, raised)), -1);
  // On a tray whose floor is one sheet of points at the table's height:
  // both bottoms are level, and the smaller object is the one inside.
  Eigen::Matrix3Xf tray = box_surface({0, 0, 0}, {0.2f, 0.2f, 0.03f}, 0.005f);
  std::vector<Eigen::Index> kept;
  for (Eigen::Index k = 0; k < tray.cols(); ++k)
    if (tray(2, k) < 0.03f - 1e-6f) kept.push_back(k);  // open at the top
  Eigen::Matrix3Xf open(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t k = 0; k < kept.size(); ++k) open.col(static_cast<Eigen::Index>(k)) = tray.col(kept[k]);
  const Eigen::Matrix3Xf in = box_surface({0.05f, 0.05f, 0}, {0.1f, 0.1f, 0.12f}, 0.005f);
  EXPECT_EQ(imitation::resting_object(scene_from_world(open, in)), 1);
  EXPECT_EQ(imitation::resting_object(scene_from_world(in, open)), 0);
}

}  // namespace
}  // namespace spatialrel
