// spatialrel_synth: writes the procedural household-scene dataset.
#include <algorithm>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "camera_flags.hpp"
#include "cli.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/synth.hpp"

namespace {

const char* const kDescription = R"(Writes a dataset of two-object household scenes in the layout of the Freiburg
Spatial Relations dataset (objects/, labels.tsv, scenes.txt,
cross_validation_splits/), plus cross_validation_splits_object_disjoint/
(test scenes use only objects never seen in training), label_names.txt and
examples/<class>.pcd (one scene file per class). The same options always
give byte-identical files from the same build. See docs/dataset.md.

The objects are a fixed catalogue of kitchen objects, --random-objects new
ones of the same kinds, or --objects: your own mesh files in any
orientation and unit, scaled to --fit (or kept at their size with --units),
stood on their steadiest rest found by dropping them onto the table in the
rigid-body simulation, and described by facts read from their geometry
(container, flat top, round, elongated). The scenes are spread over the
classes those objects can show; the classes they cannot are left out,
listed with the reason and recorded in objects_info.json. Exit status 1
when a file cannot be read or fewer than two classes can be made.

--views also renders every scene as one depth camera sees it (a camera
over the table at the --view-distance, --view-elevation and --view-azimuth
drawn per scene from --view-seed; both objects and the table occlude; the
sensor's noise) and writes the objects' visible points to views/SCENE.pcd
(x y z label, the scene's frame, VIEWPOINT the camera's pose) with the
index views.tsv, beside the complete scenes. A scene in which an object
shows fewer than --view-min-points points is seen by another camera, up to
--view-draws; after that it is left out of the views and counted.
--views-only adds the views to the dataset already in --out (any dataset
in the Freiburg layout).)";

}  // namespace

