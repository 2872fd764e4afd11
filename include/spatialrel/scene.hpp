// Scenes: two objects, each a point cloud in its own frame, with a pose each
// (paper Sec. III; docs/method.md §1). World frame: z up, gravity along -z.
// Lengths are in metres throughout the library: the relation oracle, the
// feasibility check, gravity and the imitator's distances assume it. Files
// in other units are converted on load (io.hpp, LengthUnit).
#pragma once

#include <array>
#include <utility>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spatialrel {

// A rigid pose: p_world = R(q / |q|) p_object + translation, lengths in metres.
//
// The rotation is an Eigen quaternion; it need not be unit length (the
// imitator optimises its four coefficients freely and every use normalises
// it, see transform.hpp for the Jacobians through that normalisation), but it
// must not be zero. Gradients with respect to it (PoseGradient) and the
// scalar-templated transforms of transform.hpp order the coefficients
// (w, x, y, z), the order of the paper and of Ceres' rotation helpers; wxyz()
// and FromWxyz() convert.
struct Pose {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();

  static Pose Identity() { return Pose{}; }
  // Rotation of `angle_rad` about `axis` (need not be unit), then translation.
  static Pose FromAxisAngle(const Eigen::Vector3d& axis, double angle_rad,
                            const Eigen::Vector3d& translation = Eigen::Vector3d::Zero());
  // The rotation of `q` (need not be unit, must not be zero) and a
  // translation; an isometry's linear part must be a rotation. Throws
  // OptionsError for a zero or non-finite quaternion.
  static Pose FromQuaternion(const Eigen::Quaterniond& q,
                             const Eigen::Vector3d& translation = Eigen::Vector3d::Zero());
  static Pose FromIsometry(const Eigen::Isometry3d& pose);
  // The rotation's coefficients in (w, x, y, z) order, unnormalised, and the
  // pose made from them (same errors as FromQuaternion).
  static Pose FromWxyz(const Eigen::Vector4d& q_wxyz,
                       const Eigen::Vector3d& translation = Eigen::Vector3d::Zero());
  Eigen::Vector4d wxyz() const;
  // The normalised rotation as a 3x3 matrix, as a unit quaternion (w >= 0
  // is not enforced: q and -q are the same rotation), and the whole pose as
  // an isometry: p_world = isometry() * p_object.
  Eigen::Matrix3d rotation_matrix() const;
  Eigen::Quaterniond quaternion() const;
  Eigen::Isometry3d isometry() const;
  // Exactly the same coefficients (not merely the same rotation).
  bool operator==(const Pose& other) const {
    return translation == other.translation && rotation.coeffs() == other.rotation.coeffs();
  }
  bool operator!=(const Pose& other) const { return !(*this == other); }
};

// One object: its points in its own frame and a name for messages.
struct ObjectCloud {
  std::string name;
  Eigen::Matrix3Xf points;  // 3 x N, object frame

  Eigen::Index size() const { return points.cols(); }
};

// Two objects and their poses. Object 0 is the paper's o_m, object 1 is o_n;
// the projection puts them in separate channels in that order (docs/method.md §2).
struct Scene {
  std::array<ObjectCloud, 2> objects;
  std::array<Pose, 2> poses;

  // psi: the points of object `i` (0 or 1) in the world frame.
  Eigen::Matrix3Xf world_points(int i) const;
  // Throws DataError (naming `origin`, e.g. the file it came from) unless both
  // objects have points, every coordinate is finite, both quaternions are
  // non-zero and finite, and the world-frame points do not all coincide.
  void validate(const std::string& origin = std::string()) const;
  // The largest side of the bounding box of both objects in their poses (m).
  double extent() const;
  // The bounding box of object `i`, or of both objects (i = -1), in their
  // poses, as its min and max corners.
  std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds(int i = -1) const;
  // The lowest z of object `i`, or of both objects (i = -1), in their poses.
  double lowest_z(int i = -1) const;
  // The mean of object i's points in the world frame.
  Eigen::Vector3d centroid(int i) const;
};

// Whether two pose pairs are the same: every translation within
// `translation_tolerance` (m) and every rotation with 1 - |q_a . q_b| <=
// `rotation_tolerance` for the normalised quaternions (q and -q are the
// same rotation).
bool same_poses(const std::array<Pose, 2>& a, const std::array<Pose, 2>& b, double translation_tolerance = 1e-9,
                double rotation_tolerance = 1e-9);

// Tabletop scenes: the extents (m) a scene must have for the oracle, the
// feasibility check and the imitator, whose thresholds are in metres. A
// scene outside them is almost always in another unit (a file in
// millimetres is a thousand times too large).
constexpr double kMinSceneExtent = 0.01;
constexpr double kMaxSceneExtent = 5.0;

// Throws DataError naming `origin` and the scene's size unless
// kMinSceneExtent <= scene.extent() <= kMaxSceneExtent.
void check_tabletop_extent(const Scene& scene, const std::string& origin = std::string());

// The degrees of freedom of one object, for the imitator (which poses it
// may change) and the physics (what the simulation may move).
struct ObjectFreedom {
  bool translate = true;
  enum class Rotation {
    kFree,     // any rotation (3 degrees of freedom)
    kYawOnly,  // about the world z axis through the object's origin only
    kFixed,
  };
  Rotation rotation = Rotation::kFree;
};

}  // namespace spatialrel
