// Depth scans as PCD files (perception.hpp, read_scan / save_scan). The file
// is first read by the scene files' checked reader (geometry/cloud_io.hpp),
// which refuses a header that promises more than the file holds before PCL
// sees it; only then does PCL read it again for the fields a scan adds
// (colour, label, the organised layout, the VIEWPOINT).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include "core/atomic_file.hpp"
#include "geometry/cloud_io.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/perception.hpp"

namespace spatialrel {
namespace {

const pcl::PCLPointField* field(const pcl::PCLPointCloud2& cloud, const std::string& name) {
  for (const auto& f : cloud.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

double number_at(const std::uint8_t* p, std::uint8_t type) {
  using F = pcl::PCLPointField;
  switch (type) {
    case F::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case F::UINT8: return *p;
    case F::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case F::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case F::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case F::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case F::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case F::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace

Scan read_scan(const std::string& path) {
  // Checks the file and reads x y z (NaN allowed: empty pixels).
  const geometry::CloudData xyz = geometry::read_pcd_cloud(path, false);
  const Eigen::Index n = xyz.xyz.cols();
  if (n == 0) throw DataError(path, "the scan has no points");
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  pcl::PCDReader reader;
  if (reader.read(path, cloud, origin, orientation, version) < 0 ||
      static_cast<Eigen::Index>(cloud.width) * cloud.height != n) {
    throw FormatError(path, "PCL could not read the scan");
  }
  const pcl::PCLPointField* rgb = field(cloud, "rgb");
  if (rgb == nullptr) rgb = field(cloud, "rgba");
  if (rgb && rgb->datatype != pcl::PCLPointField::FLOAT32 && rgb->datatype != pcl::PCLPointField::UINT32 &&
      rgb->datatype != pcl::PCLPointField::INT32) {
    throw FormatError(path, "the field '" + rgb->name + "' is not packed in 4 bytes");
  }
  const pcl::PCLPointField* label = field(cloud, "label");
  const bool organised = cloud.height > 1;

  Scan scan;
  std::vector<Eigen::Index> keep;
  keep.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto p = xyz.xyz.col(i);
    if (p.array().isNaN().any()) continue;  // an empty pixel
    if (!p.allFinite()) throw DataError(path, "point " + std::to_string(i) + " has an infinite coordinate");
    keep.push_back(i);
  }
  if (keep.empty()) throw DataError(path, "the scan has no valid point (all NaN)");
  const auto m = static_cast<Eigen::Index>(keep.size());
  scan.points.resize(3, m);
  if (rgb) scan.rgb.resize(3, m);
  if (label) scan.labels.resize(keep.size());
  if (organised) {
    scan.width = static_cast<int>(cloud.width);
    scan.height = static_cast<int>(cloud.height);
    scan.pixels.resize(keep.size());
  }
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Index i = keep[static_cast<std::size_t>(k)];
    scan.points.col(k) = xyz.xyz.col(i);
    const std::uint8_t* point = cloud.data.data() + static_cast<std::size_t>(i) * cloud.point_step;
    if (rgb) {
      std::uint32_t packed;
      std::memcpy(&packed, point + rgb->offset, 4);
      scan.rgb(0, k) = static_cast<std::uint8_t>((packed >> 16) & 0xff);
      scan.rgb(1, k) = static_cast<std::uint8_t>((packed >> 8) & 0xff);
      scan.rgb(2, k) = static_cast<std::uint8_t>(packed & 0xff);
    }
    if (label) {
      const double l = number_at(point + label->offset, label->datatype);
      scan.labels[static_cast<std::size_t>(k)] =
          (l == 0 || l == 1 || l == kTableLabel) ? static_cast<int>(l) : kUnknownLabel;
    }
    if (organised) scan.pixels[static_cast<std::size_t>(k)] = static_cast<int>(i);
  }
  const Eigen::Quaterniond q = orientation.cast<double>();
  if (!origin.allFinite() || !q.coeffs().allFinite() || !(q.norm() > 0.0)) {
    throw FormatError(path, "the VIEWPOINT is not a finite pose with a non-zero quaternion");
  }
  scan.has_camera_pose = true;
  scan.world_T_camera = Pose::FromQuaternion(q, origin.head<3>().cast<double>());
  return scan;
}

void save_scan(const std::string& path, const Scan& scan) {
  const Eigen::Index n = scan.size();
  if (n == 0) throw DataError(path, "refusing to write a scan without points");
  if (!scan.points.allFinite()) throw DataError(path, "the scan has NaN or infinite coordinates");
  const bool organised = !scan.pixels.empty();
  const bool has_rgb = scan.rgb.cols() == n;
  const bool has_label = scan.labels.size() == static_cast<std::size_t>(n);
  if (organised && scan.pixels.size() != static_cast<std::size_t>(n)) {
    throw DataError(path, "the scan's layout does not match its points");
  }
  pcl::PCLPointCloud2 cloud;
  std::vector<std::pair<std::string, std::uint8_t>> fields = {
      {"x", pcl::PCLPointField::FLOAT32}, {"y", pcl::PCLPointField::FLOAT32}, {"z", pcl::PCLPointField::FLOAT32}};
  if (has_label) fields.emplace_back("label", pcl::PCLPointField::INT32);
  if (has_rgb) fields.emplace_back("rgb", pcl::PCLPointField::FLOAT32);
  for (std::size_t k = 0; k < fields.size(); ++k) {
    pcl::PCLPointField f;
    f.name = fields[k].first;
    f.offset = static_cast<std::uint32_t>(4 * k);
    f.datatype = fields[k].second;
    f.count = 1;
    cloud.fields.push_back(f);
  }
  std::size_t count = static_cast<std::size_t>(n);
  if (organised) {
    const std::size_t pixels = static_cast<std::size_t>(scan.width) * static_cast<std::size_t>(scan.height);
    for (int p : scan.pixels) {
      if (p < 0 || static_cast<std::size_t>(p) >= pixels) throw DataError(path, "a pixel index outside the image");
    }
    cloud.width = static_cast<std::uint32_t>(scan.width);
    cloud.height = static_cast<std::uint32_t>(scan.height);
    count = pixels;
  } else {
    cloud.width = static_cast<std::uint32_t>(n);
    cloud.height = 1;
  }
  cloud.point_step = static_cast<std::uint32_t>(4 * fields.size());
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_bigendian = false;
  cloud.is_dense = !organised;
  cloud.data.assign(count * cloud.point_step, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (organised) {
    for (std::size_t i = 0; i < count; ++i) {
      for (int k = 0; k < 3; ++k) std::memcpy(cloud.data.data() + i * cloud.point_step + 4 * k, &nan, 4);
      if (has_label) {
        const std::int32_t unknown = kUnknownLabel;
        std::memcpy(cloud.data.data() + i * cloud.point_step + 12, &unknown, 4);
      }
    }
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const std::size_t i = organised ? static_cast<std::size_t>(scan.pixels[static_cast<std::size_t>(j)])
                                    : static_cast<std::size_t>(j);
    std::uint8_t* p = cloud.data.data() + i * cloud.point_step;
    std::memcpy(p, scan.points.col(j).data(), 12);
    std::size_t off = 12;
    if (has_label) {
      const std::int32_t l = scan.labels[static_cast<std::size_t>(j)];
      std::memcpy(p + off, &l, 4);
      off += 4;
    }
    if (has_rgb) {
      const std::uint32_t packed = (static_cast<std::uint32_t>(scan.rgb(0, j)) << 16) |
                                   (static_cast<std::uint32_t>(scan.rgb(1, j)) << 8) | scan.rgb(2, j);
      std::memcpy(p + off, &packed, 4);
    }
  }
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  if (scan.has_camera_pose) {
    origin.head<3>() = scan.world_T_camera.translation.cast<float>();
    orientation = scan.world_T_camera.quaternion().cast<float>();
  }
  core::AtomicFile file(path);
  int rc = -1;
  try {
    pcl::PCDWriter writer;
    rc = writer.writeBinaryCompressed(file.temp_path(), cloud, origin, orientation);
  } catch (const std::exception& e) {
    throw IoError(path, std::string("cannot write the PCD file: ") + e.what());
  }
  if (rc < 0) throw IoError(path, "cannot write the PCD file (disk full or no permission?)");
  file.commit();
}

}  // namespace spatialrel
