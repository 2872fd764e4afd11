// The stable resting poses of an object from a mesh file, found by dropping
// it onto the table in the rigid-body simulation of feasibility.hpp
// (drop_onto_table) from several orientations, so that a mesh given in any
// orientation is set on a face it can stand on (docs/dataset.md, "Resting
// poses").
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/io.hpp"
#include "synth/catalog.hpp"

namespace spatialrel::synth {

struct RestSearchOptions {
  // Drops from the six axis-aligned faces, the eight box corners (which
  // tip onto an edge and then a face) and this many random orientations.
  int random_drops = 4;
  std::uint64_t seed = 1;
  // The object is released this high above the table (m), tilted by
  // start_tilt_deg about a horizontal axis (no start balanced on an edge).
  double drop_height = 0.005;
  double start_tilt_deg = 2.0;
  // Surface sampling of the collision shape (m).
  double spacing = 0.003;
  // Two rests are one when their down directions (object frame) differ by
  // less than this.
  double same_rest_deg = 10.0;
  // A rest is stable when a second drop from it, tilted by settle_tilt_deg,
  // ends less than settle_deg from it with the centre of mass moved less
  // than settle_distance, and the centre of mass lies at least
  // support_margin inside the support polygon.
  double settle_tilt_deg = 1.5;
  double settle_deg = 3.0;
  double settle_distance = 0.005;
  double support_margin = 0.001;
  // Contacts: the vertices within this of the lowest one, at least
  // contact_band m.
  double contact_band = 0.0015;
  // The file's own orientation (down = -z) is kept as the upright when it
  // is a stable rest that tips only past this angle; otherwise the rest
  // that tips last is the upright.
  double keep_file_orientation_deg = 10.0;
};

// The stable rests of `mesh` (closed, metres), the upright first, then by
// tipping angle (RestingPose::tip_deg), larger first. `drops` (optional)
// receives the number of simulated drops. Empty when the simulation cannot
// build a collision shape (a mesh too thin); `why` says why.
std::vector<RestingPose> find_resting_poses(const TriangleMesh& mesh, const RestSearchOptions& options = {},
                                            int* drops = nullptr, std::string* why = nullptr);

// The rotation that turns `down` (object frame) to -z by the shortest turn.
Eigen::Matrix3d rotation_to_rest_on(const Eigen::Vector3d& down);

// The volume centroid of a closed mesh.
Eigen::Vector3d volume_centroid(const TriangleMesh& mesh);

}  // namespace spatialrel::synth
