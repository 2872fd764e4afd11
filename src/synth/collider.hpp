// Exact geometric queries on an object's closed meshes (CGAL AABB trees):
// ray casting, distance to the surface, point containment and mesh-mesh
// intersection. This and collider.cpp are the only places that include
// CGAL, which compiles slowly. All queries are in the object's own frame;
// callers move query points in with the inverse pose.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialrel/io.hpp"

namespace spatialrel::synth {

class Collider {
 public:
  // `parts`: closed, outward-oriented triangle meshes (e.g. a mug's body and
  // handle); they may overlap each other.
  explicit Collider(std::vector<TriangleMesh> parts);
  ~Collider();
  Collider(Collider&&) noexcept;
  Collider& operator=(Collider&&) noexcept;

  // Distance along the unit direction `dir` from `origin` to the first
  // surface hit; +infinity if the ray misses every part.
  double ray_distance(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
  // Distance from `p` to the nearest surface point of any part.
  double surface_distance(const Eigen::Vector3d& p) const;
  // Whether `p` lies strictly inside part `part` / inside any part.
  bool contains_in_part(const Eigen::Vector3d& p, int part) const;
  bool contains(const Eigen::Vector3d& p) const;
  // Whether the surfaces of `other`, moved into this frame by
  // `other_to_this`, cross or touch this object's surfaces, or one object's
  // part lies wholly inside the other's. Exact predicates.
  bool intersects(const Collider& other, const Eigen::Isometry3d& other_to_this) const;

  const std::vector<TriangleMesh>& parts() const { return parts_; }
  int num_parts() const { return static_cast<int>(parts_.size()); }

 private:
  struct Impl;
  std::vector<TriangleMesh> parts_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialrel::synth
