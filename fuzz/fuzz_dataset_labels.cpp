// labels.tsv on arbitrary bytes (data::parse_labels), against the fixed
// scenes of dataset_names.hpp.
#include <cstdint>
#include <string>

#include "dataset_names.hpp"
#include "spatialrel/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fz = spatialrel::fuzz;
  static const spatialrel::data::NameIndex index = fz::index_in(fz::scene_names());
  std::vector<spatialrel::DatasetScene> scenes(fz::scene_names().size());
  for (std::size_t i = 0; i < scenes.size(); ++i) scenes[i].name = fz::scene_names()[i];
  std::vector<std::string> warnings;
  const std::string text(reinterpret_cast<const char*>(data), size);
  int max_label = -1;
  try {
    max_label = spatialrel::data::parse_labels("labels.tsv", text, index, &scenes, &warnings);
  } catch (const spatialrel::Error& e) {
    if (e.kind() == spatialrel::ErrorKind::kInternal) throw;
    return 0;
  }
  // Every label set is in [0, max_label]; unlabelled scenes keep -1.
  int largest = -1;
  for (const auto& s : scenes) {
    if (s.label < -1 || s.label > 10000) __builtin_trap();
    if (s.label > largest) largest = s.label;
  }
  if (largest != max_label) __builtin_trap();
  return 0;
}
