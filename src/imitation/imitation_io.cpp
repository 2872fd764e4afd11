// poses.json (spatialrel/imitation_io.hpp): the record built from a summary,
// written with nlohmann::ordered_json so that the keys keep the order they
// are written in, and read back with every key and type checked.
#include "spatialrel/imitation_io.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "spatialrel/error.hpp"
#include "imitation/options_json.hpp"
#include "spatialrel/feasibility.hpp"
#include "spatialrel/network.hpp"

namespace spatialrel {
namespace {

using Json = nlohmann::ordered_json;

// poses.json of a run is a few hundred kilobytes at most (the settled
// candidates and the distances are short lists); anything far larger is not
// one.
constexpr std::size_t kMaxFileBytes = std::size_t{64} << 20;

// A unit quaternion written with every digit reads back within rounding;
// anything further off was not written as a rotation.
constexpr double kUnitTolerance = 1e-6;

const char* unit_name(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre: return "m";
    case LengthUnit::kCentimetre: return "cm";
    case LengthUnit::kMillimetre: return "mm";
  }
  return "m";
}

ImitationRecord::Verdict verdict(const RelationSummary& r) { return {r.relation, r.base}; }

// ------------------------------------------------------------------ writing

// Rotations are written of unit length. A quaternion of another length
// (Scene accepts any non-zero one) is normalised - the same rotation; one
// that is already unit within rounding is written as it is, digit for digit.
Json pose_json(const Pose& p, const std::string& where) {
  const Eigen::Vector4d raw = p.wxyz();
  const double norm = raw.norm();
  if (!p.translation.allFinite() || !raw.allFinite() || !(norm > 0)) {
    throw DataError("imitation record: " + where + " is not a finite pose with a non-zero quaternion");
  }
  const Eigen::Vector4d q = std::abs(norm - 1.0) > 1e-12 ? Eigen::Vector4d(raw / norm) : raw;
  return Json{{"translation", {p.translation.x(), p.translation.y(), p.translation.z()}},
              {"quaternion_wxyz", {q[0], q[1], q[2], q[3]}}};
}

Json verdict_json(const ImitationRecord::Verdict& v) {
  Json j{{"relation", relation_name(v.relation)}};
  j["base"] = v.base >= 0 ? Json(v.base) : Json(nullptr);
  return j;
}

Json record_json(const ImitationRecord& r) {
  Json j;
  j["reference"] = r.reference_file;
  j["test"] = r.test_file;
  j["model"] = r.model_file;
  j["relations"] = {{"reference", verdict_json(r.relations.reference)},
                    {"before", verdict_json(r.relations.before)},
                    {"after", verdict_json(r.relations.after)},
                    {"match", r.relations.match}};
  j["feasibility"] = {{"feasible", r.feasibility.feasible},
                      {"simulated", r.feasibility.simulated},
                      {"reasons", r.feasibility.reasons}};
  j["initial_distance"] = r.initial_distance;
  j["final_distance"] = r.final_distance;
  j["termination"] = termination_name(r.termination);
  j["message"] = r.message;
  j["seconds"] = r.seconds;
  j["cost_evaluations"] = r.cost_evaluations;
  j["gradient_evaluations"] = r.gradient_evaluations;
  j["placements_ranked"] = r.placements_ranked;
  j["placements_distinct"] = r.placements_distinct;
  Json filters = Json::array();
  for (const FilterReport& f : r.filters) filters.push_back({{"name", f.name}, {"seen", f.seen}, {"removed", f.removed}});
  j["filters"] = filters;
  j["chosen"] = r.chosen;
  j["selection"] = r.selection;
  j["oracle_assisted"] = r.oracle_assisted;
  j["notes"] = r.notes;
  Json objects = Json::array();
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const ImitationRecord::Object& o = r.objects[i];
    const std::string w = "objects[" + std::to_string(i) + "].";
    objects.push_back({{"name", o.name},
                       {"initial", pose_json(o.initial, w + "initial")},
                       {"final", pose_json(o.final_pose, w + "final")},
                       {"motion", pose_json(o.motion, w + "motion")}});
  }
  j["objects"] = objects;
  j["best_start"] = r.best_start;
  Json starts = Json::array();
  for (const ImitationStartSummary& st : r.starts) {
    starts.push_back({{"name", st.name},
                      {"initial_distance", st.initial_distance},
                      {"optimized_distance", st.optimized_distance},
                      {"settled_distance", st.settled_distance},
                      {"iterations", st.iterations}});
  }
  j["starts"] = starts;
  Json settled = Json::array();
  for (const ImitationRecord::Settled& c : r.settled) {
    settled.push_back({{"name", c.name},
                       {"distance_before", c.distance_before},
                       {"distance", c.distance},
                       {"dropped", c.dropped},
                       {"feasible", c.feasible}});
  }
  j["settled"] = settled;
  j["distances"] = r.distances;
  j["units"] = unit_name(r.units);
  j["options"] = imitation::options_json(r.options);
  return j;
}

