// spatialrel_train: learns the metric on a dataset in the Freiburg layout
// (the Freiburg Spatial Relations dataset or one made by spatialrel_synth).
#include <omp.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "cli.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/training.hpp"

namespace {

const char* const kUsage = R"(usage: spatialrel_train --dataset DIR --out MODEL.srm [options]

Trains the metric network on the scenes of a dataset (Freiburg layout) as a
triplet network (paper Sec. IV-A, V-A). The model file is written every
--checkpoint-every steps and at the end, always through a temporary file.
Ctrl-C saves a checkpoint and exits (status 130); --resume continues it and
gives the same weights as an uninterrupted run (same seed and --threads).

  --dataset DIR            dataset root (objects/, labels.tsv, scenes.txt, ...)
  --out FILE               model file to write (required)
  --split K | --all        train on split K's training scenes (1-based) or on
                           every scene (default --all)
  --splits random|object   which split files --split refers to (default random)
  --iterations N           steps in total (default 14000)
  --batch T                triplets per step (default 100)
  --resolution H           projection and network input size (default 100)
  --loss softmax|paper     the reference code's softmax-ratio loss or eq. (4)
                           of the paper (default softmax: with eq. (4) the
                           pilot runs collapsed or diverged, see
                           data/models/README.md)
  --triplets sampled|batch-all
                           the loss on the sampled triplets (SPEC section 5),
                           or on every valid triplet among the batch's
                           3 x T scenes (default sampled)
  --optimizer sgd|adam     SGD with momentum and warm restarts, or Adam
                           (default sgd)
  --lr X                   initial learning rate (default 0.001)
  --sgdr-period N          steps of the first cosine period (default 1500)
  --seed S                 seed of initialisation, sampling and augmentation
                           (default 1)
  --threads N              OpenMP threads (default: all cores)
  --checkpoint-every N     steps between checkpoints (default 500)
  --resume                 continue the model in --out (the options that
                           shape training must be the ones it was started with)
  -h, --help               this text
)";

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted.store(true); }

