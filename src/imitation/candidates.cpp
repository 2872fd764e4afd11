#include "imitation/candidates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Geometry>

#include "core/random.hpp"
#include "imitation/contact.hpp"
#include "imitation/overhang.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel::imitation {

namespace {

constexpr int kUpStates = 6;
// The base's top support region: its points within this many contact cells
// of its highest (overhang.hpp); the mover's centroid is kept this many
// cells inside its hull, so that the sampling of the top's border and the
// drop's coarse collision shapes do not tip it.
constexpr double kTopBand = 2.0;
constexpr double kOverhangMargin = 2.0;
// A lean's contact with the base's top edge at least this share of the
// mover's length above its centroid (least_lean_tilt_deg).
constexpr double kLeanContactMargin = 0.15;
// A lean inside went into the base when the mover's lowest point lies this
// many contact cells below the base's highest.
constexpr double kIntoBaseCells = 2.0;

// The turn that puts an object into up state `up` (see Placement::up).
Eigen::Quaterniond up_turn(int up) {
  switch (up) {
    case 1: return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
    case 2: return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
    case 3: return Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
    case 4: return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
    case 5: return Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()));
    default: return Eigen::Quaterniond::Identity();
  }
}

const char* up_name(int up) {
  switch (up) {
    case 1: return ", upside down";
    case 2: return ", on its side (+x turn)";
    case 3: return ", on its side (-x turn)";
    case 4: return ", on its side (+y turn)";
    case 5: return ", on its side (-y turn)";
    default: return "";
  }
}

int degrees(double radians) { return static_cast<int>(std::lround(radians * 180 / M_PI)) % 360; }

// The values of a grid of n points over [-1, 1] (just 0 for n = 1).
std::vector<double> grid_values(int n) {
  if (n <= 1) return {0.0};
  std::vector<double> v;
  for (int k = 0; k < n; ++k) v.push_back(-1.0 + 2.0 * k / (n - 1));
  return v;
}

}  // namespace

std::string Placement::name(int yaw_steps) const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  const int base = 1 - mover;
  switch (kind) {
    case Kind::kGiven: return "given";
    case Kind::kOver:
      s << mover << " over " << base;
      if (u != 0 || v != 0) s << " at (" << u << ", " << v << ")";
      if (tilt_deg != 0) s << ", tilted " << std::lround(tilt_deg) << " deg";
      break;
    case Kind::kOverEdge:
      s << mover << " over " << base << "'s " << (u != 0 && v != 0 ? "corner" : "edge") << " (" << std::lround(u)
        << ", " << std::lround(v) << "), " << std::lround(100 * share) << " % of the overhang that holds";
      break;
    case Kind::kLeanIn:
      s << mover << " leaning " << std::lround(tilt_deg) << " deg in " << base << " towards " << degrees(direction)
        << " deg";
      break;
    case Kind::kBeside:
      s << mover << " beside " << base << " at " << degrees(direction) << " deg, " << 100 * distance << " cm";
      break;
    case Kind::kLean:
      s << mover << " leaning " << std::lround(tilt_deg) << " deg on " << base << " from " << degrees(direction)
        << " deg";
      break;
  }
  s << up_name(up);
  if (yaw != 0) s << ", yaw " << std::lround(360.0 * yaw / yaw_steps);
  return s.str();
}

std::string Placement::family() const {
  Placement p = *this;
  p.up = 0;
  p.yaw = 0;
  if (kind == Kind::kBeside || kind == Kind::kLean || kind == Kind::kLeanIn) p.direction = 0;
  if (kind == Kind::kLean || kind == Kind::kLeanIn) p.tilt_deg = 0;  // one support, whatever the tilt
  return p.name(1);
}

bool placed_over(Placement::Kind kind) {
  return kind == Placement::Kind::kOver || kind == Placement::Kind::kOverEdge || kind == Placement::Kind::kLeanIn;
}

CandidateGenerator::CandidateGenerator(const Scene& test, double table_z, double cell,
                                       const ImitationOptions::Candidates& options,
                                       const std::array<ObjectFreedom, 2>& freedom, PlacementFilters filters)
    : test_(test), table_z_(table_z), cell_(cell), options_(options), freedom_(freedom), filters_(std::move(filters)) {}

