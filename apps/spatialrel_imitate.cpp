// spatialrel_imitate: imitates the spatial relation of a reference scene with
// the two objects of a test scene by optimising their poses through the
// learned metric (paper Sec. IV-B, V-B, Fig. 7; docs/method.md §10, §11), and writes what a
// robot or a person needs to act on it and to judge it.
//
// Everything is computed before the first output file is written, and the
// files are written under temporary names and renamed together at the end,
// so a failed run leaves no output folder and no half-written file.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>

#include "cli.hpp"
#include "core/atomic_file.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/feasibility.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/imitation_io.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/perception.hpp"
#include "spatialrel/projection.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/visualize.hpp"

namespace {

namespace fs = std::filesystem;

const char* const kSynopsis = "REF.pcd TEST.pcd [--model FILE] [-o OUTDIR] [options]";

const char* const kDescription = R"(Imitates the spatial relation of the reference scene REF.pcd with the two
objects of the test scene TEST.pcd: their poses are optimised so that the
learned metric finds the test scene as close as possible to the reference
(object i of the test scene takes the role of object i of the reference).
Scene files are PCDs with fields x y z label (labels 0 and 1), in metres
unless --units says otherwise. The metric is
the bundled model ()" SPATIALREL_BUNDLED_MODEL R"( from this
program's folder) unless --model names another.

Writes to OUTDIR (created only when the imitation succeeded):
  result.pcd      the test scene in its optimised poses
  poses.json      initial and final pose of each object (translation, and
                  quaternion in (w, x, y, z) order), the rigid motion from one
                  to the other (p_final = R p_initial + t), the distances, the
                  relations the oracle sees (reporting only: the metric and
                  the physics choose the result), the settled candidates
                  and the options
  distances.csv   iteration,distance of the kept result's way: its candidate,
                  the solver's iterates, the settled and the final scene
  timeline.png    the reference | the test scene | steps of the kept start |
                  the result, three views each, object 0 red, object 1
                  green, with their distances
and prints the relation the oracle sees in the reference, in the test scene
and in the result. A progress line goes to stderr.

Both scenes are thinned by a voxel grid (--voxel) before anything is
projected or simulated: the metric's 64 px views resolve no finer, and the
time then does not grow with the density of the clouds.

With --complete-views the scenes are one depth camera's views (what
spatialrel_segment writes: the table at z = 0, the camera's pose in the PCD
VIEWPOINT): each object's unseen part is completed before the imitation -
the camera's shadow below its seen surface, down to the table
(complete_scene_views in perception.hpp) - keeping each object's frame, so
the motions move the real objects. result.pcd and timeline.png show the
completed shapes. A reference without a VIEWPOINT is taken as complete.)";

const char* const kFooter = R"(--json prints, instead of the text summary, one JSON object on stdout: the
content of poses.json ("reference", "test", "model", "relations" {"reference",
"before", "after" each {"relation", "base"}, "match"}, "initial_distance",
"final_distance", "termination", "message", "seconds", "cost_evaluations",
"gradient_evaluations", "placements_ranked", "placements_distinct", "filters", "chosen",
"selection", "oracle_assisted", "notes", "feasibility" {"feasible",
"simulated", "reasons"}, "objects" [{"name", "initial", "final", "motion"}],
"best_start" (an index into "starts"; -1 when an unrefined candidate won),
"starts", "settled", "distances", "units", "options" - every setting, nested
by stage as imitation_option_table() lists them) and "files" (the paths
written). "relations" "match" is the imitation's success: the same relation
and, where the relation has one, the same base object.

Exit status: 0 success, 1 error (one line on stderr naming the file and the
problem), 2 usage error.

Example:
  spatialrel_imitate can_in_bowl.pcd tray_and_box.pcd -o imitation
  spatialrel_imitate ref.pcd scan_in_mm.pcd --units mm
  spatialrel_imitate --repeat imitation/poses.json -o again
)";

// How many steps of the kept start's trajectory the timeline shows between
// the reference and the result (evenly spaced, the start included).
constexpr int kTimelineSteps = 4;

