#include "synth/user_objects.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "relation/roles.hpp"
#include "spatialrel/error.hpp"
#include "synth/resting.hpp"

namespace fs = std::filesystem;

namespace spatialrel::synth {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

const std::set<std::string>& mesh_extensions() {
  static const std::set<std::string> e = {".obj", ".stl", ".ply", ".off", ".dae", ".gltf", ".glb"};
  return e;
}

// Whether a PLY file's header announces faces (a mesh) rather than only
// vertices (a cloud). A file that is not PLY at all counts as a mesh, so
// that the mesh reader reports what is wrong with it.
bool ply_has_faces(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) return true;
  for (int n = 0; n < 10'000 && std::getline(in, line); ++n) {
    std::istringstream words(line);
    std::string w, element;
    long long count = 0;
    words >> w;
    if (w == "end_header") return false;
    if (w == "element" && (words >> element >> count) && element == "face") return count > 0;
  }
  return true;
}

// Merges vertices at identical coordinates and drops the faces that become
// degenerate, so that faces of a file written with one vertex per face
// corner share their edges (the collider's containment needs a closed
// surface).
TriangleMesh weld(const TriangleMesh& in) {
  std::map<std::array<double, 3>, int> index;
  std::vector<int> remap(static_cast<std::size_t>(in.vertices.cols()));
  std::vector<Eigen::Vector3d> kept;
  for (Eigen::Index i = 0; i < in.vertices.cols(); ++i) {
    const std::array<double, 3> key = {in.vertices(0, i), in.vertices(1, i), in.vertices(2, i)};
    const auto [it, fresh] = index.emplace(key, static_cast<int>(kept.size()));
    if (fresh) kept.push_back(in.vertices.col(i));
    remap[static_cast<std::size_t>(i)] = it->second;
  }
  TriangleMesh out;
  out.vertices.resize(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) out.vertices.col(static_cast<Eigen::Index>(i)) = kept[i];
  std::vector<Eigen::Vector3i> faces;
  for (Eigen::Index f = 0; f < in.faces.cols(); ++f) {
    const Eigen::Vector3i v(remap[static_cast<std::size_t>(in.faces(0, f))],
                            remap[static_cast<std::size_t>(in.faces(1, f))],
                            remap[static_cast<std::size_t>(in.faces(2, f))]);
    if (v[0] != v[1] && v[1] != v[2] && v[0] != v[2]) faces.push_back(v);
  }
  out.faces.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (std::size_t f = 0; f < faces.size(); ++f) out.faces.col(static_cast<Eigen::Index>(f)) = faces[f];
  return out;
}

// Moves the upright rest to the front of `rests` (sorted steadiest first):
//  1. a vessel stands opening up: the steadiest rest in which the surface
//     has a cavity with a floor 1 cm below the rim (a bowl upside down on
//     its rim is steadier, and useless as a container);
//  2. else the file's own orientation when it is a firm rest (it tips only
//     past kFirmRestDeg): the orientation the file's author gave, as a
//     cereal box standing rather than lying on its largest face;
//  3. else the steadiest rest (a bottle or a mug given lying on its side,
//     where it barely rests, is stood on its base).
void choose_upright(const TriangleMesh& mesh, std::vector<RestingPose>* rests) {
  constexpr double kFirmRestDeg = 10.0;
  if (rests->size() < 2) return;
  const Eigen::Matrix3Xf points = sample_surface(mesh, 0.003, 1);
  std::size_t chosen = rests->size();
  for (std::size_t k = 0; k < rests->size() && chosen == rests->size(); ++k) {
    const relation::ShapeFacts f = relation::measure_shape((*rests)[k].rotation.cast<float>() * points);
    if (f.cavity_depth >= 0.01 && !f.floor_box.isEmpty() && f.floor_box.sizes().minCoeff() >= 0.01) chosen = k;
  }
  for (std::size_t k = 0; k < rests->size() && chosen == rests->size(); ++k) {
    const RestingPose& r = (*rests)[k];
    if (r.down.z() < -0.98 && r.tip_deg >= kFirmRestDeg) chosen = k;
  }
  if (chosen == rests->size()) chosen = 0;
  std::rotate(rests->begin(), rests->begin() + static_cast<std::ptrdiff_t>(chosen),
              rests->begin() + static_cast<std::ptrdiff_t>(chosen) + 1);
}

}  // namespace

std::vector<ObjectModel> build_objects(int random_objects, std::uint64_t random_object_seed,
                                       const std::vector<std::string>& dirs, double fit,
                                       std::vector<std::string>* warnings, double units) {
  if (!dirs.empty()) return load_user_objects(dirs, fit, warnings, units);
  return random_objects > 0 ? build_random_catalog(random_object_seed, random_objects) : build_catalog();
}

std::string object_name_of_stem(const std::string& stem) {
  std::string name;
  for (unsigned char c : stem) {
    if (std::isalnum(c) || c == '-') name += static_cast<char>(c);
  }
  return name.empty() ? "object" : name;
}

