// Test objects of procedural shape families the generator's catalogue has
// no kind of (docs/dataset.md lists the catalogue's): superquadrics with
// both exponents and all three semi-axes random, extrusions of random
// star-shaped outlines, random radius profiles revolved about z (bottles,
// vases, bowls; some hollow with a floor) and unions of two overlapping
// primitives (box, cylinder, sphere). Each is drawn from a seed, so a test
// set can be drawn fresh from a seed no default was tuned with.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/scene.hpp"

namespace spatialrel {

struct ShapeFamilyOptions {
  int count = 16;  // objects, the four families in turn
  std::uint64_t seed = 1;
  // Surface sampling as the generator samples its catalogue
  // (SynthOptions::point_spacing and max_points_per_object).
  double point_spacing = 0.002;
  int max_points_per_object = 40'000;

  bool IsValid(std::string* why) const;
};

struct ShapeFamilyObject {
  std::string name;    // the family's and a number ("revolved2")
  std::string family;  // "superquadric", "extrusion", "revolved" or "union"
  bool hollow = false;  // open at the top with a floor (a cavity to hold things)
  // The surface cloud, z up, standing on its base: the bounding box's bottom
  // centre at the origin (the lowest point at z = 0). Every side of the box
  // is 4 to 30 cm.
  ObjectCloud cloud;
};

// The objects of `options` (deterministic for a seed; object i depends on
// the seed and i only). Throws OptionsError for invalid options.
std::vector<ShapeFamilyObject> make_shape_family_objects(const ShapeFamilyOptions& options);

}  // namespace spatialrel
