#include "synth/catalog.hpp"

#include <algorithm>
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

// Closes a stack of rings into a mesh: ring i is either one point (a pole)
// or n points running counter-clockwise around +z (tangent e_phi), all rings
// of n points corresponding vertex by vertex, and the stack running
// counter-clockwise around the solid's cross-section in the (outward, up)
// plane. Quad (a, b, c, d) = ((i,k), (i,k+1), (i+1,k+1), (i+1,k)) then has
// (b - a) x (c - b) pointing away from the solid, so (a, b, c) and (a, c, d)
// face outwards. At a pole one of the two triangles collapses and is skipped.
TriangleMesh stack_rings(const std::vector<std::vector<Eigen::Vector3d>>& rings) {
  SPATIALREL_CHECK(rings.size() >= 3, "a ring stack needs at least three rings");
  SPATIALREL_CHECK(rings.front().size() == 1 && rings.back().size() == 1,
                   "a ring stack must start and end at a pole");
  int n = 0;
  for (const auto& r : rings) {
    if (r.size() == 1) continue;
    SPATIALREL_CHECK(n == 0 || static_cast<int>(r.size()) == n, "the rings of a stack differ in size");
    n = static_cast<int>(r.size());
  }
  SPATIALREL_CHECK(n >= 3, "a ring stack needs rings of at least three points");
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::vector<int>> ids(rings.size());
  for (std::size_t i = 0; i < rings.size(); ++i) {
    if (rings[i].size() == 1) {
      ids[i].assign(n, static_cast<int>(vertices.size()));
      vertices.push_back(rings[i][0]);
    } else {
      for (const auto& p : rings[i]) {
        ids[i].push_back(static_cast<int>(vertices.size()));
        vertices.push_back(p);
      }
    }
  }
  std::vector<Eigen::Vector3i> faces;
  for (std::size_t i = 0; i + 1 < rings.size(); ++i) {
    const bool pole_i = rings[i].size() == 1, pole_j = rings[i + 1].size() == 1;
    SPATIALREL_CHECK(!(pole_i && pole_j), "two consecutive poles in a ring stack");
    for (int k = 0; k < n; ++k) {
      const int k1 = (k + 1) % n;
      const int a = ids[i][k], b = ids[i][k1], c = ids[i + 1][k1], d = ids[i + 1][k];
      if (!pole_j) faces.emplace_back(a, c, d);
      if (!pole_i) faces.emplace_back(a, b, c);
    }
  }
  TriangleMesh mesh;
  append(&mesh, vertices, faces);
  return mesh;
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
  // Each profile point becomes a ring (a pole on the axis), so the sweep is a
  // ring stack; the profile's orientation gives the stack's.
  std::vector<std::vector<Eigen::Vector3d>> rings(profile.size());
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const double inset = profile[i].x(), z = profile[i].y();
    if (inset < 0) {
      rings[i].emplace_back(0.0, 0.0, z);
    } else {
      SPATIALREL_CHECK(inset < half_size.minCoeff(), "profile inset beyond the axis");
      for (int k = 0; k < ring; ++k) rings[i].push_back(ring_point(k, inset, z));
    }
  }
  return stack_rings(rings);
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

namespace {

// sign(c) |c|^e, the signed power of the superquadric parametrisation.
double signed_power(double c, double e) { return std::copysign(std::pow(std::abs(c), e), c); }

std::vector<Eigen::Vector3d> lift(const std::vector<Eigen::Vector2d>& outline, double z) {
  std::vector<Eigen::Vector3d> ring;
  for (const auto& p : outline) ring.emplace_back(p.x(), p.y(), z);
  return ring;
}

// Twice the signed area of triangle (a, b, c) (positive counter-clockwise).
double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

}  // namespace

