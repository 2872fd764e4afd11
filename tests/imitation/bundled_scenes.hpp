// The bundled model and scenes of the bundled objects, as the imitation
// tests (and the README's demo) use them.
#pragma once

#include <string>

#include <Eigen/Core>

#include "projection/projection_test_util.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/model_file.hpp"
#include "support/fixtures.hpp"

namespace spatialrel::testing {

// data/models/default.srm, loaded once.
inline const ModelFile& bundled_model() {
  static const ModelFile model = load_model(source_path("data/models/default.srm"));
  return model;
}

// The projector the imitator builds: the model's forward settings with the
// imitator's default gradient settings.
inline Projector imitation_projector(const ModelFile& model = bundled_model()) {
  const ImitationOptions o;
  ProjectionOptions p = model.projection;
  p.gradient_kernel = o.refinement.gradient_kernel;
  p.gradient_kernel_size = o.refinement.gradient_kernel_size;
  p.image_axis_gain = o.refinement.image_axis_gain;
  p.differentiate_normalization = o.refinement.differentiate_normalization;
  return Projector(p);
}

// data/objects/<a>.obj at the origin and <b>.obj moved by `offset`, each
// sampled at 3 mm with its origin at the bottom of its bounding box.
inline Scene bundled_pair(const std::string& a, const std::string& b, const Eigen::Vector3d& offset) {
  ObjectLoadOptions lo;
  lo.point_spacing = 0.003;
  lo.origin = ObjectOrigin::kBoundingBoxBottom;
  const Eigen::Matrix3Xf pa = load_object(source_path("data/objects/" + a + ".obj"), lo).points;
  const Eigen::Matrix3Xf pb = load_object(source_path("data/objects/" + b + ".obj"), lo).points;
  return scene_from_world(pa, pb.colwise() + offset.cast<float>());
}

}  // namespace spatialrel::testing
