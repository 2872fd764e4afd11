#include "relation/cloud_model.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "spatialrel/error.hpp"

namespace spatialrel::relation {
namespace {

// The spacing is a median, so about a thousand points pin it down; larger
// clouds are subsampled with a fixed stride (deterministic).
constexpr Eigen::Index kSpacingSamples = 1024;
// A neighbourhood is flat when its smallest principal variance is below
// this share of the middle one (standard deviations 1 : 4.5). A box edge
// seen by ten neighbours gives about 0.2-0.5, a can's side at 6 mm spacing
// about 0.01, both faces of a 4 mm wall at 6 mm spacing about 0.3.
constexpr double kFlatness = 0.05;
// Empty voxels around the occupied ones: one for the dilation, two so that
// the grid's two outer layers are exterior everywhere.
constexpr int kPad = 3;
// The walk along a tangent plane's normal that decides which side is
// outside: half-voxel steps, far enough to leave the dilated surface (at
// most two voxels thick on each side of the samples).
constexpr int kWalkSteps = 8;

}  // namespace

CloudModel::CloudModel(const Eigen::Matrix3Xf& points, const Backend& backend, const SamplingOptions& options,
                       double reach)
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
  build_coarse(reach + gap_);
}

void CloudModel::build_coarse(double cell) {
  // At most 64 cells a side: a coarser grid only prunes less.
  const double extent = static_cast<double>((hi_ - lo_).maxCoeff());
  coarse_ = std::max({cell, extent / 64.0, 1e-6});
  coarse_origin_ = lo_.cast<double>() - Eigen::Vector3d::Constant(coarse_);
  coarse_dims_ = (((hi_ - lo_).cast<double>() / coarse_).array().floor().cast<int>() + 3);
  const std::int64_t nx = coarse_dims_.x(), ny = coarse_dims_.y(), nz = coarse_dims_.z();
  std::vector<std::uint8_t> occupied(static_cast<std::size_t>(nx * ny * nz), 0);
  for (Eigen::Index i = 0; i < points_->cols(); ++i) {
    const Eigen::Array3i c =
        ((points_->col(i).cast<double>() - coarse_origin_) / coarse_).array().floor().cast<int>();
    occupied[static_cast<std::size_t>(c.x() + nx * (c.y() + ny * static_cast<std::int64_t>(c.z())))] = 1;
  }
  near_.assign(occupied.size(), 0);
  for (std::int64_t z = 1; z + 1 < nz; ++z) {
    for (std::int64_t y = 1; y + 1 < ny; ++y) {
      for (std::int64_t x = 1; x + 1 < nx; ++x) {
        if (!occupied[static_cast<std::size_t>(x + nx * (y + ny * z))]) continue;
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          for (std::int64_t dy = -1; dy <= 1; ++dy) {
            for (std::int64_t dx = -1; dx <= 1; ++dx) {
              near_[static_cast<std::size_t>((x + dx) + nx * ((y + dy) + ny * (z + dz)))] = 1;
            }
          }
        }
      }
    }
  }
}

float CloudModel::nearest_sq(const Eigen::Vector3f& q, float bound_sq) const {
  const float box_sq = (lo_ - q).cwiseMax(q - hi_).cwiseMax(0.0f).squaredNorm();
  if (box_sq >= bound_sq) return bound_sq;
  // Every point nearer than one voxel to a sample lies in a voxel of the
  // dilated surface (its indices differ from the sample's by at most one),
  // so outside the surface voxels the nearest sample is at least a voxel away.
  if (bound_sq <= voxel_ * voxel_ && region(q) != Region::kSurface) return bound_sq;
  // The same argument on the coarse grid (the bounding-box test above keeps
  // q within one cell of the grid).
  if (bound_sq <= coarse_ * coarse_) {
    const Eigen::Array3i c = ((q.cast<double>() - coarse_origin_) / coarse_).array().floor().cast<int>();
    if ((c >= 0).all() && (c < coarse_dims_).all() &&
        !near_[static_cast<std::size_t>(c.x() + coarse_dims_.x() * (c.y() + coarse_dims_.y() * static_cast<std::int64_t>(c.z())))]) {
      return bound_sq;
    }
  }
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
  e.from_plane = true;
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
  const std::size_t n = static_cast<std::size_t>(nx * ny * nz);
  std::vector<std::uint8_t> occupied(n, 0);
  for (Eigen::Index i = 0; i < points_->cols(); ++i) {
    const std::int64_t v = voxel_index(points_->col(i));
    if (v >= 0) occupied[static_cast<std::size_t>(v)] = 1;
  }
  // Dilation by the 3 x 3 x 3 block, one axis at a time (the block is the
  // product of three 3-voxel segments). Samples lie at least kPad voxels
  // from the border, so the first and last voxel of every line stay empty
  // and need no neighbours.
  std::vector<std::uint8_t> tmp(n, 0);
  const std::size_t strides[3] = {1, static_cast<std::size_t>(nx), static_cast<std::size_t>(nx * ny)};
  for (int axis = 0; axis < 3; ++axis) {
    const std::size_t st = strides[axis];
    for (std::size_t i = st; i + st < n; ++i) tmp[i] = occupied[i] | occupied[i - st] | occupied[i + st];
    occupied.swap(tmp);
  }
  // Exterior: 6-connected flood fill from the border layer of the grid. The
  // layer inside it is empty too (kPad >= 2), so the fill starts there and
  // never needs to step off the grid: the border itself is marked exterior
  // up front and never expanded.
  regions_.assign(n, Region::kInterior);
  std::vector<std::size_t> queue;
  queue.reserve(n / 4);
  for (std::int64_t z = 0; z < nz; ++z) {
    for (std::int64_t y = 0; y < ny; ++y) {
      for (std::int64_t x = 0; x < nx; ++x) {
        const std::size_t i = static_cast<std::size_t>(x + nx * (y + ny * z));
        if (occupied[i]) {
          regions_[i] = Region::kSurface;
        } else if (x == 0 || y == 0 || z == 0 || x == nx - 1 || y == ny - 1 || z == nz - 1) {
          regions_[i] = Region::kExterior;
        } else if (x == 1 || y == 1 || z == 1 || x == nx - 2 || y == ny - 2 || z == nz - 2) {
          regions_[i] = Region::kExterior;
          queue.push_back(i);
        }
      }
    }
  }
  const std::size_t next[6] = {strides[0], strides[1], strides[2]};
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::size_t i = queue[head];
    for (int a = 0; a < 3; ++a) {
      for (const std::size_t j : {i - next[a], i + next[a]}) {
        if (regions_[j] == Region::kInterior) {
          regions_[j] = Region::kExterior;
          queue.push_back(j);
        }
      }
    }
  }
}

double CloudModel::depth_inside(const Eigen::Vector3f& q, const SurfaceEstimate& e) const {
  const Region r = region(q);
  if (r == Region::kExterior) return 0.0;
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
