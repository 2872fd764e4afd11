// The generator's kitchen objects: closed triangle meshes built from a few
// parametric shapes, with the facts the scene sampler needs about each.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/io.hpp"
#include "synth/rng.hpp"

namespace spatialrel::synth {

// ------------------------------------------------------------ mesh builders
//
// All builders return closed, consistently oriented meshes (faces
// counter-clockwise seen from outside).

// A random star-shaped outline: min_vertices + [0, more_vertices) vertices
// at angles 2 pi (k + j_k) / n, the jitter j_k in [-jitter, jitter] (below
// 0.5, so consecutive vertices stay less than 180 degrees apart), and radii
// min_radius to 1 of the ellipse of half axes rx, ry. Increasing angles
// about the origin make the polygon simple and star-shaped about it.
std::vector<Eigen::Vector2d> star_outline(Rng& rng, double rx, double ry, int min_vertices, int more_vertices,
                                          double jitter, double min_radius);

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

// The closed surface ((x/a)^(2/e2) + (y/b)^(2/e2))^(e2/e1) + (z/c)^(2/e1) = 1
// with semi-axes `half` = (a, b, c), centred at the origin: e1 shapes the
// vertical profile and e2 the horizontal section (near 0 square, 1 round or
// elliptic, 2 diamond). Vertices on a grid of `rings` latitudes (even) and
// `segments` longitudes (a multiple of four), plus the two poles.
TriangleMesh make_superquadric(const Eigen::Vector3d& half, double e1, double e2, int rings, int segments);

// The outline (counter-clockwise, star-shaped about the origin:
// star_shaped_about_origin) extruded from z = 0 to `height`.
TriangleMesh make_prism(const std::vector<Eigen::Vector2d>& outline, double height);
// The same, open at the top: walls between `outline` and `inner` (as
// inset_outline gives it, vertex for vertex), a floor at floor_z.
TriangleMesh make_hollow_prism(const std::vector<Eigen::Vector2d>& outline, const std::vector<Eigen::Vector2d>& inner,
                               double height, double floor_z);
// Whether the polygon's vertices run counter-clockwise in strictly
// increasing angle about the origin, once around (then it is simple and
// star-shaped about the origin).
bool star_shaped_about_origin(const std::vector<Eigen::Vector2d>& outline);
// The outline with every edge moved inwards by `wall` (mitred corners);
// false when that does not give a clean inner outline (not star-shaped
// about the origin, a folded rim, a wall pinched below 0.9 `wall`).
bool inset_outline(const std::vector<Eigen::Vector2d>& outline, double wall, std::vector<Eigen::Vector2d>* inner);
// A large axis-aligned rectangle within the simple polygon (a grid search
// over centres and aspect ratios, not the optimum): centre and half sides.
void inscribed_rectangle(const std::vector<Eigen::Vector2d>& polygon, Eigen::Vector2d* centre, Eigen::Vector2d* half);

// Number of faces whose edges are not shared by exactly two faces with
// opposite directions (0 for a closed, consistently oriented mesh).
int count_open_or_misoriented_edges(const TriangleMesh& mesh);

// Signed volume (positive for outward-facing triangles).
double signed_volume(const TriangleMesh& mesh);

// --------------------------------------------------------------- objects

enum class Family { kBox, kCan, kBottle, kBowl, kPlate, kMug, kTray };
constexpr int kNumFamilies = 7;
const char* family_name(Family family);

// A stable rest of an object from a file (resting.hpp): the object frame's
// direction that points down, the rotation that sets it so (the shortest
// turn of `down` to -z), and how firmly it stands.
struct RestingPose {
  Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double support_area = 0.0;  // m^2, convex hull of the contacts
  double com_height = 0.0;    // m, centre of mass above the table
  // Distance (m) of the centre of mass's projection inside the support
  // polygon, and the tilt that tips the object over its nearest edge,
  // atan(com_margin / com_height): larger is steadier.
  double com_margin = 0.0;
  double tip_deg = 0.0;
  int drops = 0;  // drops that came to rest in it
};

struct ObjectModel {
  std::string name;  // no '_' (the Freiburg scene names split on it)
  Family family = Family::kBox;
  // The random catalogue's other shapes of a family: "superquadric",
  // "prism" (solid star-shaped extrusion) or "dish" (open one); empty for
  // the family's own shape.
  std::string shape;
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
  // opening above. The fixed catalogue's cavities are centred (zero); a
  // random star-shaped dish's rectangle, or a mesh from a file, may lie off
  // the box centre (a mug's handle widens its box on one side).
  Eigen::Vector2d floor_centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d opening_centre = Eigen::Vector2d::Zero();
  // Objects from files: the file, its scale (metres per file unit), its
  // stable rests in the file's frame (the upright first; resting.hpp), and
  // the rotations of the object frame (upright) into those other rests the
  // generator may also place it in (on a side, flat on top, 4 cm high, as
  // the catalogue's lying boxes). Empty for the catalogues, whose boxes lie
  // by can_lie.
  std::string source_file;
  double file_scale = 0.0;
  std::vector<RestingPose> rests;
  std::vector<Eigen::Matrix3d> lying;
};

// The fixed catalogue (28 objects of 7 families, sizes in metres).
std::vector<ObjectModel> build_catalog();

// `count` objects of the seven families in turn (box, can, bottle, bowl,
// plate, mug, tray, box, ...), each with parameters drawn uniformly from
// ranges around the fixed catalogue's (docs/dataset.md: boxes of any aspect,
// vessels of random depth, wall and curvature). A third of the boxes are
// superquadrics (rounded boxes to pillows) and a third star-shaped prisms;
// a third of the cans and bottles are round superquadrics; a third of the
// trays star-shaped open dishes. The same seed gives the same objects.
// Names are the family's and a number ("randbowl12").
std::vector<ObjectModel> build_random_catalog(std::uint64_t seed, int count);

// One object of build_random_catalog's kind of `family`, drawn from the
// random stream `stream` (build_random_catalog's object i is
// build_random_object(mix_seed(seed, i), family of i, its name)).
ObjectModel build_random_object(std::uint64_t stream, Family family, const std::string& name);

}  // namespace spatialrel::synth