// ------------------------------------------------------------------ reading

// Reads one JSON document, naming the file and the key path of whatever is
// missing or of the wrong type.
class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void format(const std::string& where, const std::string& what) const {
    throw FormatError(path_, where + ": " + what);
  }
  [[noreturn]] void data(const std::string& where, const std::string& what) const {
    throw DataError(path_, where + ": " + what);
  }

  const Json& at(const Json& object, const char* key, const std::string& where) const {
    if (!object.is_object()) format(where, "expected an object");
    const auto it = object.find(key);
    if (it == object.end()) format(where, std::string("missing key \"") + key + "\"");
    return *it;
  }
  static std::string child(const std::string& where, const char* key) {
    return where.empty() ? key : where + "." + key;
  }

  std::string string(const Json& o, const char* key, const std::string& where) const {
    const Json& v = at(o, key, where);
    if (!v.is_string()) format(child(where, key), "expected a string, got " + type(v));
    return v.get<std::string>();
  }
  bool boolean(const Json& o, const char* key, const std::string& where) const {
    const Json& v = at(o, key, where);
    if (!v.is_boolean()) format(child(where, key), "expected true or false, got " + type(v));
    return v.get<bool>();
  }
  // JSON has no NaN or infinity; nlohmann writes them as null, read back as NaN.
  double number(const Json& v, const std::string& where) const {
    if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (!v.is_number()) format(where, "expected a number, got " + type(v));
    return v.get<double>();
  }
  double number(const Json& o, const char* key, const std::string& where) const {
    return number(at(o, key, where), child(where, key));
  }
  int integer(const Json& o, const char* key, const std::string& where) const {
    const Json& v = at(o, key, where);
    const std::string w = child(where, key);
    if (!v.is_number_integer()) format(w, "expected an integer, got " + type(v));
    if (v.is_number_unsigned() ? v.get<std::uint64_t>() > std::uint64_t(std::numeric_limits<int>::max())
                               : (v.get<std::int64_t>() < std::numeric_limits<int>::min() ||
                                  v.get<std::int64_t>() > std::numeric_limits<int>::max())) {
      data(w, "integer out of range");
    }
    return static_cast<int>(v.get<std::int64_t>());
  }
  int count(const Json& o, const char* key, const std::string& where) const {
    const int n = integer(o, key, where);
    if (n < 0) data(child(where, key), "negative count " + std::to_string(n));
    return n;
  }
  std::uint64_t unsigned_integer(const Json& o, const char* key, const std::string& where) const {
    const Json& v = at(o, key, where);
    if (!v.is_number_unsigned()) format(child(where, key), "expected a non-negative integer, got " + type(v));
    return v.get<std::uint64_t>();
  }
  const Json& array(const Json& o, const char* key, const std::string& where) const {
    const Json& v = at(o, key, where);
    if (!v.is_array()) format(child(where, key), "expected an array, got " + type(v));
    return v;
  }
  std::vector<std::string> strings(const Json& o, const char* key, const std::string& where) const {
    std::vector<std::string> out;
    const Json& a = array(o, key, where);
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (!a[k].is_string()) format(index(child(where, key), k), "expected a string, got " + type(a[k]));
      out.push_back(a[k].get<std::string>());
    }
    return out;
  }
  std::string name_of(const Json& o, const char* key, const std::string& where,
                      std::initializer_list<const char*> allowed) const {
    std::string v = string(o, key, where);
    std::string list;
    for (const char* a : allowed) {
      if (v == a) return v;
      list += std::string(list.empty() ? "" : ", ") + a;
    }
    data(child(where, key), "'" + v + "' is not one of " + list);
  }
  static std::string index(const std::string& where, std::size_t k) {
    return where + "[" + std::to_string(k) + "]";
  }

  Pose pose(const Json& o, const char* key, const std::string& where) const {
    const std::string w = child(where, key);
    const Json& p = at(o, key, where);
    Pose pose;
    const Json& t = array(p, "translation", w);
    const Json& q = array(p, "quaternion_wxyz", w);
    if (t.size() != 3) format(child(w, "translation"), "expected 3 numbers, got " + std::to_string(t.size()));
    if (q.size() != 4) format(child(w, "quaternion_wxyz"), "expected 4 numbers, got " + std::to_string(q.size()));
    for (std::size_t a = 0; a < 3; ++a) pose.translation[static_cast<Eigen::Index>(a)] = finite(t[a], index(child(w, "translation"), a));
    Eigen::Vector4d wxyz;
    for (std::size_t a = 0; a < 4; ++a) wxyz[static_cast<Eigen::Index>(a)] = finite(q[a], index(child(w, "quaternion_wxyz"), a));
    pose.rotation = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    const double norm = wxyz.norm();
    if (!(std::abs(norm - 1.0) <= kUnitTolerance)) {
      data(child(w, "quaternion_wxyz"), "not a unit quaternion (norm " + std::to_string(norm) + ")");
    }
    return pose;
  }

  ImitationRecord::Verdict verdict(const Json& o, const char* key, const std::string& where) const {
    const std::string w = child(where, key);
    const Json& v = at(o, key, where);
    ImitationRecord::Verdict out;
    const std::string name = string(v, "relation", w);
    try {
      out.relation = relation_from_name(name);
    } catch (const OptionsError&) {
      data(child(w, "relation"), "unknown relation '" + name + "'");
    }
    const Json& base = at(v, "base", w);
    if (base.is_null()) {
      out.base = -1;
    } else {
      const int b = integer(v, "base", w);
      if (b != 0 && b != 1) data(child(w, "base"), "expected 0, 1 or null, got " + std::to_string(b));
      out.base = b;
    }
    return out;
  }

 private:
  double finite(const Json& v, const std::string& where) const {
    if (!v.is_number()) format(where, "expected a number, got " + type(v));
    const double x = v.get<double>();
    if (!std::isfinite(x)) data(where, "not a finite number");
    return x;
  }
  static std::string type(const Json& v) { return v.type_name(); }

  std::string path_;
};

