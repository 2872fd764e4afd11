// imitate() and its summary (imitation.hpp).
//
// ImitationOptions is not mirrored as a Python class: imitate() takes
// keyword arguments that the library's one table of settings
// (imitation_option_table(), imitation_options.hpp) reads, so every
// setting is reachable from Python under its poses.json key.
#include <algorithm>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "common.hpp"
#include "model.hpp"
#include "spatialrel/imitation.hpp"

namespace spatialrel::python {

namespace {

// A string among `names` (or an int/enum the caster takes) -> the value.
template <typename E>
E choice(const py::handle& v, const std::string& what, const std::map<std::string, E>& names) {
  if (!py::isinstance<py::str>(v)) return v.cast<E>();
  const std::string s = v.cast<std::string>();
  const auto it = names.find(s);
  if (it != names.end()) return it->second;
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n.first;
  throw OptionsError(what + ": '" + s + "' is not one of " + list);
}

ObjectFreedom freedom_from(const py::handle& v, int i) {
  const std::string what = "imitate: objects[" + std::to_string(i) + "]";
  ObjectFreedom f;
  if (py::isinstance<py::str>(v)) {  // shorthand: "free", "yaw_only", "fixed" rotation; "pinned"
    const std::string s = v.cast<std::string>();
    if (s == "pinned") return {false, ObjectFreedom::Rotation::kFixed};
    f.rotation = choice<ObjectFreedom::Rotation>(
        v, what, {{"free", ObjectFreedom::Rotation::kFree}, {"yaw_only", ObjectFreedom::Rotation::kYawOnly}, {"fixed", ObjectFreedom::Rotation::kFixed}});
    return f;
  }
  if (!py::isinstance<py::dict>(v)) {
    throw py::type_error(what + ": expected a dict {'translate': bool, 'rotation': 'free'|'yaw_only'|'fixed'} "
                                "or one of 'free', 'yaw_only', 'fixed', 'pinned'");
  }
  for (auto item : v.cast<py::dict>()) {
    const std::string key = py::str(item.first);
    if (key == "translate") {
      f.translate = item.second.cast<bool>();
    } else if (key == "rotation") {
      f.rotation = choice<ObjectFreedom::Rotation>(
          item.second, what + ".rotation",
          {{"free", ObjectFreedom::Rotation::kFree}, {"yaw_only", ObjectFreedom::Rotation::kYawOnly}, {"fixed", ObjectFreedom::Rotation::kFixed}});
    } else {
      throw py::type_error(what + ": unknown key '" + key + "' (translate, rotation)");
    }
  }
  return f;
}

// The groups of ImitationOptions, as imitate()'s dict keywords.
const std::vector<std::string>& group_names() {
  static const std::vector<std::string> names = {"candidates", "filters",   "ranking",  "refinement",
                                                 "settling",   "selection", "execution"};
  return names;
}

// A Python value as JSON text (through the json module; an enum, e.g. a
// Precision, as its name).
std::string json_of(const py::handle& value, const std::string& key) {
  if (key == "execution.precision" && !py::isinstance<py::str>(value))
    return std::string("\"") + to_string(precision_from(py::reinterpret_borrow<py::object>(value))) + "\"";
  try {
    return py::module_::import("json").attr("dumps")(value).cast<std::string>();
  } catch (const py::error_already_set&) {
    throw py::type_error("imitate: option '" + key + "' cannot take " + py::repr(value).cast<std::string>());
  }
}

// One setting by its key in imitation_option_table(); a dict below a key
// that is not a setting itself sets the settings under it
// (settling={"check": {"friction": 0.4}}), a FeasibilityOptions object the
// whole check.
void set_option(ImitationOptions& o, const std::string& key, const py::handle& value) {
  if (key == "settling.check" && !py::isinstance<py::dict>(value)) {
    try {
      o.settling.check = value.cast<FeasibilityOptions>();
    } catch (const py::cast_error&) {
      throw py::type_error("imitate: option 'settling.check' takes a FeasibilityOptions or a dict");
    }
    return;
  }
  bool known = false, group = false;
  for (const ImitationOptionInfo& info : imitation_option_table()) {
    known = known || info.key == key;
    group = group || info.key.rfind(key + ".", 0) == 0;
  }
  if (!known && group && py::isinstance<py::dict>(value)) {
    for (auto sub : value.cast<py::dict>()) set_option(o, key + "." + py::str(sub.first).cast<std::string>(), sub.second);
    return;
  }
  if (!known) {
    throw py::type_error("imitate: unknown option '" + key + "'; the settings are spatialrel.IMITATION_OPTIONS");
  }
  set_imitation_option(&o, key, json_of(value, key));
}

}  // namespace

// imitate()'s keywords: objects, the groups as dicts by their settings'
// names (imitation_option_table()), and the execution group's settings
// also directly (threads=2).
ImitationOptions imitation_options(const py::dict& kwargs) {
  ImitationOptions o;
  for (auto item : kwargs) {
    const std::string name = py::str(item.first);
    const auto& groups = group_names();
    if (name == "objects") {
      const py::sequence seq = py::reinterpret_borrow<py::sequence>(item.second);
      if (!py::isinstance<py::sequence>(item.second) || py::isinstance<py::str>(item.second) || py::len(seq) != 2) {
        throw py::type_error("imitate: objects: expected two freedoms, one per object");
      }
      o.objects = {freedom_from(seq[0], 0), freedom_from(seq[1], 1)};
    } else if (std::find(groups.begin(), groups.end(), name) != groups.end()) {
      if (!py::isinstance<py::dict>(item.second))
        throw py::type_error("imitate: " + name + ": expected a dict of its settings");
      set_option(o, name, item.second);
    } else {
      bool execution = false;
      for (const ImitationOptionInfo& info : imitation_option_table()) execution = execution || info.key == "execution." + name;
      if (!execution)
        throw py::type_error("imitate: unknown option '" + name + "'; the keywords are objects, candidates, filters, "
                             "ranking, refinement, settling, selection, execution (dicts), the execution settings "
                             "and callback");
      set_option(o, "execution." + name, item.second);
    }
  }
  validate(o);
  return o;
}

void bind_imitation(py::module_& m) {
  py::class_<ImitationIteration>(m, "ImitationIteration", "What imitate()'s callback sees after every iteration.")
      .def_readonly("start", &ImitationIteration::start)
      .def_readonly("iteration", &ImitationIteration::iteration)
      .def_readonly("distance", &ImitationIteration::distance)
      .def_readonly("seconds", &ImitationIteration::seconds)
      .def_property_readonly("poses", [](const ImitationIteration& it) { return poses_to_python(it.poses); });

  py::class_<ImitationStartSummary>(m, "ImitationStartSummary")
      .def_readonly("name", &ImitationStartSummary::name)
      .def_readonly("initial_distance", &ImitationStartSummary::initial_distance)
      .def_readonly("optimized_distance", &ImitationStartSummary::optimized_distance)
      .def_readonly("settled_distance", &ImitationStartSummary::settled_distance)
      .def_readonly("iterations", &ImitationStartSummary::iterations)
      .def("__repr__", [](const ImitationStartSummary& s) {
        return "<ImitationStartSummary '" + s.name + "' settled_distance=" + std::to_string(s.settled_distance) + ">";
      });

  py::class_<RankedPlacement>(m, "RankedPlacement", "One of the best ranked placements.")
      .def_readonly("name", &RankedPlacement::name)
      .def_readonly("family", &RankedPlacement::family)
      .def_readonly("distance", &RankedPlacement::distance)
      .def_readonly("score", &RankedPlacement::score)
      .def("__repr__", [](const RankedPlacement& r) {
        return "<RankedPlacement '" + r.name + "' distance=" + std::to_string(r.distance) + ">";
      });

  py::class_<SettledCandidate>(m, "SettledCandidate", "One result of the settling stage.")
      .def_readonly("name", &SettledCandidate::name)
      .def_readonly("distance_before", &SettledCandidate::distance_before)
      .def_readonly("distance", &SettledCandidate::distance)
      .def_readonly("dropped", &SettledCandidate::dropped)
      .def_readonly("feasible", &SettledCandidate::feasible)
      .def_readonly("keeps_supports", &SettledCandidate::keeps_supports)
      .def_property_readonly("poses", [](const SettledCandidate& c) { return poses_to_python(c.poses); })
      .def("__repr__", [](const SettledCandidate& c) {
        return "<SettledCandidate '" + c.name + "' distance=" + std::to_string(c.distance) +
               (c.feasible ? " feasible" : " infeasible") + ">";
      });

  py::class_<FilterReport>(m, "FilterReport", "One filter of the placements: its name, how many reached it, how many it removed.")
      .def_readonly("name", &FilterReport::name)
      .def_readonly("seen", &FilterReport::seen)
      .def_readonly("removed", &FilterReport::removed)
      .def("__repr__", [](const FilterReport& f) {
        return "<FilterReport '" + f.name + "': " + std::to_string(f.removed) + " of " + std::to_string(f.seen) + " removed>";
      });

  py::class_<ImitationSummary>(m, "ImitationSummary",
                               "imitate()'s result, with the C++ names. Poses are Pose objects (pose.matrix: "
                               "4 x 4; pose.quaternion (w, x, y, z), pose.translation).")
      .def_property_readonly("initial_poses", [](const ImitationSummary& s) { return poses_to_python(s.initial_poses); })
      .def_property_readonly("final_poses", [](const ImitationSummary& s) { return poses_to_python(s.final_poses); })
      .def_property_readonly("motions", [](const ImitationSummary& s) { return poses_to_python(s.motions); },
                             "The rigid motion of each object, world frame: p_final = R p_initial + t.")
      .def_property_readonly(
          "result", [](py::object self) { return py::cast(&self.cast<ImitationSummary&>().result, py::return_value_policy::reference_internal, self); },
          "The test scene in its final poses (a view into the summary).")
      .def_readonly("initial_distance", &ImitationSummary::initial_distance)
      .def_readonly("final_distance", &ImitationSummary::final_distance)
      .def_readonly("chosen", &ImitationSummary::chosen, "The kept result's candidate.")
      .def_readonly("best_start", &ImitationSummary::best_start,
                    "The index into starts of the refined start it came from (-1: an unrefined candidate).")
      .def_property_readonly(
          "distances",
          [](const ImitationSummary& s) { return py::array_t<double>(static_cast<py::ssize_t>(s.distances.size()), s.distances.data()); },
          "The kept start's distance per iteration; the last entry is the settled result.")
      .def_property_readonly("trajectory",
                             [](const ImitationSummary& s) {
                               py::list out;
                               for (const auto& poses : s.trajectory) out.append(poses_to_python(poses));
                               return out;
                             })
      .def_readonly("starts", &ImitationSummary::starts)
      .def_readonly("feasibility_checked", &ImitationSummary::feasibility_checked)
      .def_readonly("feasibility", &ImitationSummary::feasibility)
      .def_readonly("feasibility_cost", &ImitationSummary::feasibility_cost)
      .def_readonly("placements_ranked", &ImitationSummary::placements_ranked)
      .def_readonly("placements_distinct", &ImitationSummary::placements_distinct)
      .def_readonly("filters", &ImitationSummary::filters, "What each filter removed before the ranking.")
      .def_readonly("ranked", &ImitationSummary::ranked)
      .def_readonly("settled", &ImitationSummary::settled)
      .def_readonly("selection", &ImitationSummary::selection)
      .def_readonly("oracle_assisted", &ImitationSummary::oracle_assisted)
      .def_readonly("relations_reported", &ImitationSummary::relations_reported)
      .def_readonly("reference_relation", &ImitationSummary::reference_relation)
      .def_readonly("result_relation", &ImitationSummary::result_relation)
      .def_readonly("roles_kept", &ImitationSummary::roles_kept)
      .def_readonly("notes", &ImitationSummary::notes)
      .def_readonly("cost_evaluations", &ImitationSummary::cost_evaluations)
      .def_readonly("gradient_evaluations", &ImitationSummary::gradient_evaluations)
      .def_readonly("seconds", &ImitationSummary::seconds)
      .def_readonly("ranking_seconds", &ImitationSummary::ranking_seconds)
      .def_readonly("refinement_seconds", &ImitationSummary::refinement_seconds)
      .def_readonly("settling_seconds", &ImitationSummary::settling_seconds)
      .def_property_readonly("termination",
                             [](const ImitationSummary& s) {
                               switch (s.termination) {
                                 case ImitationSummary::Termination::kConverged: return "converged";
                                 case ImitationSummary::Termination::kMaxIterations: return "max_iterations";
                                 case ImitationSummary::Termination::kTimeLimit: return "time_limit";
                                 case ImitationSummary::Termination::kUserStop: return "user_stop";
                               }
                               return "unknown";
                             })
      .def_readonly("message", &ImitationSummary::message)
      .def("brief_report", &ImitationSummary::BriefReport)
      .def("full_report", &ImitationSummary::FullReport)
      .def("__repr__", [](const ImitationSummary& s) { return "<ImitationSummary: " + s.BriefReport() + ">"; });

  m.attr("IMITATION_OPTIONS") = [] {
    py::list names;
    for (const ImitationOptionInfo& info : imitation_option_table()) names.append(info.key);
    return py::tuple(names);
  }();

  m.def(
      "imitate",
      [](const Model& model, const Scene& reference, const Scene& test, const py::kwargs& kwargs_in) {
        py::object callback = py::none();
        py::dict kwargs;
        for (auto item : kwargs_in) {
          if (py::str(item.first).cast<std::string>() == "callback") {
            callback = py::reinterpret_borrow<py::object>(item.second);
          } else {
            kwargs[item.first] = item.second;
          }
        }
        if (!callback.is_none() && !PyCallable_Check(callback.ptr())) {
          throw py::type_error("imitate: callback must be callable");
        }
        ImitationOptions options = imitation_options(kwargs);
        // Called from this thread without the GIL: take it, run the Python
        // callback (a true result stops), check for Ctrl-C; an exception
        // stops the imitation and is raised when it returns.
        std::optional<py::error_already_set> error;
        options.execution.callback = [&callback, &error](const ImitationIteration& it) {
          py::gil_scoped_acquire acquire;
          try {
            if (!callback.is_none() && py::bool_(callback(it))) return CallbackResult::kStop;
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          } catch (py::error_already_set& e) {
            error.emplace(std::move(e));
            return CallbackResult::kStop;
          }
          return CallbackResult::kContinue;
        };
        std::optional<ImitationSummary> summary;
        {
          py::gil_scoped_release release;
          summary.emplace(imitate(*model.file, reference, test, options));
        }
        if (error) throw std::move(*error);
        return std::move(*summary);
      },
      py::arg("model"), py::arg("reference"), py::arg("test"),
      "Imitates the reference scene's relation with the test scene's objects (object i of the test "
      "takes the role of object i of the reference); runs without the GIL. Keyword arguments: objects "
      "(two of 'free'|'yaw_only'|'fixed'|'pinned' or {'translate', 'rotation'}); one dict per stage - "
      "candidates, filters, ranking, refinement, settling (its check a FeasibilityOptions or a dict), "
      "selection, execution - by the settings' names, IMITATION_OPTIONS listing every one as "
      "'group.setting' (the keys of poses.json's options); the execution settings also directly "
      "(threads, precision, seed, max_seconds, report_relations); callback(iteration) -> true to stop. "
      "Returns an ImitationSummary.");
  m.def(
      "default_imitation_options",
      [] { return py::module_::import("json").attr("loads")(imitation_options_to_json(ImitationOptions())); },
      "Every setting of imitate() at its default, as a dict of the stages' dicts (as poses.json records them); "
      "imitate(model, reference, test, **default_imitation_options()) runs with the defaults.");
  m.def(
      "metric_distance",
      [](const Model& model, const Scene& reference, const Scene& scene, const py::object& precision,
         int reference_turns) {
        const Precision p = precision_from(precision);
        py::gil_scoped_release release;
        return metric_distance(*model.file, reference, scene, p, reference_turns);
      },
      py::arg("model"), py::arg("reference"), py::arg("scene"), py::arg("precision") = py::none(),
      py::arg("reference_turns") = 1,
      "The normalised distance d(reference, scene); with reference_turns > 1 the mean over the reference "
      "turned about the vertical, what imitate() minimises with that setting.");
}

}  // namespace spatialrel::python