struct Flags {
  std::string reference;
  std::string test;
  std::string model;  // empty: the bundled model
  std::string output = "imitation-output";
  std::string options_file;  // --options
  std::string repeat;        // --repeat
  std::string solver = "ceres";
  std::string ceres_method = "lbfgs";
  std::string kernel = "5";
  std::string precision = spatialrel::to_string(spatialrel::kDefaultPrecision);
  bool pin_object0 = false;
  bool yaw_only = false;
  bool no_contact = false;
  bool any_supports = false;
  bool no_candidates = false;
  bool relation_check = false;
  bool settle_all = false;
  std::string units = "m";
  bool constant_normalization = false;
  bool json = false;
  // --complete-views: complete the scenes as one camera's views.
  bool complete_views = false;
  std::string completion = "columns";
  double table_z = 0.0;
  double voxel = 0.003;
  // on: the feasibility terms in the ranking and the settling (Ranking::
  // feasibility_terms, Settling::enabled); the default is the library's.
  std::string feasible = spatialrel::ImitationOptions().settling.enabled ? "on" : "off";
  // With --relation-check, when no settled result is feasible and shows the relation.
  std::string fallback = spatialrel::ImitationOptions().selection.fallback_to_feasible ? "feasible" : "best";
  spatialrel::ImitationOptions options;  // the numeric flags bind to it directly
};

void declare(spatialrel::cli::App& app, Flags& f) {
  using spatialrel::cli::kNonNegative;
  using spatialrel::cli::kPositive;
  app.footer(kFooter);
  // Files are not checked here: a missing or bad file is an error of the
  // input (exit 1, reported by the library with the file), not of usage.
  app.add_option("REF.pcd", f.reference, "reference scene (not with --repeat)");
  app.add_option("TEST.pcd", f.test, "test scene, whose objects move (not with --repeat)");
  app.add_option("--model", f.model, "model file (default: the bundled one)")->type_name("FILE");
  app.add_option("-o,--output", f.output, "output folder")->type_name("OUTDIR");
  app.add_option("--options", f.options_file,
                 "the imitator's settings from a JSON file: a poses.json (its \"options\") or an object of "
                 "the same form; flags given as well override it")
      ->type_name("FILE");
  app.add_option("--repeat", f.repeat,
                 "repeat the run a poses.json records: its scenes, model, unit and settings (flags given "
                 "as well override them)")
      ->type_name("POSES.json");
  app.add_option("--solver", f.solver, "ceres (L-BFGS) or adam (the paper's)")
      ->type_name("NAME")
      ->check(CLI::IsMember({"ceres", "adam"}));
  app.add_option("--ceres-method", f.ceres_method, "lbfgs (Wolfe), steepest or ncg (Armijo)")
      ->type_name("NAME")
      ->check(CLI::IsMember({"lbfgs", "steepest", "ncg"}));
  app.add_option("--iterations", f.options.refinement.max_iterations, "solver iterations per start")
      ->type_name("N")
      ->check(kNonNegative);
  app.add_option("--starts", f.options.refinement.starts, "best candidates refined (with --iterations > 0)")
      ->type_name("N")
      ->check(kPositive);
  app.add_option("--time-limit", f.options.execution.max_seconds, "wall-time limit, 0: none")
      ->type_name("S")
      ->check(kNonNegative);
  app.add_flag("--no-candidates", f.no_candidates,
               "only the test scene as given, no candidate placements (the paper's setting; use "
               "with --iterations)");
  app.add_option("--units", f.units, "unit of both scene files' coordinates (converted to metres)")
      ->check(CLI::IsMember({"m", "cm", "mm"}))
      ->capture_default_str();
  app.add_flag("--relation-check", f.relation_check,
               "with --feasible on: keep only results in which the relation oracle names the "
               "reference's relation (the oracle then takes part in the choice; off by default)");
  app.add_flag("--pin-object0", f.pin_object0, "object 0 neither translates nor rotates");
  app.add_flag("--yaw-only", f.yaw_only, "rotations about the vertical only");
  app.add_flag("--any-supports", f.any_supports,
               "try every kind of placement, not only those that keep what rests on what in the "
               "reference (object i over the other where it rests on it there; beside or leaning "
               "where both stand on the table)");
  app.add_flag("--no-contact", f.no_contact, "skip the contact stage on refined results");
  app.add_flag("--settle-all", f.settle_all,
               "with --feasible on: settle all the best results in the physics, not only until a "
               "feasible one is the closest");
  app.add_option("--feasible", f.feasible,
                 "on: feasibility terms in the ranking and the cost, the best results settled in the "
                 "physics and the closest feasible one kept; off: the metric's best placement as it is")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--fallback", f.fallback,
                 "with --relation-check, when no settled result is both feasible and shows the "
                 "reference's relation: feasible keeps the closest feasible one, best the metric's "
                 "best as it is")
      ->check(CLI::IsMember({"feasible", "best"}))
      ->capture_default_str();
  app.add_option("--gain", f.options.refinement.image_axis_gain, "image-axis gain of the backward pass")
      ->type_name("G")
      ->check(kPositive);
  app.add_option("--kernel", f.kernel, "image-axis kernel: 3, 5, 7, ... or sobel")->type_name("K");
  app.add_flag("--constant-normalization", f.constant_normalization,
               "scene scale and centre constant in the gradient");
  app.add_option("--precision", f.precision,
                 "arithmetic of the network: fp32, or bf16 on the CPU's AMX tiles (fp32 where "
                 "the CPU has none)")
      ->check(CLI::IsMember({"fp32", "bf16"}).description(""))
      ->type_name("fp32|bf16");
  app.add_option("--threads", f.options.execution.threads, "threads, 0: the OpenMP default")
      ->type_name("N")
      ->check(kNonNegative);
  app.add_option("--seed", f.options.execution.seed, "random seed")->type_name("S")->check(kNonNegative);
  app.add_option("--reference-turns", f.options.ranking.reference_turns,
                 "the distance is the mean over the reference turned this many times about the vertical")
      ->type_name("N")
      ->check(CLI::Range(1, 36))
      ->capture_default_str();
  app.add_flag("--json", f.json, "the summary as JSON on stdout, nothing else");
  app.add_flag("--complete-views", f.complete_views,
               "the scenes are one camera's views (the camera's pose in each PCD's VIEWPOINT, as "
               "spatialrel_segment writes it): complete each object's unseen part, down to the table, "
               "before the imitation");
  app.add_option("--completion", f.completion,
                 "with --complete-views: columns (the camera's shadow down to the table) or revolve "
                 "(also a solid of revolution where the view fits one)")
      ->check(CLI::IsMember({"columns", "revolve"}))
      ->capture_default_str();
  app.add_option("--table-z", f.table_z,
                 "with --complete-views: the table's height in the scenes' frame (spatialrel_segment's: 0)")
      ->type_name("Z")
      ->capture_default_str();
  app.add_option("--voxel", f.voxel,
                 "thin both scenes by a voxel grid of this side (m) before the imitation; 0: off")
      ->type_name("S")
      ->check(CLI::Range(0.0, 0.05))
      ->capture_default_str();
}

