// The shape families' objects as clouds (spatialrel/shape_families.hpp).
#include "spatialrel/error.hpp"
#include "spatialrel/shape_families.hpp"
#include "synth/object_clouds.hpp"
#include "synth/placement.hpp"
#include "synth/shape_families.hpp"

namespace spatialrel {

bool ShapeFamilyOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (count < 0 || count > 10'000) return fail("count must be in [0, 10000]");
  if (!(point_spacing >= 0.0005 && point_spacing <= 0.05)) return fail("point_spacing must be in [0.0005, 0.05] m");
  if (max_points_per_object < 100) return fail("max_points_per_object must be at least 100");
  return true;
}

std::vector<ShapeFamilyObject> make_shape_family_objects(const ShapeFamilyOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
  const std::vector<synth::ObjectModel> models = synth::build_shape_family_objects(options.seed, options.count);
  // The sampler's colliders drop the points of one part buried in the
  // other, as for the catalogue's mugs.
  const synth::SceneSampler sampler(models, synth::PlacementOptions{});
  std::vector<ShapeFamilyObject> out(models.size());
  for (std::size_t k = 0; k < models.size(); ++k) {
    const synth::ObjectModel& m = models[k];
    ShapeFamilyObject& o = out[k];
    o.name = m.name;
    o.hollow = m.shape.rfind("hollow ", 0) == 0;
    o.family = o.hollow ? m.shape.substr(7) : m.shape;
    o.cloud = synth::sample_object_cloud(sampler, static_cast<int>(k), options.point_spacing,
                                         options.max_points_per_object, options.seed)
                  .cloud;
    const Eigen::Vector3f lo = o.cloud.points.rowwise().minCoeff(), hi = o.cloud.points.rowwise().maxCoeff();
    o.cloud.points.colwise() -= Eigen::Vector3f((lo.x() + hi.x()) / 2, (lo.y() + hi.y()) / 2, lo.z());
  }
  return out;
}

}  // namespace spatialrel
