// The imitation benchmark's fresh never-seen objects (imitation_benchmark.hpp,
// ImitationBenchmarkOptions::fresh_objects): objects of the procedural shape
// families drawn from a seed, and the generator's placer as the judge of
// whether a pair can show a relation at all.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/test_objects.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel::benchmark {

class FreshObjects {
 public:
  // `count` shape family objects from `seed` (synth::build_shape_family_objects),
  // sampled as the generator samples its catalogue (2 mm, at most 40000
  // points); the placer tries up to `attempts` draws per pair.
  FreshObjects(std::uint64_t seed, int count, int attempts);
  ~FreshObjects();

  const std::vector<TestObject>& objects() const;

  // Empty when the generator's placer puts objects `a` and `b` (indices
  // into objects()) into `relation` in one of its draws from `seed`,
  // physically plausible (the meshes do not intersect, the upper or leaning
  // object is supported; placement.hpp), with `a` as the base (the holder,
  // container or neighbour) for base 0, `b` for base 1 and either for
  // base < 0 (a relation without a base); else why not. The placer is not asked for the facts the imitator's
  // role rules read: every object is offered as having a flat top and as
  // able to lean, so whether it carries or leans is left to the physics;
  // only a cavity (measured as the user's meshes' are) and the placer's
  // heights to lean on remain its own conditions, named in the reason. A
  // pair no draw places is refused with the placer's most frequent reason
  // ("no plausible placement in 100 draws, most often: the meshes
  // intersect").
  std::string why_not_placeable(Relation relation, int a, int b, int base, std::uint64_t seed) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialrel::benchmark
