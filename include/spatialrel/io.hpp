// Files in and out: scene files (PCD with x y z label), object files (PCD and
// PLY clouds; OBJ, STL, PLY, DAE, glTF meshes sampled to clouds) and the
// triangle meshes behind them.
//
// Every reader validates before it allocates: a header that promises more
// points than the file can hold, a truncated or corrupt body, NaN or Inf
// coordinates, labels other than 0/1, a directory instead of a file - each is
// a typed spatialrel::Error naming the file (error.hpp), never a crash or a
// huge allocation. Every writer writes a temporary file and renames it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/scene.hpp"

namespace spatialrel {

// ---------------------------------------------------------------- scene files
//
// A scene file is one PCD whose points carry the fields x y z label, in the
// world frame; label 0 and 1 mark the two objects. ASCII, binary and
// binary_compressed PCD are read; the label field may have any numeric type.

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

// The unit of a file's coordinates. In memory everything is in metres.
enum class LengthUnit { kMetre, kCentimetre, kMillimetre };
// Metres per unit: 1, 0.01, 0.001.
double metres_per(LengthUnit unit);
// "m", "cm", "mm"; throws OptionsError for anything else.
LengthUnit length_unit_from_name(const std::string& name);

// Reads a scene file whose coordinates are in `unit` and converts them to
// metres. Each object's frame is put at the centroid of its points with
// identity rotation (pose.translation = centroid), so rotations act about
// the object's centre; the objects are named "<file stem>#0" and "#1".
// Throws IoError / FormatError / DataError naming `path`; DataError also
// when the scene is not of tabletop size in metres (check_tabletop_extent:
// a file in millimetres read as metres).
Scene load_scene(const std::string& path, LengthUnit unit = LengthUnit::kMetre);

// Writes the world-frame points of both objects (float x y z, uint32 label)
// after Scene::validate. Throws DataError / IoError; never leaves a partial file.
void save_scene(const std::string& path, const Scene& scene,
                PcdEncoding encoding = PcdEncoding::kBinary);

// --------------------------------------------------------------- triangle meshes

struct TriangleMesh {
  Eigen::Matrix3Xd vertices;  // 3 x V
  Eigen::Matrix3Xi faces;     // 3 x F, vertex indices, counter-clockwise seen from outside

  // Sum of the triangle areas.
  double surface_area() const;
};

// Uniform sampling by area: round(area / spacing^2) points (at least one per
// mesh), drawn with a generator seeded by `seed` so the same inputs give the
// same cloud on every platform. Points are spread systematically over the
// cumulative area, so each triangle gets the floor or ceiling of its share. Throws DataError for an empty mesh or zero area and OptionsError
// when spacing <= 0 or the count would exceed `max_points`.
Eigen::Matrix3Xf sample_surface(const TriangleMesh& mesh, double spacing, std::uint64_t seed,
                                std::size_t max_points = 5'000'000);

// ---------------------------------------------------------------- object files

enum class UpAxis { kZ, kY, kX, kMinusZ, kMinusY, kMinusX };
enum class ObjectOrigin {
  kAsIs,              // keep the file's origin
  kBoundingBoxCenter,
  kBoundingBoxBottom  // centre of the bottom face of the bounding box (after up-axis fix)
};

// Applied in this order: up axis, then scale (or fit_to_size), then origin;
// a mesh is sampled last, so point_spacing is in the final units.
struct ObjectLoadOptions {
  // Meshes are sampled at this spacing (units after scaling; the Freiburg
  // clouds use 1 mm = 0.001). point_spacing, seed and max_points concern
  // meshes only: clouds are used point for point.
  double point_spacing = 0.002;
  std::uint64_t seed = 1;
  // A mesh whose area / point_spacing^2 exceeds this is refused (OptionsError).
  std::size_t max_points = 2'000'000;
  // Coordinates are multiplied by this factor.
  double scale = 1.0;
  // If > 0, scale so that the largest bounding-box side has this length
  // (replaces `scale`).
  double fit_to_size = 0.0;
  // Which axis of the file points up; rotated so that it becomes +z.
  UpAxis up_axis = UpAxis::kZ;
  ObjectOrigin origin = ObjectOrigin::kAsIs;

  bool IsValid(std::string* why) const;
};

struct ObjectLoadSummary {
  std::string format;             // "pcd", "ply-cloud", "mesh:obj", "mesh:stl", "mesh:ply", ...
  std::size_t source_vertices = 0;
  std::size_t source_faces = 0;   // 0 for clouds
  double surface_area = 0.0;      // meshes, after scaling
  double applied_scale = 1.0;
  // One line each, starting with the file, e.g.
  // "a/b.obj: material file 'b.mtl' not found; loaded the geometry only".
  std::vector<std::string> warnings;
};

// Reads a point cloud (PCD, PLY without faces) or a mesh (OBJ, STL, PLY with
// faces, DAE, glTF/GLB, anything assimp reads) and returns the object's points
// in its frame after the options' scale, up axis and origin. A PLY file is a
// mesh when its header announces at least one face. Mesh files keep their own
// axes (assimp's COLLADA up-axis conversion is off; its <unit> scale applies);
// node transforms of DAE/glTF scene graphs are applied. `name` is the file's
// stem. Throws IoError / FormatError / DataError naming `path`, OptionsError.
ObjectCloud load_object(const std::string& path, const ObjectLoadOptions& options = {},
                        ObjectLoadSummary* summary = nullptr);

// Reads a mesh file as triangles (no sampling, no options applied). Points
// and lines in the file are skipped (with a warning); a file without
// triangles is a DataError.
TriangleMesh load_mesh(const std::string& path, ObjectLoadSummary* summary = nullptr);

// Writes an object's points as a PCD with fields x y z.
void save_object_cloud(const std::string& path, const ObjectCloud& object,
                       PcdEncoding encoding = PcdEncoding::kBinary);

}  // namespace spatialrel