ImitationRecord parse_record(const std::string& path, const std::string& text) {
  const Reader in(path);
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception& e) {
    // A syntax error, or a number too large for a double. nlohmann's message
    // without its "[json.exception.parse_error.N] " prefix; a truncated file
    // reads "unexpected end of input".
    std::string what = e.what();
    const auto bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    throw FormatError(path, "not a JSON document: " + what);
  }
  if (!j.is_object()) throw FormatError(path, "expected a JSON object (an imitation result), got " +
                                                  std::string(j.type_name()));
  ImitationRecord r;
  const std::string top;
  r.reference_file = in.string(j, "reference", top);
  r.test_file = in.string(j, "test", top);
  r.model_file = in.string(j, "model", top);

  const Json& rel = in.at(j, "relations", top);
  r.relations.reference = in.verdict(rel, "reference", "relations");
  r.relations.before = in.verdict(rel, "before", "relations");
  r.relations.after = in.verdict(rel, "after", "relations");
  r.relations.match = in.boolean(rel, "match", "relations");

  const Json& feas = in.at(j, "feasibility", top);
  r.feasibility.feasible = in.boolean(feas, "feasible", "feasibility");
  r.feasibility.simulated = in.boolean(feas, "simulated", "feasibility");
  r.feasibility.reasons = in.strings(feas, "reasons", "feasibility");

  r.initial_distance = in.number(j, "initial_distance", top);
  r.final_distance = in.number(j, "final_distance", top);
  const std::string termination =
      in.name_of(j, "termination", top, {"converged", "max_iterations", "time_limit", "user_stop"});
  using T = ImitationSummary::Termination;
  for (T t : {T::kConverged, T::kMaxIterations, T::kTimeLimit, T::kUserStop}) {
    if (termination == termination_name(t)) r.termination = t;
  }
  r.message = in.string(j, "message", top);
  r.seconds = in.number(j, "seconds", top);
  r.cost_evaluations = in.count(j, "cost_evaluations", top);
  r.gradient_evaluations = in.count(j, "gradient_evaluations", top);
  r.placements_ranked = in.count(j, "placements_ranked", top);
  r.placements_distinct = in.count(j, "placements_distinct", top);
  const Json& filters = in.array(j, "filters", top);
  for (std::size_t k = 0; k < filters.size(); ++k) {
    const std::string w = Reader::index("filters", k);
    r.filters.push_back({in.string(filters[k], "name", w), in.count(filters[k], "seen", w),
                         in.count(filters[k], "removed", w)});
  }
  r.chosen = in.string(j, "chosen", top);
  r.selection = in.string(j, "selection", top);
  r.oracle_assisted = in.boolean(j, "oracle_assisted", top);
  r.notes = in.strings(j, "notes", top);

  const Json& objects = in.array(j, "objects", top);
  if (objects.size() != 2) {
    throw FormatError(path, "objects: expected 2 objects, got " + std::to_string(objects.size()));
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string w = Reader::index("objects", i);
    ImitationRecord::Object& o = r.objects[i];
    o.name = in.string(objects[i], "name", w);
    o.initial = in.pose(objects[i], "initial", w);
    o.final_pose = in.pose(objects[i], "final", w);
    o.motion = in.pose(objects[i], "motion", w);
  }

  const Json& starts = in.array(j, "starts", top);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const std::string w = Reader::index("starts", k);
    ImitationStartSummary s;
    s.name = in.string(starts[k], "name", w);
    s.initial_distance = in.number(starts[k], "initial_distance", w);
    s.optimized_distance = in.number(starts[k], "optimized_distance", w);
    s.settled_distance = in.number(starts[k], "settled_distance", w);
    s.iterations = in.count(starts[k], "iterations", w);
    r.starts.push_back(s);
  }
  r.best_start = in.integer(j, "best_start", top);
  if (r.best_start < -1 || r.best_start >= static_cast<int>(r.starts.size())) {
    in.data("best_start", std::to_string(r.best_start) + " is neither -1 nor an index into the " +
                              std::to_string(r.starts.size()) + " starts");
  }

  const Json& settled = in.array(j, "settled", top);
  for (std::size_t k = 0; k < settled.size(); ++k) {
    const std::string w = Reader::index("settled", k);
    ImitationRecord::Settled c;
    c.name = in.string(settled[k], "name", w);
    c.distance_before = in.number(settled[k], "distance_before", w);
    c.distance = in.number(settled[k], "distance", w);
    c.dropped = in.boolean(settled[k], "dropped", w);
    c.feasible = in.boolean(settled[k], "feasible", w);
    r.settled.push_back(c);
  }

  const Json& distances = in.array(j, "distances", top);
  for (std::size_t k = 0; k < distances.size(); ++k) {
    r.distances.push_back(in.number(distances[k], Reader::index("distances", k)));
  }

  const std::string units = in.name_of(j, "units", top, {"m", "cm", "mm"});
  r.units = units == "mm" ? LengthUnit::kMillimetre : units == "cm" ? LengthUnit::kCentimetre : LengthUnit::kMetre;
  const Json& o = in.at(j, "options", top);
  try {
    imitation::apply_options_json(&r.options, o, "options");
  } catch (const OptionsError& e) {
    throw DataError(path, e.what());
  }
  return r;
}

}  // namespace

