// spatialrel_bench_imitation: the imitation benchmark (paper Sec. V-B, V-C),
// judged by the relation oracle instead of by eye (imitation_benchmark.hpp).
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
// filtering the settled results (Selection::relation_check), reported as
// "+oracle" columns. Every result is judged by assess_feasibility
// (feasibility.hpp) on the imitator's table (the test scene's lowest point).
// With --views the reference and the test scene are each also seen from one
// depth camera, and every variant also imitates the views as seen
// ("@view") and completed ("@completed"), the poses it returns applied to
// the complete objects to judge it; every table then counts the results
// that put an object through the table or through the other one.
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include <unistd.h>

#include "cli.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/imitation_benchmark.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/perception.hpp"
#include "spatialrel/synth.hpp"

namespace fs = std::filesystem;
using namespace spatialrel;

namespace {

// The flags that set the imitator's options of the variants.
struct VariantFlags {
  // default: the library's defaults (ranked candidates, settling and
  // selection); ceres: the same with 10 L-BFGS iterations refining the
  // best start; adam: the paper's loop from the test scene as given.
  std::string solvers = "default,ceres,adam";
  std::string method = "lbfgs";
  std::string precision = spatialrel::to_string(spatialrel::kDefaultPrecision);
  std::string feasible_mode = "both";
  int feasible_candidates = 0, per_family = 0;
  double upright_weight = 0;
  std::string local_factors;
  bool oracle = false, settle_all = false;
  ImitationOptions::Candidates candidates;
  ImitationOptions::Filters filters;
  int reference_turns = 1;
  std::string keep_supports;
  int threads = 1;
  std::string fallback;
  int iterations = -1, starts = -1;
};

// The flags' defaults: the library's (ImitationOptions).
VariantFlags variant_defaults() {
  const ImitationOptions o;
  VariantFlags f;
  f.feasible_candidates = o.settling.count;
  f.per_family = o.settling.per_family;
  f.upright_weight = o.ranking.upright_weight;
  f.local_factors = o.candidates.local_factors == ImitationOptions::Candidates::Factors::kAll ? "all" : "pose";
  f.reference_turns = o.ranking.reference_turns;
  f.keep_supports = o.filters.keep_supports ? "on" : "off";
  f.fallback = o.selection.fallback_to_feasible ? "feasible" : "best";
  return f;
}

// The imitator's options of a variant ("ceres+feasible+oracle"), from the
// flags.
ImitationOptions variant_options(const VariantFlags& f, const std::string& variant) {
  using Refinement = ImitationOptions::Refinement;
  const std::string solver = variant.substr(0, variant.find('+'));
  ImitationOptions o;
  parse_precision(f.precision, &o.execution.precision);  // checked by the parser
  o.execution.threads = f.threads;
  o.ranking.feasibility_terms = o.settling.enabled = variant.find("+feasible") != std::string::npos;
  o.settling.count = f.feasible_candidates;
  o.settling.per_family = f.per_family;
  o.ranking.upright_weight = f.upright_weight;
  o.settling.stop_early = !f.settle_all;
  o.candidates = f.candidates;
  o.filters = f.filters;
  o.candidates.local_factors = f.local_factors == "pose" ? ImitationOptions::Candidates::Factors::kPose
                                                         : ImitationOptions::Candidates::Factors::kAll;
  o.ranking.reference_turns = f.reference_turns;
  o.filters.keep_supports = f.keep_supports == "on";
  o.selection.relation_check = variant.find("+oracle") != std::string::npos;
  o.execution.report_relations = false;  // the benchmark judges the result, once
  o.selection.fallback_to_feasible = f.fallback == "feasible";
  o.refinement.solver = solver == "adam" ? Refinement::Solver::kAdam : Refinement::Solver::kCeres;
  if (solver == "ceres") o.refinement.max_iterations = 10;
  if (o.refinement.solver == Refinement::Solver::kAdam) {
    // The paper's loop: the test scene as given, 300 Adam steps.
    o.refinement.max_iterations = 300;
    o.candidates.enabled = false;
  }
  if (f.iterations >= 0) o.refinement.max_iterations = f.iterations;
  if (f.method == "steepest") o.refinement.ceres_method = Refinement::CeresMethod::kSteepestDescentArmijo;
  if (f.method == "ncg") o.refinement.ceres_method = Refinement::CeresMethod::kConjugateGradientArmijo;
  if (f.starts > 0) o.refinement.starts = f.starts;
  return o;
}

struct Flags {
  ImitationBenchmarkOptions benchmark;
  std::string completion = "columns";
  VariantFlags variant = variant_defaults();
  std::string model_path, out_csv;
  std::string sets = "known,never-seen,beyond,fresh";
};

void add_case_flags(cli::App& app, Flags* f) {
  ImitationBenchmarkOptions& b = f->benchmark;
  app.add_option("--model", f->model_path, "model file (default: the bundled model)");
  app.add_option("--dataset", b.dataset,
                 "generated dataset for the known objects (default: generated with seed 2 into a "
                 "temporary folder; the bundled model was trained on every scene of seed 1)");
  app.add_option("--split", b.split, "the split whose test scenes are the references")->check(CLI::Range(1, 15).description(""));
  app.add_option("--per-class", b.references_per_class, "reference scenes per class (known objects)")->check(cli::kPositive);
  app.add_option("--known-tests", b.known_tests, "test pairs per reference (known objects)")->check(cli::kPositive);
  app.add_option("--objects", b.object_folders, "folders of never-seen objects (meshes, clouds); repeatable");
  app.add_option("--fit", b.fit, "never-seen objects are scaled so their largest side is this (m)")->check(cli::kPositive);
  app.add_option("--unseen-tests", b.unseen_tests, "test pairs per reference (never-seen objects)")->check(cli::kPositive);
  app.add_option("--fresh-objects", b.fresh_objects,
                 "objects of the procedural shape families (superquadrics, extrusions, revolved profiles, "
                 "unions) drawn from --object-seed for the fresh set (0: none); pairs drawn at random, left "
                 "out only when the generator's placer cannot show the relation with them")
      ->check(CLI::Range(0, 1000));
  app.add_option("--beyond-objects", b.beyond_objects,
                 "shape-family objects of --object-seed the beyond set's test pairs are drawn from")
      ->check(CLI::Range(2, 1000));
  app.add_option("--beyond-tests", b.beyond_tests, "test pairs per reference (beyond the classes)")
      ->check(cli::kNonNegative);
  app.add_option("--object-seed", b.object_seed,
                 "random seed of the --fresh-objects and the beyond set's objects (use one no tuning saw)")
      ->capture_default_str();
  app.add_option("--fresh-tests", b.fresh_tests, "test pairs per reference (fresh objects)")->check(cli::kPositive);
  app.add_option("--fresh-attempts", b.fresh_attempts,
                 "placement draws before a fresh pair is left out as unable to show the relation")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
}

void add_variant_flags(cli::App& app, Flags* flags) {
  VariantFlags* f = &flags->variant;
  app.add_option("--solvers", f->solvers,
                 "comma-separated: default (ranked candidates, no refinement), ceres (10 L-BFGS "
                 "iterations on the best start), adam (the paper's loop)");
  app.add_option("--ceres-method", f->method, "lbfgs (Wolfe), steepest or ncg (Armijo)");
  app.add_option("--feasible", f->feasible_mode,
                 "off, on or both: each solver without and/or with the feasibility terms and the final "
                 "settling (Ranking::feasibility_terms, Settling::enabled); 'both' runs them side by side")
      ->check(CLI::IsMember({"off", "on", "both"}));
  app.add_option("--feasible-candidates", f->feasible_candidates,
                 "with the feasibility terms: results dropped and checked in the final settling")
      ->check(cli::kPositive)
      ->capture_default_str();
  app.add_option("--per-family", f->per_family,
                 "with the feasibility terms: of the results settled, at most this many of one placement "
                 "family while others remain (0: no limit)")
      ->check(cli::kNonNegative)
      ->capture_default_str();
  app.add_option("--upright-weight", f->upright_weight,
                 "with the feasibility terms: weight of the upright prior in the ranking "
                 "(Ranking::upright_weight; 0: none)")
      ->check(cli::kNonNegative)
      ->capture_default_str();
  app.add_flag("--settle-all", f->settle_all,
               "settle all --feasible-candidates results, not only until a feasible one is the closest "
               "(Settling::stop_early off)");
  app.add_flag("--oracle", f->oracle,
               "also run each feasible variant with the relation oracle filtering the settled results "
               "(Selection::relation_check; the oracle then takes part in the choice), in columns "
               "marked +oracle");
  app.add_option("--fallback", f->fallback,
                 "in the +oracle variants, when no settled result is both feasible and shows the "
                 "reference's relation: feasible keeps the closest feasible one, best the metric's best "
                 "as it is")
      ->check(CLI::IsMember({"feasible", "best"}))
      ->capture_default_str();
  app.add_option("--sets", flags->sets,
                 "comma-separated: known (dataset objects), never-seen (--objects), beyond (relations no "
                 "class names, of the --objects files, judged by the relative pose), fresh (--fresh-objects)")
      ->capture_default_str();
}

void add_candidate_flags(cli::App& app, VariantFlags* f) {
  ImitationOptions::Candidates& candidates = f->candidates;
  app.add_option("--yaw-steps", candidates.yaw_steps, "candidates: yaws of the placed object")
      ->check(CLI::Range(1, 360))
      ->capture_default_str();
  app.add_flag("--no-flips", [&candidates](std::int64_t) { candidates.flips = false; },
               "candidates: upright only (not upside down or on a side)");
  ImitationOptions::Filters& filters = f->filters;
  app.add_flag("--lean-on-rule", [&filters](std::int64_t) { filters.lean_on_needs_room = true; },
               "filters: lean only on a base the generator leans objects on (9 cm high, the leaning object "
               "elongated) instead of letting the physics decide");
  app.add_flag("--lean-in-rule", [&filters](std::int64_t) { filters.lean_in_needs_room = true; },
               "filters: lean inside only a base with the room the generator gives it instead of letting "
               "the physics decide");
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
  app.add_option("--local-factors", f->local_factors,
                 "candidates: what the second round varies: all (every factor) or pose (the placed "
                 "object's yaw, up state, tilt and gap)")
      ->check(CLI::IsMember({"all", "pose"}))
      ->capture_default_str();
  app.add_option("--keep-supports", f->keep_supports,
                 "the result keeps the reference's supports (what rests on what): on or off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--reference-turns", f->reference_turns,
                 "the distance is the mean over the reference turned this many times about the vertical")
      ->check(CLI::Range(1, 36))
      ->capture_default_str();
  app.add_option("--iterations", f->iterations, "solver iterations per start (default: the library's)");
  app.add_option("--starts", f->starts, "candidates refined (default: the library's)");
}

void add_run_flags(cli::App& app, Flags* f) {
  ImitationBenchmarkOptions& b = f->benchmark;
  app.add_option("--jobs", b.jobs, "imitations in parallel")->check(cli::kPositive);
  app.add_option("--threads", f->variant.threads,
                 "threads of each imitation (--jobs 1 --threads 2: one imitation on two cores)")
      ->check(cli::kPositive)
      ->capture_default_str();
  app.add_option("--limit", b.limit, "at most this many combinations per object set (0: all)")->check(cli::kNonNegative);
  app.add_option("--seed", b.seed, "seed of the pair sampling")->check(cli::kNonNegative);
  app.add_option("--csv", f->out_csv, "write every imitation's outcome to this CSV file");
  app.add_option("--only", b.only,
                 "run only the combinations whose 'set/reference/test' name contains this text "
                 "(e.g. 'known/' or '/cereal+mug')");
  app.add_option("--scenes", b.scenes,
                 "write each combination's reference and test scene, and each variant's result scene "
                 "and full report, into this folder (NNN-reference.pcd, NNN-test.pcd, NNN-VARIANT.pcd, "
                 "NNN-VARIANT.txt)");
  app.add_flag("--views", b.views,
               "also imitate the reference and the test scene each seen from one depth camera (drawn "
               "from --view-seed), as seen (@view) and completed (@completed), judged on the complete "
               "objects in the poses returned");
  app.add_option("--view-seed", b.view_seed, "seed of the cameras of --views")->capture_default_str();
  app.add_option("--completion", f->completion,
                 "with --views: how the @completed columns complete the views: columns (the camera's "
                 "shadow down to the table) or revolve (also a solid of revolution where the view fits one)")
      ->check(CLI::IsMember({"columns", "revolve"}))
      ->capture_default_str();
  app.add_option("--precision", f->variant.precision, "arithmetic of the network: fp32, or bf16 on AMX tiles")
      ->check(CLI::IsMember({"fp32", "bf16"}).description(""))
      ->type_name("fp32|bf16");
}

// The variants of --solvers: each solver without ("default") and with
// ("default+feasible") the feasibility terms, as --feasible says, and with
// --oracle also with the oracle filtering the settled results.
std::vector<std::string> variant_names(const VariantFlags& f) {
  std::vector<std::string> names;
  std::stringstream ss(f.solvers);
  std::string s;
  while (std::getline(ss, s, ',')) {
    if (s != "default" && s != "ceres" && s != "adam")
      throw cli::UsageError("--solvers takes default, ceres and adam, not '" + s + "'");
    if (f.feasible_mode != "on") names.push_back(s);
    if (f.feasible_mode != "off") names.push_back(s + "+feasible");
    if (f.feasible_mode != "off" && f.oracle) names.push_back(s + "+feasible+oracle");
  }
  return names;
}

// The benchmark's options from the flags; every variant's imitator options
// are checked before the first imitation, so that a bad flag is a usage
// error, not a failure after the benchmark has started.
ImitationBenchmarkOptions benchmark_options(const Flags& f) {
  ImitationBenchmarkOptions o = f.benchmark;
  o.completion.method = completion_method_from_name(f.completion);
  for (const std::string& name : variant_names(f.variant)) o.variants.push_back({name, variant_options(f.variant, name)});
  o.known = o.never_seen = o.beyond = o.fresh = false;
  for (std::stringstream ss(f.sets); ss.good();) {
    std::string set;
    std::getline(ss, set, ',');
    if (set != "known" && set != "never-seen" && set != "beyond" && set != "fresh")
      throw cli::UsageError("--sets takes known, never-seen, beyond and fresh, not '" + set + "'");
    (set == "known" ? o.known : set == "never-seen" ? o.never_seen : set == "beyond" ? o.beyond : o.fresh) = true;
  }
  if (o.fresh && o.fresh_objects == 0 && f.sets.find("fresh") != std::string::npos &&
      f.sets != Flags().sets)
    throw cli::UsageError("--sets fresh needs --fresh-objects N");
  std::string why;
  if (!o.IsValid(&why)) throw cli::UsageError(why);
  return o;
}

// Refuses an unwritable --csv now, not after the whole benchmark.
void check_csv_writable(const std::string& out_csv) {
  if (out_csv.empty()) return;
  std::error_code ec;
  const fs::path csv(out_csv);
  const fs::path folder = csv.has_parent_path() ? csv.parent_path() : fs::path(".");
  if (fs::is_directory(csv, ec)) throw IoError(out_csv, "is a folder, not a file");
  if (!fs::is_directory(folder, ec) || ::access(folder.c_str(), W_OK) != 0)
    throw IoError(out_csv, "its folder does not exist or is not writable");
}

// Without --dataset: the seed-2 dataset (references the bundled model never
// saw) in a temporary folder, which the caller removes.
fs::path generate_default_dataset() {
  const fs::path temp = fs::temp_directory_path() / ("spatialrel-bench-" + std::to_string(::getpid()));
  SynthOptions so;
  so.seed = 2;
  so.write_examples = false;
  std::cerr << "generating the seed-2 dataset into " << temp << " ...\n";
  generate_dataset(temp.string(), so);
  return temp;
}

// What the run imitates, one line on stderr.
std::string plan(const ImitationBenchmarkCases& cases, const ImitationBenchmarkOptions& options) {
  std::ostringstream s;
  s << cases.count("beyond") << " combinations of relations no class names; " << cases.combinations.size()
    << " combinations (" << cases.left_out_total("known") << " known and " << cases.left_out_total("never-seen")
    << " never-seen pairs left out: their shapes cannot show the relation in "
    << "the reference's roles; " << cases.left_out_total("fresh")
    << " fresh pairs left out: the generator's placer could not show the relation with them), "
    << options.variants.size() << " solvers, " << options.jobs << " jobs\n";
  return s.str();
}

// The run with a progress bar, drawn once the scenes are written.
ImitationBenchmarkSummary run_with_progress(const ImitationBenchmarkOptions& options, const ModelFile& model,
                                            ImitationBenchmarkCases cases) {
  const std::string line = plan(cases, options);
  std::optional<cli::ProgressBar> bar;
  auto progress = [&](const ImitationBenchmarkProgress& p) {
    if (!bar) {
      std::cerr << line;
      bar.emplace("imitate", static_cast<long>(p.total), 30.0);
      return;
    }
    bar->update(static_cast<long>(p.done), std::to_string(p.successes) + " successes");
  };
  try {
    ImitationBenchmarkSummary summary = run_imitation_benchmark(options, model, std::move(cases), progress);
    bar->finish("");
    return summary;
  } catch (...) {
    if (bar) bar->finish("");
    throw;
  }
}

int run(const Flags& flags, int argc, char** argv) {
  ImitationBenchmarkOptions options = benchmark_options(flags);
  const std::string model_path = flags.model_path.empty() ? cli::bundled_model_path() : flags.model_path;
  const ModelFile model = load_model(model_path);
  check_csv_writable(flags.out_csv);
  fs::path temp;
  if (options.dataset.empty()) options.dataset = (temp = generate_default_dataset()).string();
  ImitationBenchmarkCases cases = make_imitation_benchmark_cases(options);
  if (cases.combinations.empty() && !options.only.empty())
    throw cli::UsageError("--only '" + options.only + "' matches no combination");
  const ImitationBenchmarkSummary summary = run_with_progress(options, model, std::move(cases));
  if (!temp.empty()) fs::remove_all(temp);
  std::cout << cli::provenance(argc, argv) << "# model: " << fs::path(model_path).filename().string()
            << ", precision " << flags.variant.precision << ", jobs " << options.jobs << ", threads "
            << flags.variant.threads
            << (options.views ? ", views: camera seed " + std::to_string(options.view_seed) + ", completion " +
                                    flags.completion
                              : std::string())
            << "\n";
  std::cout << summary.Tables();
  if (!flags.out_csv.empty()) cli::write_text_file(flags.out_csv, summary.Csv());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  cli::App app("spatialrel_bench_imitation", "[options]",
               "The imitation benchmark: imitate reference scenes with known and never-seen objects,\n"
               "judged by the relation oracle; the Ceres default and the paper's Adam loop side by side.");
  Flags flags;
  add_case_flags(app, &flags);
  add_variant_flags(app, &flags);
  add_candidate_flags(app, &flags.variant);
  add_run_flags(app, &flags);
  return cli::run(app, argc, argv, [&] { return run(flags, argc, argv); });
}