int main(int argc, char** argv) {
  namespace cli = spatialrel::cli;
  cli::App app("spatialrel_synth", "--out DIR [options]", kDescription);
  std::string out;
  bool no_examples = false;
  spatialrel::SynthOptions o;
  app.add_option("--out", out, "output folder (created if missing)")->required()->type_name("DIR");
  app.add_option("--seed", o.seed, "random seed")->check(cli::kNonNegative)->type_name("S");
  app.add_option("--scenes", o.num_scenes, "number of scenes, balanced over the 7 classes")
      ->type_name("N");
  app.add_option("--splits", o.num_splits, "cross-validation splits of each kind")->type_name("K");
  app.add_option("--test-share", o.test_share, "share of each class in a random split's test set")
      ->type_name("F");
  app.add_option("--held-out", o.held_out_object_share,
                 "share of each object family held out in an object-disjoint split")
      ->type_name("F");
  app.add_option("--min-class-test", o.min_object_disjoint_test_scenes,
                 "test scenes of every class an object-disjoint split should hold (held-out "
                 "objects are drawn again until it does; 0: the first draw)")
      ->type_name("N");
  app.add_option("--spacing", o.point_spacing,
                 "finest point spacing of the object clouds, m (coarser where an object would "
                 "exceed --max-points)")
      ->type_name("S");
  app.add_option("--max-points", o.max_points_per_object, "point budget per object")->type_name("N");
  app.add_option("--random-objects", o.random_objects,
                 "objects of the seven families with random parameters instead of the fixed "
                 "catalogue of 28 (0: the catalogue)")
      ->type_name("N");
  std::vector<std::string> object_dirs;
  app.add_option("--objects", object_dirs,
                 "folder of mesh files (.obj .stl .ply .off .dae .gltf .glb; searched recursively) to "
                 "use instead of the catalogue; repeatable. Point clouds are skipped with a warning")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->type_name("DIR");
  auto* fit = app.add_option("--fit", o.object_fit, "--objects are scaled so that their largest side is this (m)")
                  ->check(cli::kPositive)
                  ->type_name("M");
  app.add_option("--units", o.object_units,
                 "keep the --objects' sizes, reading the files in this many metres per unit (0.001: "
                 "millimetres); a mesh then outside 0.01-2 m is an error naming the file")
      ->check(cli::kPositive)
      ->excludes(fit)
      ->type_name("M");
  app.add_flag("--fresh-objects", o.fresh_objects,
               "every scene draws two new random objects (of --random-objects' kinds, from "
               "--object-seed): two objects per scene, every split object-disjoint");
  app.add_option("--object-seed", o.random_object_seed, "random seed of --random-objects and --fresh-objects")
      ->check(cli::kNonNegative)
      ->type_name("S");
  app.add_option("--groups", o.group_share,
                 "share of the blocks of seven scenes that show one pair of objects in every class "
                 "it can (same-object contrasts for training)")
      ->type_name("F");
  app.add_flag("--no-examples", no_examples, "do not write examples/");
  std::string feasibility = "off";
  app.add_option("--feasibility", feasibility,
                 "judge each scene by assess_feasibility (docs/method.md §12): off, report (count the "
                 "feasible ones), require (reject infeasible placements)")
      ->check(CLI::IsMember({"off", "report", "require"}))
      ->capture_default_str()
      ->type_name("off|report|require");
  bool views = false, views_only = false;
  std::uint64_t view_seed = 1;
  cli::CameraFlags camera;
  auto* views_flag = app.add_flag("--views", views, "also write each scene's depth-camera view (views/, views.tsv)");
  app.add_flag("--views-only", views_only, "only write the views of the dataset already in --out")
      ->excludes(views_flag);
  app.add_option("--view-seed", view_seed, "seed of the cameras (scene i's from this seed and i)")
      ->check(cli::kNonNegative)
      ->type_name("S");
  camera.add_to(app, true);
  return cli::run(app, argc, argv, [&] {
    spatialrel::DatasetViewOptions view_options;
    const bool any_views = views || views_only;
    const std::vector<CLI::Option*> options = app.get_options();
    const bool camera_given = std::any_of(options.begin(), options.end(), [](const CLI::Option* opt) {
      const std::vector<std::string>& names = opt->get_lnames();
      return !names.empty() && names[0].rfind("view-", 0) == 0 && opt->count() > 0;
    });
    if (camera_given && !any_views) throw cli::UsageError("the --view-* flags need --views or --views-only");
    if (any_views) {
      view_options.view = camera.options();
      view_options.seed = view_seed;
    }
    if (views_only) {
      const spatialrel::DatasetViewSummary v = spatialrel::write_dataset_views(out, view_options);
      std::cout << "wrote the views of " << out << ": " << v.BriefReport() << "\n";
      return 0;
    }
    o.write_examples = !no_examples;
    using F = spatialrel::SynthOptions::FeasibilityCheck;
    o.feasibility = feasibility == "require" ? F::kRequire : feasibility == "report" ? F::kReport : F::kOff;
    o.object_dirs = object_dirs;
    if (!object_dirs.empty() && o.random_objects != 0) {
      throw cli::UsageError("--objects and --random-objects exclude each other");
    }
    std::string why;
    if (!o.IsValid(&why)) throw cli::UsageError(why);
    if (!object_dirs.empty()) std::cout << "reading the objects and placing scenes...\n" << std::flush;
    const spatialrel::SynthSummary summary = spatialrel::generate_dataset(out, o);
    for (const std::string& w : summary.warnings) std::cerr << "warning: " << w << "\n";
    std::cout << "wrote " << out << ": " << summary.BriefReport() << "\n";
    if (!object_dirs.empty()) {
      std::cout << "read " << summary.num_objects << " objects and found their rests in "
                << summary.rest_search_seconds << " s:\n";
    }
    for (const std::string& line : summary.object_rests) std::cout << "  " << line << "\n";
    if (!summary.impossible_classes.empty()) {
      std::cout << "classes left out (" << summary.impossible_classes.size() << "):\n";
      for (const std::string& c : summary.impossible_classes) std::cout << "  " << c << "\n";
    }
    if (views) {
      const spatialrel::DatasetViewSummary v = spatialrel::write_dataset_views(out, view_options);
      std::cout << "wrote the views: " << v.BriefReport() << "\n";
    }
    return 0;
  });
}