ObjectModel object_from_mesh(const std::string& name, TriangleMesh mesh, double fit, const std::string& path,
                             std::vector<std::string>* warnings, double units) {
  if (mesh.vertices.cols() == 0 || mesh.faces.cols() == 0) throw DataError(path, "the mesh has no triangles");
  if (!mesh.vertices.allFinite()) throw DataError(path, "the mesh has non-finite coordinates");
  if (!(fit > 0)) throw OptionsError("the size to fit objects to must be positive");
  if (!(units >= 0) || !std::isfinite(units)) throw OptionsError("the file unit must be a positive length (m)");
  Eigen::Vector3d lo = mesh.vertices.rowwise().minCoeff(), hi = mesh.vertices.rowwise().maxCoeff();
  const double largest = (hi - lo).maxCoeff();
  if (!(largest > 0)) throw DataError(path, "the mesh has zero extent");
  // Fitted to `fit`, or kept at the file's size in `units` metres per unit.
  const double scale = units > 0 ? units : fit / largest;
  if (units > 0 && !(largest * scale >= kMinObjectSize && largest * scale <= kMaxObjectSize)) {
    std::ostringstream why;
    why << "the mesh is " << largest * scale << " m across at " << units << " m per file unit, outside ["
        << kMinObjectSize << ", " << kMaxObjectSize << "] m: give the file's unit (--units 0.001 for millimetres, "
        << "0.01 for centimetres) or scale it with --fit";
    throw DataError(path, why.str());
  }
  mesh.vertices = (mesh.vertices.colwise() - (lo + hi) / 2) * scale;
  mesh = weld(mesh);
  if (mesh.faces.cols() == 0) throw DataError(path, "the mesh has only degenerate triangles");

  ObjectModel m;
  m.name = name;
  m.source_file = path;
  m.file_scale = scale;
  // A closed surface encloses its volume; a sheet (a plane, a single wall)
  // encloses none and cannot be tested for contact from both sides.
  double volume = signed_volume(mesh);
  if (!(std::abs(volume) > 1e-3 * ((hi - lo) * scale).prod())) {
    throw DataError(path, "the mesh encloses no volume (an open sheet?): objects must be closed surfaces");
  }
  if (volume < 0) {
    mesh.faces.row(1).swap(mesh.faces.row(2));  // faces were listed clockwise seen from outside
  }
  const int open = count_open_or_misoriented_edges(mesh);
  if (open > 0 && warnings) {
    warnings->push_back(path + ": " + std::to_string(open) +
                        " faces have an edge not shared by exactly two faces (the surface is not closed); "
                        "inside/outside tests near such gaps may refuse placements");
  }

  // Upright: the mesh is dropped onto the table from several orientations
  // (resting.hpp) and stood on the rest choose_upright picks; the frame is
  // then centred on the upright bounding box.
  std::string no_rest;
  m.rests = find_resting_poses(mesh, RestSearchOptions(), nullptr, &no_rest);
  choose_upright(mesh, &m.rests);
  Eigen::Matrix3d upright = Eigen::Matrix3d::Identity();
  if (m.rests.empty()) {
    if (warnings) warnings->push_back(path + ": no resting pose found (" + no_rest + "); kept as in the file");
  } else {
    upright = m.rests.front().rotation;
    mesh.vertices = upright * mesh.vertices;
  }
  lo = mesh.vertices.rowwise().minCoeff();
  hi = mesh.vertices.rowwise().maxCoeff();
  mesh.vertices = mesh.vertices.colwise() - (lo + hi) / 2;
  m.half_extent = (hi - lo) / 2;
  const Eigen::Vector3d size = 2 * m.half_extent;

  // The facts from the upright surface, sampled as densely as the
  // generator's clouds (measure_shape's cells are 4 x the spacing, >= 4 mm).
  const Eigen::Matrix3Xf points = sample_surface(mesh, 0.002, 1);
  const relation::ShapeFacts f = relation::measure_shape(points);
  const double rim = points.row(2).maxCoeff();
  const double width = std::min(size.x(), size.y()), length = std::max(size.x(), size.y());

  // Round: the footprint's farthest point from the vertical axis is on the
  // circle of the footprint's half width (a square's corners: sqrt(2) out).
  const double farthest = mesh.vertices.topRows(2).colwise().norm().maxCoeff();
  m.round = length - width <= 0.08 * length && farthest <= 1.08 * length / 2;

  const bool flat = size.z() <= 0.25 * width;
  m.container = f.cavity_depth >= 0.01 && !f.floor_box.isEmpty() && f.floor_box.sizes().minCoeff() >= 0.01 &&
                rim - f.floor_z >= 0.01;
  if (m.container) {
    m.floor_z = f.floor_z;
    m.floor_centre = f.floor_box.center();
    m.floor_half = f.floor_box.sizes() / 2;
    m.opening_centre = f.cavity_box.center();
    m.opening_half = f.cavity_box.sizes() / 2;
    if (m.round) {
      // Round containers take the radius in x (placement.cpp).
      m.floor_half.setConstant(m.floor_half.minCoeff());
      m.opening_half.setConstant(m.opening_half.minCoeff());
    }
  }
  m.flat_top = f.flat_top && !m.container;
  m.elongated = f.elongated && !(m.container && flat);
  // The other rests it may be placed in: on a side (its down direction
  // horizontal in the upright frame), flat on top and at least 4 cm high,
  // as the catalogue's lying boxes.
  for (std::size_t k = 1; k < m.rests.size(); ++k) {
    const Eigen::Matrix3d turn = m.rests[k].rotation * upright.transpose();
    const Eigen::Vector3d down = turn.transpose() * -Eigen::Vector3d::UnitZ();
    if (std::abs(down.z()) > 0.2) continue;
    const Eigen::Matrix3Xf turned = turn.cast<float>() * points;
    const double height = turned.row(2).maxCoeff() - turned.row(2).minCoeff();
    if (height < 0.04 || !relation::measure_shape(turned).flat_top) continue;
    m.lying.push_back(turn);
  }
  m.can_lie = !m.lying.empty() && !m.container;
  if (!m.can_lie) m.lying.clear();

  if (m.container) {
    m.family = m.round ? Family::kBowl : size.z() >= 0.5 * length ? Family::kMug : Family::kTray;
  } else if (flat) {
    m.family = Family::kPlate;
  } else if (m.round) {
    m.family = m.flat_top ? Family::kCan : Family::kBottle;
  } else {
    m.family = Family::kBox;
  }
  m.parts.push_back(std::move(mesh));
  return m;
}

