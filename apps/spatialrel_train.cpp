// spatialrel_train: learns the metric on a dataset in the Freiburg layout
// (the Freiburg Spatial Relations dataset or one made by spatialrel_synth).
#include <omp.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "camera_flags.hpp"
#include "cli.hpp"
#include "processes.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/training.hpp"

namespace {

const char* const kDescription = R"(Trains the metric network on the scenes of a dataset (Freiburg layout) as a
triplet network (paper Sec. IV-A, V-A). The model file is written every
--checkpoint-every steps and at the end, always through a temporary file.
Ctrl-C saves a checkpoint and exits (status 130); --resume continues it and
gives the same weights as an uninterrupted run (same seed).

Data-parallel: mpirun -np N spatialrel_train ... (tools built with MPI) shares
every step's scenes among the N processes; the weights are bit-identical to
one process's when N is a power of two dividing the gradient blocks (8).
Under mpirun, kill -USR1 the mpirun process to stop after a checkpoint.)";

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted.store(true); }

struct Flags {
  std::vector<std::string> dataset_dirs;
  std::string out;
  bool all = false;
  long split = 0;
  std::string kind = "random";
  std::string loss = "softmax";
  std::string optimizer = "sgd";
  std::string triplets = "sampled";
  std::string roles = "keep";
  std::string precision = spatialrel::to_string(spatialrel::kDefaultPrecision);
  long threads = 0;
  bool resume = false;
  std::string init;  // --init: start from this model's weights
  double metric_span = -1;  // --metric-span (< 0: not given)
  spatialrel::cli::Processes* processes = nullptr;
  double log_seconds = 30.0;
  spatialrel::cli::CameraFlags camera;
  bool camera_given = false;
  spatialrel::TrainingOptions o;
};

// The choices of the command line in flags.o, the combinations the parser
// cannot check refused as usage errors, and the threads of this process.
void apply_flags(Flags& flags) {
  using namespace spatialrel;
  TrainingOptions& o = flags.o;
  if (flags.all && flags.split != 0) throw cli::UsageError("give either --split K or --all");
  if (flags.split != 0 && flags.dataset_dirs.size() > 1) {
    throw cli::UsageError("--split K needs one --dataset: a split belongs to its dataset");
  }
  // The choices were checked by the parser (CLI::IsMember).
  o.step.loss.type =
      flags.loss == "paper" ? LossOptions::Type::kPaperHinge : LossOptions::Type::kSoftmaxRatio;
  if (flags.triplets == "batch-all") o.step.loss.triplets = LossOptions::Triplets::kAllInBatch;
  if (flags.optimizer == "adam") o.optimizer.type = OptimizerOptions::Type::kAdam;
  o.keep_roles = flags.roles == "keep";
  parse_precision(flags.precision, &o.step.precision);
  if (flags.metric_span >= 0) o.projection.metric_span = flags.metric_span;
  const cli::Processes& processes = *flags.processes;
  if (flags.threads > 0) {
    omp_set_num_threads(static_cast<int>(flags.threads));
  } else if (processes.local_size() > 1 && std::getenv("OMP_NUM_THREADS") == nullptr) {
    // The cores of this machine shared among its ranks.
    omp_set_num_threads(std::max(1, omp_get_max_threads() / processes.local_size()));
  }
  if (flags.camera_given && !(o.view_share > 0)) throw cli::UsageError("the --view-* flags need --view-share > 0");
  if (o.view_share > 0) {
    o.views = flags.camera.options();
  }
  o.checkpoint_path = flags.out;
  std::string why;
  if (!o.IsValid(&why)) throw cli::UsageError(why);
}

// The scenes to train on: the datasets given, as one, and split K's
// training scenes of it (every scene without --split).
struct TrainingData {
  spatialrel::Dataset dataset;
  std::string name;  // the datasets' folder names, for the model file
  std::vector<int> scenes;
};

