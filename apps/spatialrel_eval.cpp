// spatialrel_eval: nearest-neighbour retrieval accuracy of a learned metric
// (paper Table I, docs/method.md §9) per cross-validation split, with a hand-made
// geometric baseline measured on the same scenes.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/evaluation.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/visualize.hpp"

namespace {

const char* const kDescription = R"(For every test scene of a split, takes its 5 nearest test scenes under the
learned metric and counts how many share its label: "3-out-of-5" is the
share of test scenes with at least 3, "5-out-of-5" with all 5 (Table I of
the paper). A baseline metric on hand-made features (centroid offsets in
units of object size, gaps and bounding-box overlaps, tilt angles) is
evaluated on the same scenes.

A model must not have seen the test scenes: train one model per split and
name them with {split}, e.g. --model models/split{split}.srm. A model
without {split} is evaluated on every split given (only meaningful when it
was trained on none of them).

--views: the dataset has depth-camera views (spatialrel_synth --views;
views.tsv): each test scene with a view is also embedded as its camera saw
it, and 3-out-of-5 is reported for complete scenes among complete ones,
views among views, and views among the complete scenes (a view's own
complete scene excluded), with the baseline on complete scenes and on
views.)";

std::vector<int> parse_splits(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto dash = item.find('-');
    try {
      if (dash == std::string::npos) {
        out.push_back(std::stoi(item));
      } else {
        const int a = std::stoi(item.substr(0, dash)), b = std::stoi(item.substr(dash + 1));
        for (int k = a; k <= b; ++k) out.push_back(k);
      }
    } catch (const std::exception&) {
      throw spatialrel::cli::UsageError("--splits: '" + item + "' is not a split number or range");
    }
  }
  for (int k : out) {
    if (k < 1) throw spatialrel::cli::UsageError("--splits: splits are numbered from 1");
  }
  if (out.empty()) throw spatialrel::cli::UsageError("--splits is empty");
  return out;
}

std::string model_for(const std::string& pattern, int split) {
  const std::string key = "{split}";
  std::string s = pattern;
  for (auto p = s.find(key); p != std::string::npos; p = s.find(key)) s.replace(p, key.size(), std::to_string(split));
  return s;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return v.size() < 2 ? 0 : std::sqrt(s / static_cast<double>(v.size()));
}

struct Flags {
  std::string dataset_dir;
  std::string model_pattern;
  std::string splits;  // empty: not given
  std::string kind = "random";
  bool all_scenes = false;
  bool views = false;
  std::string plot;
  std::string precision = spatialrel::to_string(spatialrel::kDefaultPrecision);
};