bool CandidateGenerator::allowed(const std::array<Pose, 2>& poses) const {
  for (int i = 0; i < 2; ++i) {
    const ObjectFreedom& f = freedom_[static_cast<std::size_t>(i)];
    const Pose& was = test_.poses[static_cast<std::size_t>(i)];
    const Pose& now = poses[static_cast<std::size_t>(i)];
    if (!f.translate && (now.translation - was.translation).norm() > 1e-9) return false;
    const Eigen::Quaterniond turn = now.quaternion() * was.quaternion().conjugate();
    switch (f.rotation) {
      case ObjectFreedom::Rotation::kFree: break;
      case ObjectFreedom::Rotation::kFixed:
        if (std::abs(turn.w()) < 1 - 1e-12) return false;
        break;
      case ObjectFreedom::Rotation::kYawOnly:
        if (std::abs(turn.x()) > 1e-9 || std::abs(turn.y()) > 1e-9) return false;
        break;
    }
  }
  return true;
}

std::optional<Candidate> CandidateGenerator::realize(const Placement& p) const {
  Scene s = test_;
  if (p.kind == Placement::Kind::kGiven) return Candidate{p, s.poses};
  const int m = p.mover, b = 1 - p.mover;
  // A pinned object keeps its place in the contact stage.
  const int fixed = !freedom_[static_cast<std::size_t>(b)].translate ? b
                    : !freedom_[static_cast<std::size_t>(m)].translate ? m
                                                                        : -1;
  const Eigen::Vector3d d(std::cos(p.direction), std::sin(p.direction), 0.0);
  // Orientation: the up state in the world frame, then the yaw, then a tilt.
  const double yaw = 2 * M_PI * p.yaw / std::max(1, options_.yaw_steps);
  rotate_object(&s, m, Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) * up_turn(p.up));
  Placement made = p;
  if (p.kind == Placement::Kind::kLean) made.tilt_deg = lean_tilt_deg(m, p.up, p.tilt_deg);
  if (made.tilt_deg != 0) {
    // Leaning: the top moves towards the base, which lies at -d.
    const Eigen::Vector3d axis =
        p.kind == Placement::Kind::kLean ? Eigen::Vector3d::UnitZ().cross(-d) : Eigen::Vector3d::UnitZ().cross(d);
    rotate_object(&s, m, Eigen::Quaterniond(Eigen::AngleAxisd(made.tilt_deg * M_PI / 180, axis.normalized())));
  }
  if (fixed != b) s.poses[static_cast<std::size_t>(b)].translation.z() -= s.lowest_z(b) - table_z_;
  const Eigen::Matrix3Xf pb = s.world_points(b);
  const Eigen::Vector3d lo = pb.rowwise().minCoeff().cast<double>(), hi = pb.rowwise().maxCoeff().cast<double>();
  const Eigen::Vector3d centre = (lo + hi) / 2, half = (hi - lo) / 2;
  auto mover_box_centre = [&] {
    const Eigen::Matrix3Xf pm = s.world_points(m);
    return Eigen::Vector3d(((pm.rowwise().minCoeff() + pm.rowwise().maxCoeff()) / 2).cast<double>());
  };
  Pose& mover = s.poses[static_cast<std::size_t>(m)];
  const bool over = placed_over(p.kind);
  if (over) {
    const Eigen::Matrix3Xf pm = s.world_points(m);
    const Eigen::Vector3d mlo = pm.rowwise().minCoeff().cast<double>(), mhi = pm.rowwise().maxCoeff().cast<double>();
    const Eigen::Vector3d c = (mlo + mhi) / 2, mover_half = (mhi - mlo) / 2;
    Eigen::Vector2d offset = Eigen::Vector2d::Zero();
    if (p.kind == Placement::Kind::kOver) {
      // Within the room the mover's footprint leaves on the base's box.
      const Eigen::Vector2d room = (half - mover_half).head<2>().cwiseMax(0.0);
      offset = Eigen::Vector2d(p.u * room.x(), p.v * room.y());
    } else if (p.kind == Placement::Kind::kOverEdge) {
      // The mover's centroid `share` of the way from where its edge is level
      // with the base's top to the farthest it holds (overhang.hpp), on the
      // ray from the top's centre towards the edge or corner; the offset is
      // of the box centre c, so the centroid's place in the box is added.
      const Overhang o = edge_overhang(pb, pm, p.u, p.v, kTopBand * cell_, kOverhangMargin * cell_);
      const Eigen::Vector2d centroid = pm.topRows<2>().rowwise().mean().cast<double>();
      offset = o.centre + o.offset(p.share) * o.direction + (c.head<2>() - centroid) - centre.head<2>();
    } else {
      // Leaning inside: the mover's foot (its lowest point) goes down a
      // fifth of the base's half extent from its centre towards the lean,
      // then slides on to the wall. Set down by its box centre instead, a
      // tall tilted object meets the rim with its upper part and hangs
      // there; set down further back, it lies flatter against the floor.
      Eigen::Index foot = 0;
      pm.row(2).minCoeff(&foot);
      const Eigen::Vector2d ahead = 0.2 * half.head<2>().cwiseProduct(d.head<2>());
      offset = ahead - (pm.col(foot).head<2>().cast<double>() - c.head<2>());
    }
    mover.translation.x() += centre.x() + offset.x() - c.x();
    mover.translation.y() += centre.y() + offset.y() - c.y();
    // Above the base's highest point; the contact stage lowers it onto the
    // base's top or into its cavity.
    mover.translation.z() += hi.z() + 4 * cell_ - s.lowest_z(m);
    rest_on_supports(&s, table_z_, cell_, fixed);
    if (p.kind == Placement::Kind::kLeanIn && fixed != m) {
      // Slid along the floor towards the lean until it meets the wall or
      // the rim (the floor under it, up to two cells above its lowest
      // point, does not stop it).
      const double g = gap_ahead(s.world_points(b), s.world_points(m), d, cell_, s.lowest_z(m) + 2 * cell_);
      if (std::isfinite(g) && g > 0) s.poses[static_cast<std::size_t>(m)].translation += (g - 0.5 * cell_) * d;
    }
  } else {
    // Beside or leaning: centred on the base, then moved along d until the
    // objects' extremes along d are `distance` apart, on the table.
    const Eigen::Vector3d c = mover_box_centre();
    mover.translation.x() += centre.x() - c.x();
    mover.translation.y() += centre.y() - c.y();
    const Eigen::Matrix3Xf pm = s.world_points(m);
    const double base_front = (d.transpose().cast<float>() * pb).maxCoeff();
    const double mover_back = (d.transpose().cast<float>() * pm).minCoeff();
    const double distance = p.kind == Placement::Kind::kBeside ? p.distance : 0.0;
    mover.translation += (base_front - mover_back + distance) * d;
    mover.translation.z() -= s.lowest_z(m) - table_z_;
    if (distance == 0) {
      // Extremes that touch leave curved or tilted shapes apart: slide the
      // mover on until its points meet the base's.
      rest_on_supports(&s, table_z_, cell_, fixed);
      const double g = gap_along(s.world_points(b), s.world_points(m), d, cell_);
      if (std::isfinite(g)) s.poses[static_cast<std::size_t>(m)].translation -= g * d;
    }
  }
  if (!allowed(s.poses)) return std::nullopt;
  return Candidate{made, s.poses};
}

