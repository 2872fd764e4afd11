// imitate() and its summary (imitation.hpp).
//
// ImitationOptions is not mirrored as a Python class: imitate() takes
// keyword arguments, mapped onto the struct in ONE place, kImitationSetters
// below - one line per accepted name, named as the C++ field. To expose
// another option, add a line there (and a word to docs/python.md).
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "common.hpp"
#include "model.hpp"
#include "spatialrel/imitation.hpp"

namespace spatialrel::python {

namespace {

using Setter = std::function<void(ImitationOptions&, const py::handle&)>;

template <typename T>
Setter field(T ImitationOptions::*member) {
  return [member](ImitationOptions& o, const py::handle& v) { o.*member = v.cast<T>(); };
}
template <typename T>
Setter feasibility_field(T ImitationOptions::Feasibility::*member) {
  return [member](ImitationOptions& o, const py::handle& v) { o.feasibility.*member = v.cast<T>(); };
}
template <typename T>
Setter candidates_field(T ImitationOptions::Candidates::*member) {
  return [member](ImitationOptions& o, const py::handle& v) { o.candidates.*member = v.cast<T>(); };
}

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

// imitate()'s keyword arguments, by their ImitationOptions names.
const std::map<std::string, Setter>& imitation_setters() {
  static const std::map<std::string, Setter> setters = {
      {"solver",
       [](ImitationOptions& o, const py::handle& v) {
         o.solver = choice<ImitationOptions::Solver>(v, "imitate: solver",
                                                     {{"ceres", ImitationOptions::Solver::kCeres},
                                                      {"adam", ImitationOptions::Solver::kAdam}});
       }},
      {"ceres_method",
       [](ImitationOptions& o, const py::handle& v) {
         o.ceres_method = choice<ImitationOptions::CeresMethod>(
             v, "imitate: ceres_method",
             {{"lbfgs_wolfe", ImitationOptions::CeresMethod::kLbfgsWolfe},
              {"steepest_descent_armijo", ImitationOptions::CeresMethod::kSteepestDescentArmijo},
              {"conjugate_gradient_armijo", ImitationOptions::CeresMethod::kConjugateGradientArmijo}});
       }},
      {"objects",
       [](ImitationOptions& o, const py::handle& v) {
         const py::sequence seq = py::reinterpret_borrow<py::sequence>(v);
         if (!py::isinstance<py::sequence>(v) || py::isinstance<py::str>(v) || py::len(seq) != 2) {
           throw py::type_error("imitate: objects: expected two freedoms, one per object");
         }
         o.objects = {freedom_from(seq[0], 0), freedom_from(seq[1], 1)};
       }},
      {"max_iterations", field(&ImitationOptions::max_iterations)},
      {"max_seconds", field(&ImitationOptions::max_seconds)},
      {"adam_translation_rate", field(&ImitationOptions::adam_translation_rate)},
      {"adam_rotation_rate", field(&ImitationOptions::adam_rotation_rate)},
      {"starts", field(&ImitationOptions::starts)},
      {"gradient_kernel",
       [](ImitationOptions& o, const py::handle& v) {
         o.gradient_kernel = choice<GradientKernel>(
             v, "imitate: gradient_kernel",
             {{"inverse_distance", GradientKernel::kInverseDistance}, {"sobel", GradientKernel::kSobel}});
       }},
      {"gradient_kernel_size", field(&ImitationOptions::gradient_kernel_size)},
      {"image_axis_gain", field(&ImitationOptions::image_axis_gain)},
      {"differentiate_normalization", field(&ImitationOptions::differentiate_normalization)},
      {"settle", field(&ImitationOptions::settle)},
      {"precision", [](ImitationOptions& o, const py::handle& v) {
         o.precision = precision_from(py::reinterpret_borrow<py::object>(v));
       }},
      {"reference_turns", field(&ImitationOptions::reference_turns)},
      {"keep_supports", field(&ImitationOptions::keep_supports)},
      {"report_relations", field(&ImitationOptions::report_relations)},
      {"threads", field(&ImitationOptions::threads)},
      {"seed", field(&ImitationOptions::seed)},
      // candidates={...}: the nested struct, by its field names.
      {"candidates.enabled", candidates_field(&ImitationOptions::Candidates::enabled)},
      {"candidates.yaw_steps", candidates_field(&ImitationOptions::Candidates::yaw_steps)},
      {"candidates.flips", candidates_field(&ImitationOptions::Candidates::flips)},
      {"candidates.footprint_grid", candidates_field(&ImitationOptions::Candidates::footprint_grid)},
      {"candidates.directions", candidates_field(&ImitationOptions::Candidates::directions)},
      {"candidates.distances", candidates_field(&ImitationOptions::Candidates::distances)},
      {"candidates.lean_deg", candidates_field(&ImitationOptions::Candidates::lean_deg)},
      {"candidates.lean_in_needs_room", candidates_field(&ImitationOptions::Candidates::lean_in_needs_room)},
      {"candidates.lean_on_needs_room", candidates_field(&ImitationOptions::Candidates::lean_on_needs_room)},
      {"candidates.random", candidates_field(&ImitationOptions::Candidates::random)},
      {"candidates.local_best", candidates_field(&ImitationOptions::Candidates::local_best)},
      {"candidates.first_lean_deg", candidates_field(&ImitationOptions::Candidates::first_lean_deg)},
      {"candidates.local_factors",
       [](ImitationOptions& o, const py::handle& v) {
         o.candidates.local_factors = choice<ImitationOptions::Candidates::Factors>(
             v, "imitate: candidates.local_factors",
             {{"all", ImitationOptions::Candidates::Factors::kAll},
              {"pose", ImitationOptions::Candidates::Factors::kPose}});
       }},
      // feasibility={...}: the nested struct, by its field names.
      {"feasibility.enabled", feasibility_field(&ImitationOptions::Feasibility::enabled)},
      {"feasibility.candidates", feasibility_field(&ImitationOptions::Feasibility::candidates)},
      {"feasibility.drop", feasibility_field(&ImitationOptions::Feasibility::drop)},
      {"feasibility.per_family", feasibility_field(&ImitationOptions::Feasibility::per_family)},
      {"feasibility.stop_early", feasibility_field(&ImitationOptions::Feasibility::stop_early)},
      {"feasibility.relation_check", feasibility_field(&ImitationOptions::Feasibility::relation_check)},
      {"feasibility.fallback_to_feasible", feasibility_field(&ImitationOptions::Feasibility::fallback_to_feasible)},
      {"feasibility.penetration_weight", feasibility_field(&ImitationOptions::Feasibility::penetration_weight)},
      {"feasibility.support_weight", feasibility_field(&ImitationOptions::Feasibility::support_weight)},
      {"feasibility.upright_weight", feasibility_field(&ImitationOptions::Feasibility::upright_weight)},
      {"feasibility.check",
       [](ImitationOptions& o, const py::handle& v) {
         py::object check = py::cast(o.feasibility.check);
         if (py::isinstance<py::dict>(v)) {
           apply_kwargs(check, v.cast<py::dict>(), "imitate: feasibility.check");
           o.feasibility.check = check.cast<FeasibilityOptions>();
         } else {
           o.feasibility.check = v.cast<FeasibilityOptions>();
         }
       }},
  };
  return setters;
}

std::string accepted_names() {
  std::string names;
  for (const auto& s : imitation_setters()) names += (names.empty() ? "" : ", ") + s.first;
  return names;
}

void set_option(ImitationOptions& o, const std::string& name, const py::handle& value) {
  const auto& setters = imitation_setters();
  const auto it = setters.find(name);
  if (it == setters.end()) {
    throw py::type_error("imitate: unknown option '" + name + "'; the options are " + accepted_names() +
                         ", callback");
  }
  try {
    it->second(o, value);
  } catch (const py::cast_error&) {
    throw py::type_error("imitate: option '" + name + "' cannot take " +
                         py::repr(value).cast<std::string>());
  }
}

}  // namespace

ImitationOptions imitation_options(const py::dict& kwargs) {
  ImitationOptions o;
  for (auto item : kwargs) {
    const std::string name = py::str(item.first);
    if ((name == "feasibility" || name == "candidates") && py::isinstance<py::dict>(item.second)) {
      for (auto sub : item.second.cast<py::dict>()) {
        set_option(o, name + "." + py::str(sub.first).cast<std::string>(), sub.second);
      }
    } else {
      set_option(o, name, item.second);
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
      .def_readonly("candidates", &ImitationSummary::candidates)
      .def_readonly("unique_candidates", &ImitationSummary::unique_candidates)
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
    for (const auto& s : imitation_setters()) names.append(s.first);
    names.append("callback");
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
        options.callback = [&callback, &error](const ImitationIteration& it) {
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
      "takes the role of object i of the reference); runs without the GIL. Keyword arguments, named "
      "as the ImitationOptions fields (IMITATION_OPTIONS lists them): solver ('ceres'|'adam'), "
      "ceres_method, objects (two of 'free'|'yaw_only'|'fixed'|'pinned' or {'translate', 'rotation'}), "
      "candidates (a dict: enabled, yaw_steps, flips, footprint_grid, directions, distances, lean_deg, "
      "lean_in_needs_room, lean_on_needs_room, random, local_best, first_lean_deg, local_factors), max_iterations, starts, max_seconds, gradient_kernel, gradient_kernel_size, "
      "image_axis_gain, differentiate_normalization, settle, precision, reference_turns, keep_supports, report_relations, "
      "threads, seed, "
      "feasibility (a dict: enabled, candidates, per_family, drop, stop_early, relation_check, fallback_to_feasible, the weights, "
      "check), callback(iteration) -> true to stop. Returns an ImitationSummary.");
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