int run(const Flags& flags) {
  using namespace spatialrel;
  const bool all_scenes = flags.all_scenes;
  const std::string& dataset_dir = flags.dataset_dir;
  const std::string& model_pattern = flags.model_pattern;
  const std::string& kind = flags.kind;
  const std::string& plot = flags.plot;
  const std::vector<int> splits =
      all_scenes ? std::vector<int>{0} : parse_splits(flags.splits.empty() ? "1" : flags.splits);

  DatasetLoadOptions lo;
  lo.splits = kind == "object" ? SplitKind::kObjectDisjoint : SplitKind::kRandom;
  lo.num_splits = *std::max_element(splits.begin(), splits.end());  // 0 for --all-scenes
  lo.load_views = flags.views;
  const Dataset dataset = load_dataset(dataset_dir, lo);
  if (flags.views && !dataset.has_views()) {
    throw DataError(dataset_dir, "--views: the dataset has no views (views.tsv; spatialrel_synth --views-only "
                                 "--out DIR adds them)");
  }
  // --views: per split, 3-out-of-5 of complete / views / views among
  // complete / baseline complete / baseline views, and views by relation
  // and base.
  std::vector<std::vector<double>> v3(6);
  std::vector<std::string> view_rows;

  std::vector<double> l3, l5, b3, b5, r3, r5, rb3, rb5;  // r: relation and base
  const int L = dataset.num_labels();
  std::vector<std::vector<int>> confusion(static_cast<std::size_t>(L), std::vector<int>(L, 0));
  std::cout << std::fixed << std::setprecision(1);
  std::cout << "split  scenes  learned 3/5  5/5   baseline 3/5  5/5   d_similar d_dissimilar\n";
  cli::ProgressBar bar("eval", static_cast<long>(splits.size()), 30.0);
  for (std::size_t s = 0; s < splits.size(); ++s) {
    const int k = splits[s];
    const ModelFile model = load_model(model_for(model_pattern, k));
    std::vector<int> test;
    if (all_scenes) {
      for (std::size_t i = 0; i < dataset.scenes.size(); ++i) test.push_back(static_cast<int>(i));
    } else {
      test = dataset.splits[static_cast<std::size_t>(k - 1)].test;
    }
    Precision precision = kDefaultPrecision;
    parse_precision(flags.precision, &precision);  // checked by the parser
    const SplitEvaluation e = evaluate_scenes(dataset, test, model, precision);  // its own projection
    if (flags.views) {
      const ViewEvaluation ve = evaluate_views(dataset, test, model, precision);
      const double row[6] = {100 * ve.complete.three_of_five,         100 * ve.views.three_of_five,
                             100 * ve.views_to_complete.three_of_five, 100 * ve.baseline_complete.three_of_five,
                             100 * ve.baseline_views.three_of_five,    100 * ve.views_roles.three_of_five};
      std::ostringstream line;
      line << std::fixed << std::setprecision(1) << std::setw(5)
           << (all_scenes ? std::string("all") : std::to_string(k)) << std::setw(8) << ve.scenes;
      for (int c = 0; c < 6; ++c) {
        if (c == 5 && !ve.has_roles) continue;
        v3[static_cast<std::size_t>(c)].push_back(row[c]);
        line << std::setw(c == 0 ? 14 : 12) << row[c];
      }
      if (ve.without_view > 0) line << "   (" << ve.without_view << " without a view)";
      view_rows.push_back(line.str());
    }
    l3.push_back(100 * e.learned.three_of_five);
    l5.push_back(100 * e.learned.five_of_five);
    b3.push_back(100 * e.baseline.three_of_five);
    b5.push_back(100 * e.baseline.five_of_five);
    if (e.has_roles) {
      r3.push_back(100 * e.learned_roles.three_of_five);
      r5.push_back(100 * e.learned_roles.five_of_five);
      rb3.push_back(100 * e.baseline_roles.three_of_five);
      rb5.push_back(100 * e.baseline_roles.five_of_five);
    }
    for (int i = 0; i < L; ++i)
      for (int j = 0; j < L; ++j) confusion[i][j] += e.learned.confusion[i][j];
    std::cout << std::setw(5) << (all_scenes ? std::string("all") : std::to_string(k)) << std::setw(8) << e.learned.scenes << std::setw(13) << l3.back()
              << std::setw(6) << l5.back() << std::setw(15) << b3.back() << std::setw(6) << b5.back()
              << std::setprecision(3) << std::setw(12) << e.mean_similar << std::setw(13)
              << e.mean_dissimilar << std::setprecision(1) << "\n";
    if (s == 0 && !plot.empty()) {
      write_embedding_plot_png(plot, e.embeddings, e.labels, dataset.label_names,
                               (all_scenes ? std::string("all scenes") : "split " + std::to_string(k) + " test scenes") +
                                   ", first two principal components");
    }
    bar.update(static_cast<long>(s + 1), "split " + std::to_string(k));
  }
  bar.finish("");
  std::cout << "mean   learned 3-out-of-5 " << mean(l3) << " % +- " << stddev(l3) << ", 5-out-of-5 "
            << mean(l5) << " % +- " << stddev(l5) << "\n"
            << "       baseline 3-out-of-5 " << mean(b3) << " % +- " << stddev(b3) << ", 5-out-of-5 "
            << mean(b5) << " % +- " << stddev(b5) << "\n";
  if (!r3.empty()) {
    // The dataset names base objects: a neighbour counts only with the same
    // relation and the same base.
    std::cout << "roles  learned 3-out-of-5 " << mean(r3) << " % +- " << stddev(r3) << ", 5-out-of-5 " << mean(r5)
              << " % +- " << stddev(r5) << " (relation and base)\n"
              << "       baseline 3-out-of-5 " << mean(rb3) << " % +- " << stddev(rb3) << ", 5-out-of-5 "
              << mean(rb5) << " % +- " << stddev(rb5) << " (relation and base)\n";
  }
  if (flags.views) {
    std::cout << "\nsingle views, learned 3-out-of-5 (queries among references): complete among complete, views "
                 "among views, views among complete; the baseline's; views by relation and base\n"
              << "split  scenes  compl/compl  view/view  view/compl  base c/c   base v/v   v/v roles\n";
    for (const std::string& r : view_rows) std::cout << r << "\n";
    std::cout << "views  learned 3-out-of-5: complete " << mean(v3[0]) << " %, views " << mean(v3[1])
              << " %, views among complete " << mean(v3[2]) << " %; baseline complete " << mean(v3[3])
              << " %, views " << mean(v3[4]) << " %";
    if (!v3[5].empty()) std::cout << "; views by relation and base " << mean(v3[5]) << " %";
    std::cout << "\n";
  }
  std::cout << "\nconfusion of the learned metric (rows: true label, columns: majority of the 5 "
               "nearest), summed over the splits\n";
  std::cout << std::setw(18) << "";
  for (int j = 0; j < L; ++j) std::cout << std::setw(6) << j;
  std::cout << "\n";
  for (int i = 0; i < L; ++i) {
    std::string name = std::to_string(i) + " " + dataset.label_names[static_cast<std::size_t>(i)];
    if (name.size() > 17) name.resize(17);
    std::cout << std::left << std::setw(18) << name << std::right;
    for (int j = 0; j < L; ++j) std::cout << std::setw(6) << confusion[i][j];
    std::cout << "\n";
  }
  if (!plot.empty()) std::cout << "wrote " << plot << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = spatialrel::cli;
  cli::App app("spatialrel_eval", "--dataset DIR --model MODEL.srm [options]", kDescription);
  Flags f;
  app.add_option("--dataset", f.dataset_dir, "dataset root")->required()->type_name("DIR");
  app.add_option("--model", f.model_pattern, "model file, may contain {split}")
      ->required()
      ->type_name("FILE");
  auto* splits = app.add_option("--splits", f.splits, "e.g. 1,2,3 or 1-15 (default: 1)")
                     ->type_name("LIST");
  app.add_option("--kind", f.kind, "random splits or object-disjoint splits")
      ->check(CLI::IsMember({"random", "object"}).description(""))
      ->type_name("random|object");
  app.add_flag("--all-scenes", f.all_scenes,
               "evaluate every scene of the dataset as one test set (for a model trained on "
               "another dataset, e.g. one generated with another seed)")
      ->excludes(splits);
  app.add_flag("--views", f.views,
               "also evaluate on the dataset's depth-camera views (views.tsv): views among views and among "
               "complete scenes, beside complete scenes");
  app.add_option("--plot", f.plot, "2-D embedding plot of the first split's test scenes")
      ->type_name("FILE.png");
  app.add_option("--precision", f.precision,
                 "arithmetic of the network: fp32, or bf16 on the CPU's AMX tiles (fp32 where "
                 "the CPU has none)")
      ->check(CLI::IsMember({"fp32", "bf16"}).description(""))
      ->type_name("fp32|bf16");
  return cli::run(app, argc, argv, [&] { return run(f); });
}
