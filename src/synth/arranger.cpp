// ObjectArranger: the generator's sampler on a chosen pair of objects.
#include <Eigen/Geometry>

#include "spatialrel/error.hpp"
#include "spatialrel/synth.hpp"
#include "synth/catalog.hpp"
#include "synth/object_clouds.hpp"
#include "synth/placement.hpp"
#include "synth/rng.hpp"
#include "synth/user_objects.hpp"

namespace spatialrel {

bool ArrangerOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (random_objects < 0 || random_objects > 100'000) return fail("random_objects must be in [0, 100000]");
  if (!object_dirs.empty() && random_objects != 0) return fail("object_dirs and random_objects exclude each other");
  for (const auto& d : object_dirs) {
    if (d.empty()) return fail("object_dirs holds an empty folder name");
  }
  if (!(object_fit >= 0.01 && object_fit <= 2.0)) return fail("object_fit must be in [0.01, 2] m");
  if (!(point_spacing >= 0.0005 && point_spacing <= 0.05)) return fail("point_spacing must be in [0.0005, 0.05] m");
  if (max_points_per_object < 100) return fail("max_points_per_object must be at least 100");
  return true;
}

struct ObjectArranger::Impl {
  std::vector<synth::ObjectModel> catalog;
  std::unique_ptr<synth::SceneSampler> sampler;
  std::vector<ObjectCloud> clouds;
};


ObjectArranger::ObjectArranger(const ArrangerOptions& options) : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
  impl_->catalog = synth::build_objects(options.random_objects, options.random_object_seed, options.object_dirs,
                                       options.object_fit);
  impl_->sampler = std::make_unique<synth::SceneSampler>(impl_->catalog, synth::PlacementOptions{});
  impl_->clouds.resize(impl_->catalog.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < static_cast<int>(impl_->catalog.size()); ++k) {
    impl_->clouds[static_cast<std::size_t>(k)] =
        synth::sample_object_cloud(*impl_->sampler, k, options.point_spacing, options.max_points_per_object,
                                   options.cloud_seed)
            .cloud;
  }
}

ObjectArranger::~ObjectArranger() = default;
ObjectArranger::ObjectArranger(ObjectArranger&&) noexcept = default;
ObjectArranger& ObjectArranger::operator=(ObjectArranger&&) noexcept = default;

int ObjectArranger::num_objects() const { return static_cast<int>(impl_->catalog.size()); }

const ObjectCloud& ObjectArranger::cloud(int i) const {
  if (i < 0 || i >= num_objects()) throw OptionsError("object index " + std::to_string(i) + " out of range");
  return impl_->clouds[static_cast<std::size_t>(i)];
}

std::string ObjectArranger::family(int i) const {
  if (i < 0 || i >= num_objects()) throw OptionsError("object index " + std::to_string(i) + " out of range");
  return synth::family_name(impl_->catalog[static_cast<std::size_t>(i)].family);
}

bool ObjectArranger::can_arrange(Relation relation, int base, int other) const {
  if (base < 0 || other < 0 || base >= num_objects() || other >= num_objects()) return false;
  return impl_->sampler->can_place(relation, base, other);
}

bool ObjectArranger::arrange(Relation relation, int base, int other, std::uint64_t seed, Scene* scene,
                             bool base_second, int max_attempts, std::string* why) const {
  if (base < 0 || other < 0 || base >= num_objects() || other >= num_objects()) {
    throw OptionsError("object index out of range (" + std::to_string(num_objects()) + " objects)");
  }
  SPATIALREL_CHECK(scene != nullptr, "arrange needs a scene to write to");
  synth::Rng rng(seed);
  synth::Placement placement;
  std::string failure = "no attempt";
  // A pair that cannot show the relation fails on the first draw with the
  // reason; no later draw can succeed.
  const int attempts = impl_->sampler->can_place(relation, base, other) ? max_attempts : 1;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    if (!impl_->sampler->try_place(relation, base, other, rng, &placement, &failure)) continue;
    const int b = base_second ? 1 : 0;
    scene->objects[b] = impl_->clouds[static_cast<std::size_t>(base)];
    scene->objects[1 - b] = impl_->clouds[static_cast<std::size_t>(other)];
    scene->poses[b] = Pose::FromIsometry(placement.base_pose);
    scene->poses[1 - b] = Pose::FromIsometry(placement.other_pose);
    return true;
  }
  if (why) *why = failure;
  return false;
}

}  // namespace spatialrel
