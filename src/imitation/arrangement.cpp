#include "imitation/arrangement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace spatialrel::imitation {

namespace {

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
    for (const auto& [k, z] : raw) {
      const long long cx = k >> 32, cy = static_cast<int>(k & 0xffffffff);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy) {
          auto [it, fresh] = top_.emplace(key(cx + dx, cy + dy), z);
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
  static long long key(long long cx, long long cy) {
    return (cx << 32) ^ static_cast<long long>(static_cast<std::uint32_t>(cy));
  }
  double cell_;
  std::unordered_map<long long, float> top_;
};

double lowest_z(const Scene& scene, int i) { return scene.world_points(i).row(2).minCoeff(); }

// How far object `moving` can fall onto the table or onto `support`.
double fall_distance(const Eigen::Matrix3Xf& moving, const HeightField& support, double table_z,
                     double tolerance) {
  double fall = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < moving.cols(); ++i) {
    const double z = moving(2, i);
    double below = table_z;
    const double h = support.at(moving(0, i), moving(1, i));
    if (h <= z + tolerance) below = std::max(below, h);
    fall = std::min(fall, z - below);
  }
  return fall;
}

Eigen::Vector3d centroid(const Scene& scene, int i) {
  return scene.world_points(i).rowwise().mean().cast<double>();
}

}  // namespace

double lowest_point(const Scene& scene) { return std::min(lowest_z(scene, 0), lowest_z(scene, 1)); }

void settle(Scene* scene, double table_z, double cell, double tolerance) {
  const int first = lowest_z(*scene, 0) <= lowest_z(*scene, 1) ? 0 : 1;
  const int second = 1 - first;
  scene->poses[first].translation.z() -= lowest_z(*scene, first) - table_z;
  const HeightField support(scene->world_points(first), cell);
  const double fall = fall_distance(scene->world_points(second), support, table_z, tolerance);
  if (std::isfinite(fall)) scene->poses[second].translation.z() -= fall;
}

void anchor(Scene* scene, const Scene& initial, int anchor_object, double table_z) {
  Eigen::Vector3d shift = centroid(initial, anchor_object) - centroid(*scene, anchor_object);
  shift.z() = table_z - lowest_point(*scene);
  for (Pose& p : scene->poses) p.translation += shift;
}

std::vector<StartArrangement> start_arrangements(const Scene& test, double table_z, double gap,
                                                 double cell, double tolerance) {
  std::vector<StartArrangement> out;
  out.push_back({"given", test.poses});
  auto add = [&](const std::string& name, Scene s, bool settle_it) {
    if (settle_it) settle(&s, table_z, cell, tolerance);
    for (const StartArrangement& o : out) {
      bool same = true;
      for (int i = 0; i < 2; ++i)
        same = same && (o.poses[i].translation - s.poses[i].translation).norm() < 0.5 * cell &&
               o.poses[i].rotation.isApprox(s.poses[i].rotation, 1e-9);
      if (same) return;
    }
    out.push_back({name, s.poses});
  };
  // Object `upper` centred over object `base`, its lowest point at `z`.
  auto centred = [&](int upper, int base, bool on_top) {
    Scene s = test;
    s.poses[base].translation.z() -= lowest_z(s, base) - table_z;
    const Eigen::Vector3d over = centroid(s, base) - centroid(s, upper);
    s.poses[upper].translation.x() += over.x();
    s.poses[upper].translation.y() += over.y();
    const double top = s.world_points(base).row(2).maxCoeff();
    // On top: resting on the base's highest point. Inside: lowered from
    // above, so it ends on the base's floor when it fits its opening.
    s.poses[upper].translation.z() += top + (on_top ? 0.0 : gap) - lowest_z(s, upper);
    return s;
  };
  add("1 on top of 0", centred(1, 0, true), false);
  add("0 on top of 1", centred(0, 1, true), false);
  add("1 lowered into 0", centred(1, 0, false), true);
  add("0 lowered into 1", centred(0, 1, false), true);
  // Beside: bounding boxes `gap` apart along the axis, both on the table.
  for (const auto& [name, axis, sign] :
       {std::tuple{"1 beside 0 (+x)", 0, 1.0}, std::tuple{"1 beside 0 (-x)", 0, -1.0},
        std::tuple{"1 beside 0 (+y)", 1, 1.0}, std::tuple{"1 beside 0 (-y)", 1, -1.0}}) {
    Scene s = test;
    const Eigen::Matrix3Xf p0 = s.world_points(0), p1 = s.world_points(1);
    const Eigen::Vector3d over = centroid(s, 0) - centroid(s, 1);
    s.poses[1].translation += Eigen::Vector3d(over.x(), over.y(), 0.0);
    const double edge0 = sign > 0 ? p0.row(axis).maxCoeff() : p0.row(axis).minCoeff();
    const Eigen::Matrix3Xf moved = s.world_points(1);
    const double edge1 = sign > 0 ? moved.row(axis).minCoeff() : moved.row(axis).maxCoeff();
    s.poses[1].translation[axis] += edge0 - edge1 + sign * gap;
    add(name, s, true);
  }
  return out;
}

}  // namespace spatialrel::imitation