// --complete-views: the scene of `path` completed as the view its VIEWPOINT
// records. Without a recorded camera the test scene is an error and the
// reference is used as it is (a complete scene).
spatialrel::Scene completed_view(const Flags& f, const std::string& path, const spatialrel::Scene& scene,
                                 bool required) {
  using namespace spatialrel;
  CameraOptions camera;
  camera.use_pose = true;
  if (!read_scene_viewpoint(path, &camera.world_T_camera)) {
    if (!required) return scene;
    throw DataError(path, "--complete-views needs the camera's pose, and the file's VIEWPOINT is the PCD "
                          "default (none recorded); spatialrel_segment writes it");
  }
  CompletionOptions options;
  options.method = completion_method_from_name(f.completion);
  return complete_scene_views(scene, camera, f.table_z, options, path);
}

// --kernel: an odd size of the inverse-distance kernel, or "sobel".
void apply_kernel(const std::string& kernel, spatialrel::ImitationOptions::Refinement* r) {
  if (kernel == "sobel") {
    r->gradient_kernel = spatialrel::GradientKernel::kSobel;
    r->gradient_kernel_size = 3;
    return;
  }
  r->gradient_kernel = spatialrel::GradientKernel::kInverseDistance;
  std::size_t used = 0;
  try {
    r->gradient_kernel_size = std::stoi(kernel, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != kernel.size())
    throw spatialrel::cli::UsageError("--kernel: '" + kernel + "' is neither an odd size nor 'sobel'");
}

// The settings: the library's defaults, or those of --options / --repeat,
// then every flag given on the command line (the table of
// imitation_option_table() names the setting of each flag).
spatialrel::ImitationOptions imitation_options(const Flags& f, const CLI::App& app,
                                               const spatialrel::ImitationOptions& base) {
  using spatialrel::ImitationOptions;
  using spatialrel::ObjectFreedom;
  using Refinement = ImitationOptions::Refinement;
  auto given = [&](const char* flag) { return app.count(flag) > 0; };
  ImitationOptions o = base;
  if (given("--solver")) o.refinement.solver = f.solver == "adam" ? Refinement::Solver::kAdam : Refinement::Solver::kCeres;
  if (given("--ceres-method"))
    o.refinement.ceres_method = f.ceres_method == "steepest" ? Refinement::CeresMethod::kSteepestDescentArmijo
                                : f.ceres_method == "ncg"    ? Refinement::CeresMethod::kConjugateGradientArmijo
                                                             : Refinement::CeresMethod::kLbfgsWolfe;
  if (given("--iterations")) o.refinement.max_iterations = f.options.refinement.max_iterations;
  if (given("--starts")) o.refinement.starts = f.options.refinement.starts;
  if (given("--time-limit")) o.execution.max_seconds = f.options.execution.max_seconds;
  if (given("--no-candidates")) o.candidates.enabled = false;
  if (given("--relation-check")) o.selection.relation_check = true;
  if (given("--settle-all")) o.settling.stop_early = false;
  if (given("--precision")) spatialrel::parse_precision(f.precision, &o.execution.precision);  // checked by the parser
  if (given("--feasible")) o.ranking.feasibility_terms = o.settling.enabled = f.feasible == "on";
  if (given("--fallback")) o.selection.fallback_to_feasible = f.fallback == "feasible";
  if (given("--kernel")) apply_kernel(f.kernel, &o.refinement);
  if (given("--gain")) o.refinement.image_axis_gain = f.options.refinement.image_axis_gain;
  if (given("--constant-normalization")) o.refinement.differentiate_normalization = false;
  if (given("--threads")) o.execution.threads = f.options.execution.threads;
  if (given("--seed")) o.execution.seed = f.options.execution.seed;
  if (given("--reference-turns")) o.ranking.reference_turns = f.options.ranking.reference_turns;
  if (given("--yaw-only"))
    for (ObjectFreedom& freedom : o.objects) freedom.rotation = ObjectFreedom::Rotation::kYawOnly;
  if (given("--pin-object0")) o.objects[0] = {false, ObjectFreedom::Rotation::kFixed};
  if (given("--no-contact")) o.refinement.contact = false;
  if (given("--any-supports")) o.filters.keep_supports = false;
  std::string why;
  if (!o.IsValid(&why)) throw spatialrel::cli::UsageError(why);
  return o;
}

// --------------------------------------------------------------- the model

// What imitate() needs of a model beyond a valid file, checked here so that
// the message names the file.
void check_model_fits(const std::string& path, const spatialrel::ModelFile& model) {
  const spatialrel::NetworkArchitecture& a = model.network.architecture();
  if (a.views != spatialrel::Projection::kViews || a.channels_per_view != 2) {
    throw spatialrel::DataError(
        path, "the model's network takes " + std::to_string(a.views) + " views of " +
                  std::to_string(a.channels_per_view) +
                  " channels; a scene projects to 3 views of 2 channels (one per object)");
  }
  if (model.projection.resolution != a.resolution) {
    throw spatialrel::DataError(path, "the model's projection is " +
                                          std::to_string(model.projection.resolution) +
                                          " px but its network takes " +
                                          std::to_string(a.resolution) + " px");
  }
  // Imitation divides distances by the moving mean of training distances;
  // a model that never saw a training step has none, and its distances say
  // nothing about relations.
  if (model.network.distance_mean_updates() == 0) {
    throw spatialrel::DataError(path, "the model was never trained (it has no moving mean of "
                                      "training distances); imitation needs a trained metric");
  }
}

// ----------------------------------------------------------------- outputs

// Fails early - before minutes of optimisation - when the output folder can
// never be made: a file in its place or an unwritable parent.
void check_output_folder(const std::string& dir) {
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec);
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) throw spatialrel::IoError(dir, "exists and is not a folder");
    if (::access(p.c_str(), W_OK) != 0) throw spatialrel::IoError(dir, "the output folder is not writable");
    return;
  }
  while (!p.empty() && !fs::exists(p, ec) && p != p.root_path()) p = p.parent_path();
  if (!fs::is_directory(p, ec) || ::access(p.c_str(), W_OK) != 0) {
    throw spatialrel::IoError(dir, "cannot create the output folder (" + p.string() +
                                       " is not a writable folder)");
  }
}

