// Meshes (via assimp), uniform surface sampling and load_object, which turns
// any supported object file into a cloud in the object's frame.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "core/atomic_file.hpp"
#include "core/random.hpp"
#include "geometry/cloud_io.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

void check_mesh(const TriangleMesh& mesh, const std::string& origin) {
  if (mesh.faces.cols() == 0) throw DataError(origin, "the mesh has no triangles");
  if (!mesh.vertices.allFinite()) {
    throw DataError(origin, "the mesh has NaN or infinite vertex coordinates");
  }
  const int nv = static_cast<int>(mesh.vertices.cols());
  if (mesh.faces.minCoeff() < 0 || mesh.faces.maxCoeff() >= nv) {
    throw DataError(origin, "a triangle refers to a vertex that does not exist");
  }
}

// Rotation that turns the file's up axis into +z (a proper rotation, so the
// mesh is not mirrored).
Eigen::Matrix3d up_axis_rotation(UpAxis up) {
  Eigen::Matrix3d r;
  switch (up) {
    case UpAxis::kZ: r.setIdentity(); break;
    case UpAxis::kY: r << 1, 0, 0, 0, 0, -1, 0, 1, 0; break;   // +90 deg about x: y -> z
    case UpAxis::kX: r << 0, 0, -1, 0, 1, 0, 1, 0, 0; break;   // -90 deg about y: x -> z
    case UpAxis::kMinusZ: r << 1, 0, 0, 0, -1, 0, 0, 0, -1; break;  // 180 deg about x
    case UpAxis::kMinusY: r << 1, 0, 0, 0, 0, 1, 0, -1, 0; break;   // -90 deg about x
    case UpAxis::kMinusX: r << 0, 0, 1, 0, 1, 0, -1, 0, 0; break;   // +90 deg about y
  }
  return r;
}

// The .mtl files an OBJ names that do not exist beside it. assimp carries on
// without them (silently, as we install no logger); the caller says so once.
std::vector<std::string> missing_materials(const std::string& path) {
  std::vector<std::string> missing;
  std::ifstream in(path);
  const fs::path dir = fs::path(path).parent_path();
  for (std::string line; std::getline(in, line);) {
    std::size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos || line.compare(i, 6, "mtllib") != 0) continue;
    std::istringstream words(line.substr(i + 6));
    for (std::string name; words >> name;) {
      if (!name.empty() && name.back() == '\r') name.pop_back();
      std::error_code ec;
      if (!fs::exists(dir / name, ec) &&
          std::find(missing.begin(), missing.end(), name) == missing.end()) {
        missing.push_back(name);
      }
    }
  }
  return missing;
}

// Appends the triangles of `node` and its children, with the node transforms
// applied (DAE and glTF place meshes through their scene graph).
void collect(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& parent,
             std::vector<Eigen::Vector3d>* vertices, std::vector<Eigen::Vector3i>* faces,
             std::size_t* skipped) {
  const aiMatrix4x4& m = node.mTransformation;
  Eigen::Matrix4d local;
  local << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2,
      m.d3, m.d4;
  const Eigen::Matrix4d world = parent * local;
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    if (node.mMeshes[k] >= scene.mNumMeshes) continue;
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
    const int base = static_cast<int>(vertices->size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      vertices->push_back((world * Eigen::Vector4d(p.x, p.y, p.z, 1.0)).head<3>());
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) {  // points and lines have no area
        ++*skipped;
        continue;
      }
      faces->emplace_back(base + static_cast<int>(face.mIndices[0]),
                          base + static_cast<int>(face.mIndices[1]),
                          base + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    collect(scene, *node.mChildren[c], world, vertices, faces, skipped);
  }
}

// Bounding box of the vertices that triangles use (stray vertices are not
// part of the surface).
void used_bounds(const TriangleMesh& mesh, Eigen::Vector3d* lo, Eigen::Vector3d* hi) {
  lo->setConstant(std::numeric_limits<double>::infinity());
  hi->setConstant(-std::numeric_limits<double>::infinity());
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d v = mesh.vertices.col(mesh.faces(k, f));
      *lo = lo->cwiseMin(v);
      *hi = hi->cwiseMax(v);
    }
  }
}

