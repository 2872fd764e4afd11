// From a depth camera to a scene: a simulated depth camera that renders a
// scan of a scene (render_view), and the tabletop segmentation that turns one
// scan into the two labelled objects spatialrel works on (segment_tabletop),
// with the scan files that carry them (read_scan, save_scan).
//
// Frames. The camera frame is the usual pinhole one: x right, y down, z along
// the optical axis; world_T_camera maps camera coordinates to the world (or
// input) frame. The table frame of a segmentation has z up (the table's
// normal, turned towards the camera), the table at z = 0, and x, y those of
// the input frame projected onto the table.
//
// Lengths in metres throughout, as in scene.hpp.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/scene.hpp"

namespace spatialrel {

// The label of table points in a rendered scan (objects are 0 and 1).
constexpr int kTableLabel = 2;
// A point of a scan without a ground-truth label (a file without one).
constexpr int kUnknownLabel = -1;

// ------------------------------------------------------------------ the camera

// The sensor's error model, after the structured-light / stereo depth
// cameras it imitates (Kinect-like defaults; Nguyen, Izadi and Lovell 2012,
// "Modeling Kinect Sensor Noise"):
//  * axial noise along the ray, sigma(z) = axial_a + axial_b z^2 (z the depth);
//  * lateral noise at depth discontinuities: a pixel next to a jump in depth
//    (or next to an empty pixel) takes its depth from a pixel displaced by a
//    Gaussian offset of lateral_sigma_px pixels, so silhouettes fray;
//  * dropouts at grazing angles: a surface seen at angle theta between its
//    normal and the ray is lost with a probability that rises linearly from
//    0 at grazing_start_deg to 1 at grazing_end_deg;
//  * depth quantisation in disparity: 1/z is rounded to multiples of
//    quantisation (1/m), so the step in depth is about quantisation * z^2
//    (a disparity step of 1/8 px at f = 580 px and a 7.5 cm baseline gives
//    0.0029 / m).
struct DepthNoise {
  double axial_a = 0.0012;   // m
  double axial_b = 0.0019;   // 1/m
  double lateral_sigma_px = 0.6;
  double edge_jump = 0.02;   // m: neighbours differing by more are a discontinuity
  double grazing_start_deg = 70.0;
  double grazing_end_deg = 85.0;
  double quantisation = 0.0029;  // 1/m; 0: no quantisation

  // No noise at all (for tests of visibility).
  static DepthNoise None();
  bool IsValid(std::string* why) const;
};

struct CameraOptions {
  // Pinhole intrinsics (pixels) and resolution. The defaults are a 640x480
  // Kinect-class camera at half resolution.
  int width = 320;
  int height = 240;
  double fx = 285.0, fy = 285.0;
  double cx = 159.5, cy = 119.5;

  // The camera's pose: given (use_pose), or drawn from the seed over the
  // table, looking at the centre of the scene's bounding box from `distance`
  // metres, `elevation` degrees above the table plane and `azimuth` degrees
  // about the vertical (0 along world +x), each uniform in its range.
  bool use_pose = false;
  Pose world_T_camera;
  double min_distance = 0.7, max_distance = 1.0;
  double min_elevation_deg = 35.0, max_elevation_deg = 65.0;
  double min_azimuth_deg = 0.0, max_azimuth_deg = 360.0;

  // The table: a horizontal rectangle at the scene's lowest point, centred
  // under the scene, of side table_scale x the scene's extent. It occludes
  // and is seen like the objects.
  bool table = true;
  double table_scale = 3.0;

  // Splatting. The scene's points are surface samples; each is drawn as a
  // disc of radius splat_scale * spacing * f / z pixels so that a surface
  // covers its pixels and what lies behind does not show through. spacing
  // is point_spacing, or (0) estimated per object as the median distance
  // from a point to its 6th nearest neighbour (camera.cpp: random samples
  // then leave 0.25 % of a surface uncovered).
  double point_spacing = 0.0;
  double splat_scale = 1.0;

  // Colour: each object gets a uniform colour drawn from the seed (distinct
  // hues), the table a grey, plus rgb_noise (0-255 scale) per pixel.
  bool colour = false;
  double rgb_noise = 4.0;

  DepthNoise noise;