// Loads the training data; the lead rank prints the datasets' warnings.
TrainingData load_training_data(const Flags& flags, bool lead) {
  using namespace spatialrel;
  DatasetLoadOptions lo;
  lo.splits = flags.kind == "object" ? SplitKind::kObjectDisjoint : SplitKind::kRandom;
  if (flags.split == 0) lo.num_splits = 0;
  if (flags.split > 0) lo.num_splits = static_cast<int>(flags.split);
  std::vector<Dataset> parts;
  for (const std::string& dir : flags.dataset_dirs) parts.push_back(load_dataset(dir, lo));
  // One dataset keeps its splits for --split; merge_datasets has none to
  // give (the parts' splits would not partition the joined scenes).
  TrainingData data{parts.size() == 1 ? std::move(parts[0]) : merge_datasets(std::move(parts)), {}, {}};
  const Dataset& dataset = data.dataset;
  for (const std::string& dir : flags.dataset_dirs) {
    data.name += (data.name.empty() ? "" : "+") + std::filesystem::path(dir).filename().string();
  }
  if (lead) {
    for (const auto& w : dataset.warnings) std::cerr << "warning: " << w << "\n";
  }
  data.scenes = training_scenes(dataset, static_cast<int>(flags.split));
  if (lead && flags.o.keep_roles &&
      std::none_of(dataset.scenes.begin(), dataset.scenes.end(), [](const DatasetScene& s) { return s.base >= 0; })) {
    std::cerr << "warning: " << dataset.root
              << ": labels.tsv names no base object (no BASE column): every scene is swapped at random, so the "
                 "metric will not tell the roles apart\n";
  }
  return data;
}

// The options that shape the weights, kept in the model so that --resume
// can refuse a command that would not continue the same run.
std::map<std::string, std::string> shaping_settings(const Flags& flags, const std::string& init_name) {
  using namespace spatialrel;
  const TrainingOptions& o = flags.o;
  std::ostringstream lr;
  lr << std::setprecision(17) << o.optimizer.learning_rate;
  std::ostringstream same_objects;
  same_objects << o.same_objects_negative_probability << "/" << o.near_miss_share
               << (o.lean_near_miss ? "/lean" : "");
  std::ostringstream pose_contrasts;
  pose_contrasts << o.pose_contrast_probability;
  std::ostringstream metric_span;
  metric_span << o.projection.metric_span;
  std::ostringstream views;
  views << o.view_share;
  if (o.view_share > 0) views << "; " << cli::CameraFlags::describe(o.views);
  return {{"training.loss", flags.loss},
          {"training.triplets", flags.triplets},
          {"training.optimizer", flags.optimizer},
          {"training.lr", lr.str()},
          {"training.batch", std::to_string(o.batch_triplets)},
          {"training.sgdr_period", std::to_string(o.optimizer.sgdr_period)},
          {"training.gradient_blocks", std::to_string(o.gradient_blocks)},
          {"training.init", init_name},
          {"training.roles", flags.roles},
          {"training.same_objects", same_objects.str()},
          {"training.pose_contrasts", pose_contrasts.str()},
          {"training.metric_span", metric_span.str()},
          {"training.views", views.str()},
          // What runs, not what was asked for: bf16 is fp32 without AMX.
          {"training.precision", to_string(Network::effective_precision(o.step.precision))}};
}

// --resume: the model in --out, refused when it was started with another
// seed or other shaping options.
spatialrel::ModelFile resumed_model(const Flags& flags, const spatialrel::NetworkArchitecture& architecture,
                                    const std::map<std::string, std::string>& shaping) {
  using namespace spatialrel;
  const std::string& out = flags.out;
  ModelFile m = load_model(out, architecture);
  if (m.training.seed != flags.o.seed) {
    throw cli::UsageError("--resume: " + out + " was trained with --seed " + std::to_string(m.training.seed) +
                          ", not " + std::to_string(flags.o.seed));
  }
  for (const auto& [key, value] : shaping) {
    const auto it = m.settings.find(key);
    // Models from before these keys were recorded resume on trust.
    if (it != m.settings.end() && it->second != value) {
      std::string why = "--resume: " + out + " was trained with " + key + " = " + it->second + ", not " + value;
      // A bf16 run moved to a CPU without AMX-BF16 would continue in fp32:
      // say so rather than leave "not fp32" unexplained after --precision bf16.
      if (key == "training.precision" && flags.o.step.precision == Precision::kBf16 &&
          Network::effective_precision(Precision::kBf16) == Precision::kFp32) {
        why += " (--precision bf16 runs as fp32 here: this CPU or kernel has no AMX-BF16, or SPATIALREL_ISA is "
               "below amx; a bf16 run resumes bit-exactly only on a CPU with AMX)";
      }
      throw cli::UsageError(why);
    }
  }
  return m;
}

