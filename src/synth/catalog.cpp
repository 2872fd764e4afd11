#include "synth/catalog.hpp"

#include <cmath>
#include <map>
#include <utility>

#include <Eigen/Geometry>

#include "spatialrel/error.hpp"
#include "synth/rng.hpp"

namespace spatialrel::synth {
namespace {

// Appends `part` to `mesh` (vertex indices shifted).
void append(TriangleMesh* mesh, const std::vector<Eigen::Vector3d>& vertices,
            const std::vector<Eigen::Vector3i>& faces) {
  mesh->vertices.resize(3, static_cast<Eigen::Index>(vertices.size()));
  for (std::size_t i = 0; i < vertices.size(); ++i) mesh->vertices.col(i) = vertices[i];
  mesh->faces.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (std::size_t i = 0; i < faces.size(); ++i) mesh->faces.col(i) = faces[i];
}

}  // namespace

TriangleMesh make_box(const Eigen::Vector3d& size) {
  // A box is the rectangular sweep of the profile axis -> bottom edge -> top
  // edge -> axis.
  const double h = size.z() / 2;
  const std::vector<Eigen::Vector2d> profile = {{-1, -h}, {0, -h}, {0, h}, {-1, h}};
  return make_swept(profile, size.head<2>() / 2, /*round=*/false, 4);
}

TriangleMesh make_swept(const std::vector<Eigen::Vector2d>& profile,
                        const Eigen::Vector2d& half_size, bool round, int segments) {
  SPATIALREL_CHECK(profile.size() >= 3, "a swept profile needs at least three points");
  SPATIALREL_CHECK(profile.front().x() < 0 && profile.back().x() < 0,
                   "a swept profile must start and end on the axis");
  const int ring = round ? segments : 4;
  // Ring point k of outline inset `inset` at height z, counter-clockwise
  // around +z.
  auto ring_point = [&](int k, double inset, double z) -> Eigen::Vector3d {
    if (round) {
      const double a = 2.0 * M_PI * k / ring;
      const double r = half_size.x() - inset;
      return {r * std::cos(a), r * std::sin(a), z};
    }
    static const int sx[4] = {1, 1, -1, -1};
    static const int sy[4] = {-1, 1, 1, -1};
    return {sx[k] * (half_size.x() - inset), sy[k] * (half_size.y() - inset), z};
  };
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::vector<int>> ids(profile.size());
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const double inset = profile[i].x(), z = profile[i].y();
    if (inset < 0) {  // a pole on the axis
      ids[i].assign(ring, static_cast<int>(vertices.size()));
      vertices.emplace_back(0.0, 0.0, z);
    } else {
      SPATIALREL_CHECK(inset < half_size.minCoeff(), "profile inset beyond the axis");
      for (int k = 0; k < ring; ++k) {
        ids[i].push_back(static_cast<int>(vertices.size()));
        vertices.push_back(ring_point(k, inset, z));
      }
    }
  }
  // Quad (a, b, c, d) = ((i,k), (i,k+1), (i+1,k+1), (i+1,k)). With k running
  // counter-clockwise (tangent e_phi) and the profile running
  // counter-clockwise in the (outward, up) plane, (b - a) x (c - b) points
  // away from the solid, so (a, b, c) and (a, c, d) face outwards. At a pole
  // one of the two triangles collapses and is skipped.
  std::vector<Eigen::Vector3i> faces;
  for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
    const bool pole_i = profile[i].x() < 0, pole_j = profile[i + 1].x() < 0;
    SPATIALREL_CHECK(!(pole_i && pole_j), "two consecutive axis points in a profile");
    for (int k = 0; k < ring; ++k) {
      const int k1 = (k + 1) % ring;
      const int a = ids[i][k], b = ids[i][k1], c = ids[i + 1][k1], d = ids[i + 1][k];
      if (!pole_j) faces.emplace_back(a, c, d);
      if (!pole_i) faces.emplace_back(a, b, c);
    }
  }
  TriangleMesh mesh;
  append(&mesh, vertices, faces);
  return mesh;
}

