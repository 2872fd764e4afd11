// Procedural shape families the generator's catalogue has no kind of,
// for test objects no default was tuned on (shape_families.hpp in
// include/spatialrel): superquadrics with both exponents free, extrusions of
// random star-shaped outlines, random radius profiles revolved about z
// (bottles, vases, bowls) and unions of two overlapping primitives. Some
// extrusions and revolved shapes are hollow with a floor, so that "inside"
// is possible. Every object is a function of its random stream alone.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "synth/catalog.hpp"

namespace spatialrel::synth {

enum class ShapeFamily { kSuperquadric, kExtrusion, kRevolved, kUnion };
constexpr int kNumShapeFamilies = 4;
const char* shape_family_name(ShapeFamily family);  // "superquadric", "extrusion", "revolved", "union"

// Every side of a shape family object's bounding box lies in this range (m).
constexpr double kShapeFamilyMinSide = 0.04, kShapeFamilyMaxSide = 0.30;

// One object of `family` drawn from the random stream `stream`: closed
// meshes in the object frame (bounding-box centre at the origin, z up, the
// base flat or rounded below), with the facts the scene sampler needs read
// from its geometry as for the user's meshes (object_from_mesh: the same
// measure_shape of relation/roles.hpp). ObjectModel::shape is the family's
// name, prefixed "hollow " for an open shape with a floor; a hollow draw
// whose cavity the measure does not find is drawn again, as is one whose
// box leaves the size range.
ObjectModel build_shape_family_object(std::uint64_t stream, ShapeFamily family, const std::string& name);

// `count` objects of the four families in turn (superquadric, extrusion,
// revolved, union, superquadric, ...), object i from mix_seed(seed, i);
// names are the family's and a number ("revolved6").
std::vector<ObjectModel> build_shape_family_objects(std::uint64_t seed, int count);

}  // namespace spatialrel::synth