TriangleMesh make_superquadric(const Eigen::Vector3d& half, double e1, double e2, int rings, int segments) {
  SPATIALREL_CHECK(half.minCoeff() > 0, "a superquadric needs positive semi-axes");
  SPATIALREL_CHECK(e1 > 0 && e2 > 0, "superquadric exponents must be positive");
  SPATIALREL_CHECK(rings >= 2 && rings % 2 == 0 && segments >= 4 && segments % 4 == 0,
                   "a superquadric needs an even number of rings and a multiple of four segments");
  // x = a C(eta)^e1 C(omega)^e2, y = b C(eta)^e1 S(omega)^e2, z = c S(eta)^e1
  // with the signed powers C^e = sign(cos) |cos|^e, S^e likewise, solves
  // ((x/a)^(2/e2) + (y/b)^(2/e2))^(e2/e1) + (z/c)^(2/e1) = 1 (insert and use
  // cos^2 + sin^2 = 1 twice). eta runs from the south pole up, omega
  // counter-clockwise about +z: the ring stack's orientation. An even ring
  // count puts a ring on the equator and segments in fours put vertices on
  // the x and y axes, so the mesh reaches the bounding box exactly.
  std::vector<std::vector<Eigen::Vector3d>> stack;
  stack.push_back({Eigen::Vector3d(0, 0, -half.z())});
  for (int i = 1; i < rings; ++i) {
    const double eta = -M_PI / 2 + M_PI * i / rings;
    const double ce = signed_power(std::cos(eta), e1), se = signed_power(std::sin(eta), e1);
    std::vector<Eigen::Vector3d> ring;
    for (int k = 0; k < segments; ++k) {
      const double omega = 2 * M_PI * k / segments;
      ring.emplace_back(half.x() * ce * signed_power(std::cos(omega), e2),
                        half.y() * ce * signed_power(std::sin(omega), e2), half.z() * se);
    }
    stack.push_back(ring);
  }
  stack.push_back({Eigen::Vector3d(0, 0, half.z())});
  return stack_rings(stack);
}

TriangleMesh make_prism(const std::vector<Eigen::Vector2d>& outline, double height) {
  SPATIALREL_CHECK(height > 0, "a prism needs a positive height");
  // Bottom fan, side wall, top fan: the poles at the origin, which sees the
  // whole star-shaped outline.
  return stack_rings({{Eigen::Vector3d::Zero()}, lift(outline, 0.0), lift(outline, height),
                      {Eigen::Vector3d(0, 0, height)}});
}

TriangleMesh make_hollow_prism(const std::vector<Eigen::Vector2d>& outline, const std::vector<Eigen::Vector2d>& inner,
                               double height, double floor_z) {
  SPATIALREL_CHECK(outline.size() == inner.size(), "a hollow prism's outlines differ in size");
  SPATIALREL_CHECK(floor_z > 0 && floor_z < height, "a hollow prism's floor must lie within its height");
  // Up the outer wall, in across the rim, down the inner wall, in across
  // the floor to the axis: counter-clockwise around the wall's section.
  return stack_rings({{Eigen::Vector3d::Zero()}, lift(outline, 0.0), lift(outline, height), lift(inner, height),
                      lift(inner, floor_z), {Eigen::Vector3d(0, 0, floor_z)}});
}

bool star_shaped_about_origin(const std::vector<Eigen::Vector2d>& outline) {
  // Vertices in strictly increasing angle about the origin, winding once:
  // every fan triangle (origin, p_k, p_k+1) counter-clockwise and the turns
  // adding up to one full circle. Such a polygon is simple and every ray
  // from the origin leaves it once.
  const int n = static_cast<int>(outline.size());
  if (n < 3) return false;
  double turn = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d& a = outline[k];
    const Eigen::Vector2d& b = outline[(k + 1) % n];
    if (cross2(Eigen::Vector2d::Zero(), a, b) <= 0) return false;
    turn += std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
  }
  return std::abs(turn - 2 * M_PI) < 1e-6;
}

