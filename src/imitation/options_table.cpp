// The one table of the imitator's settings (imitation_options.hpp): each
// entry names a setting by its key, says which spatialrel_imitate flag sets
// it, and reads and writes it as JSON. poses.json's "options" object,
// Python's imitate() keywords and the tool's --options file are read
// through it.
#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>

#include "imitation/options_json.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/imitation_options.hpp"

namespace spatialrel {

namespace {

using Json = nlohmann::ordered_json;
using imitation::OptionEntry;

[[noreturn]] void refuse(const std::string& key, const std::string& wanted, const Json& value) {
  throw OptionsError("option '" + key + "' takes " + wanted + ", not " + value.dump());
}

template <class T>
const char* type_of() {
  if constexpr (std::is_same_v<T, bool>) return "boolean";
  if constexpr (std::is_integral_v<T>) return "integer";
  if constexpr (std::is_floating_point_v<T>) return "number";
  if constexpr (std::is_same_v<T, std::vector<double>>) return "numbers";
  return "?";
}

template <class T>
T from_json(const std::string& key, const Json& v) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) refuse(key, "true or false", v);
    return v.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number_integer() && !v.is_number_unsigned()) refuse(key, "an integer", v);
    if constexpr (std::is_unsigned_v<T>) {
      if (!v.is_number_unsigned()) refuse(key, "an integer >= 0", v);  // a JSON integer < 0
      return v.get<T>();
    } else {
      const std::int64_t x = v.get<std::int64_t>();
      if (x < std::numeric_limits<T>::min() || x > std::numeric_limits<T>::max()) refuse(key, "a smaller integer", v);
      return static_cast<T>(x);
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) refuse(key, "a number", v);
    return static_cast<T>(v.get<double>());
  } else {
    if (!v.is_array()) refuse(key, "an array of numbers", v);
    std::vector<double> out;
    for (const Json& x : v) {
      if (!x.is_number()) refuse(key, "an array of numbers", v);
      out.push_back(x.get<double>());
    }
    return out;
  }
}

// A plain setting: member `member` of group `group` (or of the options
// themselves when `group` is null).
template <class G, class T>
OptionEntry field(std::string key, std::string flag, G ImitationOptions::*group, T G::*member) {
  OptionEntry e;
  e.info = {key, std::move(flag), type_of<T>(), {}};
  e.get = [group, member](const ImitationOptions& o) { return Json((o.*group).*member); };
  e.set = [group, member, key](ImitationOptions& o, const Json& v) { (o.*group).*member = from_json<T>(key, v); };
  return e;
}

// A setting of Settling::check (FeasibilityOptions).
template <class T>
OptionEntry check_field(const std::string& name, T FeasibilityOptions::*member) {
  OptionEntry e;
  const std::string key = "settling.check." + name;
  e.info = {key, "", type_of<T>(), {}};
  e.get = [member](const ImitationOptions& o) { return Json(o.settling.check.*member); };
  e.set = [member, key](ImitationOptions& o, const Json& v) { o.settling.check.*member = from_json<T>(key, v); };
  return e;
}

// A setting of Settling::check's plausibility rules (PlausibilityOptions),
// recorded beside the check's own settings.
template <class T>
OptionEntry check_plausibility_field(const std::string& name, T PlausibilityOptions::*member) {
  OptionEntry e;
  const std::string key = "settling.check." + name;
  e.info = {key, "", type_of<T>(), {}};
  e.get = [member](const ImitationOptions& o) { return Json(o.settling.check.plausibility.*member); };
  e.set = [member, key](ImitationOptions& o, const Json& v) {
    o.settling.check.plausibility.*member = from_json<T>(key, v);
  };
  return e;
}

// A setting with named values; `names[k]` is the name of value `values[k]`.
template <class G, class E>
OptionEntry choice(std::string key, std::string flag, G ImitationOptions::*group, E G::*member,
                   std::vector<std::string> names, std::vector<E> values) {
  OptionEntry e;
  e.info = {key, std::move(flag), "string", names};
  e.get = [group, member, names, values](const ImitationOptions& o) {
    for (std::size_t k = 0; k < values.size(); ++k)
      if (values[k] == (o.*group).*member) return Json(names[k]);
    return Json(nullptr);
  };
  e.set = [group, member, names, values, key](ImitationOptions& o, const Json& v) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    if (v.is_string())
      for (std::size_t k = 0; k < names.size(); ++k)
        if (names[k] == v.get<std::string>()) {
          (o.*group).*member = values[k];
          return;
        }
    refuse(key, "one of " + list, v);
  };
  return e;
}