TriangleMesh make_handle(const Eigen::Vector3d& centre, double arc_radius, double tube_radius,
                         int arc_segments, int tube_segments) {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  for (int i = 0; i <= arc_segments; ++i) {
    const double a = -M_PI / 2 + M_PI * i / arc_segments;
    const Eigen::Vector3d radial(std::cos(a), 0.0, std::sin(a));
    const Eigen::Vector3d p = centre + arc_radius * radial;
    for (int k = 0; k < tube_segments; ++k) {
      const double b = 2.0 * M_PI * k / tube_segments;
      vertices.push_back(p + tube_radius * (std::cos(b) * radial +
                                            std::sin(b) * Eigen::Vector3d::UnitY()));
    }
  }
  auto id = [&](int i, int k) { return i * tube_segments + (k % tube_segments); };
  // Along k the tube circle turns from the radial direction towards +y; the
  // arc tangent T = d/da. (b - a) x (c - b) ~ e_k x T = the tube's outward
  // normal (e.g. y x z = x at a = 0, k = 0).
  for (int i = 0; i < arc_segments; ++i) {
    for (int k = 0; k < tube_segments; ++k) {
      faces.emplace_back(id(i, k), id(i, k + 1), id(i + 1, k + 1));
      faces.emplace_back(id(i, k), id(i + 1, k + 1), id(i + 1, k));
    }
  }
  // Caps: the circle runs counter-clockwise about T, so (centre, k+1, k)
  // faces -T (start) and (centre, k, k+1) faces +T (end).
  const int start = static_cast<int>(vertices.size());
  vertices.push_back(centre + arc_radius * Eigen::Vector3d(0, 0, -1));
  const int end = static_cast<int>(vertices.size());
  vertices.push_back(centre + arc_radius * Eigen::Vector3d(0, 0, 1));
  for (int k = 0; k < tube_segments; ++k) {
    faces.emplace_back(start, id(0, k + 1), id(0, k));
    faces.emplace_back(end, id(arc_segments, k), id(arc_segments, k + 1));
  }
  TriangleMesh mesh;
  append(&mesh, vertices, faces);
  return mesh;
}

int count_open_or_misoriented_edges(const TriangleMesh& mesh) {
  // A closed, consistently oriented mesh uses every directed edge exactly
  // once and its reverse exactly once.
  std::map<std::pair<int, int>, int> directed;
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    for (int e = 0; e < 3; ++e) ++directed[{mesh.faces(e, f), mesh.faces((e + 1) % 3, f)}];
  }
  int bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) ++bad;
  }
  return bad;
}

double signed_volume(const TriangleMesh& mesh) {
  // Divergence theorem: V = 1/6 sum over faces of a . (b x c).
  double v = 0.0;
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f));
    const Eigen::Vector3d b = mesh.vertices.col(mesh.faces(1, f));
    const Eigen::Vector3d c = mesh.vertices.col(mesh.faces(2, f));
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

const char* family_name(Family family) {
  switch (family) {
    case Family::kBox: return "box";
    case Family::kCan: return "can";
    case Family::kBottle: return "bottle";
    case Family::kBowl: return "bowl";
    case Family::kPlate: return "plate";
    case Family::kMug: return "mug";
    case Family::kTray: return "tray";
  }
  return "?";
}