bool inset_outline(const std::vector<Eigen::Vector2d>& outline, double wall, std::vector<Eigen::Vector2d>* inner) {
  // Each edge moved inwards (to its left: the outline is counter-clockwise)
  // by `wall`; inner vertex k is where the moved edges k-1 and k meet (the
  // mitre point, on the bisector of the corner).
  const int n = static_cast<int>(outline.size());
  inner->clear();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d& p0 = outline[(k + n - 1) % n];
    const Eigen::Vector2d& p1 = outline[k];
    const Eigen::Vector2d& p2 = outline[(k + 1) % n];
    const Eigen::Vector2d d0 = (p1 - p0).normalized(), d1 = (p2 - p1).normalized();
    const Eigen::Vector2d n0(-d0.y(), d0.x()), n1(-d1.y(), d1.x());
    // p1 + wall n0 + s d0 = p1 + wall n1 + t d1, solved for s.
    const double det = d0.x() * (-d1.y()) - d0.y() * (-d1.x());
    if (std::abs(det) < 1e-9) return false;  // a straight corner: no vertex
    const Eigen::Vector2d rhs = wall * (n1 - n0);
    const double s = (rhs.x() * (-d1.y()) - rhs.y() * (-d1.x())) / det;
    inner->push_back(p1 + wall * n0 + s * d0);
  }
  if (!star_shaped_about_origin(*inner)) return false;
  for (int k = 0; k < n; ++k) {
    // The rim's quads (outer k, outer k+1, inner k+1, inner k) must face up
    // (no fold), and no inner vertex may come nearer than 0.9 walls to an
    // outer edge (a sharp notch would pinch the wall).
    const Eigen::Vector2d &a = outline[k], &b = outline[(k + 1) % n], &c = (*inner)[(k + 1) % n], &d = (*inner)[k];
    if (cross2(a, b, c) <= 0 || cross2(a, c, d) <= 0) return false;
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d &e0 = outline[j], &e1 = outline[(j + 1) % n];
      const double t = std::clamp((d - e0).dot(e1 - e0) / (e1 - e0).squaredNorm(), 0.0, 1.0);
      if ((e0 + t * (e1 - e0) - d).norm() < 0.9 * wall) return false;
    }
  }
  return true;
}

namespace {

bool inside_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& q) {
  // Crossings of the ray from q towards +x.
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d &a = poly[i], &b = poly[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) &&
        q.x() < a.x() + (q.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y())) {
      in = !in;
    }
  }
  return in;
}

// Whether the rectangle centre +- half lies within the simple polygon: its
// corners inside and no polygon vertex strictly inside it. (An edge that
// crossed the rectangle without a vertex in it would cut off a corner.)
bool rectangle_inside(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& centre,
                      const Eigen::Vector2d& half) {
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector2d corner(centre.x() + (c & 1 ? half.x() : -half.x()), centre.y() + (c & 2 ? half.y() : -half.y()));
    if (!inside_polygon(poly, corner)) return false;
  }
  for (const auto& p : poly) {
    if ((p - centre).cwiseAbs().cwiseMax(0.0).cwiseQuotient(half).maxCoeff() < 1.0) return false;
  }
  return true;
}

}  // namespace

void inscribed_rectangle(const std::vector<Eigen::Vector2d>& polygon, Eigen::Vector2d* centre, Eigen::Vector2d* half) {
  // A search, not the optimum: centres on a 9 x 9 grid over the middle half
  // of the polygon's box and 9 aspect ratios; for each the largest scale
  // (bisection) at which the rectangle still fits. The largest area wins.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (const auto& p : polygon) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector2d mid = (lo + hi) / 2, span = hi - lo;
  *centre = mid;
  *half = Eigen::Vector2d::Zero();
  double best = 0;
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) {
      const Eigen::Vector2d c = mid + Eigen::Vector2d((i - 4) / 16.0 * span.x(), (j - 4) / 16.0 * span.y());
      if (!inside_polygon(polygon, c)) continue;
      for (int a = 0; a < 9; ++a) {
        const double angle = M_PI / 2 * (a + 0.5) / 9;  // direction of the corner
        const Eigen::Vector2d shape(span.x() * std::cos(angle), span.y() * std::sin(angle));
        double in = 0, out = 1;
        for (int it = 0; it < 30; ++it) {
          const double s = (in + out) / 2;
          (rectangle_inside(polygon, c, s * shape) ? in : out) = s;
        }
        const Eigen::Vector2d h = in * shape;
        if (h.x() * h.y() > best) {
          best = h.x() * h.y();
          *centre = c;
          *half = h;
        }
      }
    }
  }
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
  if (m->container) {
    m->floor_centre -= centre.head<2>();
    m->opening_centre -= centre.head<2>();
  }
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

