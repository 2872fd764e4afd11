#include "imitation/contact.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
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

// Columns along a direction d: an orthonormal frame (d, b, c), a column
// being a cell (side `cell`) of the (b, c) plane (gap_along, gap_ahead).
struct Columns {
  Columns(const Eigen::Vector3d& direction, double cell_side)
      : d(direction.normalized().cast<float>()),
        b((std::abs(d.z()) < 0.9f ? Eigen::Vector3f::UnitZ() : Eigen::Vector3f::UnitX()).cross(d).normalized()),
        c(d.cross(b)),
        cell(cell_side) {}
  long long key(const Eigen::Vector3f& p) const {
    return cell_key(static_cast<long long>(std::floor(p.dot(b) / cell)),
                    static_cast<long long>(std::floor(p.dot(c) / cell)));
  }
  // Per column, the largest p . d of the points in it.
  std::unordered_map<long long, float> farthest(const Eigen::Matrix3Xf& points) const {
    std::unordered_map<long long, float> out;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const Eigen::Vector3f p = points.col(i);
      const float v = p.dot(d);
      auto [it, fresh] = out.emplace(key(p), v);
      if (!fresh) it->second = std::max(it->second, v);
    }
    return out;
  }
  Eigen::Vector3f d, b, c;
  double cell;
};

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

}  // namespace

void rest_on_supports(Scene* scene, double table_z, double cell, int fixed_object) {
  const int first = fixed_object >= 0 ? fixed_object : scene->lowest_z(0) <= scene->lowest_z(1) ? 0 : 1;
  const int second = 1 - first;
  if (first != fixed_object) scene->poses[first].translation.z() -= scene->lowest_z(first) - table_z;
  const HeightField support(scene->world_points(first), cell);
  const double fall = fall_distance(scene->world_points(second), support, table_z);
  if (std::isfinite(fall)) scene->poses[second].translation.z() -= fall;
}

void rotate_object(Scene* scene, int i, const Eigen::Quaterniond& rotation) {
  scene->poses[i].rotation = rotation * scene->poses[i].rotation.normalized();
}

double gap_along(const Eigen::Matrix3Xf& still, const Eigen::Matrix3Xf& mover, const Eigen::Vector3d& direction,
                 double cell) {
  const Columns columns(direction, cell);
  // The still object's extreme towards the mover, per column.
  const std::unordered_map<long long, float> front = columns.farthest(still);
  double gap = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < mover.cols(); ++i) {
    const Eigen::Vector3f p = mover.col(i);
    const auto it = front.find(columns.key(p));
    if (it != front.end()) gap = std::min(gap, static_cast<double>(p.dot(columns.d) - it->second));
  }
  return gap;
}

double gap_ahead(const Eigen::Matrix3Xf& still, const Eigen::Matrix3Xf& mover, const Eigen::Vector3d& direction,
                 double cell, double ignore_below_z) {
  const Columns columns(direction, cell);
  // The mover's extreme along the direction, per column.
  const std::unordered_map<long long, float> front = columns.farthest(mover);
  double gap = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < still.cols(); ++i) {
    const Eigen::Vector3f p = still.col(i);
    if (p.z() < ignore_below_z) continue;
    const auto it = front.find(columns.key(p));
    if (it == front.end()) continue;
    const double g = p.dot(columns.d) - it->second;
    if (g >= 0) gap = std::min(gap, g);
  }
  return gap;
}

}  // namespace spatialrel::imitation