namespace {

constexpr int kRoundSegments = 32;

// Solid of revolution from (radius, z) pairs going up the outer wall; the
// profile is closed by the bottom and top poles.
TriangleMesh lathe_solid(const std::vector<Eigen::Vector2d>& outline, double radius) {
  std::vector<Eigen::Vector2d> profile;
  profile.emplace_back(-1, outline.front().y());
  for (const auto& p : outline) profile.emplace_back(radius - p.x(), p.y());
  profile.emplace_back(-1, outline.back().y());
  return make_swept(profile, Eigen::Vector2d(radius, radius), true, kRoundSegments);
}

// An open vessel of revolution (bowl, plate, cup): outer wall
// r(u) = rf + (R - rf) sin(u pi / 2), z(u) = H u^p for u in [0, 1] - a flat
// foot of radius rf curving out to the rim; the inner wall is the outer one
// moved in by `wall` and up to the floor at `floor_z`:
// r_in(u) = r(u) - wall, z_in(u) = floor_z + (H - floor_z) u^p. At any height
// the inner wall lies at a smaller u than the outer, hence strictly inside.
TriangleMesh vessel(double R, double H, double rf, double wall, double floor_z, double p,
                    int steps) {
  std::vector<Eigen::Vector2d> profile;
  profile.emplace_back(-1, 0.0);
  auto r_of = [&](double u) { return rf + (R - rf) * std::sin(u * M_PI / 2); };
  const int n = rf < R ? steps : 1;
  for (int j = 0; j <= n; ++j) {
    const double u = static_cast<double>(j) / n;
    profile.emplace_back(R - r_of(u), H * std::pow(u, p));
  }
  for (int j = n; j >= 0; --j) {
    const double u = static_cast<double>(j) / n;
    profile.emplace_back(R - (r_of(u) - wall), floor_z + (H - floor_z) * std::pow(u, p));
  }
  profile.emplace_back(-1, floor_z);
  return make_swept(profile, Eigen::Vector2d(R, R), true, kRoundSegments);
}

// Open rectangular box / tray: outer walls flare in by `flare` at the bottom,
// inner walls parallel to them, `wall` thick at the rim, floor at floor_z.
TriangleMesh tray(const Eigen::Vector3d& size, double wall, double flare, double floor_z) {
  const double H = size.z();
  const double floor_inset = wall + flare * (1.0 - floor_z / H);
  const std::vector<Eigen::Vector2d> profile = {
      {-1, 0}, {flare, 0}, {0, H}, {wall, H}, {floor_inset, floor_z}, {-1, floor_z}};
  return make_swept(profile, size.head<2>() / 2, false, 4);
}

void finish(ObjectModel* m) {
  // Put the object frame at the centre of the bounding box of all parts.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& part : m->parts) {
    lo = lo.cwiseMin(part.vertices.rowwise().minCoeff());
    hi = hi.cwiseMax(part.vertices.rowwise().maxCoeff());
  }
  const Eigen::Vector3d centre = (lo + hi) / 2;
  for (auto& part : m->parts) part.vertices.colwise() -= centre;
  m->half_extent = (hi - lo) / 2;
  m->floor_z -= centre.z();
}

ObjectModel box(const std::string& name, double x, double y, double z) {
  ObjectModel m;
  m.name = name;
  m.family = Family::kBox;
  m.parts.push_back(make_box({x, y, z}));
  m.flat_top = true;
  m.can_lie = std::min(x, y) >= 0.04;
  m.elongated = z >= 1.3 * std::min(x, y);
  finish(&m);
  return m;
}

ObjectModel can(const std::string& name, double r, double h) {
  ObjectModel m;
  m.name = name;
  m.family = Family::kCan;
  // A slight bevel at both rims, as on real cans.
  const double b = 0.003;
  m.parts.push_back(lathe_solid({{r - b, 0}, {r, b}, {r, h - b}, {r - b, h}}, r));
  m.round = m.flat_top = true;
  m.elongated = h >= 1.2 * 2 * r;
  finish(&m);
  return m;
}

ObjectModel bottle(const std::string& name, double r, double h, double neck_r) {
  ObjectModel m;
  m.name = name;
  m.family = Family::kBottle;
  // Body to 60 % of the height, a cosine shoulder over 25 %, then the neck.
  std::vector<Eigen::Vector2d> outline = {{r - 0.002, 0}, {r, 0.002}, {r, 0.6 * h}};
  for (int j = 1; j <= 6; ++j) {
    const double u = j / 6.0;
    outline.emplace_back(neck_r + (r - neck_r) * (1 + std::cos(M_PI * u)) / 2, (0.6 + 0.25 * u) * h);
  }
  outline.emplace_back(neck_r, h);
  m.parts.push_back(lathe_solid(outline, r));
  m.round = m.elongated = true;
  finish(&m);
  return m;
}

