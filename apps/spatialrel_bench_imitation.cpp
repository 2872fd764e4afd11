// spatialrel_bench_imitation: the imitation benchmark (paper Sec. V-B, V-C),
// judged by the relation oracle instead of by eye.
//
// Known objects: reference scenes from the test set of one split of a
// generated dataset (the bundled model never trained on them), every class,
// each imitated with pairs of other objects of the dataset placed side by
// side. Never-seen objects: the reference scenes of one scene per class,
// imitated with ordered pairs of the objects in --objects folders (side by
// side, as the paper placed its five models). Only pairs whose shapes can
// show the reference's relation in its roles are asked (role_obstacle in
// relation.hpp); the others are counted by reason. Success (relation_matches in
// relation.hpp): the oracle names the reference's label as the result's
// relation, with the reference's base object (the dataset's base column)
// where the relation has one; the oracle judges only - in the default
// variants the imitator's choice does not ask it. The variants (the
// library's default, 10 L-BFGS iterations, the paper's Adam loop) run on the
// same combinations in the same run, each without and with the feasibility
// terms and settling (--feasible), and with --oracle also with the oracle
// filtering the settled results (Feasibility::relation_check), reported as
// "+oracle" columns. Every result is judged by assess_feasibility
// (feasibility.hpp) on the imitator's table (the test scene's lowest point).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include <unistd.h>

#include <Eigen/Geometry>

#include "cli.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/feasibility.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"

namespace fs = std::filesystem;
using namespace spatialrel;

namespace {

struct Combination {
  std::string set;        // "known" or "never-seen"
  std::string reference;  // scene name
  int label = -1;
  int base = -1;  // the reference's base object (-1: a symmetric relation)
  Scene reference_scene;
  Scene test_scene;
  std::string test_name;
  // The "beyond" set: judged by the relative pose, not by the oracle.
  bool by_pose = false;
  RelativePoseTolerances tolerances;
};

struct Outcome {
  std::string solver;
  Relation relation = Relation::kNone;
  bool success = false;       // the relation and the base
  bool roles_swapped = false;  // the relation, but the other object as the base
  bool plausible = false;  // the oracle's plausibility report on the result
  // assess_feasibility on the result and its reasons.
  bool feasible = false;
  bool interpenetrating = false, floating = false, unstable = false, moved = false, no_shape = false;
  std::string reasons;
  double seconds = 0;
  double ranking_seconds = 0, settling_seconds = 0;  // ImitationSummary's stages
  double initial_distance = 0, final_distance = 0;
  int evaluations = 0;
  int settled = 0;  // results settled in the physics
  std::string pose_match;  // the "beyond" set: RelativePoseMatch::BriefReport
  bool by_frames = false;  // the "beyond" set: matches without the objects' symmetries
};

// ------------------------------------------------------------ test objects

// A test object upright as loaded, in its own frame with the bounding-box
// bottom centre at the origin.
struct TestObject {
  std::string name;
  ObjectCloud cloud;
};

TestObject make_test_object(const std::string& name, Eigen::Matrix3Xf points) {
  TestObject o;
  o.name = name;
  const Eigen::Vector3f lo = points.rowwise().minCoeff(), hi = points.rowwise().maxCoeff();
  const Eigen::Vector3f bottom_centre((lo.x() + hi.x()) / 2, (lo.y() + hi.y()) / 2, lo.z());
  o.cloud.name = name;
  o.cloud.points = points.colwise() - bottom_centre;
  return o;
}

// The paper's test arrangement: side by side along x, just touching
// (object 1 shifted by object 0's max x plus object 1's |min x|), both on the
// table; each object's frame at its cloud's centroid so it turns about it.
Scene side_by_side(const TestObject& a, const TestObject& b) {
  Scene s;
  s.objects = {a.cloud, b.cloud};
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3f c = s.objects[i].points.rowwise().mean();
    s.objects[i].points.colwise() -= c;
    s.poses[i].translation = c.cast<double>();
  }
  s.poses[1].translation.x() += a.cloud.points.row(0).maxCoeff() - b.cloud.points.row(0).minCoeff();
  return s;
}

std::vector<TestObject> objects_of_dataset(const Dataset& d) {
  std::vector<TestObject> out;
  for (const ObjectCloud& o : d.objects) out.push_back(make_test_object(o.name, o.points));
  return out;
}

