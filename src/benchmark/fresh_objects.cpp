#include "benchmark/fresh_objects.hpp"

#include <algorithm>
#include <map>

#include "synth/object_clouds.hpp"
#include "synth/placement.hpp"
#include "synth/rng.hpp"
#include "synth/shape_families.hpp"

namespace spatialrel::benchmark {

namespace {

// A placement failure without the objects' names and the figures (from
// " (" on), so that failures of one kind count together: "object 'union3'
// is not supported" -> "object is not supported".
std::string failure_kind(const std::string& failure) {
  std::string out;
  for (std::size_t i = 0; i < failure.size(); ++i) {
    if (failure[i] == '\'') {
      const std::size_t close = failure.find('\'', i + 1);
      if (close == std::string::npos) break;
      i = close + (close + 1 < failure.size() && failure[close + 1] == ' ' ? 1 : 0);
      continue;
    }
    if (failure.compare(i, 2, " (") == 0 || failure[i] == ':') break;
    out += failure[i];
  }
  return out;
}

}  // namespace

struct FreshObjects::Impl {
  std::vector<synth::ObjectModel> models;  // the sampler points into these
  std::unique_ptr<synth::SceneSampler> sampler;
  std::vector<TestObject> objects;
  int attempts = 0;
};

FreshObjects::FreshObjects(std::uint64_t seed, int count, int attempts) : impl_(std::make_unique<Impl>()) {
  impl_->attempts = attempts;
  impl_->models = synth::build_shape_family_objects(seed, count);
  for (synth::ObjectModel& m : impl_->models) {
    m.flat_top = true;
    m.elongated = true;
  }
  impl_->sampler = std::make_unique<synth::SceneSampler>(impl_->models, synth::PlacementOptions{});
  impl_->objects.resize(impl_->models.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < static_cast<int>(impl_->models.size()); ++k) {
    const ObjectCloud c = synth::sample_object_cloud(*impl_->sampler, k, 0.002, 40'000, seed).cloud;
    impl_->objects[static_cast<std::size_t>(k)] = make_test_object(c.name, c.points);
  }
}

FreshObjects::~FreshObjects() = default;

const std::vector<TestObject>& FreshObjects::objects() const { return impl_->objects; }

std::string FreshObjects::why_not_placeable(Relation relation, int a, int b, int base, std::uint64_t seed) const {
  const synth::SceneSampler& s = *impl_->sampler;
  // (base, other) as the placer takes them.
  std::vector<std::pair<int, int>> roles;
  if (base != 1) roles.emplace_back(a, b);
  if (base != 0) roles.emplace_back(b, a);
  std::vector<std::pair<int, int>> placeable;
  for (const auto& r : roles)
    if (s.can_place(relation, r.first, r.second)) placeable.push_back(r);
  if (placeable.empty()) {
    const synth::ObjectModel& holder = *s.object(roles.front().first).model;
    const bool needs_cavity = relation == Relation::kInside || relation == Relation::kInsideInclined;
    if (needs_cavity && !holder.container) return "the placer finds no cavity in the base";
    if (relation == Relation::kInsideInclined) return "the placer needs a base 4.5 cm high";
    if (relation == Relation::kInclined) return "the placer needs a base 9 cm high";
    return "the placer has no such roles";
  }
  synth::Rng rng(seed);
  synth::Placement placement;
  std::map<std::string, int> failures;
  for (int t = 0; t < impl_->attempts; ++t) {
    const auto& [holder, other] = placeable[static_cast<std::size_t>(t) % placeable.size()];
    std::string failure;
    if (s.try_place(relation, holder, other, rng, &placement, &failure)) return "";
    ++failures[failure_kind(failure)];
  }
  const auto most = std::max_element(failures.begin(), failures.end(),
                                     [](const auto& x, const auto& y) { return x.second < y.second; });
  return "no plausible placement in " + std::to_string(impl_->attempts) + " draws, most often: " + most->first;
}

}  // namespace spatialrel::benchmark
