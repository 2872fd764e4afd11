// The relation oracle's reading of a generated dataset, shared by the
// generator's tests: every scene should read as its label.
#pragma once

#include <cstddef>
#include <iostream>
#include <string>

#include "spatialrel/dataset.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel::testing {

// The scenes of `d` whose oracle relation is not their label, each printed
// with `tag` (the test's log then says which scenes and what the oracle saw).
inline int oracle_misses(const Dataset& d, const std::string& tag) {
  int misses = 0;
  for (std::size_t i = 0; i < d.scenes.size(); ++i) {
    const RelationSummary r = judge_relation(d.make_scene(i));
    if (static_cast<int>(r.relation) != d.scenes[i].label) {
      ++misses;
      std::cout << tag << ": " << d.scenes[i].name << " labelled "
                << relation_name(static_cast<Relation>(d.scenes[i].label)) << ", oracle: " << r.BriefReport() << "\n";
    }
  }
  std::cout << tag << ": oracle agrees on " << d.scenes.size() - misses << " of " << d.scenes.size() << "\n";
  return misses;
}

// The share of the scenes of `d` that the oracle reads as their label.
inline double oracle_agreement(const Dataset& d, const std::string& tag) {
  if (d.scenes.empty()) return 0.0;
  return 1.0 - static_cast<double>(oracle_misses(d, tag)) / static_cast<double>(d.scenes.size());
}

}  // namespace spatialrel::testing