std::vector<TestObject> objects_of_folders(const std::vector<std::string>& dirs, double fit) {
  std::map<std::string, fs::path> by_stem;  // can.obj and can.stl are one object
  const std::set<std::string> known = {".obj", ".stl", ".ply", ".pcd", ".dae", ".gltf", ".glb", ".off"};
  for (const std::string& dir : dirs) {
    if (!fs::is_directory(dir)) throw IoError(dir, "not a folder");
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (!e.is_regular_file() || known.count(ext) == 0) continue;
      const std::string stem = e.path().stem().string();
      if (by_stem.count(stem) == 0 || ext == ".obj") by_stem[stem] = e.path();
    }
  }
  std::vector<TestObject> out;
  for (const auto& [stem, path] : by_stem) {
    ObjectLoadOptions lo;
    lo.fit_to_size = fit;
    lo.point_spacing = 0.002;
    ObjectCloud c = load_object(path.string(), lo);
    // Clouds are used as they are: thin them to about the meshes' density.
    if (c.points.cols() > 40000) {
      const Eigen::Index step = c.points.cols() / 20000;
      Eigen::Matrix3Xf thin(3, c.points.cols() / step);
      for (Eigen::Index i = 0; i < thin.cols(); ++i) thin.col(i) = c.points.col(i * step);
      c.points = thin;
    }
    out.push_back(make_test_object(stem, c.points));
  }
  return out;
}

// ------------------------------------------------- relations no class names

// References of relations the generator's seven classes do not produce,
// composed from two upright objects as the scene tool does (object 0 at the
// origin, object 1 turned by `turn`, then set on object 0's top, centred, or
// beside it along `direction` with a gap of `gap`); judged by the relative
// pose (compare_relative_poses) with `tolerances`.
struct BeyondRelation {
  std::string name;
  std::string object0, object1;  // the reference's objects (file stems)
  Eigen::Quaterniond turn;
  bool beside = false;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  double gap = 0;
  RelativePoseTolerances tolerances;
};

std::vector<BeyondRelation> beyond_relations() {
  RelativePoseTolerances no_yaw;
  no_yaw.yaw_deg = 180;  // the relative yaw is not part of these relations
  RelativePoseTolerances yaw = no_yaw;
  yaw.yaw_deg = 15;
  yaw.yaw_period_deg = 180;  // a box turned by half a turn looks the same
  const Eigen::Quaterniond none = Eigen::Quaterniond::Identity();
  return {
      {"upside down on", "box", "bowl", Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())), false,
       {}, 0, no_yaw},
      {"turned 45 deg on", "box", "box", Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ())),
       false, {}, 0, yaw},
      {"10 cm in front of", "box", "can", none, true, -Eigen::Vector3d::UnitY(), 0.10, no_yaw},
      {"on its side on", "box", "can", Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())),
       false, {}, 0, no_yaw},
  };
}

// The reference scene of `r` with objects a (object 0) and b (object 1), each
// frame at its bounding box's bottom centre before the turn.
Scene beyond_reference(const BeyondRelation& r, const TestObject& a, const TestObject& b) {
  Scene s;
  s.objects = {a.cloud, b.cloud};
  s.poses[1].rotation = r.turn;
  const Eigen::Matrix3Xf pa = s.world_points(0), pb = s.world_points(1);
  const Eigen::Vector3d lo = pb.rowwise().minCoeff().cast<double>(), hi = pb.rowwise().maxCoeff().cast<double>();
  Eigen::Vector3d t(-(lo.x() + hi.x()) / 2, -(lo.y() + hi.y()) / 2, -lo.z());
  if (r.beside) {
    const Eigen::RowVector3f d = r.direction.transpose().cast<float>();
    t += ((d * pa).maxCoeff() - (d * pb).minCoeff() + r.gap) * r.direction;
  } else {
    t.z() += pa.row(2).maxCoeff();
  }
  s.poses[1].translation = t;
  return s;
}

// The --scenes file of combination `c`: NNN-what.ext.
std::string scene_file(const std::string& dir, std::size_t c, const std::string& what, const std::string& ext) {
  std::ostringstream name;
  name << std::setw(3) << std::setfill('0') << c << "-" << what << ext;
  return (fs::path(dir) / name.str()).string();
}

// ---------------------------------------------------------------- statistics

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

}  // namespace

