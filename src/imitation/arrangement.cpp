#include "imitation/arrangement.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <unordered_map>

#include <Eigen/Geometry>

namespace spatialrel::imitation {

namespace {

// A 2-D grid cell (cx, cy) as one hash key. Shifted as unsigned: shifting a
// negative cx left is undefined behaviour (UBSan, tests/imitation under
// scripts/test.sh --sanitize); the bits are those of the signed shift on
// two's-complement machines.
long long cell_key(long long cx, long long cy) {
  return static_cast<long long>(static_cast<std::uint64_t>(cx) << 32) ^
         static_cast<long long>(static_cast<std::uint32_t>(cy));
}

// The highest point of a cloud per grid cell, dilated by one cell.
class HeightField {
 public:
  HeightField(const Eigen::Matrix3Xf& points, double cell) : cell_(cell) {
    std::unordered_map<long long, float> raw;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const long long k = key(cell_of(points(0, i)), cell_of(points(1, i)));
      auto [it, fresh] = raw.emplace(k, points(2, i));
      if (!fresh) it->second = std::max(it->second, points(2, i));
    }
    // Empty cells next to occupied ones take their neighbours' highest
    // point (sampling gaps); occupied cells keep their own, so a sloping
    // wall is not raised by its neighbour's height.
    top_ = raw;
    for (const auto& [k, z] : raw) {
      const long long cx = k >> 32, cy = static_cast<int>(k & 0xffffffff);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy) {
          const long long n = key(cx + dx, cy + dy);
          if (raw.count(n) != 0) continue;
          auto [it, fresh] = top_.emplace(n, z);
          if (!fresh) it->second = std::max(it->second, z);
        }
    }
  }
  // The height at (x, y), or -infinity where the cloud is not.
  float at(float x, float y) const {
    const auto it = top_.find(key(cell_of(x), cell_of(y)));
    return it == top_.end() ? -std::numeric_limits<float>::infinity() : it->second;
  }

 private:
  long long cell_of(float v) const { return static_cast<long long>(std::floor(v / cell_)); }
  static long long key(long long cx, long long cy) { return cell_key(cx, cy); }
  double cell_;
  std::unordered_map<long long, float> top_;
};

double lowest_z(const Scene& scene, int i) { return scene.world_points(i).row(2).minCoeff(); }

// How far object `moving` can fall onto the table or onto `support`.
double fall_distance(const Eigen::Matrix3Xf& moving, const HeightField& support, double table_z) {
  double fall = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < moving.cols(); ++i) {
    const double z = moving(2, i);
    double below = table_z;
    // Only what is below the point supports it: a higher point of the
    // support in the same column is beside it (a side contact, a wall
    // the height field's dilation reached) or above it (an overhang).
    const double h = support.at(moving(0, i), moving(1, i));
    if (h <= z) below = std::max(below, h);
    fall = std::min(fall, z - below);
  }
  return fall;
}

Eigen::Vector3d centroid(const Scene& scene, int i) {
  return scene.world_points(i).rowwise().mean().cast<double>();
}

}  // namespace

double lowest_point(const Scene& scene) { return std::min(lowest_z(scene, 0), lowest_z(scene, 1)); }

void settle(Scene* scene, double table_z, double cell, int fixed_object) {
  const int first = fixed_object >= 0 ? fixed_object : lowest_z(*scene, 0) <= lowest_z(*scene, 1) ? 0 : 1;
  const int second = 1 - first;
  if (first != fixed_object) scene->poses[first].translation.z() -= lowest_z(*scene, first) - table_z;
  const HeightField support(scene->world_points(first), cell);
  const double fall = fall_distance(scene->world_points(second), support, table_z);
  if (std::isfinite(fall)) scene->poses[second].translation.z() -= fall;
}

void anchor(Scene* scene, const Scene& initial, int anchor_object, double table_z) {
  Eigen::Vector3d shift = centroid(initial, anchor_object) - centroid(*scene, anchor_object);
  shift.z() = table_z - lowest_point(*scene);
  for (Pose& p : scene->poses) p.translation += shift;
}

namespace {

// Rotates object i about a horizontal world axis through its origin.
void tilt(Scene* s, int i, const Eigen::Vector3d& axis, double angle) {
  const Pose r = Pose::FromAxisAngle(axis, angle);
  const Eigen::Quaterniond a(r.rotation[0], r.rotation[1], r.rotation[2], r.rotation[3]);
  const Eigen::Vector4d& q0 = s->poses[i].rotation;
  const Eigen::Quaterniond b = a * Eigen::Quaterniond(q0[0], q0[1], q0[2], q0[3]).normalized();
  s->poses[i].rotation << b.w(), b.x(), b.y(), b.z();
}

// How far `mover` can slide along `sign` * axis `axis` towards `still`
// before it touches it: per column of a grid (side `cell`) in the plane
// normal to the axis, the gap between the mover's nearest and the still
// object's farthest point; infinite when no column holds both.
double gap_along(const Eigen::Matrix3Xf& still, const Eigen::Matrix3Xf& mover, int axis,
                 double sign, double cell) {
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  auto key = [&](const Eigen::Matrix3Xf& p, Eigen::Index i) {
    return cell_key(static_cast<long long>(std::floor(p(b, i) / cell)),
                    static_cast<int>(std::floor(p(c, i) / cell)));
  };
  // Along -sign the mover approaches: the still object's extreme towards it.
  std::unordered_map<long long, float> front;
  for (Eigen::Index i = 0; i < still.cols(); ++i) {
    const float v = static_cast<float>(sign) * still(axis, i);
    auto [it, fresh] = front.emplace(key(still, i), v);
    if (!fresh) it->second = std::max(it->second, v);
  }
  double gap = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < mover.cols(); ++i) {
    const auto it = front.find(key(mover, i));
    if (it != front.end()) gap = std::min(gap, static_cast<double>(sign * mover(axis, i) - it->second));
  }
  return gap;
}

}  // namespace

