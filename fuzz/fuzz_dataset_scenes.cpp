// scenes.txt on arbitrary bytes (data::parse_scenes, the parser
// load_dataset uses). Besides the sanitizers, it checks what the parser
// promises of every scene it returns.
#include <cmath>
#include <cstdint>
#include <set>
#include <string>

#include "dataset_names.hpp"
#include "spatialrel/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fz = spatialrel::fuzz;
  static const spatialrel::data::NameIndex objects = fz::index_in(fz::object_names());
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<spatialrel::DatasetScene> scenes;
  try {
    scenes = spatialrel::data::parse_scenes("scenes.txt", text, objects);
  } catch (const spatialrel::Error& e) {
    if (e.kind() == spatialrel::ErrorKind::kInternal) throw;
    return 0;
  }
  if (scenes.empty()) __builtin_trap();
  std::set<std::string> names;
  for (const auto& s : scenes) {
    if (!names.insert(s.name).second) __builtin_trap();
    for (int j = 0; j < 2; ++j) {
      if (s.object_ids[j] < 0 || s.object_ids[j] >= static_cast<int>(fz::object_names().size()))
        __builtin_trap();
      if (!s.poses[j].translation.allFinite() || !s.poses[j].rotation.coeffs().allFinite()) __builtin_trap();
      if (!(s.poses[j].rotation.norm() >= 1e-9)) __builtin_trap();
    }
  }
  return 0;
}
