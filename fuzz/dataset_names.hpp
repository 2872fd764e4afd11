// The fixed names the dataset-file targets resolve against: the objects and
// scenes of the seed corpora (fuzz/corpus/dataset_*), so that mutations of
// the seeds keep reaching the parsers past the name look-up.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "data/dataset_files.hpp"

namespace spatialrel::fuzz {

inline const std::vector<std::string>& object_names() {
  static const std::vector<std::string> names = {"bowl", "box", "can", "mug", "tray"};
  return names;
}

inline const std::vector<std::string>& scene_names() {
  static const std::vector<std::string> names = {"box_can_0", "bowl_can_1", "tray_mug_2",
                                                 "can_box_3", "mug_tray_4", "bowl_mug_5"};
  return names;
}

// Index of `name` in `names`, or -1.
inline data::NameIndex index_in(const std::vector<std::string>& names) {
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < names.size(); ++i) index[names[i]] = static_cast<int>(i);
  return [index](const std::string& name) {
    const auto it = index.find(name);
    return it == index.end() ? -1 : it->second;
  };
}

}  // namespace spatialrel::fuzz