  bool IsValid(std::string* why) const;
};

// A depth scan: the valid pixels of one depth image as points.
struct Scan {
  Eigen::Matrix3Xf points;  // 3 x N, world (or input) frame
  // Per point: 0 or 1 (object), kTableLabel, or kUnknownLabel. Empty when
  // the scan has no ground truth.
  std::vector<int> labels;
  // Per point: r g b (0-255); no columns when the scan has no colour.
  Eigen::Matrix<std::uint8_t, 3, Eigen::Dynamic> rgb;
  // The image layout: per point the pixel v * width + u it came from, with
  // width x height the image; empty (and width = height = 0) for an
  // unorganised cloud.
  std::vector<int> pixels;
  int width = 0, height = 0;
  // The camera pose in the points' frame, when known (a PCD VIEWPOINT).
  bool has_camera_pose = false;
  Pose world_T_camera;

  Eigen::Index size() const { return points.cols(); }
};

// Renders `scene` (its world-frame points) as `camera` sees it: a z-buffer of
// splatted object points and the table (both occlude), then the noise model.
// The same scene, options and seed give the same scan. Throws OptionsError
// for invalid options and DataError for an invalid scene.
Scan render_view(const Scene& scene, const CameraOptions& camera, std::uint64_t seed);

// ---------------------------------------------------------------- segmentation

enum class ObjectOrder {
  kLargest,      // object 0 has the most points
  kNearest,      // object 0 is nearest (centroid) to nearest_point
  kLeftToRight,  // object 0 is the left one as the camera sees it
};

struct SegmentationOptions {
  // Thinning (PCL filters): a voxel grid of voxel_size before the plane fit
  // (0: off); a statistical outlier removal over outlier_neighbours
  // neighbours on the points above the plane before clustering (points
  // further than the mean distance + outlier_std_ratio standard deviations
  // are dropped; 0 neighbours: off).
  int outlier_neighbours = 16;
  double outlier_std_ratio = 2.5;
  double voxel_size = 0.004;

  // The support plane by RANSAC: inliers within plane_distance; with a
  // known up direction (non-zero `up`, input frame) only planes whose
  // normal is within up_tolerance_deg of it. At least min_plane_share of the
  // thinned cloud must lie on it.
  double plane_distance = 0.008;
  int plane_iterations = 500;
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  double up_tolerance_deg = 20.0;
  double min_plane_share = 0.15;

  // The objects: points between min_height and max_height above the plane,
  // grouped by Euclidean clustering at cluster_tolerance; clusters smaller
  // than min_cluster_points (thinned points) are noise and dropped.
  double min_height = 0.008;
  double max_height = 1.0;
  double cluster_tolerance = 0.012;
  int min_cluster_points = 100;

  // Which object is 0.
  ObjectOrder order = ObjectOrder::kLargest;
  Eigen::Vector3d nearest_point = Eigen::Vector3d::Zero();  // input frame

  // One cluster where two objects are expected (objects in contact): split
  // it by colour when the scan has rgb and the two colour groups differ by
  // more than colour_separation (0-255 scale), else by LCCP over supervoxels
  // (convex parts joined by convex edges; docs/results/perception.md). The
  // smaller part must hold min_split_share of the cluster.
  bool split_contact = true;
  double colour_separation = 40.0;
  double supervoxel_resolution = 0.006;
  double supervoxel_seed = 0.025;
  double concavity_tolerance_deg = 5.0;
  double min_split_share = 0.08;

  // An object is cut by the scan's border when one of its points lies
  // within border_pixels of the image border (organised scans) or within
  // border_distance of the cloud's bounding box in x or y of the table frame
  // (unorganised ones).
  int border_pixels = 1;
  double border_distance = 0.003;

  bool IsValid(std::string* why) const;
};

struct FoundCluster {
  Eigen::Vector3d size = Eigen::Vector3d::Zero();      // bounding box in the table frame (m)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // table frame
  int points = 0;                                      // of the input scan
};

struct SegmentationResult {
  // The two objects in the table frame, labelled by the chosen order; each
  // object's frame at the centroid of its points (as load_scene does).
  Scene scene;
  // table_T_input: maps input coordinates to the table frame.
  Pose table_T_input;
  // The plane n . p + d = 0 in the input frame, n towards the camera.
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();
  bool has_camera_pose = false;
  Pose table_T_camera;
  // The clusters found above the table (before any split), largest first,
  // and the two objects (after it), in label order.
  std::vector<FoundCluster> clusters;
  FoundCluster objects[2];
  // Per input point: 0 or 1 (object), kTableLabel (on the plane) or
  // kUnknownLabel (anything else: noise, removed, outside the band).
  std::vector<int> labels;
  // "none", "colour" or "lccp".
  std::string split;
  int thinned_points = 0;
  int plane_points = 0;
  double seconds = 0.0;

