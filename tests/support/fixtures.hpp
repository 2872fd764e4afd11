// Files the tests read from the source tree: the bundled objects and model
// under data/, the fixtures under tests/fixtures/ (sources and licences in
// third_party_notes/). Every one of them is tracked by git, so a plain clone
// has them; nothing is read from outside the repository.
//
// SPATIALREL_TEST_SOURCE_DIR (environment) points the tests at another
// checkout of the same sources: scripts/test.sh reruns the fixture tests
// against a fresh `git clone` outside this folder tree, so a fixture that was
// never committed, or a path that leaves the repository, fails the run.
#pragma once

#include <cstdlib>
#include <string>

namespace spatialrel::testing {

inline std::string source_path(const std::string& relative) {
  const char* other = std::getenv("SPATIALREL_TEST_SOURCE_DIR");
  return std::string(other != nullptr && *other != '\0' ? other : SPATIALREL_SOURCE_DIR) + "/" +
         relative;
}

// The real objects of data/objects/real/ (third_party_notes/README.md).
inline std::string real_mesh(const std::string& name) {
  return source_path("data/objects/real/mesh/" + name);
}
inline std::string real_cloud(const std::string& name) {
  return source_path("data/objects/real/pcd/" + name);
}

}  // namespace spatialrel::testing