std::string distances_csv(const spatialrel::ImitationSummary& s) {
  std::ostringstream csv;
  // Every digit, so that a script reads back exactly the distances reported.
  csv << std::setprecision(17) << "iteration,distance\n";
  for (std::size_t k = 0; k < s.distances.size(); ++k) csv << k << "," << s.distances[k] << "\n";
  return csv.str();
}

std::string distance_caption(double d) {
  std::ostringstream c;
  c << "d = " << std::fixed << std::setprecision(3) << d;
  return c.str();
}

// The reference | the test scene as given, unless the kept result's way
// begins there | up to kTimelineSteps entries of that way (its candidate,
// the solver's iterates, the settled scene), evenly spaced from its start |
// the result. The way's last entry is the result itself, so the steps come
// from the others.
std::vector<spatialrel::TimelinePanel> timeline_panels(const spatialrel::ModelFile& model,
                                                       const spatialrel::Scene& reference,
                                                       const spatialrel::Scene& test,
                                                       const spatialrel::ImitationSummary& s) {
  const spatialrel::Projector projector(model.projection);  // what the network saw
  auto project = [&](const std::array<spatialrel::Pose, 2>& poses) {
    spatialrel::Scene scene = test;
    scene.poses = poses;
    std::vector<float> v(projector.image_size());
    projector.project_images(scene, v.data());
    return v;
  };
  std::vector<spatialrel::TimelinePanel> panels;
  {
    std::vector<float> v(projector.image_size());
    projector.project_images(reference, v.data());
    panels.push_back({"reference", distance_caption(0.0), std::move(v)});
  }
  const int steps = static_cast<int>(s.trajectory.size()) - 1;
  if (steps <= 0 || !spatialrel::same_poses(s.trajectory.front(), s.initial_poses)) {
    panels.push_back({"test as given", distance_caption(s.initial_distance), project(s.initial_poses)});
  }
  std::vector<int> picked;
  for (int k = 0; k < kTimelineSteps && steps > 0; ++k) {
    const int index = steps <= kTimelineSteps
                          ? k
                          : static_cast<int>(std::lround(double(k) * (steps - 1) / (kTimelineSteps - 1)));
    if (index >= steps) break;
    if (picked.empty() || picked.back() != index) picked.push_back(index);
  }
  for (int index : picked) {
    panels.push_back({index == 0 ? "start: " + s.chosen : "step " + std::to_string(index),
                      distance_caption(s.distances[static_cast<std::size_t>(index)]),
                      project(s.trajectory[static_cast<std::size_t>(index)])});
  }
  panels.push_back({"result", distance_caption(s.final_distance), project(s.result.poses)});
  return panels;
}