double CandidateGenerator::lean_tilt_deg(int mover, int up, double tilt_deg) const {
  // The mover as it stands before the tilt (the yaw does not change its
  // heights), the base on the table.
  Scene s = test_;
  rotate_object(&s, mover, up_turn(up));
  const Eigen::Matrix3Xf pm = s.world_points(mover), pb = s.world_points(1 - mover);
  const double foot = pm.row(2).minCoeff();
  const double length = pm.row(2).maxCoeff() - foot, centroid = pm.row(2).mean() - foot;
  const double base_height = pb.row(2).maxCoeff() - pb.row(2).minCoeff();
  const double least = least_lean_tilt_deg(base_height, length, centroid, kLeanContactMargin);
  return std::min(std::max(tilt_deg, least), std::max(tilt_deg, kMaxLeanDeg));
}

void CandidateGenerator::add(const Placement& p, std::vector<Candidate>* out, FilterLog* log) const {
  if (!filters_.keeps(p, log)) return;
  FilterLog ignored;
  FilterLog& l = log ? *log : ignored;
  std::optional<Candidate> c = realize(p);
  if (l.count("freedoms", !c)) return;
  if (p.kind == Placement::Kind::kLeanIn) {
    // Leaning inside needs something to lean in: the mover, lowered, reaches
    // below the base's top (a cavity took it); on a flat top it would stand
    // tilted on an edge, not in the base.
    Scene s = test_;
    s.poses = c->poses;
    const double top = s.world_points(1 - p.mover).row(2).maxCoeff();
    if (l.count("into the base", s.lowest_z(p.mover) > top - kIntoBaseCells * cell_)) return;
  }
  bool duplicate = false;
  for (const Candidate& o : *out) duplicate = duplicate || same_poses(o.poses, c->poses, 0.5 * cell_, 1e-9);
  if (l.count("duplicates", duplicate)) return;
  out->push_back(std::move(*c));
}

