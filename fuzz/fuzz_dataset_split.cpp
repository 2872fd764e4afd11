// A cross-validation split list on arbitrary bytes (data::parse_split_list),
// against the fixed scenes of dataset_names.hpp.
#include <cstdint>
#include <set>
#include <string>

#include "dataset_names.hpp"
#include "spatialrel/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fz = spatialrel::fuzz;
  static const spatialrel::data::NameIndex index = fz::index_in(fz::scene_names());
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<int> split;
  try {
    split = spatialrel::data::parse_split_list("split1_train.txt", text, index);
  } catch (const spatialrel::Error& e) {
    if (e.kind() == spatialrel::ErrorKind::kInternal) throw;
    return 0;
  }
  // Non-empty, valid indices, none twice.
  if (split.empty()) __builtin_trap();
  std::set<int> seen;
  for (int i : split) {
    if (i < 0 || i >= static_cast<int>(fz::scene_names().size()) || !seen.insert(i).second)
      __builtin_trap();
  }
  return 0;
}
