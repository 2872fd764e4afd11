// The relation oracle, plausibility and physical feasibility (relation.hpp,
// feasibility.hpp). Reports are returned as read-only objects with the C++
// field names; relation values as their names ("on_top", ...).
#include <string>

#include "common.hpp"
#include "spatialrel/feasibility.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel::python {

namespace {

template <typename T>
py::tuple pair(const std::array<T, 2>& a) {
  return py::make_tuple(a[0], a[1]);
}

}  // namespace

void bind_relation(py::module_& m) {
  // --------------------------------------------------------------- options
  {
    OptionsClass<SamplingOptions> o(m, "SamplingOptions", "How the oracle models a cloud's sampling and solid.");
    o.def_field("gap_factor", &SamplingOptions::gap_factor)
        .def_field("plane_neighbours", &SamplingOptions::plane_neighbours)
        .def_field("voxel_factor", &SamplingOptions::voxel_factor)
        .def_field("max_voxels_per_axis", &SamplingOptions::max_voxels_per_axis);
  }
  {
    OptionsClass<PlausibilityOptions> o(m, "PlausibilityOptions", "Thresholds of the oracle's plausibility report (m).");
    o.def_field("max_penetration", &PlausibilityOptions::max_penetration)
        .def_field("contact_tolerance", &PlausibilityOptions::contact_tolerance)
        .def_field("min_support_spread", &PlausibilityOptions::min_support_spread)
        .def_field("support_spread_factor", &PlausibilityOptions::support_spread_factor)
        .def_field("com_margin", &PlausibilityOptions::com_margin);
  }
  {
    OptionsClass<RelationOptions> o(m, "RelationOptions", "Thresholds of the relation oracle (docs/oracle.md).");
    o.def_field("contact_distance", &RelationOptions::contact_distance)
        .def_field("ground_tolerance", &RelationOptions::ground_tolerance)
        .def_field("bottom_band", &RelationOptions::bottom_band)
        .def_field("support_radius", &RelationOptions::support_radius)
        .def_field("corner_overhang", &RelationOptions::corner_overhang)
        .def_field("inside_depth", &RelationOptions::inside_depth)
        .def_field("inside_footprint", &RelationOptions::inside_footprint)
        .def_field("inside_support", &RelationOptions::inside_support)
        .def_field("tilt_threshold_deg", &RelationOptions::tilt_threshold_deg)
        .def_field("flat_face_spread", &RelationOptions::flat_face_spread)
        .def_field("isotropy_ratio", &RelationOptions::isotropy_ratio)
        .def_field("adjacency_distance", &RelationOptions::adjacency_distance)
        .def_field("sampling", &RelationOptions::sampling)
        .def_field("plausibility", &RelationOptions::plausibility);
  }
  {
    OptionsClass<FeasibilityOptions> o(m, "FeasibilityOptions",
                                       "Physical feasibility: interpenetration, support, stability and a "
                                       "Bullet simulation (feasibility.hpp).");
    o.def_field("fixed_table", &FeasibilityOptions::fixed_table)
        .def_field("table_z", &FeasibilityOptions::table_z)
        .def_field("stack_com_margin", &FeasibilityOptions::stack_com_margin)
        .def_field("simulate", &FeasibilityOptions::simulate)
        .def_field("simulation_seconds", &FeasibilityOptions::simulation_seconds)
        .def_field("time_step", &FeasibilityOptions::time_step)
        .def_field("max_displacement", &FeasibilityOptions::max_displacement)
        .def_field("max_rotation_deg", &FeasibilityOptions::max_rotation_deg)
        .def_field("friction", &FeasibilityOptions::friction)
        .def_field("rolling_resistance", &FeasibilityOptions::rolling_resistance)
        .def_field("rest_seconds", &FeasibilityOptions::rest_seconds)
        .def_field("rest_speed", &FeasibilityOptions::rest_speed)
        .def_field("rest_angular_speed_deg", &FeasibilityOptions::rest_angular_speed_deg)
        .def_field("max_cells_per_axis", &FeasibilityOptions::max_cells_per_axis)
        .def_field("refine_levels", &FeasibilityOptions::refine_levels)
        .def_field("refine_thickness", &FeasibilityOptions::refine_thickness)
        .def_field("min_half_thickness", &FeasibilityOptions::min_half_thickness)
        .def_field("min_shape_points", &FeasibilityOptions::min_shape_points)
        .def_field("min_thickness", &FeasibilityOptions::min_thickness)
        .def_field("plausibility", &FeasibilityOptions::plausibility)
        .def_field("sampling", &FeasibilityOptions::sampling);
  }

  // --------------------------------------------------------------- reports
  py::class_<PlausibilitySummary>(m, "PlausibilitySummary")
      .def_property_readonly("penetration_depth", [](const PlausibilitySummary& r) { return pair(r.penetration_depth); })
      .def_readonly("interpenetrating", &PlausibilitySummary::interpenetrating)
      .def_property_readonly("floating", [](const PlausibilitySummary& r) { return pair(r.floating); })
      .def_property_readonly("on_edge_or_corner", [](const PlausibilitySummary& r) { return pair(r.on_edge_or_corner); })
      .def_readonly("plausible", &PlausibilitySummary::plausible)
      .def("brief_report", &PlausibilitySummary::BriefReport)
      .def("full_report", &PlausibilitySummary::FullReport)
      .def("__repr__", [](const PlausibilitySummary& r) { return "<PlausibilitySummary: " + r.BriefReport() + ">"; });

  py::class_<ObjectPredicates>(m, "ObjectPredicates")
      .def_readonly("num_points", &ObjectPredicates::num_points)
      .def_readonly("spacing", &ObjectPredicates::spacing)
      .def_readonly("sampling_gap", &ObjectPredicates::sampling_gap)
      .def_readonly("lowest_z", &ObjectPredicates::lowest_z)
      .def_readonly("highest_z", &ObjectPredicates::highest_z)
      .def_readonly("centroid", &ObjectPredicates::centroid)
      .def_readonly("on_ground", &ObjectPredicates::on_ground)
      .def_readonly("tilt_deg", &ObjectPredicates::tilt_deg)
      .def_readonly("isotropic", &ObjectPredicates::isotropic)
      .def_readonly("bottom_spread", &ObjectPredicates::bottom_spread)
      .def_readonly("flat_bottom", &ObjectPredicates::flat_bottom)
      .def_readonly("tilted", &ObjectPredicates::tilted);
  py::class_<PairPredicates>(m, "PairPredicates")
      .def_readonly("supported_share", &PairPredicates::supported_share)
      .def_readonly("footprint_share", &PairPredicates::footprint_share)
      .def_readonly("depth_below_top", &PairPredicates::depth_below_top)
      .def_readonly("rests_on", &PairPredicates::rests_on)
      .def_readonly("inside", &PairPredicates::inside);

  py::class_<RelationSummary>(m, "RelationSummary", "What the oracle sees: the relation, its base and why.")
      .def_property_readonly("relation", [](const RelationSummary& r) { return std::string(relation_name(r.relation)); },
                             "The relation's name: on_top, on_top_corner, inside, inside_inclined, next_to, "
                             "inclined, touching or none.")
      .def_property_readonly("label", [](const RelationSummary& r) { return static_cast<int>(r.relation); },
                             "The relation's integer label (labels.tsv), -1 for none.")
      .def_readonly("base", &RelationSummary::base,
                    "The supporting / containing / leaned-against object (0 or 1), -1 for symmetric relations.")
      .def_readonly("reason", &RelationSummary::reason, "Which rule decided, in words.")
      .def_readonly("ground_z", &RelationSummary::ground_z)
      .def_readonly("min_distance", &RelationSummary::min_distance)
      .def_readonly("surface_gap", &RelationSummary::surface_gap)
      .def_readonly("contact", &RelationSummary::contact)
      .def_property_readonly("objects", [](const RelationSummary& r) { return pair(r.objects); })
      .def_property_readonly("pair", [](const RelationSummary& r) { return pair(r.pair); })
      .def_readonly("plausibility", &RelationSummary::plausibility)
      .def_readonly("options", &RelationSummary::options)
      .def("brief_report", &RelationSummary::BriefReport)
      .def("full_report", &RelationSummary::FullReport)
      .def("__repr__", [](const RelationSummary& r) { return "<RelationSummary: " + r.BriefReport() + ">"; });

  py::class_<FeasibilitySummary>(m, "FeasibilitySummary")
      .def_readonly("feasible", &FeasibilitySummary::feasible)
      .def_readonly("reasons", &FeasibilitySummary::reasons)
      .def_readonly("statics", &FeasibilitySummary::statics)
      .def_readonly("interpenetrating", &FeasibilitySummary::interpenetrating)
      .def_property_readonly("unsupported", [](const FeasibilitySummary& r) { return pair(r.unsupported); })
      .def_readonly("off_table", &FeasibilitySummary::off_table)
      .def_property_readonly("unstable", [](const FeasibilitySummary& r) { return pair(r.unstable); })
      .def_readonly("stack_unstable", &FeasibilitySummary::stack_unstable)
      .def_readonly("stack_com_margin", &FeasibilitySummary::stack_com_margin)
      .def_readonly("ground_z", &FeasibilitySummary::ground_z)
      .def_property_readonly("shape_problem", [](const FeasibilitySummary& r) { return pair(r.shape_problem); })
      .def_readonly("simulated", &FeasibilitySummary::simulated)
      .def_property_readonly("displacement", [](const FeasibilitySummary& r) { return pair(r.displacement); })
      .def_property_readonly("rotation_deg", [](const FeasibilitySummary& r) { return pair(r.rotation_deg); })
      .def_property_readonly("moved", [](const FeasibilitySummary& r) { return pair(r.moved); })
      .def_readonly("simulated_seconds", &FeasibilitySummary::simulated_seconds)
      .def_readonly("options", &FeasibilitySummary::options)
      .def("brief_report", &FeasibilitySummary::BriefReport)
      .def("full_report", &FeasibilitySummary::FullReport)
      .def("__repr__", [](const FeasibilitySummary& r) { return "<FeasibilitySummary: " + r.BriefReport() + ">"; });

  // ------------------------------------------------------------- functions
  py::list names;
  for (int r = 0; r < kNumRelations; ++r) names.append(relation_name(static_cast<Relation>(r)));
  m.attr("RELATION_NAMES") = py::tuple(names);
  m.def(
      "relation_name", [](int label) { return std::string(relation_name(static_cast<Relation>(label))); },
      py::arg("label"), "The name of a relation label (0..6; -1 is 'none').");
  m.def(
      "relation_from_name", [](const std::string& name) { return static_cast<int>(relation_from_name(name)); },
      py::arg("name"), "The label of a relation name; OptionsError for an unknown one.");

  m.def(
      "relation_has_base", [](const std::string& name) { return relation_has_base(relation_from_name(name)); },
      py::arg("relation"), "Whether a relation (by name) has a base object (on_top, inside, ...).");
  m.def(
      "relation_matches",
      [](const std::string& wanted, int wanted_base, const RelationSummary& result) {
        return relation_matches(relation_from_name(wanted), wanted_base, result);
      },
      py::arg("wanted"), py::arg("wanted_base"), py::arg("result"),
      "Whether a RelationSummary shows relation `wanted` (a name) with the same base (for a relation "
      "that has one): the success of an imitation.");
  m.def(
      "judge_relation",
      [](const py::object& scene, const py::object& object1, const py::object& options, const py::kwargs& kwargs) {
        const RelationOptions o = options_from<RelationOptions>(options, kwargs, "judge_relation");
        if (object1.is_none()) {
          const Scene& s = scene.cast<const Scene&>();
          py::gil_scoped_release release;
          return judge_relation(s, o);
        }
        const Eigen::Matrix3Xf a = cloud_from_array(scene, "object0");
        const Eigen::Matrix3Xf b = cloud_from_array(object1, "object1");
        py::gil_scoped_release release;
        return judge_relation(a, b, o);
      },
      py::arg("scene"), py::arg("object1") = py::none(), py::kw_only(), py::arg("options") = py::none(),
      "The relation the oracle sees in a Scene (or between two (N, 3) world-frame arrays): a "
      "RelationSummary with relation, base, reason, brief_report() and full_report(). Keyword "
      "arguments set RelationOptions fields.");
  m.def(
      "assess_feasibility",
      [](const Scene& s, const py::object& options, const py::kwargs& kwargs) {
        const FeasibilityOptions o = options_from<FeasibilityOptions>(options, kwargs, "assess_feasibility");
        py::gil_scoped_release release;
        return assess_feasibility(s, o);
      },
      py::arg("scene"), py::arg("options") = py::none(),
      "Could a robot build the scene and would it stay (statics and a Bullet simulation)? Keyword "
      "arguments set FeasibilityOptions fields.");
}

}  // namespace spatialrel::python