std::vector<ObjectModel> load_user_objects(const std::vector<std::string>& dirs, double fit,
                                           std::vector<std::string>* warnings, double units) {
  if (dirs.empty()) throw OptionsError("no object folders given");
  // (folder, stem) -> files of that stem; a std::map keeps the order of
  // paths, so the objects and their names do not depend on the file
  // system's listing order.
  std::map<std::pair<std::string, std::string>, std::vector<fs::path>> groups;
  for (const std::string& dir : dirs) {
    std::error_code ec;
    if (!fs::exists(dir, ec)) throw IoError(dir, "object folder does not exist");
    if (!fs::is_directory(dir, ec)) throw IoError(dir, "not a folder (--objects takes folders of mesh files)");
    fs::recursive_directory_iterator it(dir, fs::directory_options::follow_directory_symlink, ec), end;
    if (ec) throw IoError(dir, "cannot list the folder: " + ec.message());
    for (; it != end; it.increment(ec)) {
      if (ec) throw IoError(dir, "cannot list the folder: " + ec.message());
      const fs::path& p = it->path();
      const std::string ext = lower(p.extension().string());
      if (!it->is_regular_file(ec) || (ext != ".pcd" && mesh_extensions().count(ext) == 0)) continue;
      groups[{p.parent_path().lexically_normal().string(), p.stem().string()}].push_back(p);
    }
  }
  std::vector<ObjectModel> out;
  std::set<std::string> names;
  std::string folders, clouds;
  for (const std::string& d : dirs) folders += (folders.empty() ? "" : ", ") + d;
  for (auto& [key, files] : groups) {
    std::sort(files.begin(), files.end());
    // The .obj first, then any other mesh, a cloud last.
    auto rank = [](const fs::path& p) {
      const std::string ext = lower(p.extension().string());
      if (ext == ".obj") return 0;
      if (ext == ".pcd" || (ext == ".ply" && !ply_has_faces(p))) return 2;
      return 1;
    };
    const auto chosen = std::min_element(files.begin(), files.end(), [&](const fs::path& a, const fs::path& b) {
      return rank(a) < rank(b);
    });
    if (rank(*chosen) == 2) {
      clouds += (clouds.empty() ? "" : ", ") + chosen->filename().string();
      if (warnings) {
        warnings->push_back(chosen->string() +
                            ": a point cloud, skipped (the generator collides and samples surfaces; give a "
                            "mesh of the object)");
      }
      continue;
    }
    // The reader's own warnings (missing material files, skipped points
    // and lines) do not concern the triangles used here.
    TriangleMesh mesh = load_mesh(chosen->string());
    std::string name = object_name_of_stem(key.second);
    for (int k = 2; names.count(name) != 0; ++k) name = object_name_of_stem(key.second) + std::to_string(k);
    names.insert(name);
    out.push_back(object_from_mesh(name, std::move(mesh), fit, chosen->string(), warnings, units));
  }
  if (out.empty()) {
    throw DataError(folders, "no usable object: no mesh files (.obj, .stl, .ply with faces, .off, .dae, .gltf, "
                             ".glb) in the folder(s)" +
                                 (clouds.empty() ? std::string() : "; point clouds cannot be placed: " + clouds));
  }
  if (out.size() < 2) {
    throw DataError(folders, "only one usable object (" + out.front().name + "): a scene needs two");
  }
  return out;
}

}  // namespace spatialrel::synth