const char* rotation_name(ObjectFreedom::Rotation r) {
  switch (r) {
    case ObjectFreedom::Rotation::kFree: return "free";
    case ObjectFreedom::Rotation::kYawOnly: return "yaw_only";
    case ObjectFreedom::Rotation::kFixed: return "fixed";
  }
  return "free";
}

OptionEntry freedoms() {
  OptionEntry e;
  e.info = {"objects", "--pin-object0, --yaw-only", "freedoms", {}};
  e.get = [](const ImitationOptions& o) {
    Json a = Json::array();
    for (const ObjectFreedom& f : o.objects) a.push_back({{"translate", f.translate}, {"rotation", rotation_name(f.rotation)}});
    return a;
  };
  e.set = [](ImitationOptions& o, const Json& v) {
    const std::string wanted = "two freedoms [{\"translate\": bool, \"rotation\": \"free\"|\"yaw_only\"|\"fixed\"}, ...]";
    if (!v.is_array() || v.size() != 2) refuse("objects", wanted, v);
    for (std::size_t i = 0; i < 2; ++i) {
      const Json& f = v[i];
      if (!f.is_object()) refuse("objects", wanted, v);
      ObjectFreedom out;
      for (const auto& [k, x] : f.items()) {
        if (k == "translate") {
          out.translate = from_json<bool>("objects[" + std::to_string(i) + "].translate", x);
        } else if (k == "rotation") {
          bool found = false;
          for (auto r : {ObjectFreedom::Rotation::kFree, ObjectFreedom::Rotation::kYawOnly, ObjectFreedom::Rotation::kFixed})
            if (x.is_string() && x.get<std::string>() == rotation_name(r)) out.rotation = r, found = true;
          if (!found) refuse("objects[" + std::to_string(i) + "].rotation", "one of free, yaw_only, fixed", x);
        } else {
          throw OptionsError("option 'objects[" + std::to_string(i) + "]': unknown key '" + k + "' (translate, rotation)");
        }
      }
      o.objects[i] = out;
    }
  };
  return e;
}