std::vector<Candidate> CandidateGenerator::first_round(std::uint64_t seed, FilterLog* log) const {
  std::vector<Candidate> out;
  add(Placement{}, &out, log);
  if (!options_.enabled) return out;
  using Kind = Placement::Kind;
  const std::vector<int> ups = options_.flips ? std::vector<int>{0, 1, 2, 4} : std::vector<int>{0};
  for (int mover : {1, 0}) {
    // Over the base's centre, upright, upside down and on two sides.
    for (int up : ups) {
      Placement p;
      p.kind = Kind::kOver;
      p.mover = mover;
      p.up = up;
      add(p, &out, log);
    }
    // Over an edge and over a corner, at the largest share of the overhang
    // that holds (the most unlike a placement on top; the second round and
    // the random placements take the others): more placements of one kind
    // here push other kinds out of the settling.
    for (const auto& [u, v] : {std::pair{1.0, 0.0}, std::pair{1.0, 1.0}}) {
      Placement p;
      p.kind = Kind::kOverEdge;
      p.mover = mover;
      p.u = u;
      p.v = v;
      p.share = options_.overhang_shares.empty()
                    ? 0.8
                    : *std::max_element(options_.overhang_shares.begin(), options_.overhang_shares.end());
      add(p, &out, log);
    }
    // Leaning inside the base (where it has a cavity) and on it, in two
    // directions (the metric does not see a common turn about the
    // vertical; the second round tries the others).
    for (double tilt : options_.first_lean_deg) {
      Placement in;
      in.kind = Kind::kLeanIn;
      in.mover = mover;
      in.tilt_deg = tilt;
      add(in, &out, log);
      for (int k = 0; k < 2; ++k) {
        Placement p;
        p.kind = Kind::kLean;
        p.mover = mover;
        p.direction = k * M_PI / 2;
        p.tilt_deg = tilt;
        add(p, &out, log);
      }
    }
  }
  // Beside is symmetric in the roles: object 1 moves.
  std::vector<double> distances;
  if (!options_.distances.empty()) {
    distances.push_back(options_.distances.front());
    if (options_.distances.size() > 2) distances.push_back(options_.distances[options_.distances.size() / 2]);
  }
  for (int k = 0; k < 4; ++k)
    for (double distance : distances) {
      Placement p;
      p.kind = Kind::kBeside;
      p.direction = k * M_PI / 2;
      p.distance = distance;
      add(p, &out, log);
    }
  // Random placements over the whole space of the structured ones.
  core::Random rng(core::mix_seed(seed, 0x1A7E));
  const double max_lean = options_.lean_deg.empty() ? 35.0 : *std::max_element(options_.lean_deg.begin(), options_.lean_deg.end());
  double least_share = 0.5, most_share = 0.5;
  if (!options_.overhang_shares.empty()) {
    least_share = *std::min_element(options_.overhang_shares.begin(), options_.overhang_shares.end());
    most_share = *std::max_element(options_.overhang_shares.begin(), options_.overhang_shares.end());
  }
  for (int k = 0; k < options_.random; ++k) {
    Placement p;
    const int kind = static_cast<int>(rng.index(5));
    const Kind kinds[] = {Kind::kOver, Kind::kOverEdge, Kind::kLeanIn, Kind::kBeside, Kind::kLean};
    p.kind = kinds[kind];
    p.mover = static_cast<int>(rng.index(2));
    p.up = options_.flips ? static_cast<int>(rng.index(kUpStates)) : 0;
    p.yaw = static_cast<int>(rng.index(static_cast<std::uint64_t>(std::max(1, options_.yaw_steps))));
    p.direction = 2 * M_PI * rng.uniform();
    switch (p.kind) {
      case Kind::kOver:
        p.u = 2 * rng.uniform() - 1;
        p.v = 2 * rng.uniform() - 1;
        break;
      case Kind::kOverEdge: {
        const int e = static_cast<int>(rng.index(8));  // 4 edges, 4 corners
        const int ex[] = {1, -1, 0, 0, 1, 1, -1, -1}, ey[] = {0, 0, 1, -1, 1, -1, 1, -1};
        p.u = ex[e], p.v = ey[e];
        p.share = least_share + (most_share - least_share) * rng.uniform();
        break;
      }
      case Kind::kBeside:
        if (!options_.distances.empty()) p.distance = options_.distances[rng.index(options_.distances.size())];
        break;
      case Kind::kLean:
      case Kind::kLeanIn: p.tilt_deg = 10 + (max_lean - 10) * rng.uniform(); break;
      case Kind::kGiven: break;
    }
    add(p, &out, log);
  }
  return out;
}

