// The generator's objects from the user's mesh files (SynthOptions::
// object_dirs): each mesh scaled to a common size, centred at its bounding
// box, and described by the facts the scene sampler needs, read from its
// geometry with the shape analysis of relation/roles.hpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "spatialrel/io.hpp"
#include "synth/catalog.hpp"

namespace spatialrel::synth {

// The sizes an object may have (m, its largest side): --fit's range, and
// what a mesh kept at its file's size (--units) must measure.
constexpr double kMinObjectSize = 0.01;
constexpr double kMaxObjectSize = 2.0;

// An object model of `mesh` (any orientation, any units): scaled so that
// its largest bounding-box side is `fit` metres, or, with `units` > 0,
// kept at its size with `units` metres per file unit (DataError naming the
// file when that is outside [kMinObjectSize, kMaxObjectSize]); faces turned
// outwards if the file has them inwards, coincident vertices merged; stood
// on a rest found by the rigid-body simulation (resting.hpp;
// ObjectModel::rests, the upright first): a vessel opening up, else the
// file's orientation when that is a firm rest (tips only past 10 degrees),
// else the steadiest; its frame put at the upright bounding-box centre. The facts (docs/dataset.md, "Objects from files"):
//  * flat_top, elongated, and the cavity from relation::measure_shape on
//    the surface sampled at 2 mm, upright;
//  * container: a cavity whose floor is at least 1 cm below the rim and
//    1 cm across; floor_z, floor_half / floor_centre from the floor's band
//    and box, opening_half / opening_centre from the cavity's box;
//  * round: a footprint as wide in x as in y (within 8 %) whose farthest
//    vertex from the vertical axis lies on the circle of that width (within
//    8 %; a square's corners lie sqrt(2) farther out);
//  * can_lie / lying: the rests on a side (found by the simulation) in
//    which it has a flat top and is at least 4 cm high, as the catalogue's
//    lying boxes;
//  * flat containers (trays) do not lean, as in the catalogue;
//  * family: the nearest of the catalogue's (bowl, mug, tray, plate, can,
//    bottle, box) by those facts; it names the cloud folder and gives
//    plates their steeper lean.
// `path` names the file in errors. Throws DataError for a mesh without
// volume (a single sheet) or of zero extent.
ObjectModel object_from_mesh(const std::string& name, TriangleMesh mesh, double fit,
                             const std::string& path, std::vector<std::string>* warnings = nullptr,
                             double units = 0.0);

// The objects of the mesh files in `dirs` (searched recursively; .obj, .stl,
// .ply, .off, .dae, .gltf, .glb), sorted by path. Files of one stem in one
// folder are one object, read from the .obj if there is one. Names are the
// file stems without characters other than letters, digits and '-' (scene
// names split on '_'), made unique with a number ("can", "can2"). Point
// clouds (.pcd, .ply without faces) have no surface to collide and are
// skipped with a warning naming the file. Throws IoError for a folder that
// does not exist, IoError / FormatError / DataError naming the file for
// one that cannot be read, DataError when fewer than two objects remain.
std::vector<ObjectModel> load_user_objects(const std::vector<std::string>& dirs, double fit,
                                           std::vector<std::string>* warnings = nullptr, double units = 0.0);

// The generator's objects by the options: the mesh files of `dirs` when
// there are any, else `random_objects` > 0 random ones from
// `random_object_seed`, else the fixed catalogue.
std::vector<ObjectModel> build_objects(int random_objects, std::uint64_t random_object_seed,
                                       const std::vector<std::string>& dirs, double fit,
                                       std::vector<std::string>* warnings = nullptr, double units = 0.0);

// `stem` with only letters, digits and '-' kept ("object" if none remain).
std::string object_name_of_stem(const std::string& stem);

}  // namespace spatialrel::synth