// Scale and origin shift of an object whose (up-axis corrected) bounding box
// is [lo, hi]: p_object = scale * p - shift.
struct Placement {
  double scale = 1.0;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
};

Placement placement(const std::string& path, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                    const ObjectLoadOptions& options) {
  Placement out;
  out.scale = options.scale;
  if (options.fit_to_size > 0.0) {
    const double side = (hi - lo).maxCoeff();
    if (!(side > 0.0)) throw DataError(path, "the object has zero extent; cannot fit it to a size");
    out.scale = options.fit_to_size / side;
  }
  const Eigen::Vector3d center = 0.5 * (lo + hi);
  switch (options.origin) {
    case ObjectOrigin::kAsIs: break;
    case ObjectOrigin::kBoundingBoxCenter: out.shift = out.scale * center; break;
    case ObjectOrigin::kBoundingBoxBottom:
      out.shift = out.scale * Eigen::Vector3d(center.x(), center.y(), lo.z());
      break;
  }
  return out;
}

// A point count for a message. The count can exceed every integer type (a
// corrupt file's area over a small spacing); converting such a double to an
// integer is undefined behaviour (found by UBSan in fuzz/fuzz_load_object_ply.cpp).
std::string point_count_text(double count) {
  if (count < 1e15) return std::to_string(static_cast<std::uint64_t>(count));
  std::ostringstream s;
  s << std::setprecision(3) << count;
  return s.str();
}

std::size_t expected_samples(double area, double spacing) {
  return static_cast<std::size_t>(std::max(1.0, std::round(area / (spacing * spacing))));
}

}  // namespace

// ------------------------------------------------------------------- meshes

double TriangleMesh::surface_area() const {
  double area = 0.0;
  for (Eigen::Index f = 0; f < faces.cols(); ++f) {
    area += triangle_area(vertices.col(faces(0, f)), vertices.col(faces(1, f)),
                          vertices.col(faces(2, f)));
  }
  return area;
}

// Systematic sampling over the cumulative area: the k-th point lands where the
// running area reaches (k + u0) A / N for one random u0. Every triangle gets
// floor or ceil of its expected share N a_i / A (far less clumping than N
// independent draws) and the total is exactly N. Inside its triangle a point
// is uniform by area: with s = sqrt(r1), p = (1 - s) a + s (1 - r2) b + s r2 c.
Eigen::Matrix3Xf sample_surface(const TriangleMesh& mesh, double spacing, std::uint64_t seed,
                                std::size_t max_points) {
  if (!(spacing > 0.0) || !std::isfinite(spacing)) {
    throw OptionsError("point spacing must be positive and finite");
  }
  check_mesh(mesh, std::string());
  const Eigen::Index nf = mesh.faces.cols();
  std::vector<double> cumulative(static_cast<std::size_t>(nf));
  double total = 0.0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    total += triangle_area(mesh.vertices.col(mesh.faces(0, f)), mesh.vertices.col(mesh.faces(1, f)),
                           mesh.vertices.col(mesh.faces(2, f)));
    cumulative[static_cast<std::size_t>(f)] = total;
  }
  if (!(total > 0.0) || !std::isfinite(total)) {
    throw DataError("the mesh has zero surface area; nothing to sample");
  }
  const double expected = total / (spacing * spacing);
  if (expected > static_cast<double>(max_points)) {
    throw OptionsError("sampling at spacing " + std::to_string(spacing) + " would give about " +
                       point_count_text(expected) +
                       " points, more than the limit of " + std::to_string(max_points) +
                       "; choose a larger spacing");
  }
  const std::size_t n = expected_samples(total, spacing);
  core::Random rng(seed);
  const double u0 = rng.uniform();
  Eigen::Matrix3Xf points(3, static_cast<Eigen::Index>(n));
  std::size_t f = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double target = (static_cast<double>(k) + u0) * total / static_cast<double>(n);
    while (f + 1 < cumulative.size() && cumulative[f] <= target) ++f;
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, static_cast<Eigen::Index>(f)));
    const Eigen::Vector3d b = mesh.vertices.col(mesh.faces(1, static_cast<Eigen::Index>(f)));
    const Eigen::Vector3d c = mesh.vertices.col(mesh.faces(2, static_cast<Eigen::Index>(f)));
    const double s = std::sqrt(rng.uniform());
    const double r2 = rng.uniform();
    points.col(static_cast<Eigen::Index>(k)) =
        ((1.0 - s) * a + s * (1.0 - r2) * b + s * r2 * c).cast<float>();
  }
  return points;
}