  // One line: the plane, the two objects (points and sizes), the split.
  std::string BriefReport() const;
};

// Segments a tabletop scan into its support plane and two objects. `origin`
// names the data in errors (the file it came from). Throws OptionsError for
// invalid options (and for kLeftToRight without a camera pose), DataError
// naming `origin` when the scan is empty or not finite, when no plane holds
// min_plane_share of it, when not exactly two objects stand on it (the
// message lists each cluster found with its size and point count), or when
// an object is cut by the scan's border.
SegmentationResult segment_tabletop(const Scan& scan, const SegmentationOptions& options = {},
                                    const std::string& origin = std::string());
// The same for bare points (no colour, no layout, no camera pose).
SegmentationResult segment_tabletop(const Eigen::Matrix3Xf& points,
                                    const SegmentationOptions& options = {},
                                    const std::string& origin = std::string());

// Of the points labelled k in `truth`, the intersection over union with the
// points labelled k in `found`, for k = 0 and 1, under the better of the two
// ways to match the found objects to the true ones; returns the smaller.
// `per_object` (optional) receives both, in the truth's order.
double object_iou(const std::vector<int>& truth, const std::vector<int>& found,
                  double per_object[2] = nullptr);

// ------------------------------------------------------------------ completion
//
// One camera sees the front of each object; what it does not see is bounded
// by two facts (docs/results/perception.md, "Completing a viewed object"):
// the object stood on the table when it was seen, and nothing lay between
// the camera and the surface it saw. So the unseen part lies above the table
// and inside the camera's shadow - behind the seen surface along each ray.
// complete_view fills that shadow: below every seen point a column of points
// down to the table, or to the other object's seen surface below it (an
// object may stand on the other), each kept only where it projects behind
// the depth observed at its pixel (in front of it the camera saw free space; a pixel
// where nothing of the object, nor of an occluder, was seen is free space
// too - the table or the background was seen through it). A solid of
// revolution about a vertical axis, where the seen points fit one, may be
// added (kRevolve); its copies of the seen surface obey the same free-space
// test.

enum class CompletionMethod {
  kNone,     // the seen points as they are (thinned)
  kColumns,  // the camera's shadow below the seen surface, down to the table
  kRevolve,  // kColumns, and where the seen points fit a vertical solid of
             // revolution, the seen surface turned about its axis
};

// "none", "columns", "revolve"; completion_method_from_name throws
// OptionsError for anything else.
const char* completion_method_name(CompletionMethod method);
CompletionMethod completion_method_from_name(const std::string& name);

struct CompletionOptions {
  CompletionMethod method = CompletionMethod::kColumns;
  // The seen points are first thinned by a voxel grid of this side (PCL's
  // VoxelGrid), and so is the completed cloud; it bounds the cost for any
  // density of the scan (0: no thinning).
  double voxel_size = 0.003;
  // The step of the columns and of the revolution (m); 0: the thinned seen
  // points' median distance to their 4th nearest neighbour.
  double spacing = 0.0;
  // A completed point is in front of the observed surface, hence in free
  // space, when it is nearer to the camera than the depth observed at its
  // pixel by more than this (m): it absorbs the sensor's axial noise.
  double depth_margin = 0.005;
  // The observed depth image: each seen point covers a disc of
  // splat_scale * spacing * f / z pixels (f the camera's focal length), so
  // that a surface has no holes between its samples.
  double splat_scale = 1.5;
  // kRevolve: circles fitted to horizontal slabs of the seen points (at
  // least 12 points and slab_height each) about one common vertical axis
  // must leave an RMS radial residual of at most max_revolve_residual of
  // their radius, cover at least min_revolve_arc_deg about the axis, and
  // have a radius of at most max_revolve_radius (m).
  double slab_height = 0.01;
  double max_revolve_residual = 0.06;
  double min_revolve_arc_deg = 100.0;
  double max_revolve_radius = 0.2;

