// The imitation benchmark's test objects and the scenes made of them
// (imitation_benchmark.hpp): objects upright in their own frames, the
// paper's side-by-side test arrangement, and the references of relations
// the generator's classes do not name.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialrel/continuous_relation.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel::benchmark {

// A test object upright as loaded, in its own frame with the bounding-box
// bottom centre at the origin.
struct TestObject {
  std::string name;
  ObjectCloud cloud;
};

TestObject make_test_object(const std::string& name, const Eigen::Matrix3Xf& points);

// The paper's test arrangement: side by side along x, just touching
// (object 1 shifted by object 0's max x plus object 1's |min x|), both on the
// table; each object's frame at its cloud's centroid so it turns about it.
Scene side_by_side(const TestObject& a, const TestObject& b);

std::vector<TestObject> objects_of_dataset(const Dataset& dataset);
// Every mesh or cloud under `folders` (one object per file stem, the .obj
// preferred), scaled so that its largest side is `fit`. Throws IoError for
// a path that is not a folder.
std::vector<TestObject> objects_of_folders(const std::vector<std::string>& folders, double fit);

// A reference of a relation the generator's seven classes do not produce:
// `relation` (continuous_relation.hpp) composed from the bundled objects
// `object0` (the base or neighbour) and `object1`; judged by the relative
// pose (compare_relative_poses) with the relation's tolerances.
struct BeyondRelation {
  std::string object0, object1;  // the reference's objects (file stems)
  ContinuousRelation relation;
  std::string name() const { return relation.name(); }
};

// Eight relations: turns (upside down, on a side, 45 degrees about the
// vertical), gaps (2, 5, 10 and 20 cm) in four directions, and both.
std::vector<BeyondRelation> beyond_relations();

Scene beyond_reference(const BeyondRelation& r, const TestObject& a, const TestObject& b);

}  // namespace spatialrel::benchmark
