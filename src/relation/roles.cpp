// What an object's shape lets it be in a relation (relation.hpp,
// role_obstacle; docs/method.md §11, "Roles"): the facts the generator
// places its scenes by (src/synth/placement.cpp, SceneSampler::eligible),
// read from a cloud instead of a mesh description.
#include "relation/roles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include "spatialrel/error.hpp"

namespace spatialrel {

namespace relation {

namespace {

// The height field's cell: at least 4 mm, and 4 times the cloud's median
// nearest-neighbour distance, so that a cell of a face holds about a dozen
// of its points (an empty cell of a top would show the bottom through it).
constexpr double kMinCell = 0.004;
// A top point within this of the highest point belongs to the top face.
constexpr double kTopBand = 0.003;
// A cavity's cells within this height band of each other form its floor.
constexpr float kFloorBand = 0.003f;

std::string metres(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v << " m";
  return s.str();
}

// The sides of a box sorted, smallest first.
Eigen::Vector3f sorted(Eigen::Vector3f e) {
  std::sort(e.data(), e.data() + 3);
  return e;
}

// The median distance from up to 256 evenly spread points to their nearest
// neighbour in the cloud.
double spacing(const Eigen::Matrix3Xf& p) {
  const Eigen::Index n = p.cols();
  if (n < 2) return 0;
  const Eigen::Index probes = std::min<Eigen::Index>(n, 256);
  std::vector<float> nearest;
  for (Eigen::Index k = 0; k < probes; ++k) {
    const Eigen::Index i = k * n / probes;
    float best = std::numeric_limits<float>::infinity();
    for (Eigen::Index j = 0; j < n; ++j)
      if (j != i) best = std::min(best, (p.col(j) - p.col(i)).squaredNorm());
    nearest.push_back(best);
  }
  std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
  return std::sqrt(nearest[nearest.size() / 2]);
}

}  // namespace

ShapeFacts measure_shape(const Eigen::Matrix3Xf& points) {
  if (points.cols() == 0) throw DataError("an object without points has no shape");
  ShapeFacts f;
  const Eigen::Vector3f lo = points.rowwise().minCoeff(), hi = points.rowwise().maxCoeff();
  f.extent = hi - lo;
  const double cell = std::max(kMinCell, 4 * spacing(points));
  // The top's height field: the highest point per cell.
  std::map<std::pair<int, int>, float> top;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const auto k = std::make_pair(static_cast<int>(std::floor((points(0, i) - lo.x()) / cell)),
                                  static_cast<int>(std::floor((points(1, i) - lo.y()) / cell)));
    auto [it, fresh] = top.emplace(k, points(2, i));
    if (!fresh) it->second = std::max(it->second, points(2, i));
  }
  const float rim = hi.z();
  // Interior cells only: all four neighbours present (inside the footprint,
  // not its ragged border, whose highest points are the side walls').
  int interior = 0, flat = 0;
  int fx0 = 1 << 30, fx1 = -(1 << 30), fy0 = fx0, fy1 = fx1;
  int cx0 = fx0, cx1 = fx1, cy0 = fx0, cy1 = fx1;
  float floor_z = rim;
  for (const auto& [k, z] : top) {
    bool inner = true;
    for (const auto& d : {std::make_pair(1, 0), std::make_pair(-1, 0), std::make_pair(0, 1), std::make_pair(0, -1)})
      inner = inner && top.count({k.first + d.first, k.second + d.second}) > 0;
    if (!inner) continue;
    ++interior;
    if (z >= rim - kTopBand) {
      ++flat;
      fx0 = std::min(fx0, k.first), fx1 = std::max(fx1, k.first);
      fy0 = std::min(fy0, k.second), fy1 = std::max(fy1, k.second);
    }
  }
  // The cavity: cells at least 1 cm below the rim whose four neighbours are
  // too (a stray low cell is a gap in the sampling, not a cavity), walled
  // in - a cell within 5 mm of the rim's height lies beyond it in each of
  // the four directions (a bottle's shoulders are low but open outwards).
  // Its box grows back by the cell on each side the first test took off.
  auto low = [&](int x, int y) {
    const auto it = top.find({x, y});
    return it != top.end() && it->second <= rim - 0.01f;
  };
  const int span = static_cast<int>(std::ceil(std::max(f.extent.x(), f.extent.y()) / cell)) + 1;
  auto walled = [&](int x, int y, int dx, int dy) {
    for (int s = 1; s <= span; ++s) {
      const auto it = top.find({x + s * dx, y + s * dy});
      if (it != top.end() && it->second >= rim - 0.005f) return true;
    }
    return false;
  };
  std::vector<std::pair<std::pair<int, int>, float>> cavity;
  for (const auto& [k, z] : top) {
    if (!low(k.first, k.second) || !low(k.first + 1, k.second) || !low(k.first - 1, k.second) ||
        !low(k.first, k.second + 1) || !low(k.first, k.second - 1))
      continue;
    if (!walled(k.first, k.second, 1, 0) || !walled(k.first, k.second, -1, 0) || !walled(k.first, k.second, 0, 1) ||
        !walled(k.first, k.second, 0, -1))
      continue;
    cx0 = std::min(cx0, k.first - 1), cx1 = std::max(cx1, k.first + 1);
    cy0 = std::min(cy0, k.second - 1), cy1 = std::max(cy1, k.second + 1);
    floor_z = std::min(floor_z, z);
    cavity.emplace_back(k, z);
  }
  // Cell (i, j) covers [lo + i * cell, lo + (i + 1) * cell) in x and y.
  auto cell_box = [&](int x0, int x1, int y0, int y1) {
    return Eigen::AlignedBox2d(Eigen::Vector2d(lo.x() + cell * x0, lo.y() + cell * y0),
                               Eigen::Vector2d(lo.x() + cell * (x1 + 1), lo.y() + cell * (y1 + 1)));
  };
  if (!cavity.empty()) {
    f.cavity_box = cell_box(cx0, cx1, cy0, cy1);
    // The floor's band [h, h + 3 mm]: h runs over the cell heights of the
    // lower half, in increasing order, and `end` past the band's last cell.
    std::vector<float> heights;
    for (const auto& c : cavity) heights.push_back(c.second);
    std::sort(heights.begin(), heights.end());
    const float half = floor_z + (rim - floor_z) / 2;
    float band_low = heights.front();
    std::size_t best = 0, end = 0;
    for (std::size_t i = 0; i < heights.size() && heights[i] <= half; ++i) {
      while (end < heights.size() && heights[end] <= heights[i] + kFloorBand) ++end;
      if (end - i > best) best = end - i, band_low = heights[i];
    }
    int gx0 = 1 << 30, gx1 = -(1 << 30), gy0 = gx0, gy1 = gx1;
    f.floor_z = band_low;
    for (const auto& [k, z] : cavity) {
      if (z < band_low || z > band_low + kFloorBand) continue;
      gx0 = std::min(gx0, k.first), gx1 = std::max(gx1, k.first);
      gy0 = std::min(gy0, k.second), gy1 = std::max(gy1, k.second);
      f.floor_z = std::max<double>(f.floor_z, z);
    }
    f.floor_box = cell_box(gx0, gx1, gy0, gy1);
  }
  // A flat top covers most of the footprint (a box, a can); a rim, a cap or
  // a handle does not.
  f.flat_top = interior > 0 && flat >= 0.6 * interior;
  if (f.flat_top) {
    // Grown by the border cell on each side the interior test took off.
    const double a = std::min<double>(f.extent.x(), cell * (fx1 - fx0 + 3));
    const double b = std::min<double>(f.extent.y(), cell * (fy1 - fy0 + 3));
    f.top_sides = Eigen::Vector2d(std::min(a, b), std::max(a, b));
  }
  if (cx1 >= cx0) {
    f.cavity_depth = rim - floor_z;
    const double a = cell * (cx1 - cx0 + 1), b = cell * (cy1 - cy0 + 1);
    f.cavity_opening = std::min(a, b);
    f.cavity_length = std::max(a, b);
  }
  // Leaning needs a long axis to lean along: taller than wide (the
  // generator's boxes from 1.3, cans from 1.2 times their narrower side),
  // or flat (a plate or a book leans on its rim or edge).
  const double width = std::min(f.extent.x(), f.extent.y());
  f.elongated = f.extent.z() >= 1.25 * width || f.extent.z() <= 0.25 * width;
  return f;
}

std::string role_obstacle(const ShapeFacts& base, const ShapeFacts& other, Relation relation) {
  switch (relation) {
    case Relation::kOnTop:
    case Relation::kOnTopCorner: {
      if (!base.flat_top) return "the base has no flat top to rest on";
      if (relation == Relation::kOnTopCorner) return "";
      // Resting wholly on the top: some face of the other object's box fits
      // in the top's.
      const Eigen::Vector3f o = sorted(other.extent);
      if (o[0] > base.top_sides[0] + 1e-3 || o[1] > base.top_sides[1] + 1e-3)
        return "the other object's smallest face (" + metres(o[0]) + " x " + metres(o[1]) +
               ") does not fit on the base's top (" + metres(base.top_sides[0]) + " x " +
               metres(base.top_sides[1]) + ")";
      return "";
    }
    case Relation::kInside:
    case Relation::kInsideInclined: {
      if (base.cavity_depth < 0.01) return "the base has no cavity at least 1 cm deep";
      const Eigen::Vector3f o = sorted(other.extent);
      // The other goes in with its longest side up at most: its two
      // smaller sides must pass the opening's two.
      if (base.cavity_opening <= o[0] + 0.002 || base.cavity_length <= o[1] + 0.002)
        return "the base's opening (" + metres(base.cavity_opening) + " x " + metres(base.cavity_length) +
               ") is too small for the other object's smaller sides (" + metres(o[0]) + " x " + metres(o[1]) + ")";
      if (relation == Relation::kInsideInclined) {
        // Leaning in a container needs walls to lean on and a long axis.
        if (base.extent.z() < 0.044) return "the base is too shallow to lean in (" + metres(base.extent.z()) + ")";
        if (!other.elongated) return "the other object is not elongated enough to lean";
      }
      return "";
    }
    case Relation::kInclined:
      if (base.extent.z() < 0.09) return "the base is too low to lean on (" + metres(base.extent.z()) + ")";
      if (!other.elongated) return "the other object is not elongated enough to lean";
      return "";
    case Relation::kNextTo:
    case Relation::kTouching:
    case Relation::kNone: return "";
  }
  return "";
}

}  // namespace relation

std::string role_obstacle(const Scene& scene, Relation relation, int base) {
  if (base < -1 || base > 1) throw OptionsError("role_obstacle: base must be 0, 1 or -1, not " + std::to_string(base));
  if (!relation_has_base(relation) || base < 0) return "";
  const relation::ShapeFacts b = relation::measure_shape(scene.world_points(base));
  const relation::ShapeFacts o = relation::measure_shape(scene.world_points(1 - base));
  const std::string why = relation::role_obstacle(b, o, relation);
  if (why.empty()) return why;
  return "object " + std::to_string(1 - base) + " cannot be '" + relation_name(relation) + "' with object " +
         std::to_string(base) + " as the base: " + why;
}

}  // namespace spatialrel