TriangleMesh load_mesh(const std::string& path, ObjectLoadSummary* summary) {
  core::require_regular_file(path);
  const std::string ext = lower_extension(path);
  if (ext == ".pcd") throw FormatError(path, "is a point cloud (PCD), not a mesh");
  // assimp's PLY reader sizes its arrays from the header; check it first.
  if (ext == ".ply") geometry::inspect_ply(path);

  Assimp::Importer importer;  // no DefaultLogger: assimp stays silent and global-state free
  if (!ext.empty() && !importer.IsExtensionSupported(ext)) {
    throw FormatError(path, "unsupported file type '" + ext +
                                "' (clouds: .pcd .ply; meshes: .obj .stl .ply .dae .gltf .glb "
                                "and the other formats assimp reads)");
  }
  // Keep the file's own axes for COLLADA, as for every other format; the
  // caller picks the up axis. (assimp would otherwise turn Z_UP files to y-up.)
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // Imported in two steps, the same steps as one ReadFile with all flags: a
  // face without vertices passes assimp's validation (which checks faces
  // only once primitive types are known) and then trips an assertion in
  // its triangulation, which Debian's assimp 5.2.5 compiles in and which
  // aborts the process (found by fuzz/fuzz_load_object_ply.cpp). So such a
  // face is refused between reading and post-processing.
  const aiScene* scene = nullptr;
  const auto fail_if_null = [&] {
    if (scene != nullptr) return;
    std::string why = importer.GetErrorString();
    if (why.empty()) why = "unknown error";
    throw FormatError(path, "cannot import the mesh: " + why);
  };
  try {
    scene = importer.ReadFile(path, aiProcess_ValidateDataStructure);
    fail_if_null();
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
      const aiMesh* mesh = scene->mMeshes[m];
      for (unsigned f = 0; mesh != nullptr && f < mesh->mNumFaces; ++f) {
        if (mesh->mFaces[f].mNumIndices == 0) {
          throw FormatError(path, "face " + std::to_string(f) + " of mesh " + std::to_string(m) +
                                      " has no vertices");
        }
      }
    }
    scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                         aiProcess_SortByPType);
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw FormatError(path, "out of memory while importing the mesh (corrupt file?)");
  } catch (const std::exception& e) {
    throw FormatError(path, std::string("cannot import the mesh: ") + e.what());
  }
  fail_if_null();
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  std::size_t skipped = 0;
  if (scene->mRootNode != nullptr) {
    collect(*scene, *scene->mRootNode, Eigen::Matrix4d::Identity(), &vertices, &faces, &skipped);
  }
  if (faces.empty()) {
    throw DataError(path, "the file has no triangles (" + std::to_string(vertices.size()) +
                              " vertices, no faces): nothing to sample");
  }
  TriangleMesh mesh;
  mesh.vertices.resize(3, static_cast<Eigen::Index>(vertices.size()));
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    mesh.vertices.col(static_cast<Eigen::Index>(i)) = vertices[i];
  }
  mesh.faces.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (std::size_t i = 0; i < faces.size(); ++i) {
    mesh.faces.col(static_cast<Eigen::Index>(i)) = faces[i];
  }
  check_mesh(mesh, path);

  if (summary != nullptr) {
    summary->format = "mesh:" + (ext.empty() ? std::string("unknown") : ext.substr(1));
    summary->source_vertices = vertices.size();
    summary->source_faces = faces.size();
    summary->surface_area = mesh.surface_area();
    if (ext == ".obj") {
      const auto missing = missing_materials(path);
      if (!missing.empty()) {
        std::string names;
        for (const auto& m : missing) names += (names.empty() ? "'" : ", '") + m + "'";
        summary->warnings.push_back(path + ": material file" + (missing.size() > 1 ? "s " : " ") +
                                    names + " not found; loaded the geometry only");
      }
    }
    if (skipped > 0) {
      summary->warnings.push_back(path + ": ignored " + std::to_string(skipped) +
                                  " point and line primitives");
    }
  }
  return mesh;
}

