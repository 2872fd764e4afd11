// spatialrel_relation: names the spatial relation in a scene file.
#include <iostream>
#include <string>

#include "cli.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/relation.hpp"

namespace {

const char* const kUsage = R"(usage: spatialrel_relation SCENE.pcd [options]

Reads a scene file (PCD with fields x y z label; world frame, z up) and prints
the relation between its two objects as the geometric oracle judges it, with
every predicate value and threshold behind the decision (docs/oracle.md).
The first line is "relation: NAME", NAME one of on_top, on_top_corner,
inside, inside_inclined, next_to, inclined, touching, none.

  --brief                 print one line only
  --contact D             contact distance, m (default 0.008)
  --ground-tolerance D    on-the-ground tolerance, m (default 0.006)
  --support-radius D      support radius, m (default 0.006)
  --corner-overhang F     overhang share for "on top at the corner" (default 0.12)
  --tilt DEG              tilt threshold, degrees (default 8)
  --adjacency D           largest gap of "next to", m (default 0.30)
  -h, --help              this text
)";

int judge(spatialrel::cli::Args& args) {
  spatialrel::RelationOptions o;
  const bool brief = args.flag("brief");
  o.contact_distance = args.number_or("contact", o.contact_distance);
  o.ground_tolerance = args.number_or("ground-tolerance", o.ground_tolerance);
  o.support_radius = args.number_or("support-radius", o.support_radius);
  o.corner_overhang = args.number_or("corner-overhang", o.corner_overhang);
  o.tilt_threshold_deg = args.number_or("tilt", o.tilt_threshold_deg);
  o.adjacency_distance = args.number_or("adjacency", o.adjacency_distance);
  const auto files = args.positionals(1, 1);
  std::string why;
  if (!o.IsValid(&why)) throw spatialrel::cli::UsageError(why);
  const spatialrel::Scene scene = spatialrel::load_scene(files[0]);
  const spatialrel::RelationReport report = spatialrel::judge_relation(scene, o);
  if (brief) {
    std::cout << report.BriefReport() << "\n";
  } else {
    std::cout << report.FullReport();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return spatialrel::cli::run(argc, argv, kUsage, judge); }