std::vector<OptionEntry> make_table() {
  using O = ImitationOptions;
  using C = O::Candidates;
  using F = O::Filters;
  using R = O::Ranking;
  using Re = O::Refinement;
  using S = O::Settling;
  using Se = O::Selection;
  using X = O::Execution;
  using FO = FeasibilityOptions;
  std::vector<OptionEntry> t;
  t.push_back(freedoms());
  t.push_back(field("candidates.enabled", "--no-candidates", &O::candidates, &C::enabled));
  t.push_back(field("candidates.yaw_steps", "", &O::candidates, &C::yaw_steps));
  t.push_back(field("candidates.flips", "", &O::candidates, &C::flips));
  t.push_back(field("candidates.footprint_grid", "", &O::candidates, &C::footprint_grid));
  t.push_back(field("candidates.directions", "", &O::candidates, &C::directions));
  t.push_back(field("candidates.distances", "", &O::candidates, &C::distances));
  t.push_back(field("candidates.lean_deg", "", &O::candidates, &C::lean_deg));
  t.push_back(field("candidates.first_lean_deg", "", &O::candidates, &C::first_lean_deg));
  t.push_back(field("candidates.overhang_shares", "", &O::candidates, &C::overhang_shares));
  t.push_back(field("candidates.random", "", &O::candidates, &C::random));
  t.push_back(field("candidates.local_best", "", &O::candidates, &C::local_best));
  t.push_back(choice("candidates.local_factors", "", &O::candidates, &C::local_factors, {"all", "pose"},
                     {C::Factors::kAll, C::Factors::kPose}));
  t.push_back(field("filters.keep_supports", "--any-supports", &O::filters, &F::keep_supports));
  t.push_back(field("filters.lean_in_needs_room", "", &O::filters, &F::lean_in_needs_room));
  t.push_back(field("filters.lean_on_needs_room", "", &O::filters, &F::lean_on_needs_room));
  t.push_back(field("ranking.reference_turns", "--reference-turns", &O::ranking, &R::reference_turns));
  t.push_back(field("ranking.feasibility_terms", "--feasible", &O::ranking, &R::feasibility_terms));
  t.push_back(field("ranking.penetration_weight", "", &O::ranking, &R::penetration_weight));
  t.push_back(field("ranking.support_weight", "", &O::ranking, &R::support_weight));
  t.push_back(field("ranking.upright_weight", "", &O::ranking, &R::upright_weight));
  t.push_back(field("ranking.length_scale", "", &O::ranking, &R::length_scale));
  t.push_back(field("refinement.max_iterations", "--iterations", &O::refinement, &Re::max_iterations));
  t.push_back(field("refinement.starts", "--starts", &O::refinement, &Re::starts));
  t.push_back(choice("refinement.solver", "--solver", &O::refinement, &Re::solver, {"ceres", "adam"},
                     {Re::Solver::kCeres, Re::Solver::kAdam}));
  t.push_back(choice("refinement.ceres_method", "--ceres-method", &O::refinement, &Re::ceres_method,
                     {"lbfgs", "steepest", "ncg"},
                     {Re::CeresMethod::kLbfgsWolfe, Re::CeresMethod::kSteepestDescentArmijo,
                      Re::CeresMethod::kConjugateGradientArmijo}));
  t.push_back(field("refinement.adam_translation_rate", "", &O::refinement, &Re::adam_translation_rate));
  t.push_back(field("refinement.adam_rotation_rate", "", &O::refinement, &Re::adam_rotation_rate));
  t.push_back(choice("refinement.gradient_kernel", "--kernel", &O::refinement, &Re::gradient_kernel,
                     {"inverse_distance", "sobel"}, {GradientKernel::kInverseDistance, GradientKernel::kSobel}));
  t.push_back(field("refinement.gradient_kernel_size", "--kernel", &O::refinement, &Re::gradient_kernel_size));
  t.push_back(field("refinement.image_axis_gain", "--gain", &O::refinement, &Re::image_axis_gain));
  t.push_back(field("refinement.differentiate_normalization", "--constant-normalization", &O::refinement,
                    &Re::differentiate_normalization));
  t.push_back(field("refinement.contact", "--no-contact", &O::refinement, &Re::contact));
  t.push_back(field("settling.enabled", "--feasible", &O::settling, &S::enabled));
  t.push_back(field("settling.drop", "", &O::settling, &S::drop));
  t.push_back(field("settling.count", "", &O::settling, &S::count));
  t.push_back(field("settling.per_family", "", &O::settling, &S::per_family));
  t.push_back(field("settling.stop_early", "--settle-all", &O::settling, &S::stop_early));
  t.push_back(check_plausibility_field("max_penetration", &PlausibilityOptions::max_penetration));
  t.push_back(check_field("stack_com_margin", &FO::stack_com_margin));
  t.push_back(check_field("simulate", &FO::simulate));
  t.push_back(check_field("simulation_seconds", &FO::simulation_seconds));
  t.push_back(check_field("time_step", &FO::time_step));
  t.push_back(check_field("max_displacement", &FO::max_displacement));
  t.push_back(check_field("max_rotation_deg", &FO::max_rotation_deg));
  t.push_back(check_field("friction", &FO::friction));
  t.push_back(check_field("rolling_resistance", &FO::rolling_resistance));
  t.push_back(check_field("rest_seconds", &FO::rest_seconds));
  t.push_back(check_field("rest_speed", &FO::rest_speed));
  t.push_back(check_field("rest_angular_speed_deg", &FO::rest_angular_speed_deg));
  t.push_back(check_field("max_cells_per_axis", &FO::max_cells_per_axis));
  t.push_back(check_field("refine_levels", &FO::refine_levels));
  t.push_back(check_field("refine_thickness", &FO::refine_thickness));
  t.push_back(check_field("min_half_thickness", &FO::min_half_thickness));
  t.push_back(check_field("min_shape_points", &FO::min_shape_points));
  t.push_back(check_field("min_thickness", &FO::min_thickness));
  t.push_back(field("selection.relation_check", "--relation-check", &O::selection, &Se::relation_check));
  t.push_back(field("selection.fallback_to_feasible", "--fallback", &O::selection, &Se::fallback_to_feasible));
  t.push_back(field("selection.local_search_rounds", "", &O::selection, &Se::local_search_rounds));
  t.push_back(field("selection.local_step", "", &O::selection, &Se::local_step));
  t.push_back(field("selection.local_turn_deg", "", &O::selection, &Se::local_turn_deg));
  t.push_back(field("execution.threads", "--threads", &O::execution, &X::threads));
  t.push_back(choice("execution.precision", "--precision", &O::execution, &X::precision, {"fp32", "bf16"},
                     {Precision::kFp32, Precision::kBf16}));
  t.push_back(field("execution.seed", "--seed", &O::execution, &X::seed));
  t.push_back(field("execution.max_seconds", "--time-limit", &O::execution, &X::max_seconds));
  t.push_back(field("execution.report_relations", "", &O::execution, &X::report_relations));
  return t;
}