// ------------------------------------------------- superquadrics, prisms

// The superellipse radius rho (1 on the outline, the footprint scaled by
// rho inside) within which the top of a superquadric of vertical semi-axis
// c and exponent e1 lies less than t below its highest point: the top is
// z(rho) = c (1 - rho^(2/e1))^(e1/2) (the inside-outside function with the
// horizontal term rho^(2/e1)); z(rho) = c - t solved for rho.
double flat_radius(double c, double e1, double t) {
  if (t >= c) return 1.0;
  return std::pow(1.0 - std::pow(1.0 - t / c, 2.0 / e1), e1 / 2.0);
}

// A top that carries an object: within the placement's support tolerance
// (gap + 1 mm, placement.cpp) of its highest point out to a fillet of at
// most 5 mm and 10 % of the semi-axis along x and y, like a box's edge.
bool top_is_flat(const Eigen::Vector3d& half, double e1) {
  const double band = 1.0 - flat_radius(half.z(), e1, 0.0015);
  return band * half.x() <= std::min(0.005, 0.1 * half.x()) && band * half.y() <= std::min(0.005, 0.1 * half.y());
}

// A top that is clearly not flat to the shape analysis (roles.hpp: 60 % of
// the top within 3 mm makes a flat top): at most 45 % of the footprint
// within 3 mm of the highest point. The bottom, the same shape mirrored,
// still spreads its lowest 4 mm over a patch at least 1.5 cm across its
// narrower side (the oracle's flat bottom, docs/oracle.md: a standard
// deviation of 5 mm), so the object stands upright and reads as upright.
bool top_is_rounded(const Eigen::Vector3d& half, double e1) {
  const double r3 = flat_radius(half.z(), e1, 0.003), r4 = flat_radius(half.z(), e1, 0.004);
  return r3 * r3 <= 0.45 && r4 * half.head<2>().minCoeff() >= 0.015;
}

// The vertical exponent e1 of a superquadric with semi-axes `half`: half of
// the draws aim at a flat top (e1 in [0.05, 0.3]: a box or a can with
// rounded edges), half at a rounded one (e1 in [0.4, 1]: a pillow, a
// barrel); a draw that is neither clearly flat nor clearly rounded is drawn
// again, so that the facts are true with a margin. e1 = 0.03 is flat for
// every size of the ranges below.
double draw_vertical_exponent(Rng& rng, const Eigen::Vector3d& half, bool* flat) {
  for (int t = 0; t < 32; ++t) {
    const bool want_flat = rng.chance(0.5);
    const double e1 = want_flat ? rng.uniform(0.05, 0.3) : rng.uniform(0.4, 1.0);
    if (want_flat ? top_is_flat(half, e1) : top_is_rounded(half, e1)) {
      *flat = want_flat;
      return e1;
    }
  }
  *flat = true;
  return 0.03;
}

