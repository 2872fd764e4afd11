#include "spatialrel/continuous_relation.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include <Eigen/Geometry>

#include "spatialrel/error.hpp"

namespace spatialrel {

namespace {

// a mod 360 in [0, 360).
double wrap_degrees(double a) {
  const double w = std::fmod(a, 360.0);
  return w < 0 ? w + 360.0 : w;
}

std::string number(double v) {
  std::ostringstream s;
  s << std::round(v * 10.0) / 10.0;
  return s.str();
}

// "in front of" and the like for the axis directions (the camera-free
// convention of the benchmark: -y is the front), else "at D deg of".
std::string direction_words(double degrees) {
  const double d = wrap_degrees(degrees);
  if (std::abs(d - 0.0) < 1e-9) return "right of";
  if (std::abs(d - 90.0) < 1e-9) return "behind";
  if (std::abs(d - 180.0) < 1e-9) return "left of";
  if (std::abs(d - 270.0) < 1e-9) return "in front of";
  return "at " + number(d) + " deg of";
}

Eigen::Quaterniond up_turn(ContinuousRelation::Up up) {
  switch (up) {
    case ContinuousRelation::Up::kUpsideDown: return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
    case ContinuousRelation::Up::kOnSide: return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
    case ContinuousRelation::Up::kUpright: break;
  }
  return Eigen::Quaterniond::Identity();
}

// The cloud with its bounding box's bottom centre at the origin.
ObjectCloud at_bottom_centre(const ObjectCloud& c, const char* role) {
  if (c.points.cols() == 0) throw DataError(c.name, std::string("the ") + role + " object has no points");
  if (!c.points.allFinite()) throw DataError(c.name, std::string("the ") + role + " object has a non-finite point");
  const Eigen::Vector3f lo = c.points.rowwise().minCoeff(), hi = c.points.rowwise().maxCoeff();
  ObjectCloud out = c;
  out.points.colwise() -= Eigen::Vector3f((lo.x() + hi.x()) / 2, (lo.y() + hi.y()) / 2, lo.z());
  return out;
}

}  // namespace

std::string ContinuousRelation::name() const {
  std::string s = up == Up::kUpsideDown ? "upside down " : up == Up::kOnSide ? "on its side " : "";
  const bool turned = std::abs(std::remainder(yaw_deg, 180.0)) > 1e-9;
  if (support == Support::kOnTop) {
    if (turned && up == Up::kUpright) return "turned " + number(wrap_degrees(yaw_deg)) + " deg on";
    s += "on";
  } else {
    s += number(100.0 * gap) + " cm " + direction_words(direction_deg);
  }
  if (turned) s += ", turned " + number(wrap_degrees(yaw_deg)) + " deg";
  return s;
}

RelativePoseTolerances ContinuousRelation::tolerances() const {
  RelativePoseTolerances t;
  t.distance = 0.02;
  t.up_deg = 40.0;
  t.direction_deg = 20.0;
  if (std::abs(std::remainder(yaw_deg, 180.0)) > 1e-9) {
    t.yaw_deg = 15.0;
    t.yaw_period_deg = 180.0;
  } else {
    t.yaw_deg = 180.0;  // any turn
  }
  return t;
}

bool ContinuousRelation::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!std::isfinite(yaw_deg) || !std::isfinite(direction_deg)) return fail("yaw and direction must be finite");
  if (!(gap >= 0.0 && gap <= 1.0)) return fail("gap must be in [0, 1] m");
  if (support == Support::kOnTop && gap != 0.0) return fail("a relation on top has no gap");
  return true;
}

Scene compose_relation(const ObjectCloud& base, const ObjectCloud& placed, const ContinuousRelation& relation) {
  std::string why;
  if (!relation.IsValid(&why)) throw OptionsError("relation '" + relation.name() + "': " + why);
  Scene s;
  s.objects = {at_bottom_centre(base, "base"), at_bottom_centre(placed, "placed")};
  s.poses[1].rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(relation.yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ())) *
      up_turn(relation.up);
  // Turned in place: its box centred over the base's, its lowest point on
  // the table.
  const auto [lo, hi] = s.bounds(1);
  Pose& p = s.poses[1];
  p.translation = Eigen::Vector3d(-(lo.x() + hi.x()) / 2, -(lo.y() + hi.y()) / 2, -lo.z());
  if (relation.support == ContinuousRelation::Support::kOnTop) {
    p.translation.z() += s.bounds(0).second.z();
  } else {
    // Along d: object 1's nearest extreme `gap` beyond object 0's farthest
    // (the gap compare_relative_poses measures).
    const double a = relation.direction_deg * M_PI / 180;
    const Eigen::Vector3d d(std::cos(a), std::sin(a), 0.0);
    const Eigen::RowVector3f df = d.transpose().cast<float>();
    const double far0 = (df * s.world_points(0)).maxCoeff(), near1 = (df * s.world_points(1)).minCoeff();
    p.translation += (far0 - near1 + relation.gap) * d;
  }
  return s;
}

ContinuousRelation parse_continuous_relation(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) parts.push_back(part);
  auto bad = [&](const std::string& what) {
    return OptionsError("relation '" + text + "': " + what +
                        " (expected on|beside[,up=upright|upside-down|side][,yaw=DEG][,direction=DEG][,gap=M])");
  };
  if (parts.empty()) throw bad("empty");
  ContinuousRelation r;
  if (parts[0] == "on") {
    r.support = ContinuousRelation::Support::kOnTop;
  } else if (parts[0] != "beside") {
    throw bad("'" + parts[0] + "' is neither on nor beside");
  }
  for (std::size_t k = 1; k < parts.size(); ++k) {
    const std::size_t eq = parts[k].find('=');
    if (eq == std::string::npos) throw bad("'" + parts[k] + "' is not key=value");
    const std::string key = parts[k].substr(0, eq), value = parts[k].substr(eq + 1);
    if (key == "up") {
      if (value == "upright") r.up = ContinuousRelation::Up::kUpright;
      else if (value == "upside-down") r.up = ContinuousRelation::Up::kUpsideDown;
      else if (value == "side") r.up = ContinuousRelation::Up::kOnSide;
      else throw bad("up '" + value + "' is not upright, upside-down or side");
      continue;
    }
    double v = 0;
    std::size_t used = 0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != value.size()) throw bad(key + " '" + value + "' is not a number");
    if (key == "yaw") r.yaw_deg = v;
    else if (key == "direction") r.direction_deg = v;
    else if (key == "gap") r.gap = v;
    else throw bad("unknown setting '" + key + "'");
  }
  std::string why;
  if (!r.IsValid(&why)) throw bad(why);
  return r;
}

}  // namespace spatialrel
