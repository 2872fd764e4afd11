// load_object on arbitrary bytes named .ply: PLY point clouds are checked by
// spatialrel's own header reader and read by PCL; a PLY whose header
// announces faces goes to assimp as a mesh and is sampled. Any exception
// other than spatialrel::Error, any sanitizer report, leak or hang is a
// finding.
#include <cstdint>
#include <string>

#include "fuzz_input.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = spatialrel::fuzz::write_input(data, size, ".ply");
  spatialrel::ObjectLoadOptions options;
  // A fuzzed mesh may be large in area: keep sampling small so that one
  // execution stays in milliseconds (the limit is checked before sampling).
  options.max_points = 20000;
  options.point_spacing = 0.01;
  spatialrel::ObjectCloud cloud;
  try {
    cloud = spatialrel::load_object(path, options);
  } catch (const spatialrel::Error& e) {
    if (e.kind() == spatialrel::ErrorKind::kInternal) throw;
    return 0;
  }
  // A loaded object has points, all finite (io.hpp's promise).
  if (cloud.points.cols() == 0 || !cloud.points.allFinite()) __builtin_trap();
  return 0;
}
