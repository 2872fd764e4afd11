#include "synth/resting.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "relation/hull2d.hpp"
#include "spatialrel/feasibility.hpp"
#include "synth/rng.hpp"

namespace spatialrel::synth {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The support of `mesh` turned by `r` and resting on its lowest vertex:
// the contacts' hull area, the centre of mass's height and its signed
// distance inside the hull (negative outside; minus its distance to the
// contacts for a hull of fewer than three corners).
void measure_support(const TriangleMesh& mesh, const Eigen::Vector3d& com, const Eigen::Matrix3d& r, double band,
                     RestingPose* rest) {
  const Eigen::Matrix3Xd v = r * mesh.vertices;
  const double low = v.row(2).minCoeff();
  std::vector<Eigen::Vector2d> contacts;
  for (Eigen::Index i = 0; i < v.cols(); ++i) {
    if (v(2, i) <= low + band) contacts.emplace_back(v(0, i), v(1, i));
  }
  const Eigen::Vector3d c = r * com;
  const Eigen::Vector2d q = c.head<2>();
  rest->com_height = c.z() - low;
  const std::vector<Eigen::Vector2d> h = relation::convex_hull(contacts);
  double area = 0.0;
  for (std::size_t i = 0; i < h.size() && h.size() >= 3; ++i) {
    const Eigen::Vector2d& a = h[i];
    const Eigen::Vector2d& b = h[(i + 1) % h.size()];
    area += 0.5 * (a.x() * b.y() - a.y() * b.x());
  }
  rest->support_area = area;
  if (h.size() < 3 || area < 1e-10) {
    double d = 1e9;
    for (const auto& p : contacts) d = std::min(d, (p - q).norm());
    rest->com_margin = -d;
  } else {
    double margin = 1e9;
    for (std::size_t i = 0; i < h.size(); ++i) {
      const Eigen::Vector2d e = h[(i + 1) % h.size()] - h[i];
      const Eigen::Vector2d w = q - h[i];
      margin = std::min(margin, (e.x() * w.y() - e.y() * w.x()) / e.norm());  // left of a ccw edge: inside
    }
    rest->com_margin = margin;
  }
  rest->tip_deg = std::atan2(std::max(rest->com_margin, 0.0), std::max(rest->com_height, 1e-9)) / kDeg;
}

// The object, released `height` above the table with rotation r, where it
// comes to rest: its final rotation, and how far its centre of mass moved
// (m). The other body of the two-object simulation is a small cube pinned
// far away.
bool drop(const ObjectCloud& object, const ObjectCloud& far_cube, const Eigen::Matrix3d& r, double height,
          Eigen::Matrix3d* rest, double* moved, std::string* why) {
  Scene scene;
  scene.objects = {object, far_cube};
  const double low = (r.cast<float>() * object.points).row(2).minCoeff();
  scene.poses[0].rotation = Eigen::Quaterniond(r);
  scene.poses[0].translation = Eigen::Vector3d(0, 0, height - low);
  scene.poses[1].translation = Eigen::Vector3d(100, 100, 0.05);
  std::array<ObjectFreedom, 2> freedom;
  freedom[1].translate = false;
  freedom[1].rotation = ObjectFreedom::Rotation::kFixed;
  FeasibilityOptions physics;
  physics.simulation_seconds = 3.0;
  std::array<Pose, 2> poses;
  if (!drop_onto_table(scene, 0.0, physics, &poses, why, freedom)) return false;
  *rest = poses[0].rotation.normalized().toRotationMatrix();
  const Eigen::Vector3d c = object.points.cast<double>().rowwise().mean();
  *moved = ((*rest * c + poses[0].translation) - (r * c + scene.poses[0].translation)).head<2>().norm();
  return true;
}

// `d` set exactly onto the file frame's axis it is within `deg` of (a mesh
// modelled square to its axes rests square to them; the simulation's
// single precision and its compound of boxes leave a fraction of a degree).
Eigen::Vector3d snap_to_axis(const Eigen::Vector3d& d, double deg) {
  Eigen::Index a = 0;
  d.cwiseAbs().maxCoeff(&a);
  if (std::abs(d[a]) < std::cos(deg * kDeg)) return d;
  return Eigen::Vector3d::Unit(a) * (d[a] > 0 ? 1.0 : -1.0);
}

}  // namespace

