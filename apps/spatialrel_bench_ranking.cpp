// spatialrel_bench_ranking: the metric's ranking of the generator's
// placements of a test pair against a reference (ranking_benchmark.hpp) -
// the imitator's ranking step without the imitator. Known objects: the
// references and the test pairs from the generator's fixed catalogue (the
// bundled model trained on other scenes of these objects), no test pair
// sharing an object with its reference. Never-seen objects: the test pairs
// from objects of the seven families with random parameters (--object-seed),
// the references from the catalogue.
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/ranking_benchmark.hpp"
#include "spatialrel/synth.hpp"

using namespace spatialrel;

namespace {

const char* const kDescription = R"(Ranks the generator's placements of a pair of test objects in every
relation and role against a reference scene, with the learned metric: a
case is right when the nearest placement shows the reference's relation
with the reference's base object. Prints top-1 per class for known objects
(the generator's catalogue) and never-seen objects (random shapes of the
same families), the top-1 relation of the wrong cases, and the turn check:
a placement and its copy turned about the vertical nearer to each other
than to any placement of another relation of the same objects; and the
pose check: the reference and a right placement with the placed object
changed alike (upside down, on a side, turned 45 degrees, farther away),
the changed reference nearer the changed placement than the unchanged.)";

std::string percent(int k, int n) {
  if (n == 0) return "-";
  std::ostringstream s;
  s << k << "/" << n << " (" << std::fixed << std::setprecision(0) << 100.0 * k / n << " %)";
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  cli::App app("spatialrel_bench_ranking", "[--model FILE] [options]", kDescription);
  std::vector<std::string> model_paths;
  std::string sets = "known,never-seen", out_csv, precision = "fp32";
  RankingBenchmarkOptions options;
  int random_objects = 70;
  std::uint64_t object_seed = 1001;
  app.add_option("--model", model_paths,
                 "the metric (default: the bundled model); several --model rank the same cases, "
                 "one column each (\"bundled\" names the bundled model)")
      ->type_name("FILE");
  app.add_option("--sets", sets, "object sets: known, never-seen or both")->capture_default_str();
  app.add_option("--references", options.references_per_class, "reference scenes per class")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_option("--pairs", options.pairs_per_reference, "test pairs per reference")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--placements", options.placements_per_class, "placements per relation and role")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--random-objects", random_objects, "never-seen objects: how many random shapes")
      ->check(CLI::Range(14, 100000))
      ->capture_default_str();
  app.add_option("--object-seed", object_seed, "never-seen objects: their seed")->capture_default_str();
  app.add_option("--seed", options.seed, "seed of the references, pairs and placements")->capture_default_str();
  app.add_option("--csv", out_csv, "write every case to this CSV file")->type_name("FILE");
  app.add_option("--precision", precision, "arithmetic of the network: fp32, or bf16 on AMX tiles")
      ->check(CLI::IsMember({"fp32", "bf16"}))
      ->capture_default_str();
  return cli::run(app, argc, argv, [&] {
    const bool known = sets.find("known") != std::string::npos;
    const bool unseen = sets.find("never-seen") != std::string::npos;
    if (!known && !unseen) throw cli::UsageError("--sets names neither known nor never-seen");
    options.precision = precision == "bf16" ? Precision::kBf16 : Precision::kFp32;
    // The models by their file names: a full path is one of this machine's.
    if (model_paths.empty()) model_paths = {"bundled"};
    std::vector<ModelFile> models;
    std::vector<std::string> model_names;
    for (const std::string& path : model_paths) {
      const bool bundled = path == "bundled";
      models.push_back(load_model(bundled ? cli::bundled_model_path() : path));
      model_names.push_back(bundled ? "default.srm (bundled)" : std::filesystem::path(path).filename().string());
    }
    std::vector<const ModelFile*> model_list;
    for (const ModelFile& m : models) model_list.push_back(&m);
    std::cout << cli::provenance(argc, argv);
    for (std::size_t m = 0; m < models.size(); ++m) std::cout << "# model " << m + 1 << ": " << model_names[m] << "\n";
    std::cerr << "preparing the objects ...\n";
    const ObjectArranger catalogue;
    ArrangerOptions ro;
    ro.random_objects = random_objects;
    ro.random_object_seed = object_seed;
    const ObjectArranger random_shapes = unseen ? ObjectArranger(ro) : ObjectArranger();

    std::ostringstream csv;
    csv << "set,model,reference,test,relation,base,top_relation,top_base,correct,placements,rank_of_right\n";
    // One column per (set, model).
    std::vector<std::pair<std::string, RankingSummary>> results;
    for (const std::string set : {"known", "never-seen"}) {
      if ((set == "known" && !known) || (set == "never-seen" && !unseen)) continue;
      const int total = kNumRelations * options.references_per_class * options.pairs_per_reference;
      cli::ProgressBar bar("ranking, " + set, total);
      const std::vector<RankingSummary> s = run_ranking_benchmark(
          model_list, catalogue, set == "known" ? catalogue : random_shapes, options,
          [&](const RankingProgress& p) { bar.update(p.done, std::to_string(p.correct) + " right (model 1)"); });
      bar.finish(std::to_string(s.front().total_correct()) + " right (model 1)");
      for (std::size_t m = 0; m < s.size(); ++m) {
        for (const RankingCase& c : s[m].cases) {
          csv << set << "," << model_names[m] << "," << c.reference << "," << c.test << ","
              << relation_name(c.relation) << "," << c.base << "," << relation_name(c.top_relation) << ","
              << c.top_base << "," << (c.correct ? 1 : 0) << "," << c.placements << "," << c.rank_of_right << "\n";
        }
        results.emplace_back(set + (s.size() > 1 ? ", model " + std::to_string(m + 1) : std::string()), s[m]);
      }
    }

    std::cout << "\n| class |";
    for (const auto& r : results) std::cout << " top-1, " << r.first << " |";
    std::cout << "\n|---|";
    for (std::size_t i = 0; i < results.size(); ++i) std::cout << "---|";
    std::cout << "\n";
    for (int c = 0; c < kNumRelations; ++c) {
      std::cout << "| " << relation_name(static_cast<Relation>(c)) << " |";
      for (const auto& r : results) {
        std::cout << " " << percent(r.second.correct_per_class[c], r.second.cases_per_class[c]) << " |";
      }
      std::cout << "\n";
    }
    std::cout << "| **all** |";
    for (const auto& r : results) std::cout << " **" << percent(r.second.total_correct(), r.second.total_cases()) << "** |";
    std::cout << "\n| right relation, other base |";
    for (const auto& r : results) std::cout << " " << r.second.roles_swapped << " |";
    std::cout << "\n| turn check holds |";
    for (const auto& r : results) std::cout << " " << percent(r.second.turn_holds, r.second.turn_checks) << " |";
    for (std::size_t k = 0; k < kPoseChangeNames.size(); ++k) {
      std::cout << "\n| pose check, " << kPoseChangeNames[k] << " |";
      for (const auto& r : results) std::cout << " " << percent(r.second.pose_holds[k], r.second.pose_checks[k]) << " |";
    }
    std::cout << "\n| seconds (the set, all models) |";
    for (const auto& r : results) std::cout << " " << std::fixed << std::setprecision(0) << r.second.seconds << " |";
    std::cout << "\n";
    for (const auto& r : results) {
      std::cout << "\nTop-1 relation (rows: the reference's), " << r.first << ":\n\n| |";
      for (int c = 0; c < kNumRelations; ++c) std::cout << " " << relation_name(static_cast<Relation>(c)) << " |";
      std::cout << "\n|---|";
      for (int c = 0; c < kNumRelations; ++c) std::cout << "---|";
      std::cout << "\n";
      for (int c = 0; c < kNumRelations; ++c) {
        std::cout << "| " << relation_name(static_cast<Relation>(c)) << " |";
        for (int d = 0; d < kNumRelations; ++d) std::cout << " " << r.second.confusion[c][d] << " |";
        std::cout << "\n";
      }
    }
    if (!out_csv.empty()) cli::write_text_file(out_csv, csv.str());
    return 0;
  });
}
