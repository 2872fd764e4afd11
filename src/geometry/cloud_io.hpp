// Internal point-cloud file access shared by the scene and object loaders
// (pcd_io.cpp). PCL stays inside the .cpp so this header is usable from tests.
//
// Every reader checks the file's header against its size before PCL sees it:
// PCL allocates the body as soon as it has parsed the header, so a header that
// promises 10^12 points must be refused here, not there.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/io.hpp"

namespace spatialrel::geometry {

struct CloudData {
  Eigen::Matrix3Xf xyz;        // 3 x N, as stored in the file
  std::vector<double> labels;  // the 'label' field per point; empty unless asked for
};

// Reads x y z (and 'label' when `with_label`) from a PCD file of any encoding.
// Throws IoError / FormatError (header, truncation, corruption, missing fields).
// Does not check the values themselves (NaN, empty, label range): callers do.
CloudData read_pcd_cloud(const std::string& path, bool with_label);

// What a PLY header says, after its element sizes were checked against the
// size of the file.
struct PlyInfo {
  std::uint64_t vertices = 0;
  std::uint64_t faces = 0;
  bool vertex_lists = false;  // the vertex element has a list property
  std::vector<std::string> vertex_properties;  // their names, in order
};
// Parses and checks a PLY header. Throws IoError / FormatError.
PlyInfo inspect_ply(const std::string& path);

// Reads the x y z vertex properties of a PLY point cloud (via PCL).
CloudData read_ply_cloud(const std::string& path);

// Writes points (and, if given, a uint32 'label' per point) as PCD through an
// AtomicFile. Throws IoError / DataError.
void write_pcd(const std::string& path, const Eigen::Matrix3Xf& xyz,
               const std::vector<std::uint32_t>* labels, PcdEncoding encoding);

}  // namespace spatialrel::geometry