std::string relation_line(const std::string& what, const std::string& file,
                          const spatialrel::RelationSummary& r) {
  return what + file + ": " + r.BriefReport() + "\n";
}

// ------------------------------------------------------------------- main

// What a run reads: the scenes, the model, the unit and the settings - from
// the command line, or from the record that --repeat names.
struct Inputs {
  std::string reference, test, model;
  spatialrel::LengthUnit unit = spatialrel::LengthUnit::kMetre;
  spatialrel::ImitationOptions options;
};

Inputs inputs_of(const Flags& f, const CLI::App& app) {
  using namespace spatialrel;
  Inputs in;
  ImitationOptions base;
  if (!f.repeat.empty()) {
    if (!f.reference.empty() || !f.test.empty())
      throw cli::UsageError("--repeat takes the scenes from the record; give no REF.pcd or TEST.pcd");
    const ImitationRecord record = read_imitation_poses(f.repeat);
    in.reference = record.reference_file;
    in.test = record.test_file;
    in.model = record.model_file;
    in.unit = record.units;
    base = record.options;
  } else if (f.reference.empty() || f.test.empty()) {
    throw cli::UsageError("REF.pcd and TEST.pcd are required (or --repeat POSES.json)");
  }
  if (!f.options_file.empty()) base = read_imitation_options(f.options_file, base);
  if (!f.reference.empty()) in.reference = f.reference, in.test = f.test;
  if (!f.model.empty() || in.model.empty()) in.model = f.model.empty() ? cli::bundled_model_path() : f.model;
  if (app.count("--units") > 0 || f.repeat.empty()) in.unit = length_unit_from_name(f.units);  // checked by the parser
  in.options = imitation_options(f, app, base);
  return in;
}