Eigen::Matrix3d rotation_to_rest_on(const Eigen::Vector3d& down) {
  return Eigen::Quaterniond::FromTwoVectors(down.normalized(), -Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Eigen::Vector3d volume_centroid(const TriangleMesh& mesh) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double volume = 0.0;
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)), b = mesh.vertices.col(mesh.faces(1, f)),
                          c = mesh.vertices.col(mesh.faces(2, f));
    const double v = a.dot(b.cross(c)) / 6.0;  // signed tetrahedron with the origin
    volume += v;
    sum += v * (a + b + c) / 4.0;
  }
  if (std::abs(volume) < 1e-15) return mesh.vertices.rowwise().mean();
  return sum / volume;
}

namespace {

// The stable rests of `mesh` in its own frame, unsorted.
std::vector<RestingPose> rests_in_frame(const TriangleMesh& mesh, const RestSearchOptions& options, int* drops,
                                        std::string* why) {
  ObjectCloud object{"object", sample_surface(mesh, options.spacing, options.seed)};
  // Its centre of mass as the simulation weighs it (uniform surface
  // density); the static check below uses the solid's.
  ObjectCloud far_cube{"far", Eigen::Matrix3Xf(3, 0)};
  {
    TriangleMesh cube;
    cube.vertices.resize(3, 8);
    for (int i = 0; i < 8; ++i) cube.vertices.col(i) = 0.02 * Eigen::Vector3d(i & 1, (i >> 1) & 1, (i >> 2) & 1);
    cube.faces.resize(3, 12);
    const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                          {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    for (int k = 0; k < 12; ++k) cube.faces.col(k) = Eigen::Vector3i(f[k][0], f[k][1], f[k][2]);
    far_cube.points = sample_surface(cube, 0.004, 1);
  }
  // The drops' start orientations, as the direction that points down.
  std::vector<Eigen::Vector3d> starts;
  for (int a = 0; a < 3; ++a) {
    for (double s : {-1.0, 1.0}) starts.push_back(s * Eigen::Vector3d::Unit(a));
  }
  for (int k = 0; k < 8; ++k) {
    starts.push_back(Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1).normalized());
  }
  Rng rng(options.seed);
  for (int k = 0; k < options.random_drops; ++k) {
    Eigen::Vector3d d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    starts.push_back(d.norm() > 1e-6 ? d.normalized() : Eigen::Vector3d::UnitX());
  }
  const int n = static_cast<int>(starts.size());
  std::vector<Eigen::Vector3d> ended(static_cast<std::size_t>(n));
  std::vector<char> ok(static_cast<std::size_t>(n), 0);
  std::string problem;
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < n; ++k) {
    Eigen::Matrix3d rest;
    double moved = 0;
    std::string w;
    if (drop(object, far_cube, rotation_to_rest_on(starts[static_cast<std::size_t>(k)]), options.drop_height, &rest,
             &moved, &w)) {
      ended[static_cast<std::size_t>(k)] = rest.transpose() * -Eigen::Vector3d::UnitZ();
      ok[static_cast<std::size_t>(k)] = 1;
    } else {
#pragma omp critical
      problem = w;
    }
  }
  if (drops) *drops = n;
  // The distinct rests the drops ended in, in the order of the starts.
  std::vector<RestingPose> found;
  for (int k = 0; k < n; ++k) {
    if (!ok[static_cast<std::size_t>(k)]) continue;
    const Eigen::Vector3d d = snap_to_axis(ended[static_cast<std::size_t>(k)], options.settle_deg);
    bool seen = false;
    for (RestingPose& r : found) {
      if (r.down.dot(d) >= std::cos(options.same_rest_deg * kDeg)) {
        ++r.drops;
        seen = true;
        break;
      }
    }
    if (!seen) {
      RestingPose r;
      r.down = d;
      r.drops = 1;
      found.push_back(r);
    }
  }
  if (found.empty()) {
    if (why) *why = problem;
    return {};
  }
  // Each one is dropped again from where it came to rest, tilted a little:
  // a stable rest rights itself (a rolling or tipping object was caught in
  // motion when the first drop's time ran out, or balanced on an edge), and
  // its centre of mass is inside the contacts' polygon, not on its edge.
  const Eigen::Vector3d com = volume_centroid(mesh);
  const double band = options.contact_band;
  std::vector<char> stable(found.size(), 0);
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < static_cast<int>(found.size()); ++k) {
    RestingPose& r = found[static_cast<std::size_t>(k)];
    const Eigen::Matrix3d start = rotation_to_rest_on(r.down);
    const Eigen::Matrix3d tilt =
        Eigen::AngleAxisd(options.settle_tilt_deg * kDeg, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    Eigen::Matrix3d rest;
    double moved = 0;
    if (!drop(object, far_cube, tilt * start, options.drop_height, &rest, &moved, nullptr)) continue;
    const Eigen::Vector3d d = rest.transpose() * -Eigen::Vector3d::UnitZ();
    if (std::acos(std::clamp(d.dot(r.down), -1.0, 1.0)) >= options.settle_deg * kDeg ||
        moved >= options.settle_distance) {
      continue;
    }
    r.rotation = start;
    measure_support(mesh, com, start, band, &r);
    stable[static_cast<std::size_t>(k)] = r.com_margin >= options.support_margin ? 1 : 0;
  }
  std::vector<RestingPose> rests;
  for (std::size_t k = 0; k < found.size(); ++k) {
    if (stable[k]) rests.push_back(found[k]);
  }
  if (rests.empty()) {
    // Every drop was caught moving (a sphere rolls on): the rest the most
    // drops ended in stands for the object.
    RestingPose r = *std::max_element(found.begin(), found.end(),
                                      [](const RestingPose& a, const RestingPose& b) { return a.drops < b.drops; });
    r.rotation = rotation_to_rest_on(r.down);
    measure_support(mesh, com, r.rotation, band, &r);
    rests.push_back(r);
  }
  return rests;
}

