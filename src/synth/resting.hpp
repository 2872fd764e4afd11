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
  // Contacts: the vertices within this of the lowest one (m). Tight, so that
  // a can lying on its side touches along one facet of its wall (it rolls
  // at a small tilt), not three.
  double contact_band = 0.0005;
  // The upright is the rest that tips last (RestingPose::tip_deg); the
  // file's own orientation (down = -z) when it is a rest that tips within
  // this of it (equivalent rests: a cube's faces).
  double equivalent_tip_deg = 2.0;
  // The search frame: the mesh's principal axes when its box in them is
  // smaller than this share of its box in the file's frame, else the
  // file's.
  double principal_frame_share = 0.9;
};

// The stable rests of `mesh` (closed, metres; down directions and rotations
// in its frame), the upright first, then by tipping angle
// (RestingPose::tip_deg), larger first. `drops` (optional)
// receives the number of simulated drops. Empty when the simulation cannot
// build a collision shape (a mesh too thin); `why` says why.
std::vector<RestingPose> find_resting_poses(const TriangleMesh& mesh, const RestSearchOptions& options = {},
                                            int* drops = nullptr, std::string* why = nullptr);

// The rotation that turns `down` (object frame) to -z by the shortest turn.
Eigen::Matrix3d rotation_to_rest_on(const Eigen::Vector3d& down);

// The volume centroid of a closed mesh.
Eigen::Vector3d volume_centroid(const TriangleMesh& mesh);

}  // namespace spatialrel::synth