ObjectModel superquadric(const std::string& name, Family family, const Eigen::Vector3d& half, double e1,
                         double e2, bool flat, bool round) {
  ObjectModel m;
  m.name = name;
  m.family = family;
  m.shape = "superquadric";
  m.parts.push_back(make_superquadric(half, e1, e2, 24, 48));
  m.round = round;  // e2 = 1 and a = b: a circular footprint
  m.flat_top = flat;
  // Only the flat-topped ones lean: their bottom rim is an edge (a fillet
  // of a few millimetres) that tips like a box's; a rounded body would roll
  // on its bulge and, tipped, show the oracle a broad bottom rather than a
  // tilt. Nor do they lie: the side faces are curved.
  m.elongated = flat && half.z() >= 1.3 * half.head<2>().minCoeff();
  finish(&m);
  return m;
}

// The catalogue's random outlines: 5 to 9 vertices, jitter 0.3, radii 0.65
// to 1 (star_outline in catalog.hpp).
std::vector<Eigen::Vector2d> star_outline(Rng& rng, double rx, double ry) {
  return synth::star_outline(rng, rx, ry, 5, 5, 0.3, 0.65);
}

ObjectModel prism(const std::string& name, const std::vector<Eigen::Vector2d>& outline, double h) {
  ObjectModel m;
  m.name = name;
  m.family = Family::kBox;
  m.shape = "prism";
  m.parts.push_back(make_prism(outline, h));
  finish(&m);
  m.flat_top = true;  // the whole top face is the outline
  // A prism lies on no particular face (the boxes' lying turns about x or
  // y, which would rest it on an edge), so it only stands.
  m.elongated = 2 * m.half_extent.z() >= 1.3 * 2 * m.half_extent.head<2>().minCoeff();
  return m;
}

ObjectModel hollow_prism(const std::string& name, const std::vector<Eigen::Vector2d>& outline,
                         const std::vector<Eigen::Vector2d>& inner, double h, double floor_z) {
  ObjectModel m;
  m.name = name;
  m.family = Family::kTray;
  m.shape = "dish";
  m.parts.push_back(make_hollow_prism(outline, inner, h, floor_z));
  m.container = true;
  m.floor_z = floor_z;
  // The walls are vertical, so the floor and the opening are the inner
  // outline; the facts are its inscribed axis-aligned rectangle, a part of
  // both that the placement may fill without meeting a wall.
  inscribed_rectangle(inner, &m.floor_centre, &m.floor_half);
  m.opening_centre = m.floor_centre;
  m.opening_half = m.floor_half;
  finish(&m);
  return m;
}