int run(spatialrel::cli::Args& args) {
  using namespace spatialrel;
  const std::string dataset_dir = args.value_or("dataset", "");
  const std::string out = args.value_or("output", args.value_or("out", ""));
  const bool all = args.flag("all");
  const long split = args.integer_or("split", 0);
  const std::string kind = args.value_or("splits", "random");
  TrainingOptions o;
  o.iterations = static_cast<std::uint64_t>(args.integer_or("iterations", 14000));
  o.batch_triplets = static_cast<int>(args.integer_or("batch", 100));
  o.projection.resolution = static_cast<int>(args.integer_or("resolution", 100));
  const std::string loss = args.value_or("loss", "softmax");
  const std::string optimizer = args.value_or("optimizer", "sgd");
  const std::string triplets = args.value_or("triplets", "sampled");
  o.optimizer.learning_rate = args.number_or("lr", o.optimizer.learning_rate);
  o.optimizer.sgdr_period = static_cast<int>(args.integer_or("sgdr-period", o.optimizer.sgdr_period));
  o.seed = static_cast<std::uint64_t>(args.integer_or("seed", 1));
  const long threads = args.integer_or("threads", 0);
  o.checkpoint_every = static_cast<std::uint64_t>(args.integer_or("checkpoint-every", 500));
  const bool resume = args.flag("resume");
  args.positionals(0, 0);

  if (dataset_dir.empty()) throw cli::UsageError("--dataset DIR is required");
  if (out.empty()) throw cli::UsageError("--out MODEL.srm is required");
  if (all && split != 0) throw cli::UsageError("give either --split K or --all");
  if (split < 0) throw cli::UsageError("--split must be >= 1");
  if (kind != "random" && kind != "object") throw cli::UsageError("--splits is random or object");
  if (loss == "paper") {
    o.step.loss.type = LossOptions::Type::kPaperHinge;
  } else if (loss == "softmax") {
    o.step.loss.type = LossOptions::Type::kSoftmaxRatio;
  } else {
    throw cli::UsageError("--loss is paper or softmax");
  }
  if (triplets == "batch-all") {
    o.step.loss.triplets = LossOptions::Triplets::kAllInBatch;
  } else if (triplets != "sampled") {
    throw cli::UsageError("--triplets is sampled or batch-all");
  }
  if (optimizer == "adam") {
    o.optimizer.type = OptimizerOptions::Type::kAdam;
  } else if (optimizer != "sgd") {
    throw cli::UsageError("--optimizer is sgd or adam");
  }
  if (threads < 0) throw cli::UsageError("--threads must be >= 1");
  if (threads > 0) omp_set_num_threads(static_cast<int>(threads));
  o.checkpoint_path = out;
  std::string why;
  if (!o.IsValid(&why)) throw cli::UsageError(why);

  DatasetLoadOptions lo;
  lo.splits = kind == "object" ? SplitKind::kObjectDisjoint : SplitKind::kRandom;
  if (split == 0) lo.num_splits = 0;
  if (split > 0) lo.num_splits = static_cast<int>(split);
  const Dataset dataset = load_dataset(dataset_dir, lo);
  for (const auto& w : dataset.warnings) std::cerr << "warning: " << w << "\n";
  const std::vector<int> scenes = training_scenes(dataset, static_cast<int>(split));

  // The options that shape the weights, kept in the model so that --resume
  // can refuse a command that would not continue the same run.
  std::ostringstream lr;
  lr << std::setprecision(17) << o.optimizer.learning_rate;
  const std::map<std::string, std::string> shaping = {
      {"training.loss", loss},           {"training.triplets", triplets},
      {"training.optimizer", optimizer}, {"training.lr", lr.str()},
      {"training.batch", std::to_string(o.batch_triplets)},
      {"training.sgdr_period", std::to_string(o.optimizer.sgdr_period)}};
  ModelFile model = [&] {
    if (!resume) return make_training_model(o, NetworkArchitecture::Paper(o.projection.resolution));
    ModelFile m = load_model(out, NetworkArchitecture::Paper(o.projection.resolution));
    if (m.training.seed != o.seed) {
      throw cli::UsageError("--resume: " + out + " was trained with --seed " +
                            std::to_string(m.training.seed) + ", not " + std::to_string(o.seed));
    }
    for (const auto& [key, value] : shaping) {
      const auto it = m.settings.find(key);
      // Models from before these keys were recorded resume on trust.
      if (it != m.settings.end() && it->second != value) {
        throw cli::UsageError("--resume: " + out + " was trained with " + key + " = " +
                              it->second + ", not " + value);
      }
    }
    return m;
  }();
  for (const auto& [key, value] : shaping) model.settings[key] = value;
  model.training.dataset = std::filesystem::path(dataset_dir).filename().string() +
                           (split ? " split " + std::to_string(split) + " (" + kind + ")" : " all");
  model.settings["training.threads"] = std::to_string(omp_get_max_threads());
  std::cerr << "training on " << scenes.size() << " scenes, " << dataset.num_labels()
            << " labels, from step " << model.training.iterations << " to " << o.iterations
            << ", " << o.batch_triplets << " triplets per step, " << omp_get_max_threads()
            << " threads, kernels " << Network::kernel_isa() << "\n";

  std::signal(SIGINT, on_sigint);
  cli::ProgressBar bar("train", static_cast<long>(o.iterations), 30.0);
  TrainingCallbacks callbacks;
  callbacks.should_stop = [] { return g_interrupted.load(); };
  callbacks.on_progress = [&](const TrainingProgress& p) {
    std::ostringstream s;
    s << std::setprecision(3) << "loss " << p.stats.loss << " lr " << p.learning_rate << " d+ "
      << p.stats.mean_positive_distance << " d- " << p.stats.mean_negative_distance << " left "
      << cli::format_duration(p.seconds_left);
    bar.update(static_cast<long>(p.iteration), s.str());
  };
  const TrainingSummary summary = train(dataset, scenes, o, &model, callbacks);
  bar.finish(summary.BriefReport());
  if (summary.stopped) {
    std::cerr << "interrupted at step " << summary.iterations << "; checkpoint saved to " << out
              << "; continue with the same command and --resume\n";
    return 130;
  }
  std::cout << "wrote " << out << " (" << summary.iterations << " steps)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return spatialrel::cli::run(argc, argv, kUsage, run); }