// The model to train: resumed, or fresh with --init's weights when given;
// with the run's settings recorded.
spatialrel::ModelFile start_model(const Flags& flags, const TrainingData& data,
                                  const spatialrel::NetworkArchitecture& architecture,
                                  const std::optional<spatialrel::ModelFile>& init,
                                  const std::map<std::string, std::string>& shaping) {
  using namespace spatialrel;
  ModelFile model = [&] {
    if (flags.resume) return resumed_model(flags, architecture, shaping);
    ModelFile m = make_training_model(flags.o, architecture);
    if (init) {
      m.network = init->network;
      m.settings["training.init_from"] =
          init->training.dataset + ", " + std::to_string(init->training.iterations) + " steps";
    }
    return m;
  }();
  for (const auto& [key, value] : shaping) model.settings[key] = value;
  const long split = flags.split;
  model.training.dataset =
      data.name + (split ? " split " + std::to_string(split) + " (" + flags.kind + ")" : " all");
  model.settings["training.threads"] = std::to_string(omp_get_max_threads());
  model.settings["training.processes"] = std::to_string(flags.processes->size());
  return model;
}

// The first lines of a run that starts (bad input fails with one line), and
// a warning on every rank bound to fewer cores than it has threads.
void announce(const Flags& flags, const TrainingData& data, const spatialrel::ModelFile& model) {
  using namespace spatialrel;
  const cli::Processes& processes = *flags.processes;
  const bool lead = processes.rank() == 0;
  if (lead) {
    std::cerr << processes.size() << (processes.size() == 1 ? " process" : " processes") << " ("
              << processes.backend() << "), " << omp_get_max_threads()
              << (omp_get_max_threads() == 1 ? " thread" : " threads") << " each\n";
  }
  // mpirun binds each rank to a core by default (up to two ranks): more
  // threads than the cores a process may use only take turns.
  cpu_set_t allowed;
  if (sched_getaffinity(0, sizeof(allowed), &allowed) == 0 && CPU_COUNT(&allowed) < omp_get_max_threads()) {
    std::cerr << "warning: rank " << processes.rank() << " may run on " << CPU_COUNT(&allowed)
              << " core(s) only but has " << omp_get_max_threads()
              << " threads (mpirun --bind-to none lifts the binding)\n";
  }
  const TrainingOptions& o = flags.o;
  if (lead) {
    std::cerr << "training on " << data.scenes.size() << " scenes, " << data.dataset.num_labels()
              << " labels, from step " << model.training.iterations << " to " << o.iterations << ", "
              << o.batch_triplets << " triplets per step, " << omp_get_max_threads() << " threads, kernels "
              << Network::kernel_isa(o.step.precision) << "\n";
    if (o.view_share > 0) {
      std::cerr << "single views: each scene with probability " << o.view_share << " seen by a depth camera ("
                << cli::CameraFlags::describe(o.views) << ")\n";
    }
  }
}

// Trains with a progress bar until done or interrupted (Ctrl-C, or SIGUSR1
// forwarded by mpirun); returns the exit status: 0, or 130 when stopped.
int train_and_report(Flags& flags, const TrainingData& data, spatialrel::ModelFile* model) {
  using namespace spatialrel;
  cli::Processes& processes = *flags.processes;
  std::signal(SIGINT, on_sigint);
  std::signal(SIGUSR1, on_sigint);  // what mpirun forwards to the ranks
  cli::ProgressBar bar("train", static_cast<long>(flags.o.iterations), flags.log_seconds);
  TrainingCallbacks callbacks;
  callbacks.should_stop = [] { return g_interrupted.load(); };
  callbacks.on_progress = [&](const TrainingProgress& p) {
    std::ostringstream s;
    s << std::setprecision(3) << "loss " << p.stats.loss << " lr " << p.learning_rate << " d+ "
      << p.stats.mean_positive_distance << " d- " << p.stats.mean_negative_distance << " left "
      << cli::format_duration(p.seconds_left);
    bar.update(static_cast<long>(p.iteration), s.str());
  };
  TrainingSummary summary;
  try {
    summary = train(data.dataset, data.scenes, flags.o, model, callbacks, processes.communicator());
  } catch (const std::exception& e) {
    if (processes.size() == 1) throw;
    // The other ranks may be waiting for this one in a collective call.
    std::cerr << "error: rank " << processes.rank() << ": " << e.what() << "\n";
    processes.abort(1);
  }
  if (processes.rank() != 0) return summary.stopped ? 130 : 0;
  bar.finish(summary.BriefReport());
  if (summary.stopped) {
    std::cerr << "interrupted at step " << summary.iterations << "; checkpoint saved to " << flags.out
              << "; continue with the same command and --resume\n";
    return 130;
  }
  std::cout << "wrote " << flags.out << " (" << summary.iterations << " steps)\n";
  return 0;
}