// ------------------------------------------------------------------- objects

bool ObjectLoadOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (!(point_spacing > 0.0) || !std::isfinite(point_spacing)) {
    return fail("point_spacing must be positive and finite");
  }
  if (!(scale > 0.0) || !std::isfinite(scale)) return fail("scale must be positive and finite");
  if (!(fit_to_size >= 0.0) || !std::isfinite(fit_to_size)) {
    return fail("fit_to_size must be 0 (off) or positive and finite");
  }
  if (max_points == 0) return fail("max_points must be positive");
  return true;
}

ObjectCloud load_object(const std::string& path, const ObjectLoadOptions& options,
                        ObjectLoadSummary* summary) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
  core::require_regular_file(path);
  ObjectLoadSummary info;
  const std::string ext = lower_extension(path);

  // A PLY is a mesh when its header announces faces, a cloud otherwise.
  bool is_cloud = ext == ".pcd";
  if (ext == ".ply") is_cloud = geometry::inspect_ply(path).faces == 0;

  const Eigen::Matrix3d up = up_axis_rotation(options.up_axis);
  ObjectCloud object;
  object.name = fs::path(path).stem().string();
  if (is_cloud) {
    geometry::CloudData data =
        ext == ".pcd" ? geometry::read_pcd_cloud(path, false) : geometry::read_ply_cloud(path);
    info.format = ext == ".pcd" ? "pcd" : "ply-cloud";
    info.source_vertices = static_cast<std::size_t>(data.xyz.cols());
    if (data.xyz.cols() == 0) throw DataError(path, "the cloud has no points");
    if (!data.xyz.allFinite()) throw DataError(path, "the cloud has NaN or infinite coordinates");
    Eigen::Matrix3Xd p = up * data.xyz.cast<double>();
    const Placement place =
        placement(path, p.rowwise().minCoeff(), p.rowwise().maxCoeff(), options);
    info.applied_scale = place.scale;
    object.points = ((place.scale * p).colwise() - place.shift).cast<float>();
  } else {
    TriangleMesh mesh = load_mesh(path, &info);
    mesh.vertices = up * mesh.vertices;
    Eigen::Vector3d lo, hi;
    used_bounds(mesh, &lo, &hi);
    const Placement place = placement(path, lo, hi, options);
    info.applied_scale = place.scale;
    mesh.vertices = (place.scale * mesh.vertices).colwise() - place.shift;
    info.surface_area = mesh.surface_area();
    if (!(info.surface_area > 0.0)) throw DataError(path, "the mesh has zero surface area");
    const double expected =
        info.surface_area / (options.point_spacing * options.point_spacing);
    if (expected > static_cast<double>(options.max_points)) {
      throw OptionsError(path + ": sampling its " + std::to_string(info.surface_area) +
                         " square units at spacing " + std::to_string(options.point_spacing) +
                         " would give about " +
                         point_count_text(expected) +
                         " points, more than max_points = " + std::to_string(options.max_points) +
                         "; choose a larger spacing or a smaller size");
    }
    object.points = sample_surface(mesh, options.point_spacing, options.seed, options.max_points);
  }
  if (summary != nullptr) *summary = info;
  return object;
}

}  // namespace spatialrel
