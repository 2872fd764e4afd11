// The checks every consumer of a Scene needs before it touches the points:
// both objects have points and both poses are finite with a non-zero
// quaternion. Scene::validate adds the finite-coordinates and extent checks;
// the projector does those on the world points it computes anyway.
#pragma once

#include <string>

#include "spatialrel/scene.hpp"

namespace spatialrel::geometry {

// Throws DataError naming `origin` (may be empty) and the object.
void check_objects_and_poses(const Scene& scene, const std::string& origin);

// "object 1 ('can')" for messages.
std::string describe_object(const Scene& scene, int i);

}  // namespace spatialrel::geometry
