// What the oracle knows about one world-frame cloud beyond its points: its
// sampling spacing, a nearest-neighbour search, local surface estimates and
// a solid model. Built once per cloud and per judgement; all queries are
// const (callers pass their own scratch buffers), so one model may be shared
// by threads.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "relation/search.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel::relation {

// The solid model's voxel classes.
enum class Region : std::uint8_t {
  kExterior,  // reachable from outside without crossing the surface (a cavity open to the outside too)
  kSurface,   // a voxel with a sample or next to one (26-neighbourhood)
  kInterior,  // enclosed by the surface: a closed object's material
};

// The surface near a query point, from its nearest samples.
struct SurfaceEstimate {
  double nearest = std::numeric_limits<double>::infinity();   // distance to the nearest sample
  double distance = std::numeric_limits<double>::infinity();  // estimated distance to the surface
  // The neighbourhood is flat: `normal` (unit, either sign) and `centroid`
  // describe the local tangent plane.
  bool planar = false;
  // `distance` comes from the tangent plane (planar, and q lies over the
  // fitted patch); otherwise it is `nearest`.
  bool from_plane = false;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

// Buffers for the nearest-neighbour queries of one caller.
struct QueryScratch {
  std::vector<int> indices;
  std::vector<float> sq_distances;
};

class CloudModel {
 public:
  // `points` must be non-empty and finite (the caller validates them); the
  // model keeps a reference, so they must outlive it.
  // `reach`: the largest bound, beyond the sampling gap, that callers will
  // pass to nearest_sq for points near the cloud; a coarse occupancy grid of
  // that cell size answers "nothing that near" without a search.
  CloudModel(const Eigen::Matrix3Xf& points, const Backend& backend, const SamplingOptions& options,
             double reach);

  const Eigen::Matrix3Xf& points() const { return *points_; }
  const PointSearch& search() const { return *search_; }
  const Eigen::Vector3f& lo() const { return lo_; }
  const Eigen::Vector3f& hi() const { return hi_; }
  // Median nearest-neighbour distance (0 for a single point).
  double spacing() const { return spacing_; }
  // gap_factor x spacing: how far a surface point may be from every sample.
  double sampling_gap() const { return gap_; }
  double voxel_size() const { return voxel_; }

  // Squared distance from q to the nearest sample if below bound_sq (see
  // PointSearch::nearest_sq), skipping the search when the bounding box, the
  // solid model's surface voxels or the coarse occupancy grid show that no
  // sample is that near.
  float nearest_sq(const Eigen::Vector3f& q, float bound_sq) const;

  // Distance from q to the sampled surface. Near a flat or gently curved
  // neighbourhood it is the distance to the local tangent plane, clamped to
  // [nearest - h, nearest] (the true distance lies in that interval); where
  // the neighbourhood is not flat (an edge, a corner, both sides of a thin
  // wall) or q lies beside it, the nearest-sample distance.
  SurfaceEstimate surface(const Eigen::Vector3f& q, QueryScratch* scratch) const;

  Region region(const Eigen::Vector3f& q) const;

  // How deep q lies inside the object's material (0 outside). Interior
  // voxels: the estimated distance to the surface. Surface voxels: the side
  // of the local tangent plane, told apart by walking along its normal to
  // the first exterior and interior voxels; 0 where that is undecided (an
  // edge, a sheet thinner than the voxels).
  // `e` is surface(q); it is not needed (nor computed by callers) where
  // region(q) is exterior.
  double depth_inside(const Eigen::Vector3f& q, const SurfaceEstimate& e) const;

 private:
  std::int64_t voxel_index(const Eigen::Vector3f& q) const;  // -1 outside the grid
  void build_solid();
  void build_coarse(double cell);

  const Eigen::Matrix3Xf* points_;
  std::unique_ptr<PointSearch> search_;
  SamplingOptions options_;
  Eigen::Vector3f lo_, hi_;
  double spacing_ = 0.0;
  double gap_ = 0.0;
  // The solid model: a grid of `dims_` voxels of side `voxel_` from `origin_`.
  double voxel_ = 0.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Array3i dims_ = Eigen::Array3i::Zero();
  std::vector<Region> regions_;
  // Coarse cells of side `coarse_` from `coarse_origin_`: 1 where a sample
  // lies in the cell or one of its 26 neighbours, so a point in a 0 cell is
  // at least one cell away from every sample.
  double coarse_ = 0.0;
  Eigen::Vector3d coarse_origin_ = Eigen::Vector3d::Zero();
  Eigen::Array3i coarse_dims_ = Eigen::Array3i::Zero();
  std::vector<std::uint8_t> near_;
};

}  // namespace spatialrel::relation