int imitate_tool(const Flags& f, const CLI::App& app) {
  using namespace spatialrel;
  const Inputs in = inputs_of(f, app);
  ImitationOptions options = in.options;
  check_output_folder(f.output);

  const ModelFile model = load_model(in.model);
  check_model_fits(in.model, model);
  Scene reference = load_scene(in.reference, in.unit);
  Scene test = load_scene(in.test, in.unit);
  if (f.complete_views) {
    if (in.unit != LengthUnit::kMetre) throw cli::UsageError("--complete-views reads scenes in metres (--units m)");
    reference = completed_view(f, in.reference, reference, false);
    test = completed_view(f, in.test, test, true);
  }
  // What the imitator projects and simulates; the result is written with
  // the scene's own points in the poses found.
  const Scene reference_used = f.voxel > 0.0 ? thin_scene(reference, f.voxel) : reference;
  const Scene test_used = f.voxel > 0.0 ? thin_scene(test, f.voxel) : test;

  // The oracle's verdict on the test scene as given; the summary holds its
  // verdicts on the reference and on the result (report_relations is on).
  ImitationRun run{in.reference, in.test, in.model, in.unit, {}, judge_relation(test), std::nullopt};

  // One progress line: start, iteration, the current and the best distance.
  const int starts = options.refinement.starts;
  const long per_start = static_cast<long>(options.refinement.max_iterations) + 1;
  cli::ProgressBar progress("imitate", per_start * starts);
  double best = std::numeric_limits<double>::infinity();
  options.execution.callback = [&](const ImitationIteration& it) {
    best = std::min(best, it.distance);
    std::ostringstream status;
    status << "start " << it.start + 1 << "/" << starts << ", iteration " << it.iteration
           << ", d " << std::fixed << std::setprecision(3) << it.distance << " (best " << best << ")";
    progress.update(std::min(per_start * starts,
                             it.start * per_start + std::min<long>(it.iteration, per_start - 1) + 1),
                    status.str());
    return CallbackResult::kContinue;
  };
  ImitationSummary summary = imitate(model, reference_used, test_used, options);
  summary.result.objects = test.objects;
  progress.finish(distance_caption(summary.final_distance));
  // The verdict with or without --feasible: the library's definition on the
  // imitator's table (the test scene's lowest point).
  FeasibilitySummary feasibility = summary.feasibility;
  if (!summary.feasibility_checked) {
    feasibility = assess_feasibility(summary.result, imitation_check(test));
    run.result_feasibility = feasibility;
  }
  run.options = options;

  // Everything that can fail without touching the disk comes first.
  const std::vector<TimelinePanel> panels = timeline_panels(model, reference, test, summary);
  const ImitationRecord record = imitation_record(summary, run);
  const std::string poses_json = imitation_record_json(record);
  const std::string csv = distances_csv(summary);
  FigureOptions figure;
  figure.pixel_scale = std::clamp(static_cast<int>(std::lround(192.0 / model.projection.resolution)), 1, 16);

  core::AtomicFileSet outputs(f.output);
  save_scene(outputs.stage("result.pcd"), summary.result);
  outputs.write("poses.json", poses_json);
  outputs.write("distances.csv", csv);
  write_timeline_png(outputs.stage("timeline.png"), model.projection.resolution, panels, figure);
  outputs.commit();
  const std::vector<std::string> files = outputs.paths();

  if (f.json) {
    std::cout << imitation_record_json(record, {{"result", files[0]},
                                                {"poses", files[1]},
                                                {"distances", files[2]},
                                                {"timeline", files[3]}});
    return 0;
  }
  std::cout << relation_line("reference  ", in.reference, summary.reference_relation)
            << relation_line("before     ", in.test, *run.test_relation)
            << relation_line("after      ", files[0], summary.result_relation)
            << (record.relations.match ? "the result shows the reference's relation\n"
                                       : "the result does not show the reference's relation\n")
            << "feasibility: " << feasibility.BriefReport() << "\n"
            << summary.FullReport() << "wrote";
  for (const std::string& file : files) std::cout << " " << file;
  std::cout << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  spatialrel::cli::App app("spatialrel_imitate", kSynopsis, kDescription);
  Flags flags;
  declare(app, flags);
  return spatialrel::cli::run(app, argc, argv, [&] { return imitate_tool(flags, app); });
}