ObjectModel bowl_like(const std::string& name, Family family, double R, double H, double rf,
                      double wall, double floor_z, double p) {
  ObjectModel m;
  m.name = name;
  m.family = family;
  m.parts.push_back(vessel(R, H, rf, wall, floor_z, p, 10));
  m.round = true;
  m.container = family == Family::kBowl;
  m.elongated = family == Family::kPlate;  // plates lean on their rim
  m.floor_z = floor_z;
  m.floor_half = Eigen::Vector2d::Constant(rf - wall);
  m.opening_half = Eigen::Vector2d::Constant(R - wall);
  finish(&m);
  return m;
}

ObjectModel mug(const std::string& name, double R, double H, double rf) {
  ObjectModel m;
  m.name = name;
  m.family = Family::kMug;
  const double wall = 0.005;
  m.parts.push_back(vessel(R, H, rf, wall, 0.008, 1.0, rf < R ? 4 : 1));
  // The handle's half circle ends at x = R - wall / 2, inside the wall; its
  // end caps are vertical discs within the wall's thickness.
  const double arc = 0.3 * H, tube = 0.0055;
  m.parts.push_back(make_handle({R - wall / 2, 0.0, 0.52 * H}, arc, tube, 12, 10));
  finish(&m);
  return m;
}

ObjectModel open_box(const std::string& name, double x, double y, double h, double wall,
                     double flare, double floor_z) {
  ObjectModel m;
  m.name = name;
  m.family = Family::kTray;
  m.parts.push_back(tray({x, y, h}, wall, flare, floor_z));
  m.container = true;
  const double floor_inset = wall + flare * (1.0 - floor_z / h);
  m.floor_z = floor_z;
  m.floor_half = Eigen::Vector2d(x / 2 - floor_inset, y / 2 - floor_inset);
  m.opening_half = Eigen::Vector2d(x / 2 - wall, y / 2 - wall);
  finish(&m);
  return m;
}

}  // namespace

std::vector<ObjectModel> build_catalog() {
  std::vector<ObjectModel> c;
  // Boxes: packaging of many proportions (metres, x y z with z up).
  c.push_back(box("cerealbox", 0.19, 0.07, 0.29));
  c.push_back(box("milkcarton", 0.075, 0.066, 0.20));
  c.push_back(box("crackerbox", 0.16, 0.06, 0.21));
  c.push_back(box("sugarbox", 0.09, 0.045, 0.175));
  c.push_back(box("teabox", 0.15, 0.075, 0.065));
  c.push_back(box("book", 0.21, 0.15, 0.03));
  c.push_back(box("shoebox", 0.33, 0.19, 0.12));
  // Cans: radius, height.
  c.push_back(can("sodacan", 0.033, 0.122));
  c.push_back(can("soupcan", 0.0375, 0.10));
  c.push_back(can("chipscan", 0.037, 0.25));
  c.push_back(can("tunacan", 0.043, 0.04));
  c.push_back(can("coffeetin", 0.05, 0.16));
  // Bottles: body radius, height, neck radius.
  c.push_back(bottle("waterbottle", 0.034, 0.24, 0.013));
  c.push_back(bottle("winebottle", 0.038, 0.30, 0.014));
  c.push_back(bottle("saucebottle", 0.028, 0.19, 0.012));
  // Bowls and plates: rim radius, height, foot radius, wall, floor, curve.
  c.push_back(bowl_like("cerealbowl", Family::kBowl, 0.075, 0.06, 0.04, 0.004, 0.006, 1.6));
  c.push_back(bowl_like("saladbowl", Family::kBowl, 0.12, 0.09, 0.065, 0.005, 0.007, 1.6));
  c.push_back(bowl_like("smallbowl", Family::kBowl, 0.058, 0.045, 0.032, 0.004, 0.005, 1.6));
  c.push_back(bowl_like("dinnerplate", Family::kPlate, 0.13, 0.022, 0.085, 0.004, 0.005, 1.5));
  c.push_back(bowl_like("dessertplate", Family::kPlate, 0.10, 0.019, 0.065, 0.004, 0.005, 1.5));
  c.push_back(bowl_like("saucer", Family::kPlate, 0.075, 0.017, 0.045, 0.004, 0.005, 1.5));
  // Mugs and cups with a handle: rim radius, height, foot radius.
  c.push_back(mug("coffeemug", 0.041, 0.095, 0.041));
  c.push_back(mug("teacup", 0.046, 0.07, 0.042));
  c.push_back(mug("tallmug", 0.043, 0.12, 0.040));
  // Trays and open boxes: x, y, height, wall, flare, floor.
  c.push_back(open_box("servingtray", 0.40, 0.28, 0.03, 0.008, 0.01, 0.005));
  c.push_back(open_box("bakingdish", 0.30, 0.20, 0.06, 0.007, 0.015, 0.006));
  c.push_back(open_box("storagebox", 0.30, 0.21, 0.15, 0.006, 0.0, 0.006));
  c.push_back(open_box("fruitcrate", 0.26, 0.18, 0.10, 0.008, 0.0, 0.008));
  return c;
}

