#include "synth/shape_families.hpp"

#include <algorithm>
#include <cmath>

#include "spatialrel/error.hpp"
#include "synth/rng.hpp"
#include "synth/user_objects.hpp"

namespace spatialrel::synth {

const char* shape_family_name(ShapeFamily family) {
  switch (family) {
    case ShapeFamily::kSuperquadric: return "superquadric";
    case ShapeFamily::kExtrusion: return "extrusion";
    case ShapeFamily::kRevolved: return "revolved";
    case ShapeFamily::kUnion: return "union";
  }
  return "?";
}

namespace {

constexpr int kSegments = 40;

// A draw of the meshes of one object, in any frame; `hollow` when it is
// meant to have a cavity.
struct Draw {
  std::vector<TriangleMesh> parts;
  bool hollow = false;
};

void translate(TriangleMesh* m, const Eigen::Vector3d& t) { m->vertices.colwise() += t; }

// (x/a)^(2/e2)... with semi-axes of 2 to 15 cm. e2 spans square (0.1) to
// diamond (2) sections; e1 at most 1 keeps a base to stand on (a larger e1
// narrows the bottom to a point).
Draw superquadric(Rng& rng) {
  const Eigen::Vector3d half(rng.uniform(0.02, 0.15), rng.uniform(0.02, 0.15), rng.uniform(0.02, 0.15));
  Draw d;
  d.parts.push_back(make_superquadric(half, rng.uniform(0.1, 1.0), rng.uniform(0.1, 2.0), 24, 48));
  return d;
}

// A random star-shaped outline of 3 to 12 vertices, radii 0.35 to 1: wider
// than the catalogue's (catalog.hpp).
std::vector<Eigen::Vector2d> random_outline(Rng& rng, double rx, double ry) {
  return star_outline(rng, rx, ry, 3, 10, 0.35, 0.35);
}

// The outline extruded to a height of 4 to 30 cm; two in five open at the
// top with a wall of 3 to 8 mm and a floor 4 to 15 mm up.
Draw extrusion(Rng& rng) {
  Draw d;
  const std::vector<Eigen::Vector2d> outline = random_outline(rng, rng.uniform(0.03, 0.15), rng.uniform(0.03, 0.15));
  const double h = rng.uniform(0.04, 0.30);
  if (!star_shaped_about_origin(outline)) return d;
  d.hollow = rng.chance(0.4);
  if (!d.hollow) {
    d.parts.push_back(make_prism(outline, h));
    return d;
  }
  std::vector<Eigen::Vector2d> inner;
  if (!inset_outline(outline, rng.uniform(0.003, 0.008), &inner)) return d;
  d.parts.push_back(make_hollow_prism(outline, inner, h, rng.uniform(0.004, 0.015)));
  return d;
}

// A radius profile r(z) over a height H of 4 to 30 cm: 3 to 6 segments
// between control radii of 0.3 to 1 x the largest radius R (2 to 15 cm; the
// foot at least 0.5 R so the shape stands), eased by a cosine between the
// control points, revolved about z. Half of them are open at the top: the
// inner wall is the outer one moved in by the wall (3 to 7 mm) down to a
// floor 4 to 20 mm up, which needs an inner radius of at least 5 mm
// everywhere above the floor (a bottle's neck may close it: drawn again).
Draw revolved(Rng& rng) {
  const double R = rng.uniform(0.02, 0.15), H = rng.uniform(0.04, 0.30);
  const int segments = 3 + rng.index(4);
  std::vector<double> control;
  control.push_back(R * rng.uniform(0.5, 1.0));
  for (int i = 1; i <= segments; ++i) control.push_back(R * rng.uniform(0.3, 1.0));
  const double largest = *std::max_element(control.begin(), control.end());
  constexpr int kSteps = 4;  // profile points per segment
  auto radius = [&](double z) {
    const double u = std::clamp(z / H, 0.0, 1.0) * segments;
    const int i = std::min(static_cast<int>(u), segments - 1);
    const double t = (1 - std::cos((u - i) * M_PI)) / 2;
    return control[static_cast<std::size_t>(i)] * (1 - t) + control[static_cast<std::size_t>(i) + 1] * t;
  };
  Draw d;
  d.hollow = rng.chance(0.5);
  const double wall = rng.uniform(0.003, 0.007), floor_z = rng.uniform(0.004, 0.02);
  // Insets from the largest radius (make_swept's outline).
  std::vector<Eigen::Vector2d> profile;
  profile.emplace_back(-1, 0.0);
  for (int j = 0; j <= segments * kSteps; ++j) {
    const double z = H * j / (segments * kSteps);
    profile.emplace_back(largest - radius(z), z);
  }
  if (d.hollow) {
    for (int j = segments * kSteps; j >= 0; --j) {
      const double z = floor_z + (H - floor_z) * j / (segments * kSteps);
      const double r = radius(z) - wall;
      if (r < 0.005) return Draw{};
      profile.emplace_back(largest - r, z);
    }
    profile.emplace_back(-1, floor_z);
  } else {
    profile.emplace_back(-1, H);
  }
  d.parts.push_back(make_swept(profile, Eigen::Vector2d(largest, largest), true, kSegments));
  return d;
}

// A primitive of sides (or diameter and height) drawn in [lo, hi], centred
// at the origin: 0 a box, 1 an upright cylinder, 2 a sphere.
TriangleMesh primitive(Rng& rng, int kind, double lo, double hi, Eigen::Vector3d* half) {
  if (kind == 0) {
    const Eigen::Vector3d size(rng.uniform(lo, hi), rng.uniform(lo, hi), rng.uniform(lo, hi));
    *half = size / 2;
    return make_box(size);
  }
  const double r = rng.uniform(lo, hi) / 2;
  if (kind == 1) {
    const double h = rng.uniform(lo, hi);
    *half = Eigen::Vector3d(r, r, h / 2);
    return make_swept({{-1, -h / 2}, {0, -h / 2}, {0, h / 2}, {-1, h / 2}}, Eigen::Vector2d(r, r), true, kSegments);
  }
  *half = Eigen::Vector3d::Constant(r);
  return make_superquadric(*half, 1.0, 1.0, 24, 48);
}

// Two overlapping primitives: a box or cylinder A on the ground and a box,
// cylinder or sphere B, either set into A's top (sunk by 20 to 50 % of its
// height, its axis over A's footprint, up to half of A's half sides off
// centre) or, for a box or cylinder, standing beside A on the ground
// overlapping it by 20 to 50 % of the narrower of the two along x. The
// parts overlap, so the union is one solid (the clouds drop the points
// buried in the other part).
Draw union_of_two(Rng& rng) {
  Draw d;
  Eigen::Vector3d ha, hb;
  TriangleMesh a = primitive(rng, rng.index(2), 0.04, 0.18, &ha);
  const int kind_b = rng.index(3);
  TriangleMesh b = primitive(rng, kind_b, 0.03, 0.14, &hb);
  translate(&a, Eigen::Vector3d(0, 0, ha.z()));
  const bool stacked = kind_b == 2 || rng.chance(0.5);
  Eigen::Vector3d t;
  if (stacked) {
    const double sink = rng.uniform(0.2, 0.5) * 2 * hb.z();
    t = Eigen::Vector3d(rng.uniform(-0.5, 0.5) * ha.x(), rng.uniform(-0.5, 0.5) * ha.y(), 2 * ha.z() - sink + hb.z());
  } else {
    const double overlap = rng.uniform(0.2, 0.5) * 2 * std::min(ha.x(), hb.x());
    t = Eigen::Vector3d(ha.x() + hb.x() - overlap, rng.uniform(-0.5, 0.5) * std::min(ha.y(), hb.y()), hb.z());
  }
  translate(&b, t);
  d.parts = {std::move(a), std::move(b)};
  return d;
}

Draw draw_shape(Rng& rng, ShapeFamily family) {
  switch (family) {
    case ShapeFamily::kSuperquadric: return superquadric(rng);
    case ShapeFamily::kExtrusion: return extrusion(rng);
    case ShapeFamily::kRevolved: return revolved(rng);
    case ShapeFamily::kUnion: return union_of_two(rng);
  }
  return {};
}

TriangleMesh concatenated(const std::vector<TriangleMesh>& parts) {
  TriangleMesh all;
  Eigen::Index nv = 0, nf = 0;
  for (const TriangleMesh& p : parts) nv += p.vertices.cols(), nf += p.faces.cols();
  all.vertices.resize(3, nv);
  all.faces.resize(3, nf);
  nv = nf = 0;
  for (const TriangleMesh& p : parts) {
    all.vertices.middleCols(nv, p.vertices.cols()) = p.vertices;
    all.faces.middleCols(nf, p.faces.cols()) = p.faces.array() + static_cast<int>(nv);
    nv += p.vertices.cols();
    nf += p.faces.cols();
  }
  return all;
}

}  // namespace

ObjectModel build_shape_family_object(std::uint64_t stream, ShapeFamily family, const std::string& name) {
  Rng rng(stream);
  for (int attempt = 0; attempt < 200; ++attempt) {
    Draw d = draw_shape(rng, family);
    if (d.parts.empty()) continue;
    const TriangleMesh all = concatenated(d.parts);
    const Eigen::Vector3d lo = all.vertices.rowwise().minCoeff(), hi = all.vertices.rowwise().maxCoeff();
    const Eigen::Vector3d size = hi - lo;
    if (size.minCoeff() < kShapeFamilyMinSide || size.maxCoeff() > kShapeFamilyMaxSide) continue;
    // Centred at the box centre first, so that object_from_mesh's fit to
    // the largest side is a scale of exactly 1 and the parts keep its frame.
    const Eigen::Vector3d centre = (lo + hi) / 2;
    for (TriangleMesh& p : d.parts) translate(&p, -centre);
    ObjectModel m = object_from_mesh(name, concatenated(d.parts), size.maxCoeff(), name);
    if (d.hollow != m.container) continue;  // a cavity the measure does not see, or one where none was meant
    m.parts = std::move(d.parts);
    m.shape = std::string(d.hollow ? "hollow " : "") + shape_family_name(family);
    return m;
  }
  throw DataError(name, "no shape of the family '" + std::string(shape_family_name(family)) +
                            "' within the size range in 200 draws");
}

std::vector<ObjectModel> build_shape_family_objects(std::uint64_t seed, int count) {
  if (count < 0) throw OptionsError("the number of shape family objects must not be negative");
  std::vector<ObjectModel> out;
  for (int i = 0; i < count; ++i) {
    const auto family = static_cast<ShapeFamily>(i % kNumShapeFamilies);
    out.push_back(build_shape_family_object(mix_seed(seed, static_cast<std::uint64_t>(i)), family,
                                            shape_family_name(family) + std::to_string(i)));
  }
  return out;
}

}  // namespace spatialrel::synth