  bool IsValid(std::string* why) const;
};

// What complete_view did.
struct CompletionReport {
  int seen = 0;       // seen points after thinning
  int added = 0;      // points the completion kept (before the final thinning)
  int points = 0;     // of the completed cloud
  double spacing = 0.0;
  bool revolved = false;  // kRevolve found a solid of revolution
  Eigen::Vector2d axis = Eigen::Vector2d::Zero();  // its axis (x, y), when revolved
};

// Completes one object's seen points (world frame, z up) as a camera of
// `camera`'s focal lengths at `camera.world_T_camera` saw them, the table at
// z = table_z; `occluders` are the other points the camera saw in front of
// the table (the other object): a completed point behind them is kept. The
// result is in the world frame and contains the (thinned) seen points.
// Throws OptionsError for invalid options or a camera without a pose
// (camera.use_pose false: the completion needs to know where the camera
// was), DataError naming `origin` when the object has no points or a
// coordinate that is not finite, or when the camera is not above the table.
Eigen::Matrix3Xf complete_view(const Eigen::Matrix3Xf& seen, const CameraOptions& camera, double table_z,
                               const CompletionOptions& options = {},
                               const Eigen::Matrix3Xf& occluders = Eigen::Matrix3Xf(),
                               const std::string& origin = std::string(), CompletionReport* report = nullptr);

// Both objects of a viewed scene completed (complete_view, each with the
// other as its occluder), each in its own frame: the poses are the scene's,
// so poses found for the completed scene move the real objects. `report`
// (optional) receives both objects' reports. Throws as complete_view and
// DataError for an invalid scene (Scene::validate).
Scene complete_scene_views(const Scene& scene, const CameraOptions& camera, double table_z,
                           const CompletionOptions& options = {}, const std::string& origin = std::string(),
                           std::array<CompletionReport, 2>* report = nullptr);

// A completion against the object it stands for (both world frame): the
// lowest points' difference (completed minus true: > 0 the completion stops
// above the true bottom), the mean distance from the true object's points
// to the completion (what of the object it misses) and from the
// completion's points to the true object (what it adds that is not there).
struct CompletionError {
  double bottom_gap = 0.0;
  double true_to_completed = 0.0;
  double completed_to_true = 0.0;
  double chamfer() const { return 0.5 * (true_to_completed + completed_to_true); }
};
CompletionError completion_error(const Eigen::Matrix3Xf& completed, const Eigen::Matrix3Xf& truth);

// Each object's points thinned by a voxel grid of side `voxel_size` in its
// own frame (PCL's VoxelGrid: a voxel's points become their centroid); the
// poses unchanged. An object with fewer points than voxels keeps its own.
// Throws OptionsError unless voxel_size > 0.
Scene thin_scene(const Scene& scene, double voxel_size);

// A scene file with the camera that saw it: the scene as save_scene writes
// it, its PCD VIEWPOINT the camera's pose in the scene's frame (what
// spatialrel_segment writes). read_scene_viewpoint returns false when the
// file's VIEWPOINT is the PCD default (the identity: no camera recorded).
// Binary PCD, or ASCII with `ascii`. IoError / FormatError naming `path`.
void save_viewed_scene(const std::string& path, const Scene& scene, const Pose& world_T_camera,
                       bool ascii = false);
bool read_scene_viewpoint(const std::string& path, Pose* world_T_camera);

// ------------------------------------------------------------------ scan files

// Reads a depth scan from a PCD: fields x y z, optionally rgb (packed float
// or uint32, or rgba) and label; a cloud of height > 1 is organised (its NaN
// points are the empty pixels and are skipped); the VIEWPOINT is the camera
// pose. Throws IoError / FormatError / DataError naming `path` (no valid
// point, an infinite coordinate).
Scan read_scan(const std::string& path);

// Writes a scan as an organised PCD (x y z label [rgb], NaN at empty pixels)
// when it has a layout, else unorganised; VIEWPOINT = its camera pose.
// Throws DataError / IoError; never leaves a partial file.
void save_scan(const std::string& path, const Scan& scan);

}  // namespace spatialrel
