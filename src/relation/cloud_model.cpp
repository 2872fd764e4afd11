#include "relation/cloud_model.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "spatialrel/error.hpp"

namespace spatialrel::relation {
namespace {

// The spacing is a median, so a few thousand points pin it down; larger
// clouds are subsampled with a fixed stride (deterministic).
constexpr Eigen::Index kSpacingSamples = 2048;
// A neighbourhood is flat when its smallest principal variance is below
// this share of the middle one (standard deviations 1 : 4.5). A box edge
// seen by ten neighbours gives about 0.2-0.5, a can's side at 6 mm spacing
// about 0.01, both faces of a 4 mm wall at 6 mm spacing about 0.3.
constexpr double kFlatness = 0.05;
// Empty voxels around the occupied ones: one for the dilation, one so that
// the grid's border is exterior everywhere.
constexpr int kPad = 2;
// The walk along a tangent plane's normal that decides which side is
// outside: half-voxel steps, far enough to leave the dilated surface (at
// most two voxels thick on each side of the samples).
constexpr int kWalkSteps = 8;

}  // namespace

CloudModel::CloudModel(const Eigen::Matrix3Xf& points, const Backend& backend, const SamplingOptions& options)
    : points_(&points), search_(backend.make_search(points)), options_(options) {
  SPATIALREL_CHECK(points.cols() > 0, "cloud model of an empty cloud");
  lo_ = points.rowwise().minCoeff();
  hi_ = points.rowwise().maxCoeff();

  // Spacing: the median distance to the nearest other sample (duplicates
  // skipped, so a doubled cloud has the spacing of the original).
  const Eigen::Index stride = std::max<Eigen::Index>(1, points.cols() / kSpacingSamples);
  std::vector<double> nn;
  nn.reserve(static_cast<std::size_t>(points.cols() / stride + 1));
  QueryScratch s;
  for (Eigen::Index i = 0; i < points.cols(); i += stride) {
    search_->nearest_k(points.col(i), 4, &s.indices, &s.sq_distances);
    for (float d2 : s.sq_distances) {
      if (d2 > 0.0f) {
        nn.push_back(std::sqrt(static_cast<double>(d2)));
        break;
      }
    }
  }
  if (!nn.empty()) {
    std::nth_element(nn.begin(), nn.begin() + nn.size() / 2, nn.end());
    spacing_ = nn[nn.size() / 2];
  }
  gap_ = options.gap_factor * spacing_;
  build_solid();
}

float CloudModel::nearest_sq(const Eigen::Vector3f& q, float bound_sq) const {
  const float box_sq = (lo_ - q).cwiseMax(q - hi_).cwiseMax(0.0f).squaredNorm();
  if (box_sq >= bound_sq) return bound_sq;
  // Every point nearer than one voxel to a sample lies in a voxel of the
  // dilated surface (its indices differ from the sample's by at most one),
  // so outside the surface voxels the nearest sample is at least a voxel away.
  if (bound_sq <= voxel_ * voxel_ && region(q) != Region::kSurface) return bound_sq;
  return search_->nearest_sq(q, bound_sq);
}

SurfaceEstimate CloudModel::surface(const Eigen::Vector3f& q, QueryScratch* scratch) const {
  SurfaceEstimate e;
  search_->nearest_k(q, options_.plane_neighbours, &scratch->indices, &scratch->sq_distances);
  const std::vector<int>& idx = scratch->indices;
  e.nearest = std::sqrt(static_cast<double>(scratch->sq_distances[0]));
  e.distance = e.nearest;
  if (idx.size() < 3) return e;
  const Eigen::Matrix3Xf& p = *points_;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : idx) mean += p.col(i).cast<double>();
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d d = p.col(i).cast<double>() - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d l = es.eigenvalues();  // ascending
  if (!(l[0] <= kFlatness * l[1])) return e;
  e.planar = true;
  e.normal = es.eigenvectors().col(0);
  e.centroid = mean;
  // q must lie over the fitted patch: its offset from the nearest sample
  // along the plane is at most the sampling gap. Beside the patch (past an
  // edge) the plane says nothing about the distance.
  const Eigen::Vector3d to_q = q.cast<double>() - p.col(idx[0]).cast<double>();
  const double lateral = (to_q - e.normal * e.normal.dot(to_q)).norm();
  if (lateral > std::max(gap_, 1e-9)) return e;
  const double plane = std::abs(e.normal.dot(q.cast<double>() - mean));
  e.distance = std::clamp(plane, std::max(0.0, e.nearest - gap_), e.nearest);
  return e;
}

std::int64_t CloudModel::voxel_index(const Eigen::Vector3f& q) const {
  const Eigen::Array3d v = ((q.cast<double>() - origin_) / voxel_).array().floor();
  if ((v < 0).any() || (v >= dims_.cast<double>()).any()) return -1;
  return static_cast<std::int64_t>(v.x()) +
         dims_.x() * (static_cast<std::int64_t>(v.y()) + dims_.y() * static_cast<std::int64_t>(v.z()));
}