// One random object of `family` from `rng` (parameters: docs/dataset.md);
// `shape` draws which shape the family takes and that shape's parameters,
// a stream apart so that the classic shapes keep the parameters they had.
ObjectModel random_object(Rng& rng, Rng& shape, Family family, const std::string& name) {
  // The ranges span the fixed catalogue's objects and a margin beyond;
  // the lower bounds keep walls and floors meshable and every object
  // within the scene extents of scene.hpp.
  const double variant = shape.uniform();
  switch (family) {
    case Family::kBox: {
      const double x = rng.uniform(0.04, 0.32), y = rng.uniform(0.03, std::min(x, 0.2));
      const double z = rng.uniform(0.025, 0.30);
      if (variant < 1.0 / 3) {
        // A rounded box to a pillow: e2 from 0.1 (square corners) to 0.9
        // (nearly elliptic); the sizes of the boxes.
        const Eigen::Vector3d half(x / 2, y / 2, z / 2);
        bool flat = false;
        const double e1 = draw_vertical_exponent(shape, half, &flat);
        return superquadric(name, family, half, e1, shape.uniform(0.1, 0.9), flat, false);
      }
      if (variant < 2.0 / 3) return prism(name, star_outline(shape, x / 2, y / 2), z);
      return box(name, x, y, z);
    }
    case Family::kCan: {
      const double r = rng.uniform(0.028, 0.055), h = rng.uniform(0.035, 0.26);
      if (variant < 1.0 / 3) {
        // e2 = 1 and equal horizontal semi-axes: a circular footprint, from
        // a can with rounded rims to a barrel.
        const Eigen::Vector3d half(r, r, h / 2);
        bool flat = false;
        const double e1 = draw_vertical_exponent(shape, half, &flat);
        return superquadric(name, family, half, e1, 1.0, flat, true);
      }
      return can(name, r, h);
    }
    case Family::kBottle: {
      const double r = rng.uniform(0.025, 0.045), h = rng.uniform(0.14, 0.32), neck = rng.uniform(0.01, 0.45 * r);
      if (variant < 1.0 / 3) {
        // A tall round body without a neck: a flask or a capsule.
        const Eigen::Vector3d half(r, r, h / 2);
        bool flat = false;
        const double e1 = draw_vertical_exponent(shape, half, &flat);
        return superquadric(name, family, half, e1, 1.0, flat, true);
      }
      return bottle(name, r, h, neck);
    }
    case Family::kBowl: {
      const double R = rng.uniform(0.05, 0.13);
      return bowl_like(name, family, R, rng.uniform(0.45, 0.85) * R, rng.uniform(0.45, 0.65) * R,
                       rng.uniform(0.003, 0.006), rng.uniform(0.005, 0.008), rng.uniform(1.2, 2.2));
    }
    case Family::kPlate: {
      const double R = rng.uniform(0.07, 0.14);
      return bowl_like(name, family, R, rng.uniform(0.014, 0.03), rng.uniform(0.55, 0.7) * R,
                       rng.uniform(0.003, 0.005), rng.uniform(0.004, 0.006), rng.uniform(1.3, 1.8));
    }
    case Family::kMug: {
      const double R = rng.uniform(0.035, 0.052);
      return mug(name, R, rng.uniform(0.06, 0.13), rng.uniform(0.85, 1.0) * R);
    }
    case Family::kTray: {
      const double x = rng.uniform(0.18, 0.42), y = rng.uniform(0.13, std::min(x, 0.30));
      const double h = rng.uniform(0.03, 0.16);
      if (variant < 1.0 / 3) {
        // An open star-shaped dish: the outline inset by the wall (redrawn
        // until the inset is a clean outline with a floor at least 4 cm
        // across), a floor of the trays' thickness.
        const double wall = shape.uniform(0.006, 0.009), floor_z = shape.uniform(0.005, 0.008);
        for (int t = 0; t < 64; ++t) {
          const std::vector<Eigen::Vector2d> outline = star_outline(shape, x / 2, y / 2);
          std::vector<Eigen::Vector2d> inner;
          if (!inset_outline(outline, wall, &inner)) continue;
          Eigen::Vector2d centre, half;
          inscribed_rectangle(inner, &centre, &half);
          if (half.minCoeff() < 0.02) continue;
          return hollow_prism(name, outline, inner, h, floor_z);
        }
      }
      return open_box(name, x, y, h, rng.uniform(0.006, 0.009), rng.chance(0.5) ? 0.0 : rng.uniform(0.0, 0.015),
                      rng.uniform(0.005, 0.008));
    }
  }
  return box(name, 0.1, 0.1, 0.1);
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
    const auto family = static_cast<Family>(i % kNumFamilies);
    c.push_back(build_random_object(mix_seed(seed, static_cast<std::uint64_t>(i)), family,
                                    std::string("rand") + family_name(family) + std::to_string(i)));
  }
  return c;
}

ObjectModel build_random_object(std::uint64_t stream, Family family, const std::string& name) {
  Rng rng(stream), shape(mix_seed(stream, 0x5ba9eull));
  return random_object(rng, shape, family, name);
}

std::vector<Eigen::Vector2d> star_outline(Rng& rng, double rx, double ry, int min_vertices, int more_vertices,
                                          double jitter, double min_radius) {
  const int n = min_vertices + rng.index(more_vertices);
  std::vector<Eigen::Vector2d> outline;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * (k + rng.uniform(-jitter, jitter)) / n, r = rng.uniform(min_radius, 1.0);
    outline.emplace_back(rx * r * std::cos(a), ry * r * std::sin(a));
  }
  return outline;
}

}  // namespace spatialrel::synth