int main(int argc, char** argv) {
  cli::App app("spatialrel_bench_imitation", "[options]",
               "The imitation benchmark: imitate reference scenes with known and never-seen objects,\n"
               "judged by the relation oracle; the Ceres default and the paper's Adam loop side by side.");
  std::string model_path, dataset_dir, out_csv;
  std::vector<std::string> object_dirs;
  int split = 1, per_class = 3, known_tests = 7, unseen_per_reference = 24, jobs = 2, limit = 0;
  int iterations = -1, starts = -1;
  double fit = 0.12;
  std::uint64_t seed = 1;
  // default: the library's defaults (ranked candidates, settling and
  // selection); ceres: the same with 10 L-BFGS iterations refining the
  // best start; adam: the paper's loop from the test scene as given.
  std::string solvers = "default,ceres,adam";
  std::string method = "lbfgs";
  std::string precision = spatialrel::to_string(spatialrel::kDefaultPrecision);
  std::string feasible_mode = "both";
  int feasible_candidates = ImitationOptions().feasibility.candidates;
  int per_family = ImitationOptions().feasibility.per_family;
  double upright_weight = ImitationOptions().feasibility.upright_weight;
  std::string local_factors =
      ImitationOptions().candidates.local_factors == ImitationOptions::Candidates::Factors::kAll ? "all" : "pose";
  bool oracle = false;
  bool settle_all = false;
  std::string sets = "known,never-seen,beyond";
  ImitationOptions::Candidates candidates;
  int reference_turns = ImitationOptions().reference_turns;
  std::string keep_supports = ImitationOptions().keep_supports ? "on" : "off";
  int threads = 1;
  std::string fallback = ImitationOptions().feasibility.fallback_to_feasible ? "feasible" : "best";
  std::string only, scenes_dir;
  app.add_option("--model", model_path, "model file (default: the bundled model)");
  app.add_option("--dataset", dataset_dir,
                 "generated dataset for the known objects (default: generated with seed 2 into a "
                 "temporary folder; the bundled model was trained on every scene of seed 1)");
  app.add_option("--split", split, "the split whose test scenes are the references")->check(CLI::Range(1, 15).description(""));
  app.add_option("--per-class", per_class, "reference scenes per class (known objects)")->check(cli::kPositive);
  app.add_option("--known-tests", known_tests, "test pairs per reference (known objects)")->check(cli::kPositive);
  app.add_option("--objects", object_dirs, "folders of never-seen objects (meshes, clouds); repeatable");
  app.add_option("--fit", fit, "never-seen objects are scaled so their largest side is this (m)")->check(cli::kPositive);
  app.add_option("--unseen-tests", unseen_per_reference, "test pairs per reference (never-seen objects)")->check(cli::kPositive);
  app.add_option("--solvers", solvers,
                 "comma-separated: default (ranked candidates, no refinement), ceres (10 L-BFGS "
                 "iterations on the best start), adam (the paper's loop)");
  app.add_option("--ceres-method", method, "lbfgs (Wolfe), steepest or ncg (Armijo)");
  app.add_option("--feasible", feasible_mode,
                 "off, on or both: each solver without and/or with the feasibility terms and the final "
                 "settling (ImitationOptions::feasibility); 'both' runs them side by side")
      ->check(CLI::IsMember({"off", "on", "both"}));
  app.add_option("--feasible-candidates", feasible_candidates,
                 "with the feasibility terms: results dropped and checked in the final settling")
      ->check(cli::kPositive)
      ->capture_default_str();
  app.add_option("--per-family", per_family,
                 "with the feasibility terms: of the results settled, at most this many of one placement "
                 "family while others remain (0: no limit)")
      ->check(cli::kNonNegative)
      ->capture_default_str();
  app.add_option("--upright-weight", upright_weight,
                 "with the feasibility terms: weight of the upright prior in the ranking "
                 "(Feasibility::upright_weight; 0: none)")
      ->check(cli::kNonNegative)
      ->capture_default_str();
  app.add_flag("--settle-all", settle_all,
               "settle all --feasible-candidates results, not only until a feasible one is the closest "
               "(Feasibility::stop_early off)");
  app.add_flag("--oracle", oracle,
               "also run each feasible variant with the relation oracle filtering the settled results "
               "(Feasibility::relation_check; the oracle then takes part in the choice), in columns "
               "marked +oracle");
  app.add_option("--fallback", fallback,
                 "in the +oracle variants, when no settled result is both feasible and shows the "
                 "reference's relation: feasible keeps the closest feasible one, best the metric's best "
                 "as it is")
      ->check(CLI::IsMember({"feasible", "best"}))
      ->capture_default_str();
  app.add_option("--sets", sets,
                 "comma-separated: known (dataset objects), never-seen (--objects), beyond (relations no "
                 "class names, of the --objects files, judged by the relative pose)")
      ->capture_default_str();
  app.add_option("--yaw-steps", candidates.yaw_steps, "candidates: yaws of the placed object")
      ->check(CLI::Range(1, 360))
      ->capture_default_str();
  app.add_flag("--no-flips", [&](std::int64_t) { candidates.flips = false; },
               "candidates: upright only (not upside down or on a side)");
  app.add_flag("--lean-on-anything", [&](std::int64_t) { candidates.lean_on_needs_room = false; },
               "candidates: lean on any base, not only one the generator leans objects on (9 cm high, "
               "the leaning object elongated)");
  app.add_flag("--lean-in-anywhere", [&](std::int64_t) { candidates.lean_in_needs_room = false; },
               "candidates: lean the placed object inside any base, also one without the room for it");
  app.add_option("--random-candidates", candidates.random, "candidates: random placements")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  app.add_option("--local-best", candidates.local_best,
                 "candidates: placements the second round varies (0: no second round)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  app.add_option("--first-lean-deg", candidates.first_lean_deg,
                 "candidates: tilts of the first round's leans, degrees, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--local-factors", local_factors,
                 "candidates: what the second round varies: all (every factor) or pose (the placed "
                 "object's yaw, up state, tilt and gap)")
      ->check(CLI::IsMember({"all", "pose"}))
      ->capture_default_str();
  app.add_option("--keep-supports", keep_supports,
                 "the result keeps the reference's supports (what rests on what): on or off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--reference-turns", reference_turns,
                 "the distance is the mean over the reference turned this many times about the vertical")
      ->check(CLI::Range(1, 36))
      ->capture_default_str();
  app.add_option("--iterations", iterations, "solver iterations per start (default: the library's)");
  app.add_option("--starts", starts, "candidates refined (default: the library's)");
  app.add_option("--jobs", jobs, "imitations in parallel")->check(cli::kPositive);
  app.add_option("--threads", threads, "threads of each imitation (--jobs 1 --threads 2: one imitation on two cores)")
      ->check(cli::kPositive)
      ->capture_default_str();
  app.add_option("--limit", limit, "at most this many combinations per object set (0: all)")->check(cli::kNonNegative);
  app.add_option("--seed", seed, "seed of the pair sampling")->check(cli::kNonNegative);
  app.add_option("--csv", out_csv, "write every imitation's outcome to this CSV file");
  app.add_option("--only", only,
                 "run only the combinations whose 'set/reference/test' name contains this text "
                 "(e.g. 'known/' or '/cereal+mug')");
  app.add_option("--scenes", scenes_dir,
                 "write each combination's reference and test scene, and each variant's result scene "
                 "and full report, into this folder (NNN-reference.pcd, NNN-test.pcd, NNN-VARIANT.pcd, "
                 "NNN-VARIANT.txt)");
  app.add_option("--precision", precision, "arithmetic of the network: fp32, or bf16 on AMX tiles")
      ->check(CLI::IsMember({"fp32", "bf16"}).description(""))
      ->type_name("fp32|bf16");
  return cli::run(app, argc, argv, [&] {
    // Variants: each solver without ("default") and with ("default+feasible")
    // the feasibility terms.
    std::vector<std::string> solver_names;
    {
      std::stringstream ss(solvers);
      std::string s;
      while (std::getline(ss, s, ',')) {
        if (s != "default" && s != "ceres" && s != "adam")
          throw cli::UsageError("--solvers takes default, ceres and adam, not '" + s + "'");
        if (feasible_mode != "on") solver_names.push_back(s);
        if (feasible_mode != "off") solver_names.push_back(s + "+feasible");
        if (feasible_mode != "off" && oracle) solver_names.push_back(s + "+feasible+oracle");
      }
    }

    // The imitator's options of a variant, from the flags; every variant's
    // are checked before the first imitation, so that a bad flag is a usage
    // error, not a failure after the benchmark has started.
    auto options_for = [&](const std::string& variant) {
      const std::string solver = variant.substr(0, variant.find('+'));
      ImitationOptions o;
      parse_precision(precision, &o.precision);  // checked by the parser
      o.threads = threads;
      o.feasibility.enabled = variant.find("+feasible") != std::string::npos;
      o.feasibility.candidates = feasible_candidates;
      o.feasibility.per_family = per_family;
      o.feasibility.upright_weight = upright_weight;
      o.feasibility.stop_early = !settle_all;
      o.candidates = candidates;
      o.candidates.local_factors = local_factors == "pose" ? ImitationOptions::Candidates::Factors::kPose
                                                           : ImitationOptions::Candidates::Factors::kAll;
      o.reference_turns = reference_turns;
      o.keep_supports = keep_supports == "on";
      o.feasibility.relation_check = variant.find("+oracle") != std::string::npos;
      o.report_relations = false;  // judged below, once
      o.feasibility.fallback_to_feasible = fallback == "feasible";
      o.solver = solver == "adam" ? ImitationOptions::Solver::kAdam : ImitationOptions::Solver::kCeres;
      if (solver == "ceres") o.max_iterations = 10;
      if (o.solver == ImitationOptions::Solver::kAdam) {
        // The paper's loop: the test scene as given, 300 Adam steps.
        o.max_iterations = 300;
        o.candidates.enabled = false;
      }
      if (iterations >= 0) o.max_iterations = iterations;
      if (method == "steepest") o.ceres_method = ImitationOptions::CeresMethod::kSteepestDescentArmijo;
      if (method == "ncg") o.ceres_method = ImitationOptions::CeresMethod::kConjugateGradientArmijo;
      if (starts > 0) o.starts = starts;
      return o;
    };
    for (const std::string& variant : solver_names) {
      std::string why;
      if (!options_for(variant).IsValid(&why)) throw cli::UsageError(why);
    }

    // -------------------------------------------------------------- inputs
    if (model_path.empty()) model_path = cli::bundled_model_path();
    const ModelFile model = load_model(model_path);
    if (!out_csv.empty()) {
      // Refuse an unwritable --csv now, not after the whole benchmark.
      std::error_code ec;
      const fs::path csv(out_csv);
      const fs::path folder = csv.has_parent_path() ? csv.parent_path() : fs::path(".");
      if (fs::is_directory(csv, ec)) throw IoError(out_csv, "is a folder, not a file");
      if (!fs::is_directory(folder, ec) || ::access(folder.c_str(), W_OK) != 0)
        throw IoError(out_csv, "its folder does not exist or is not writable");
    }
    fs::path temp;
    if (dataset_dir.empty()) {
      temp = fs::temp_directory_path() / ("spatialrel-bench-" + std::to_string(::getpid()));
      SynthOptions so;
      so.seed = 2;  // references the bundled model never saw
      so.write_examples = false;
      std::cerr << "generating the seed-2 dataset into " << temp << " ...\n";
      generate_dataset(temp.string(), so);
      dataset_dir = temp.string();
    }
    DatasetLoadOptions lo;
    lo.num_splits = split;
    const Dataset dataset = load_dataset(dataset_dir, lo);
    std::mt19937_64 rng(seed);
    std::vector<Combination> combos;
    const std::vector<TestObject> known = objects_of_dataset(dataset);
    // References: per class the first `per_class` test scenes of the split.
    std::map<int, std::vector<int>> refs_by_label;
    for (int i : dataset.splits[static_cast<std::size_t>(split - 1)].test) {
      auto& v = refs_by_label[dataset.scenes[static_cast<std::size_t>(i)].label];
      if (static_cast<int>(v.size()) < per_class) v.push_back(i);
    }
    // Pairs left out, by what stands in the way (role_obstacle's reason,
    // with its sizes).
    std::map<std::string, int> excluded_known, excluded_unseen;
    auto add_set = [&](const std::string& set, const std::vector<TestObject>& objects,
                       const std::vector<int>& references, int tests_per_reference,
                       std::map<std::string, int>* excluded) {
      int added = 0;
      for (int r : references) {
        const DatasetScene& ds = dataset.scenes[static_cast<std::size_t>(r)];
        const Scene ref = dataset.make_scene(static_cast<std::size_t>(r));
        const RelationSummary rr = judge_relation(ref);
        std::vector<std::pair<int, int>> pairs;
        for (int a = 0; a < static_cast<int>(objects.size()); ++a)
          for (int b = 0; b < static_cast<int>(objects.size()); ++b) {
            if (a == b) continue;
            // Known objects: other objects than the reference's.
            if (set == "known" && (objects[a].name == ds.object_names[0] || objects[a].name == ds.object_names[1] ||
                                   objects[b].name == ds.object_names[0] || objects[b].name == ds.object_names[1]))
              continue;
            pairs.emplace_back(a, b);
          }
        std::shuffle(pairs.begin(), pairs.end(), rng);
        int taken = 0;
        for (const auto& [a, b] : pairs) {
          if (taken == tests_per_reference) break;
          // Only pairs whose shapes can show the relation in the
          // reference's roles (role_obstacle: a flat top to carry, a cavity
          // to contain, the height to be leaned on, a long axis to lean).
          const int base = relation_has_base(static_cast<Relation>(ds.label)) ? (ds.base >= 0 ? ds.base : rr.base) : -1;
          const Scene test = side_by_side(objects[a], objects[b]);
          const std::string obstacle = role_obstacle(test, static_cast<Relation>(ds.label), base);
          if (!obstacle.empty()) {
            const std::string why = obstacle.substr(obstacle.find(": ") + 2);
            ++(*excluded)[why.substr(0, why.find(" ("))];
            continue;
          }
          if (limit > 0 && added >= limit) return;
          Combination c;
          c.set = set;
          c.reference = ds.name;
          c.label = ds.label;
          c.base = base;
          c.reference_scene = ref;
          c.test_scene = test;
          c.test_name = objects[a].name + "+" + objects[b].name;
          combos.push_back(std::move(c));
          ++taken;
          ++added;
        }
      }
    };
    std::vector<int> known_refs, unseen_refs;
    for (const auto& [label, v] : refs_by_label) {
      known_refs.insert(known_refs.end(), v.begin(), v.end());
      unseen_refs.push_back(v.front());
    }
    auto wanted = [&](const std::string& set) { return ("," + sets + ",").find("," + set + ",") != std::string::npos; };
    for (std::stringstream ss(sets); ss.good();) {
      std::string set;
      std::getline(ss, set, ',');
      if (set != "known" && set != "never-seen" && set != "beyond")
        throw cli::UsageError("--sets takes known, never-seen and beyond, not '" + set + "'");
    }
    if (wanted("known")) add_set("known", known, known_refs, known_tests, &excluded_known);
    if (!object_dirs.empty() && wanted("never-seen")) {
      add_set("never-seen", objects_of_folders(object_dirs, fit), unseen_refs, unseen_per_reference,
              &excluded_unseen);
    }
    // Relations no class names: references of the bundled objects, test
    // pairs of four other objects of the --objects folders.
    int beyond = 0;
    if (!object_dirs.empty() && wanted("beyond")) {
      std::map<std::string, TestObject> by_name;
      for (TestObject& o : objects_of_folders(object_dirs, fit)) by_name.emplace(o.name, std::move(o));
      const std::vector<std::pair<std::string, std::string>> pairs = {
          {"cereal", "mug"}, {"jenga", "milk"}, {"cereal", "jenga"}, {"jenga", "mug"}};
      for (const BeyondRelation& r : beyond_relations()) {
        if (!by_name.count(r.object0) || !by_name.count(r.object1)) continue;
        const Scene ref = beyond_reference(r, by_name.at(r.object0), by_name.at(r.object1));
        for (const auto& [a, b] : pairs) {
          if (!by_name.count(a) || !by_name.count(b)) continue;
          Combination c;
          c.set = "beyond";
          c.reference = r.name;
          c.by_pose = true;
          c.tolerances = r.tolerances;
          c.reference_scene = ref;
          c.test_scene = side_by_side(by_name.at(a), by_name.at(b));
          c.test_name = a + "+" + b;
          combos.push_back(std::move(c));
          ++beyond;
        }
      }
    }
    if (!only.empty()) {
      std::vector<Combination> kept;
      for (Combination& c : combos)
        if ((c.set + "/" + c.reference + "/" + c.test_name).find(only) != std::string::npos) kept.push_back(std::move(c));
      if (kept.empty()) throw cli::UsageError("--only '" + only + "' matches no combination");
      combos = std::move(kept);
      beyond = static_cast<int>(std::count_if(combos.begin(), combos.end(),
                                              [](const Combination& c) { return c.set == "beyond"; }));
    }
    if (!scenes_dir.empty()) {
      std::error_code ec;
      fs::create_directories(scenes_dir, ec);
      if (!fs::is_directory(scenes_dir, ec) || ::access(scenes_dir.c_str(), W_OK) != 0)
        throw IoError(scenes_dir, "cannot be made or is not a writable folder");
      for (std::size_t c = 0; c < combos.size(); ++c) {
        save_scene(scene_file(scenes_dir, c, "reference", ".pcd"), combos[c].reference_scene);
        save_scene(scene_file(scenes_dir, c, "test", ".pcd"), combos[c].test_scene);
      }
    }
    std::cerr << beyond << " combinations of relations no class names; ";
    auto total_of = [](const std::map<std::string, int>& m) {
      int n = 0;
      for (const auto& [why, k] : m) n += k;
      return n;
    };
    std::cerr << combos.size() << " combinations (" << total_of(excluded_known) << " known and "
              << total_of(excluded_unseen) << " never-seen pairs left out: their shapes cannot show the relation in "
              << "the reference's roles), " << solver_names.size() << " solvers, "
              << jobs << " jobs\n";

    // --------------------------------------------------------------- runs
    std::vector<std::vector<Outcome>> outcomes(combos.size(), std::vector<Outcome>(solver_names.size()));
    const std::size_t total = combos.size() * solver_names.size();
    std::atomic<std::size_t> next{0}, done{0};
    std::mutex print;
    cli::ProgressBar bar("imitate", static_cast<long>(total), 30.0);
    std::atomic<int> successes{0};
    std::exception_ptr failure;
    auto worker = [&] {
      for (std::size_t job; (job = next++) < total;) {
        const std::size_t c = job / solver_names.size(), s = job % solver_names.size();
        try {
          const std::string& variant = solver_names[s];
          const ImitationOptions o = options_for(variant);
          const ImitationSummary r = imitate(model, combos[c].reference_scene, combos[c].test_scene, o);
          Outcome& out = outcomes[c][s];
          out.solver = solver_names[s];
          const RelationSummary judged = judge_relation(r.result);
          out.relation = judged.relation;
          out.plausible = judged.plausibility.plausible;
          if (combos[c].by_pose) {
            const RelativePoseMatch m = compare_relative_poses(combos[c].reference_scene, r.result, combos[c].tolerances);
            out.success = m.matches;
            out.pose_match = m.BriefReport();
            RelativePoseTolerances frames = combos[c].tolerances;
            frames.symmetries = false;
            out.by_frames = compare_relative_poses(combos[c].reference_scene, r.result, frames).matches;
          } else {
            out.success = relation_matches(static_cast<Relation>(combos[c].label), combos[c].base, judged);
            out.roles_swapped = !out.success && static_cast<int>(out.relation) == combos[c].label;
          }
          // One definition for every variant: the library's, on the
          // imitator's table.
          FeasibilityOptions fo;
          fo.fixed_table = true;
          fo.table_z = std::min(combos[c].test_scene.world_points(0).row(2).minCoeff(),
                                combos[c].test_scene.world_points(1).row(2).minCoeff());
          const FeasibilitySummary fr = assess_feasibility(r.result, fo);
          out.feasible = fr.feasible;
          out.interpenetrating = fr.interpenetrating;
          out.floating = fr.unsupported[0] || fr.unsupported[1] || fr.off_table;
          out.unstable = fr.unstable[0] || fr.unstable[1] || fr.stack_unstable;
          out.moved = fr.moved[0] || fr.moved[1];
          out.no_shape = !fr.shape_problem[0].empty() || !fr.shape_problem[1].empty();
          for (std::size_t k = 0; k < fr.reasons.size(); ++k) out.reasons += (k ? "; " : "") + fr.reasons[k];
          out.seconds = r.seconds;
          out.ranking_seconds = r.ranking_seconds;
          out.settling_seconds = r.settling_seconds;
          out.initial_distance = r.initial_distance;
          out.final_distance = r.final_distance;
          out.evaluations = r.cost_evaluations;
          out.settled = static_cast<int>(r.settled.size());
          if (!scenes_dir.empty()) {
            std::string file_variant = variant;
            std::replace(file_variant.begin(), file_variant.end(), '+', '-');
            save_scene(scene_file(scenes_dir, c, file_variant, ".pcd"), r.result);
            std::ostringstream report;
            report << combos[c].set << " '" << combos[c].reference << "' with " << combos[c].test_name << ", "
                   << variant << ": " << (out.success ? "success" : "failure") << ", result "
                   << relation_name(out.relation) << (out.feasible ? ", feasible" : ", infeasible")
                   << (out.pose_match.empty() ? "" : ", " + out.pose_match) << "\n"
                   << r.FullReport();
            cli::write_text_file(scene_file(scenes_dir, c, file_variant, ".txt"), report.str());
          }
          successes += out.success;
        } catch (...) {
          std::lock_guard<std::mutex> l(print);
          if (!failure) failure = std::current_exception();
          next = total;
        }
        const std::size_t n = ++done;
        std::lock_guard<std::mutex> l(print);
        bar.update(static_cast<long>(n), std::to_string(successes.load()) + " successes");
      }
    };
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    bar.finish("");
    if (failure) std::rethrow_exception(failure);
    if (!temp.empty()) fs::remove_all(temp);

    // ------------------------------------------------------------- report
    std::cout << cli::provenance(argc, argv) << "# model: " << fs::path(model_path).filename().string()
              << ", precision " << precision << ", jobs " << jobs << ", threads " << threads << "\n";
    std::cout << std::fixed << std::setprecision(1);
    for (const std::string set : {"known", "never-seen"}) {
      bool any = false;
      for (const auto& c : combos) any = any || c.set == set;
      if (!any) continue;
      std::cout << "\n" << set << " objects\n";
      const std::map<std::string, int>& left_out = set == "known" ? excluded_known : excluded_unseen;
      if (!left_out.empty()) {
        std::cout << "pairs left out, their shapes cannot show the relation in the reference's roles:";
        const char* sep = " ";
        for (const auto& [why, n] : left_out) std::cout << sep << why << " " << n, sep = "; ";
        std::cout << "\n";
      }
      // Per variant: successes, successes that are also feasible (by
      // assess_feasibility), successes the oracle's plausibility report
      // rejects, and the median and 90th percentile of the time.
      std::cout << std::left << std::setw(18) << "class" << std::right << std::setw(6) << "n";
      for (const auto& s : solver_names)
        std::cout << "  | " << std::setw(16) << s << std::setw(11) << "ok+feas" << std::setw(12) << "implausible"
                  << std::setw(7) << "med s" << std::setw(7) << "p90 s";
      std::cout << "\n";
      for (int label = -1; label < dataset.num_labels(); ++label) {
        int n = 0;
        std::vector<int> ok(solver_names.size(), 0), ok_feasible(solver_names.size(), 0),
            implausible(solver_names.size(), 0);
        std::vector<std::vector<double>> times(solver_names.size());
        for (std::size_t c = 0; c < combos.size(); ++c) {
          if (combos[c].set != set || (label >= 0 && combos[c].label != label)) continue;
          ++n;
          for (std::size_t s = 0; s < solver_names.size(); ++s) {
            ok[s] += outcomes[c][s].success;
            ok_feasible[s] += outcomes[c][s].success && outcomes[c][s].feasible;
            implausible[s] += outcomes[c][s].success && !outcomes[c][s].plausible;
            times[s].push_back(outcomes[c][s].seconds);
          }
        }
        if (n == 0) continue;
        const std::string name = label < 0 ? "all" : dataset.label_names[static_cast<std::size_t>(label)];
        std::cout << std::left << std::setw(18) << name << std::right << std::setw(6) << n;
        for (std::size_t s = 0; s < solver_names.size(); ++s) {
          std::ostringstream cell;
          cell << ok[s] << " (" << std::fixed << std::setprecision(0) << 100.0 * ok[s] / n << "%)";
          std::ostringstream feas;
          feas << ok_feasible[s] << " (" << std::fixed << std::setprecision(0) << 100.0 * ok_feasible[s] / n << "%)";
          std::ostringstream bad;
          bad << implausible[s] << " of " << ok[s];
          std::cout << "  | " << std::setw(16) << cell.str() << std::setw(11) << feas.str() << std::setw(12) << bad.str()
                    << std::setw(7) << std::setprecision(2) << percentile(times[s], 0.5) << std::setw(7)
                    << percentile(times[s], 0.9) << std::setprecision(1);
        }
        std::cout << "\n";
      }
      // The relation right but the roles swapped (counted as failures).
      std::cout << "\n" << set << " objects, the reference's relation with the other object as the base:";
      for (std::size_t s = 0; s < solver_names.size(); ++s) {
        int swapped = 0;
        for (std::size_t c = 0; c < combos.size(); ++c) swapped += combos[c].set == set && outcomes[c][s].roles_swapped;
        std::cout << (s ? ", " : " ") << solver_names[s] << " " << swapped;
      }
      std::cout << "\n";
      // Why successful imitations are infeasible (a result may have several
      // reasons); "no shape": an object without a collision shape, checked
      // statically only (not a reason by itself).
      std::cout << "\n" << set << " objects, successful imitations: reasons of infeasibility\n";
      std::cout << std::left << std::setw(18) << "variant" << std::right << std::setw(6) << "ok" << std::setw(12)
                << "infeasible" << std::setw(10) << "penetr." << std::setw(10) << "floating" << std::setw(10)
                << "unstable" << std::setw(10) << "moved" << std::setw(10) << "no shape" << "\n";
      for (std::size_t s = 0; s < solver_names.size(); ++s) {
        int ok = 0, infeasible = 0, pen = 0, flo = 0, uns = 0, mov = 0, nos = 0;
        for (std::size_t c = 0; c < combos.size(); ++c) {
          const Outcome& o = outcomes[c][s];
          if (combos[c].set != set || !o.success) continue;
          ++ok;
          infeasible += !o.feasible;
          pen += o.interpenetrating;
          flo += o.floating;
          uns += o.unstable;
          mov += o.moved;
          nos += o.no_shape;
        }
        std::cout << std::left << std::setw(18) << solver_names[s] << std::right << std::setw(6) << ok
                  << std::setw(12) << infeasible << std::setw(10) << pen << std::setw(10) << flo << std::setw(10)
                  << uns << std::setw(10) << mov << std::setw(10) << nos << "\n";
      }
    }
    // Relations no class names, per relation: matched within the pose
    // tolerances (relative yaw 15 deg where it matters, up vectors 20 deg,
    // direction 20 deg, gap 2 cm).
    if (beyond > 0) {
      std::cout << "\nrelations no class names (judged by the relative pose, not by the oracle; 'frames': "
                   "by the objects' frames alone, an object's symmetries not counted)\n";
      std::cout << std::left << std::setw(20) << "relation" << std::right << std::setw(6) << "n";
      for (const auto& sn : solver_names)
        std::cout << "  | " << std::setw(16) << sn << std::setw(8) << "frames" << std::setw(7) << "med s";
      std::cout << "\n";
      std::vector<std::string> names = {"all"};
      for (const BeyondRelation& r : beyond_relations()) names.push_back(r.name);
      for (const std::string& name : names) {
        int n = 0;
        std::vector<int> ok(solver_names.size(), 0), frames(solver_names.size(), 0);
        std::vector<std::vector<double>> times(solver_names.size());
        for (std::size_t c = 0; c < combos.size(); ++c) {
          if (combos[c].set != "beyond" || (name != "all" && combos[c].reference != name)) continue;
          ++n;
          for (std::size_t s = 0; s < solver_names.size(); ++s) {
            ok[s] += outcomes[c][s].success;
            frames[s] += outcomes[c][s].by_frames;
            times[s].push_back(outcomes[c][s].seconds);
          }
        }
        if (n == 0) continue;
        std::cout << std::left << std::setw(20) << name << std::right << std::setw(6) << n;
        for (std::size_t s = 0; s < solver_names.size(); ++s) {
          std::ostringstream cell;
          cell << ok[s] << " (" << std::fixed << std::setprecision(0) << 100.0 * ok[s] / n << "%)";
          std::cout << "  | " << std::setw(16) << cell.str() << std::setw(8) << frames[s] << std::setw(7)
                    << std::setprecision(2) << percentile(times[s], 0.5) << std::setprecision(1);
        }
        std::cout << "\n";
      }
    }
    if (!out_csv.empty()) {
      std::ostringstream f;
      f << "set,reference,label,base,test,solver,relation,success,roles_swapped,plausible,feasible,reasons,seconds,"
           "initial_distance,final_distance,evaluations,settled,ranking_seconds,settling_seconds\n";
      for (std::size_t c = 0; c < combos.size(); ++c)
        for (const Outcome& o : outcomes[c])
          f << combos[c].set << "," << combos[c].reference << "," << combos[c].label << "," << combos[c].base << ","
            << combos[c].test_name << "," << o.solver << "," << relation_name(o.relation) << "," << o.success << ","
            << o.roles_swapped << "," << o.plausible << ","
            << o.feasible << ",\"" << (o.pose_match.empty() ? o.reasons : o.pose_match) << "\"," << o.seconds << ","
            << o.initial_distance << "," << o.final_distance << "," << o.evaluations << "," << o.settled << ","
            << o.ranking_seconds << "," << o.settling_seconds << "\n";
      cli::write_text_file(out_csv, f.str());
    }
    return 0;
  });
}