double box_volume(const Eigen::Matrix3Xd& v) { return (v.rowwise().maxCoeff() - v.rowwise().minCoeff()).prod(); }

}  // namespace

std::vector<RestingPose> find_resting_poses(const TriangleMesh& mesh, const RestSearchOptions& options, int* drops,
                                            std::string* why) {
  // The search runs in the frame that fits the object's box most tightly:
  // the file's, or its principal axes when those fit clearly tighter (a
  // mesh turned by an arbitrary rotation). The simulation's collision
  // shape is a compound of boxes square to that frame (feasibility.hpp), so
  // a flat face square to it stays flat instead of becoming a staircase.
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();  // its axes as columns, in the file's frame
  {
    // The surface's second moments, integrated exactly over the triangles
    // (for a triangle of area A and corners v_i: A / 12 (sum v_i v_i^T +
    // (sum v_i)(sum v_i)^T)), so that a cuboid's axes come out exact.
    double area = 0;
    Eigen::Vector3d first = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
      const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)), b = mesh.vertices.col(mesh.faces(1, f)),
                            c = mesh.vertices.col(mesh.faces(2, f));
      const double A = 0.5 * (b - a).cross(c - a).norm();
      const Eigen::Vector3d sum = a + b + c;
      area += A;
      first += A * sum / 3.0;
      second += A / 12.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + sum * sum.transpose());
    }
    const Eigen::Vector3d mean = first / std::max(area, 1e-300);
    const Eigen::Matrix3d cov = second / std::max(area, 1e-300) - mean * mean.transpose();
    Eigen::Matrix3d axes = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors();
    if (axes.determinant() < 0) axes.col(0) = -axes.col(0);
    if (box_volume(axes.transpose() * mesh.vertices) < options.principal_frame_share * box_volume(mesh.vertices)) {
      frame = axes;
    }
  }
  TriangleMesh work = mesh;
  work.vertices = frame.transpose() * mesh.vertices;
  std::vector<RestingPose> rests = rests_in_frame(work, options, drops, why);
  for (RestingPose& r : rests) {
    r.down = frame * r.down;
    r.rotation = r.rotation * frame.transpose();
  }
  // The steadiest first: the rest that tips last (the largest support for
  // the height of the centre of mass).
  std::stable_sort(rests.begin(), rests.end(),
                   [](const RestingPose& a, const RestingPose& b) { return a.tip_deg > b.tip_deg; });
  // Among rests as steady as that (a cube's six faces), the file's own
  // orientation, if it is one.
  for (std::size_t k = 1; k < rests.size(); ++k) {
    if (rests[k].down.z() < -std::cos(options.same_rest_deg * kDeg) &&
        rests[k].tip_deg >= rests.front().tip_deg - options.equivalent_tip_deg) {
      std::rotate(rests.begin(), rests.begin() + static_cast<std::ptrdiff_t>(k),
                  rests.begin() + static_cast<std::ptrdiff_t>(k) + 1);
      break;
    }
  }
  return rests;
}

}  // namespace spatialrel::synth
