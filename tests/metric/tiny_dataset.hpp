// A dataset built in memory for the training tests: boxes of four sizes in
// two relations.
#pragma once

#include <string>

#include "projection/projection_test_util.hpp"
#include "spatialrel/dataset.hpp"

namespace spatialrel::testing {

// Two relations with boxes of a few sizes: "on top" (label 0) and "next to"
// (label 1), 8 scenes each.
inline Dataset tiny_dataset() {
  Dataset d;
  d.root = "tiny";
  d.label_names = {"on_top", "next_to"};
  for (int k = 0; k < 4; ++k) {
    const float s = 0.06f + 0.02f * k;
    ObjectCloud o;
    o.name = "box" + std::to_string(k);
    o.points = box_surface({-s, -s, -s / 2}, {s, s, s / 2}, 0.006f);
    d.objects.push_back(o);
  }
  for (int i = 0; i < 16; ++i) {
    DatasetScene s;
    const int a = i % 4, b = (i / 4 + i) % 4;
    const float sa = 0.06f + 0.02f * a, sb = 0.06f + 0.02f * b;
    s.object_ids = {a, b};
    s.object_names = {d.objects[a].name, d.objects[b].name};
    s.label = i < 8 ? 0 : 1;
    s.name = s.object_names[0] + "_" + s.object_names[1] + "_" + std::to_string(i);
    s.poses[0].translation = {0, 0, sa / 2};
    if (s.label == 0) {
      s.poses[1].translation = {0.01 * (i % 3), -0.01 * (i % 2), sa + sb / 2};
    } else {
      s.poses[1].translation = {sa + sb + 0.03 + 0.01 * (i % 3), 0.02 * (i % 2), sb / 2};
    }
    d.scenes.push_back(s);
  }
  DatasetSplit split;
  for (int i = 0; i < 16; ++i) (i % 4 == 3 ? split.test : split.train).push_back(i);
  d.splits.push_back(split);
  return d;
}

}  // namespace spatialrel::testing