std::vector<Candidate> CandidateGenerator::around(const Placement& p, FilterLog* log) const {
  std::vector<Candidate> out;
  if (p.kind == Placement::Kind::kGiven) return out;
  auto vary = [&](auto change) {
    Placement q = p;
    change(q);
    add(q, &out, log);
  };
  for (int y = 0; y < options_.yaw_steps; ++y)
    if (y != p.yaw) vary([&](Placement& q) { q.yaw = y; });
  if (options_.flips)
    for (int up = 0; up < kUpStates; ++up)
      if (up != p.up) vary([&](Placement& q) { q.up = up; });
  const bool all = options_.local_factors == ImitationOptions::Candidates::Factors::kAll;
  if (all) vary([&](Placement& q) { q.mover = 1 - q.mover; });
  std::vector<double> directions;
  if (all)
    for (int k = 0; k < options_.directions; ++k) directions.push_back(2 * M_PI * k / options_.directions);
  switch (p.kind) {
    case Placement::Kind::kOver:
      if (all)
        for (double u : grid_values(options_.footprint_grid))
          for (double v : grid_values(options_.footprint_grid))
            if (u != p.u || v != p.v) vary([&](Placement& q) { q.u = u, q.v = v; });
      vary([&](Placement& q) { q.tilt_deg = p.tilt_deg == 0 ? 20 : 0; });
      break;
    case Placement::Kind::kOverEdge: {
      if (!all) break;
      const int ex[] = {1, -1, 0, 0, 1, 1, -1, -1}, ey[] = {0, 0, 1, -1, 1, -1, 1, -1};
      for (int e = 0; e < 8; ++e)
        if (ex[e] != p.u || ey[e] != p.v) vary([&](Placement& q) { q.u = ex[e], q.v = ey[e]; });
      for (double share : options_.overhang_shares)
        if (share != p.share) vary([&](Placement& q) { q.share = share; });
      break;
    }
    case Placement::Kind::kBeside:
      for (double dir : directions)
        if (std::abs(dir - p.direction) > 1e-9) vary([&](Placement& q) { q.direction = dir; });
      for (double distance : options_.distances)
        if (distance != p.distance) vary([&](Placement& q) { q.distance = distance; });
      break;
    case Placement::Kind::kLeanIn:
    case Placement::Kind::kLean:
      for (double dir : directions)
        if (std::abs(dir - p.direction) > 1e-9) vary([&](Placement& q) { q.direction = dir; });
      for (double tilt : options_.lean_deg)
        if (tilt != p.tilt_deg) vary([&](Placement& q) { q.tilt_deg = tilt; });
      break;
    case Placement::Kind::kGiven: break;
  }
  return out;
}

}  // namespace spatialrel::imitation