const std::map<std::string, const OptionEntry*>& by_key() {
  static const std::map<std::string, const OptionEntry*> index = [] {
    std::map<std::string, const OptionEntry*> m;
    for (const OptionEntry& e : imitation::option_entries()) m[e.info.key] = &e;
    return m;
  }();
  return index;
}

const OptionEntry& entry(const std::string& key) {
  const auto it = by_key().find(key);
  if (it == by_key().end()) throw OptionsError("unknown imitation option '" + key + "'");
  return *it->second;
}

// Applies `object` (a JSON object nested by the keys' dots) below `prefix`.
void apply_object(ImitationOptions* o, const Json& object, const std::string& prefix, const std::string& where) {
  if (!object.is_object()) throw OptionsError(where + ": " + (prefix.empty() ? "options" : prefix) + ": expected an object");
  for (const auto& [k, v] : object.items()) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    const auto it = by_key().find(key);
    if (it != by_key().end()) {
      try {
        it->second->set(*o, v);
      } catch (const OptionsError& e) {
        throw OptionsError(where + ": " + e.what());
      }
      continue;
    }
    const auto below = by_key().lower_bound(key + ".");
    if (below == by_key().end() || below->first.compare(0, key.size() + 1, key + ".") != 0)
      throw OptionsError(where + ": unknown imitation option '" + key + "'");
    apply_object(o, v, key, where);
  }
}

}  // namespace

namespace imitation {

const std::vector<OptionEntry>& option_entries() {
  static const std::vector<OptionEntry> table = make_table();
  return table;
}

Json options_json(const ImitationOptions& options) {
  Json j = Json::object();
  for (const OptionEntry& e : option_entries()) {
    Json* at = &j;
    std::string rest = e.info.key;
    for (std::size_t dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
      at = &(*at)[rest.substr(0, dot)];
      rest = rest.substr(dot + 1);
    }
    (*at)[rest] = e.get(options);
  }
  return j;
}

void apply_options_json(ImitationOptions* options, const Json& object, const std::string& where) {
  apply_object(options, object, "", where);
}

}  // namespace imitation

const std::vector<ImitationOptionInfo>& imitation_option_table() {
  static const std::vector<ImitationOptionInfo> infos = [] {
    std::vector<ImitationOptionInfo> out;
    for (const OptionEntry& e : imitation::option_entries()) out.push_back(e.info);
    return out;
  }();
  return infos;
}

std::string get_imitation_option(const ImitationOptions& options, const std::string& key) {
  return entry(key).get(options).dump();
}

void set_imitation_option(ImitationOptions* options, const std::string& key, const std::string& json) {
  const OptionEntry& e = entry(key);
  Json v;
  try {
    v = Json::parse(json);
  } catch (const Json::parse_error&) {
    throw OptionsError("option '" + key + "': not a JSON value: " + json);
  }
  e.set(*options, v);
}

std::string imitation_options_to_json(const ImitationOptions& options) {
  return imitation::options_json(options).dump(2);
}

void apply_imitation_options_json(ImitationOptions* options, const std::string& json, const std::string& where) {
  Json j;
  try {
    j = Json::parse(json);
  } catch (const Json::parse_error& e) {
    throw OptionsError(where + ": not JSON: " + e.what());
  }
  imitation::apply_options_json(options, j, where);
}

}  // namespace spatialrel