std::vector<ObjectModel> build_random_catalog(std::uint64_t seed, int count) {
  SPATIALREL_CHECK(count >= 0, "object count must be >= 0");
  std::vector<ObjectModel> c;
  c.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    // Each object from its own stream: the first n objects do not depend on count.
    Rng rng(mix_seed(seed, static_cast<std::uint64_t>(i)));
    const auto family = static_cast<Family>(i % kNumFamilies);
    const std::string name = std::string("rand") + family_name(family) + std::to_string(i);
    // The ranges span the fixed catalogue's objects and a margin beyond;
    // the lower bounds keep walls and floors meshable and every object
    // within the scene extents of scene.hpp.
    switch (family) {
      case Family::kBox: {
        const double x = rng.uniform(0.04, 0.32), y = rng.uniform(0.03, std::min(x, 0.2));
        c.push_back(box(name, x, y, rng.uniform(0.025, 0.30)));
        break;
      }
      case Family::kCan: c.push_back(can(name, rng.uniform(0.028, 0.055), rng.uniform(0.035, 0.26))); break;
      case Family::kBottle: {
        const double r = rng.uniform(0.025, 0.045);
        c.push_back(bottle(name, r, rng.uniform(0.14, 0.32), rng.uniform(0.01, 0.45 * r)));
        break;
      }
      case Family::kBowl: {
        const double R = rng.uniform(0.05, 0.13);
        c.push_back(bowl_like(name, family, R, rng.uniform(0.45, 0.85) * R, rng.uniform(0.45, 0.65) * R,
                              rng.uniform(0.003, 0.006), rng.uniform(0.005, 0.008), rng.uniform(1.2, 2.2)));
        break;
      }
      case Family::kPlate: {
        const double R = rng.uniform(0.07, 0.14);
        c.push_back(bowl_like(name, family, R, rng.uniform(0.014, 0.03), rng.uniform(0.55, 0.7) * R,
                              rng.uniform(0.003, 0.005), rng.uniform(0.004, 0.006), rng.uniform(1.3, 1.8)));
        break;
      }
      case Family::kMug: {
        const double R = rng.uniform(0.035, 0.052);
        c.push_back(mug(name, R, rng.uniform(0.06, 0.13), rng.uniform(0.85, 1.0) * R));
        break;
      }
      case Family::kTray: {
        const double x = rng.uniform(0.18, 0.42), y = rng.uniform(0.13, std::min(x, 0.30));
        const double h = rng.uniform(0.03, 0.16);
        c.push_back(open_box(name, x, y, h, rng.uniform(0.006, 0.009),
                             rng.chance(0.5) ? 0.0 : rng.uniform(0.0, 0.015), rng.uniform(0.005, 0.008)));
        break;
      }
    }
  }
  return c;
}

}  // namespace spatialrel::synth