int run(Flags& flags) {
  using namespace spatialrel;
  apply_flags(flags);
  const TrainingData data = load_training_data(flags, flags.processes->rank() == 0);
  // --init: fine-tuning. The weights and the moving distance mean come from
  // the given model, with its projection (the one those weights were
  // trained for); the optimiser and the schedule start afresh at step 0.
  const NetworkArchitecture architecture = NetworkArchitecture::Paper(flags.o.projection.resolution);
  std::optional<ModelFile> init;
  if (!flags.init.empty()) {
    init = load_model(flags.init, architecture);  // names the file and what differs
    // The weights' projection, but for the metric span when --metric-span
    // asks for another: a model of the scene's own scale is a warm start
    // for a metric one whose span is about the scenes' size (recorded as
    // training.metric_span beside training.init).
    const double span = flags.metric_span >= 0 ? flags.metric_span : init->projection.metric_span;
    flags.o.projection = init->projection;
    flags.o.projection.metric_span = span;
  }
  const std::string init_name =
      init ? std::filesystem::path(flags.init).filename().string() : std::string("none");
  ModelFile model = start_model(flags, data, architecture, init, shaping_settings(flags, init_name));
  announce(flags, data, model);
  return train_and_report(flags, data, &model);
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = spatialrel::cli;
  spatialrel::cli::Processes processes(&argc, &argv);
  cli::App app("spatialrel_train", "--dataset DIR --out MODEL.srm [options]", kDescription);
  Flags f;
  f.processes = &processes;
  f.o.iterations = 14000;
  f.o.batch_triplets = 100;
  f.o.projection.resolution = 100;
  f.o.seed = 1;
  f.o.checkpoint_every = 500;
  app.add_option("--dataset", f.dataset_dirs,
                 "dataset root (objects/, labels.tsv, scenes.txt, ...); repeatable: the scenes of all, in the "
                 "order given, as one dataset (their object names must differ; --all only)")
      ->required()
      ->type_name("DIR");
  app.add_option("-o,--out,--output", f.out, "model file to write")->required()->type_name("FILE");
  app.add_flag("--all", f.all, "train on every scene (the default without --split)");
  app.add_option("--split", f.split, "train on split K's training scenes (1-based; 0: every scene)")
      ->check(cli::kNonNegative)
      ->type_name("K");
  app.add_option("--splits", f.kind, "which split files --split refers to")
      ->check(CLI::IsMember({"random", "object"}).description(""))
      ->type_name("random|object");
  app.add_option("--iterations", f.o.iterations, "steps in total")->check(cli::kNonNegative)->type_name("N");
  app.add_option("--batch", f.o.batch_triplets, "triplets per step")->type_name("T");
  app.add_option("--resolution", f.o.projection.resolution, "projection and network input size")
      ->type_name("H");
  app.add_option("--metric-span", f.metric_span,
                 "the views' cube side (m): every scene at one metric scale, so the images keep absolute "
                 "size and distance (docs/method.md §2); 0: each scene at its own scale, the paper's (default)")
      ->check(CLI::Range(0.0, 100.0))
      ->type_name("M");
  app.add_option("--loss", f.loss,
                 "the reference code's softmax-ratio loss or eq. (4) of the paper (softmax: with "
                 "eq. (4) the pilot runs collapsed or diverged, see docs/results/metric.md)")
      ->check(CLI::IsMember({"softmax", "paper"}).description(""))
      ->type_name("softmax|paper");
  app.add_option("--triplets", f.triplets,
                 "the loss on the sampled triplets (docs/method.md §5), or on every valid triplet "
                 "among the batch's 3 x T scenes")
      ->check(CLI::IsMember({"sampled", "batch-all"}).description(""))
      ->type_name("sampled|batch-all");
  app.add_option("--roles", f.roles,
                 "keep: the metric tells 'A on B' from 'B on A' (scenes oriented by the dataset's "
                 "base column, the role-swapped scene a negative); ignore: objects swapped at random "
                 "as in the paper")
      ->check(CLI::IsMember({"keep", "ignore"}).description(""))
      ->type_name("keep|ignore");
  app.add_option("--same-objects", f.o.same_objects_negative_probability,
                 "probability that a negative is a scene of the anchor's two objects in another "
                 "relation (needs a dataset made with spatialrel_synth --groups)")
      ->check(CLI::Range(0.0, 1.0))
      ->type_name("P");
  app.add_option("--near-miss", f.o.near_miss_share,
                 "share of those negatives from the class across the anchor's class boundary")
      ->check(CLI::Range(0.0, 1.0))
      ->type_name("F");
  app.add_flag("--lean-near-miss", f.o.lean_near_miss,
               "also draw those negatives across the inclined / touching boundary");
  app.add_option("--pose-contrasts", f.o.pose_contrast_probability,
                 "probability that a triplet contrasts a pose within a class instead of a relation: "
                 "the placed object upside down, on a side, turned 45 degrees or (next to) farther "
                 "away (docs/method.md §6)")
      ->check(CLI::Range(0.0, 1.0))
      ->type_name("P");
  app.add_option("--view-share", f.o.view_share,
                 "probability that a scene of a triplet is replaced by a fresh depth camera's view of it "
                 "(the camera: the --view-* flags; docs/dataset.md, \"Depth-camera views\")")
      ->check(CLI::Range(0.0, 1.0))
      ->type_name("P");
  // The trainer's redraws (fewer than a dataset's: a scene no camera shows
  // stays complete).
  f.camera.draws = spatialrel::TrainingOptions{}.views.max_draws;
  f.camera.add_to(app, false);
  app.add_option("--optimizer", f.optimizer, "SGD with momentum and warm restarts, or Adam")
      ->check(CLI::IsMember({"sgd", "adam"}).description(""))
      ->type_name("sgd|adam");
  app.add_option("--lr", f.o.optimizer.learning_rate, "initial learning rate")->type_name("X");
  app.add_option("--sgdr-period", f.o.optimizer.sgdr_period, "steps of the first cosine period")
      ->type_name("N");
  app.add_option("--seed", f.o.seed, "seed of initialisation, sampling and augmentation")
      ->check(cli::kNonNegative)
      ->type_name("S");
  app.add_option("--precision", f.precision,
                 "arithmetic of the network's passes: fp32, or bf16 products with fp32 sums on "
                 "the CPU's AMX tiles (fp32 where the CPU has none); weights and optimiser stay "
                 "fp32")
      ->check(CLI::IsMember({"fp32", "bf16"}).description(""))
      ->type_name("fp32|bf16");
  app.add_option("--threads", f.threads,
                 "OpenMP threads per process (0: the machine's cores shared among its ranks)")
      ->check(cli::kNonNegative)
      ->type_name("N");
  app.add_option("--gradient-blocks", f.o.gradient_blocks,
                 "blocks of a step's scenes whose gradients are summed in a fixed order (at "
                 "most this many processes x threads share a step)")
      ->type_name("B");
  app.add_option("--checkpoint-every", f.o.checkpoint_every, "steps between checkpoints")
      ->check(cli::kNonNegative)
      ->type_name("N");
  app.add_option("--log-seconds", f.log_seconds,
                 "seconds between progress lines when stderr is not a terminal (0: every step)")
      ->check(cli::kNonNegative)
      ->type_name("S");
  app.add_option("--init", f.init,
                 "fine-tune: start from this model's weights and projection (same resolution), "
                 "with a fresh optimiser and schedule")
      ->type_name("MODEL");
  app.add_flag("--resume", f.resume,
               "continue the model in --out (the options that shape training must be the ones "
               "it was started with)");
  return cli::run(app, argc, argv, [&] {
    for (const CLI::Option* opt : app.get_options()) {
      const std::vector<std::string>& names = opt->get_lnames();
      if (!names.empty() && names[0].rfind("view-", 0) == 0 && names[0] != "view-share" && opt->count() > 0) {
        f.camera_given = true;
      }
    }
    return run(f);
  });
}
