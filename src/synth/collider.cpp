#include "synth/collider.hpp"

#include <limits>
#include <utility>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include "spatialrel/error.hpp"

namespace spatialrel::synth {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Traits = CGAL::AABB_traits<Kernel, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

Point to_point(const Eigen::Vector3d& p) { return Point(p.x(), p.y(), p.z()); }

}  // namespace

struct Collider::Impl {
  // Surface_mesh and trees per part; the trees refer to the meshes, so both
  // live in stable storage (unique_ptr) and never move.
  std::vector<std::unique_ptr<Mesh>> meshes;
  std::vector<std::unique_ptr<Tree>> trees;
};

Collider::Collider(std::vector<TriangleMesh> parts) : parts_(std::move(parts)), impl_(new Impl) {
  SPATIALREL_CHECK(!parts_.empty(), "a collider needs at least one mesh");
  for (const TriangleMesh& part : parts_) {
    auto mesh = std::make_unique<Mesh>();
    std::vector<Mesh::Vertex_index> v;
    v.reserve(part.vertices.cols());
    for (Eigen::Index i = 0; i < part.vertices.cols(); ++i) {
      v.push_back(mesh->add_vertex(to_point(part.vertices.col(i))));
    }
    for (Eigen::Index f = 0; f < part.faces.cols(); ++f) {
      const int i0 = part.faces(0, f), i1 = part.faces(1, f), i2 = part.faces(2, f);
      SPATIALREL_CHECK(i0 >= 0 && i1 >= 0 && i2 >= 0 && i0 < part.vertices.cols() &&
                           i1 < part.vertices.cols() && i2 < part.vertices.cols(),
                       "mesh face index out of range");
      if (i0 == i1 || i1 == i2 || i0 == i2) continue;  // degenerate
      if (mesh->add_face(v[i0], v[i1], v[i2]) == Mesh::null_face()) {
        // Not manifold here (meshes from files often are not): keep the
        // triangle on its own vertices. Rays and distances still work;
        // containment needs the generator's closed meshes.
        mesh->add_face(mesh->add_vertex(to_point(part.vertices.col(i0))),
                       mesh->add_vertex(to_point(part.vertices.col(i1))),
                       mesh->add_vertex(to_point(part.vertices.col(i2))));
      }
    }
    auto tree = std::make_unique<Tree>(faces(*mesh).first, faces(*mesh).second, *mesh);
    tree->build();
    // Build the distance-query search tree now, so that later const queries
    // from several threads never race on its lazy construction.
    tree->accelerate_distance_queries();
    (void)tree->squared_distance(Point(0, 0, 0));
    impl_->meshes.push_back(std::move(mesh));
    impl_->trees.push_back(std::move(tree));
  }
}

Collider::~Collider() = default;
Collider::Collider(Collider&&) noexcept = default;
Collider& Collider::operator=(Collider&&) noexcept = default;

double Collider::ray_distance(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const {
  const Point o = to_point(origin);
  const Kernel::Ray_3 ray(o, Kernel::Vector_3(dir.x(), dir.y(), dir.z()));
  double best = std::numeric_limits<double>::infinity();
  for (const auto& tree : impl_->trees) {
    const auto hit = tree->first_intersection(ray);
    if (!hit) continue;
    // A point, or a segment when the ray runs within a face. A ray in a
    // face's plane only grazes it and its computed end points are
    // ill-conditioned; the edges around the face give the contact instead.
    if (const Point* p = boost::get<Point>(&hit->first)) {
      best = std::min(best, std::sqrt(CGAL::to_double(CGAL::squared_distance(o, *p))));
    }
  }
  return best;
}

double Collider::surface_distance(const Eigen::Vector3d& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& tree : impl_->trees) {
    best = std::min(best, std::sqrt(CGAL::to_double(tree->squared_distance(to_point(p)))));
  }
  return best;
}

bool Collider::contains_in_part(const Eigen::Vector3d& p, int part) const {
  SPATIALREL_CHECK(part >= 0 && part < num_parts(), "part index out of range");
  // Side_of_triangle_mesh keeps per-query state, so each call makes its own
  // (cheap: it borrows the prebuilt tree).
  const CGAL::Side_of_triangle_mesh<Mesh, Kernel> side(*impl_->trees[part]);
  return side(to_point(p)) == CGAL::ON_BOUNDED_SIDE;
}

bool Collider::contains(const Eigen::Vector3d& p) const {
  for (int k = 0; k < num_parts(); ++k) {
    if (contains_in_part(p, k)) return true;
  }
  return false;
}

bool Collider::intersects(const Collider& other, const Eigen::Isometry3d& other_to_this) const {
  // Surfaces: every triangle of the other object against this object's
  // trees. The trees reject triangles far from this object at the root box.
  for (const TriangleMesh& part : other.parts_) {
    const Eigen::Matrix3Xd v = other_to_this * part.vertices;
    for (Eigen::Index f = 0; f < part.faces.cols(); ++f) {
      const Kernel::Triangle_3 t(to_point(v.col(part.faces(0, f))), to_point(v.col(part.faces(1, f))),
                                 to_point(v.col(part.faces(2, f))));
      for (const auto& tree : impl_->trees) {
        if (tree->do_intersect(t)) return true;
      }
    }
  }
  // No surfaces cross: a part can still lie wholly inside the other object.
  // Then all of its vertices are inside, so testing one suffices.
  for (const TriangleMesh& part : other.parts_) {
    if (contains(other_to_this * Eigen::Vector3d(part.vertices.col(0)))) return true;
  }
  const Eigen::Isometry3d this_to_other = other_to_this.inverse();
  for (const TriangleMesh& part : parts_) {
    if (other.contains(this_to_other * Eigen::Vector3d(part.vertices.col(0)))) return true;
  }
  return false;
}

}  // namespace spatialrel::synth