Region CloudModel::region(const Eigen::Vector3f& q) const {
  const std::int64_t i = voxel_index(q);
  return i < 0 ? Region::kExterior : regions_[static_cast<std::size_t>(i)];
}

void CloudModel::build_solid() {
  // Voxels of about three spacings hold about two samples of any surface
  // they cross; dilating the occupied voxels by one closes the holes left
  // by the random gaps, so the exterior flood fill cannot leak into a closed
  // object. A cavity open to the outside (a bowl, a tray) stays exterior.
  const double extent = static_cast<double>((hi_ - lo_).maxCoeff());
  voxel_ = std::max({options_.voxel_factor * spacing_, extent / options_.max_voxels_per_axis, 1e-6});
  origin_ = lo_.cast<double>() - Eigen::Vector3d::Constant(kPad * voxel_);
  dims_ = (((hi_ - lo_).cast<double>() / voxel_).array().floor().cast<int>() + 1 + 2 * kPad);
  const std::int64_t nx = dims_.x(), ny = dims_.y(), nz = dims_.z();
  const std::int64_t n = nx * ny * nz;
  std::vector<std::uint8_t> occupied(static_cast<std::size_t>(n), 0);
  for (Eigen::Index i = 0; i < points_->cols(); ++i) {
    const std::int64_t v = voxel_index(points_->col(i));
    if (v >= 0) occupied[static_cast<std::size_t>(v)] = 1;
  }
  // Dilation by the 3 x 3 x 3 block, one axis at a time (the block is the
  // product of three 3-voxel segments). The padding keeps it inside the grid.
  std::vector<std::uint8_t> tmp(occupied.size());
  const std::int64_t strides[3] = {1, nx, nx * ny};
  for (int axis = 0; axis < 3; ++axis) {
    const std::int64_t st = strides[axis];
    const std::int64_t len = dims_[axis];
    for (std::int64_t i = 0; i < n; ++i) {
      const std::int64_t c = (i / st) % len;
      std::uint8_t v = occupied[static_cast<std::size_t>(i)];
      if (c > 0) v |= occupied[static_cast<std::size_t>(i - st)];
      if (c + 1 < len) v |= occupied[static_cast<std::size_t>(i + st)];
      tmp[static_cast<std::size_t>(i)] = v;
    }
    occupied.swap(tmp);
  }
  // Exterior: 6-connected flood fill from a corner of the padding, which is
  // connected to the whole border.
  regions_.assign(static_cast<std::size_t>(n), Region::kInterior);
  for (std::int64_t i = 0; i < n; ++i) {
    if (occupied[static_cast<std::size_t>(i)]) regions_[static_cast<std::size_t>(i)] = Region::kSurface;
  }
  std::vector<std::int64_t> queue;
  queue.reserve(static_cast<std::size_t>(n / 4));
  regions_[0] = Region::kExterior;
  queue.push_back(0);
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::int64_t i = queue[head];
    const std::int64_t x = i % nx, y = (i / nx) % ny, z = i / (nx * ny);
    const std::int64_t next[6] = {x > 0 ? i - 1 : -1,           x + 1 < nx ? i + 1 : -1,
                                  y > 0 ? i - nx : -1,          y + 1 < ny ? i + nx : -1,
                                  z > 0 ? i - nx * ny : -1,     z + 1 < nz ? i + nx * ny : -1};
    for (std::int64_t j : next) {
      if (j >= 0 && regions_[static_cast<std::size_t>(j)] == Region::kInterior) {
        regions_[static_cast<std::size_t>(j)] = Region::kExterior;
        queue.push_back(j);
      }
    }
  }
}

double CloudModel::depth_inside(const Eigen::Vector3f& q, QueryScratch* scratch) const {
  const Region r = region(q);
  if (r == Region::kExterior) return 0.0;
  const SurfaceEstimate e = surface(q, scratch);
  if (r == Region::kInterior) return e.distance;
  if (!e.planar) return 0.0;
  // In the surface band: which side of the tangent plane is material? Walk
  // from q's foot on the plane along +normal and -normal to the first voxel
  // outside the band.
  const Eigen::Vector3d foot = q.cast<double>() - e.normal * e.normal.dot(q.cast<double>() - e.centroid);
  auto first_off_surface = [&](double sign) {
    for (int k = 1; k <= kWalkSteps; ++k) {
      const Eigen::Vector3d p = foot + sign * (0.5 * k * voxel_) * e.normal;
      const Region w = region(p.cast<float>());
      if (w != Region::kSurface) return w;
    }
    return Region::kSurface;
  };
  const Region plus = first_off_surface(+1.0), minus = first_off_surface(-1.0);
  double outward = 0.0;
  if (plus == Region::kExterior && minus == Region::kInterior) outward = 1.0;
  if (plus == Region::kInterior && minus == Region::kExterior) outward = -1.0;
  if (plus == Region::kInterior && minus == Region::kInterior) return e.distance;
  if (outward == 0.0) return 0.0;  // a sheet thinner than the voxels, or undecided
  const double height = outward * e.normal.dot(q.cast<double>() - e.centroid);
  return height < 0.0 ? std::min(-height, e.nearest) : 0.0;
}

}  // namespace spatialrel::relation