ImitationRecord imitation_record(const ImitationSummary& s, const ImitationRun& run) {
  if (!s.relations_reported) {
    throw OptionsError("imitation record: the summary has no relations (ImitationOptions::report_relations "
                       "was off)");
  }
  ImitationRecord r;
  r.reference_file = run.reference_file;
  r.test_file = run.test_file;
  r.model_file = run.model_file;

  // The test scene as given: the result's objects in their initial poses.
  Scene test = s.result;
  test.poses = s.initial_poses;
  r.relations.reference = verdict(s.reference_relation);
  r.relations.before = verdict(run.test_relation ? *run.test_relation : judge_relation(test));
  r.relations.after = verdict(s.result_relation);
  r.relations.match = relation_matches(s.reference_relation.relation, s.reference_relation.base,
                                       s.result_relation);

  FeasibilitySummary feasibility = s.feasibility;
  if (!s.feasibility_checked && run.result_feasibility) {
    feasibility = *run.result_feasibility;
  } else if (!s.feasibility_checked) {
    feasibility = assess_feasibility(s.result, imitation_check(test));
  }
  r.feasibility = {feasibility.feasible, feasibility.simulated, feasibility.reasons};

  r.initial_distance = s.initial_distance;
  r.final_distance = s.final_distance;
  r.termination = s.termination;
  r.message = s.message;
  r.seconds = s.seconds;
  r.cost_evaluations = s.cost_evaluations;
  r.gradient_evaluations = s.gradient_evaluations;
  r.placements_ranked = s.placements_ranked;
  r.placements_distinct = s.placements_distinct;
  r.filters = s.filters;
  r.chosen = s.chosen;
  r.selection = s.selection;
  r.oracle_assisted = s.oracle_assisted;
  r.notes = s.notes;
  for (std::size_t i = 0; i < 2; ++i) {
    r.objects[i] = {s.result.objects[i].name, s.initial_poses[i], s.final_poses[i], s.motions[i]};
  }
  r.best_start = s.best_start;
  r.starts = s.starts;
  for (const SettledCandidate& c : s.settled) {
    r.settled.push_back({c.name, c.distance_before, c.distance, c.dropped, c.feasible});
  }
  r.distances = s.distances;
  r.options = run.options;
  r.options.execution.callback = nullptr;
  r.units = run.units;
  return r;
}

