// spatialrel_relation: names the spatial relation in a scene file.
#include <iostream>
#include <string>

#include "cli.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/feasibility.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/relation.hpp"

namespace {

const char* const kDescription = R"(Reads a scene file (PCD with fields x y z label; world frame, z up) and prints
the relation between its two objects as the geometric oracle judges it, with
every predicate value and threshold behind the decision, then the physical
plausibility report (interpenetration, floating, resting on an edge or a
corner; docs/oracle.md). The first line is "relation: NAME", NAME one of
on_top, on_top_corner, inside, inside_inclined, next_to, inclined, touching,
none; with --brief it is "NAME (base: object K): REASON" (the base only for
the relations that have one), and the second line is the plausibility
verdict. Sampling allowances follow each cloud's measured spacing; the
distances of the options are geometric. With --feasibility it also judges
physical feasibility by the definition the generator, the imitator and the
imitation benchmark share (assess_feasibility: interpenetration, support,
static stability and a 2 s Bullet simulation; docs/method.md §12),
printed last as "feasibility: feasible" or "feasibility: infeasible: REASONS".)";

}  // namespace

int main(int argc, char** argv) {
  namespace cli = spatialrel::cli;
  cli::App app("spatialrel_relation", "SCENE.pcd [options]", kDescription);
  std::string scene_path;
  bool brief = false;
  spatialrel::RelationOptions o;
  app.add_option("SCENE.pcd", scene_path, "scene file")->required();
  app.add_flag("--brief", brief, "print two lines only: the relation and the plausibility (three with --feasibility)");
  bool feasibility = false;
  app.add_flag("--feasibility", feasibility, "also judge physical feasibility (assess_feasibility)");
  app.add_option("--contact", o.contact_distance, "largest gap between touching surfaces, m")->type_name("D");
  app.add_option("--ground-tolerance", o.ground_tolerance, "on-the-ground tolerance beyond the spacing, m")
      ->type_name("D");
  app.add_option("--support-radius", o.support_radius, "largest distance of a supported point, m")
      ->type_name("D");
  app.add_option("--corner-overhang", o.corner_overhang,
                 "overhang share for \"on top at the corner\"")->type_name("F");
  app.add_option("--tilt", o.tilt_threshold_deg, "tilt threshold, degrees")->type_name("DEG");
  app.add_option("--adjacency", o.adjacency_distance, "largest gap of \"next to\", m")->type_name("D");
  app.add_option("--max-penetration", o.plausibility.max_penetration,
                 "deeper is interpenetration (and never \"inside\"), m")->type_name("D");
  std::string units = "m";
  app.add_option("--units", units, "unit of the scene file's coordinates (converted to metres)")
      ->check(CLI::IsMember({"m", "cm", "mm"}))
      ->capture_default_str();
  return cli::run(app, argc, argv, [&] {
    std::string why;
    if (!o.IsValid(&why)) throw cli::UsageError(why);
    const spatialrel::LengthUnit unit = spatialrel::length_unit_from_name(units);  // checked by the parser
    const spatialrel::Scene scene = spatialrel::load_scene(scene_path, unit);
    const spatialrel::RelationSummary report = spatialrel::judge_relation(scene, o);
    if (brief) {
      std::cout << report.BriefReport() << "\n" << report.plausibility.BriefReport() << "\n";
    } else {
      std::cout << report.FullReport();
    }
    if (feasibility) {
      const spatialrel::FeasibilitySummary f = spatialrel::assess_feasibility(scene);
      if (brief) {
        std::cout << "feasibility: " << f.BriefReport() << "\n";
      } else {
        std::cout << "feasibility: " << f.FullReport();
      }
    }
    return 0;
  });
}