std::vector<StartArrangement> start_arrangements(const Scene& test, double table_z, double gap,
                                                 double cell, const std::vector<double>& steep_leans_deg) {
  std::vector<StartArrangement> out;
  out.push_back({"given", test.poses});
  auto add = [&](const std::string& name, Scene s) {
    settle(&s, table_z, cell);
    for (const StartArrangement& o : out) {
      bool same = true;
      for (int i = 0; i < 2; ++i)
        same = same && (o.poses[i].translation - s.poses[i].translation).norm() < 0.5 * cell &&
               o.poses[i].rotation.isApprox(s.poses[i].rotation, 1e-9);
      if (same) return;
    }
    out.push_back({name, s.poses});
  };
  const double tilt_angle = 20.0 * M_PI / 180.0;
  // Object `upper` over object `base` (offset by `corner` of the base's half
  // extents towards +x +y), above its highest point, optionally tilted; the
  // contact stage lowers it onto the base's top or into its cavity.
  auto over = [&](int upper, int base, double corner, bool tilted) {
    Scene s = test;
    if (tilted) tilt(&s, upper, Eigen::Vector3d::UnitX(), tilt_angle);
    s.poses[base].translation.z() -= lowest_z(s, base) - table_z;
    const Eigen::Matrix3Xf pb = s.world_points(base);
    const Eigen::Vector3d half =
        ((pb.rowwise().maxCoeff() - pb.rowwise().minCoeff()) / 2).cast<double>();
    const Eigen::Vector3d target = centroid(s, base) + corner * Eigen::Vector3d(half.x(), half.y(), 0);
    const Eigen::Vector3d shift = target - centroid(s, upper);
    s.poses[upper].translation.x() += shift.x();
    s.poses[upper].translation.y() += shift.y();
    s.poses[upper].translation.z() += pb.row(2).maxCoeff() + gap - lowest_z(s, upper);
    return s;
  };
  for (const auto& [upper, base] : {std::pair{1, 0}, std::pair{0, 1}}) {
    const std::string u = std::to_string(upper), b = std::to_string(base);
    // "Lowered onto" ends on the base's top or in its cavity.
    add(u + " lowered onto " + b, over(upper, base, 0.0, false));
    add(u + " lowered onto the corner of " + b, over(upper, base, 0.6, false));
    add(u + " tilted, lowered onto " + b, over(upper, base, 0.0, true));
  }
  // Beside: bounding boxes `distance` apart along the axis, both on the
  // table; leaning: the side object tilted towards the other first, so its
  // top reaches over to it.
  const std::array<std::tuple<const char*, int, double>, 4> sides = {
      std::tuple{"+x", 0, 1.0}, std::tuple{"-x", 0, -1.0}, std::tuple{"+y", 1, 1.0},
      std::tuple{"-y", 1, -1.0}};
  for (const auto& [mover, still] : {std::pair{1, 0}, std::pair{0, 1}}) {
    for (const auto& [side, axis, sign] : sides) {
      // touching, 4 gaps apart, leaning by 20 degrees, then leaning by each
      // of steep_leans_deg
      const int kinds = 3 + static_cast<int>(steep_leans_deg.size());
      for (int kind = 0; kind < kinds; ++kind) {
        if (mover == 0 && kind < 2) continue;  // beside is symmetric
        Scene s = test;
        if (kind >= 2) {
          // Tilt about the horizontal axis normal to the side direction so
          // the top moves towards the still object.
          const Eigen::Vector3d toward = sign * Eigen::Vector3d::Unit(axis) * (mover == 1 ? -1.0 : 1.0);
          const double angle = kind == 2 ? tilt_angle : steep_leans_deg[static_cast<std::size_t>(kind - 3)] * M_PI / 180;
          tilt(&s, mover, Eigen::Vector3d::UnitZ().cross(toward), angle);
        }
        const Eigen::Matrix3Xf p = s.world_points(still);
        const Eigen::Vector3d c = centroid(s, still) - centroid(s, mover);
        s.poses[mover].translation += Eigen::Vector3d(c.x(), c.y(), 0.0);
        const double dir = mover == 1 ? sign : -sign;
        const double edge_still = dir > 0 ? p.row(axis).maxCoeff() : p.row(axis).minCoeff();
        const Eigen::Matrix3Xf m = s.world_points(mover);
        const double edge_mover = dir > 0 ? m.row(axis).minCoeff() : m.row(axis).maxCoeff();
        const double distance = kind == 1 ? 4 * gap : 0.0;
        s.poses[mover].translation[axis] += edge_still - edge_mover + dir * distance;
        s.poses[mover].translation.z() -= lowest_z(s, mover) - table_z;
        if (kind != 1) {
          // Bounding boxes that touch leave curved or tilted shapes apart:
          // slide the mover on until its points meet the other's.
          settle(&s, table_z, cell);
          const double g = gap_along(s.world_points(still), s.world_points(mover), axis, dir, cell);
          if (std::isfinite(g)) s.poses[mover].translation[axis] -= dir * g;
        }
        const std::string what = kind == 0   ? " touching "
                                 : kind == 1 ? " beside "
                                 : kind == 2 ? " leaning on "
                                             : " leaning " + std::to_string(static_cast<int>(std::lround(
                                                                 steep_leans_deg[static_cast<std::size_t>(kind - 3)]))) +
                                                   " deg on ";
        add(std::to_string(mover) + what + std::to_string(still) + " (" + side + ")", s);
      }
    }
  }
  return out;
}

}  // namespace spatialrel::imitation