std::string imitation_record_json(const ImitationRecord& record,
                                  const std::vector<std::pair<std::string, std::string>>& files) {
  Json j = record_json(record);
  if (!files.empty()) {
    Json f = Json::object();
    for (const auto& [key, path] : files) f[key] = path;
    j["files"] = f;
  }
  return j.dump(2) + "\n";
}

std::string imitation_summary_json(const ImitationSummary& summary, const ImitationRun& run) {
  return imitation_record_json(imitation_record(summary, run));
}

void write_imitation_poses(const std::string& path, const ImitationRecord& record) {
  core::write_file_atomically(path, imitation_record_json(record));
}

void write_imitation_poses(const std::string& path, const ImitationSummary& summary,
                           const ImitationRun& run) {
  write_imitation_poses(path, imitation_record(summary, run));
}

ImitationRecord read_imitation_poses(const std::string& path) {
  return parse_record(path, core::read_file(path, kMaxFileBytes));
}

ImitationOptions read_imitation_options(const std::string& path, ImitationOptions base) {
  const std::string text = core::read_file(path, kMaxFileBytes);
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception&) {
    throw FormatError(path, "not a JSON document");
  }
  if (!j.is_object()) throw FormatError(path, "expected a JSON object of imitation settings");
  const auto options = j.find("options");
  try {
    imitation::apply_options_json(&base, options != j.end() ? *options : j, "options");
  } catch (const OptionsError& e) {
    throw DataError(path, e.what());
  }
  return base;
}

}  // namespace spatialrel
