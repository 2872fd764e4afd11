// The generator's kitchen objects: closed triangle meshes built from a few
// parametric shapes, with the facts the scene sampler needs about each.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/io.hpp"

namespace spatialrel::synth {

// ------------------------------------------------------------ mesh builders
//
// All builders return closed, consistently oriented meshes (faces
// counter-clockwise seen from outside).

// An axis-aligned box with the given side lengths, centred at the origin.
TriangleMesh make_box(const Eigen::Vector3d& size);

// A profile swept around the z axis. `profile` lists (inset, z) pairs going
// counter-clockwise around the cross-section in the (outward, up) half-plane:
// it starts and ends on the axis (inset < 0 marks an axis point) and
// `inset` >= 0 is the distance inwards from the outer outline. The outline is
// a circle of radius `half_size.x()` sampled with `segments` points (round)
// or the rectangle with half sides `half_size` (round == false; insets then
// shrink both sides equally, so walls have the same thickness everywhere).
TriangleMesh make_swept(const std::vector<Eigen::Vector2d>& profile,
                        const Eigen::Vector2d& half_size, bool round, int segments);

// A tube of radius `tube_radius` along the half circle of radius
// `arc_radius` in the xz plane centred at `centre`, bulging towards +x, with
// flat end caps (a mug handle).
TriangleMesh make_handle(const Eigen::Vector3d& centre, double arc_radius, double tube_radius,
                         int arc_segments, int tube_segments);

// Number of faces whose edges are not shared by exactly two faces with
// opposite directions (0 for a closed, consistently oriented mesh).
int count_open_or_misoriented_edges(const TriangleMesh& mesh);

// Signed volume (positive for outward-facing triangles).
double signed_volume(const TriangleMesh& mesh);

// --------------------------------------------------------------- objects

enum class Family { kBox, kCan, kBottle, kBowl, kPlate, kMug, kTray };
constexpr int kNumFamilies = 7;
const char* family_name(Family family);

struct ObjectModel {
  std::string name;  // no '_' (the Freiburg scene names split on it)
  Family family = Family::kBox;
  // Closed meshes in the object frame (origin at the centre of the bounding
  // box). A mug is a body and a handle that overlap inside the wall.
  std::vector<TriangleMesh> parts;
  Eigen::Vector3d half_extent = Eigen::Vector3d::Zero();  // bounding box
  bool round = false;        // circular footprint (cans, bottles, bowls...)
  bool container = false;    // has a cavity with a floor (bowls, trays, boxes)
  bool flat_top = false;     // can carry another object on top
  bool can_lie = false;      // boxes: may also rest on a side face
  bool elongated = false;    // can lean (height clearly above its width)
  // Containers: floor height (object frame) and the half sides (radius in x
  // for round ones) of the flat floor.
  double floor_z = 0.0;
  Eigen::Vector2d floor_half = Eigen::Vector2d::Zero();
  // Containers: half sides (radius in x) of the opening inside the rim.
  Eigen::Vector2d opening_half = Eigen::Vector2d::Zero();
  // Containers: the centres (object frame x and y) of the floor and the
  // opening above. The catalogue's cavities are centred (zero); a mesh
  // from a file may have its cavity off the box centre (a mug's handle
  // widens its box on one side).
  Eigen::Vector2d floor_centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d opening_centre = Eigen::Vector2d::Zero();
};

// The fixed catalogue (28 objects of 7 families, sizes in metres).
std::vector<ObjectModel> build_catalog();

// `count` objects of the seven families in turn (box, can, bottle, bowl,
// plate, mug, tray, box, ...), each with parameters drawn uniformly from
// ranges around the fixed catalogue's (docs/dataset.md: boxes of any aspect,
// vessels of random depth, wall and curvature): the same seed gives the same
// objects. Names are the family's and a number ("randbowl12").
std::vector<ObjectModel> build_random_catalog(std::uint64_t seed, int count);

}  // namespace spatialrel::synth
