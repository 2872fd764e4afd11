// spatialrel_synth: writes the procedural household-scene dataset.
#include <iostream>
#include <string>

#include "cli.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/synth.hpp"

namespace {

const char* const kUsage = R"(usage: spatialrel_synth --out DIR [options]

Writes a dataset of two-object household scenes in the layout of the Freiburg
Spatial Relations dataset (objects/, labels.tsv, scenes.txt,
cross_validation_splits/), plus cross_validation_splits_object_disjoint/
(test scenes use only objects never seen in training), label_names.txt and
examples/<class>.pcd (one scene file per class). The same options always
give byte-identical files from the same build. See docs/dataset.md.

  --out DIR           output folder (created if missing; required)
  --seed S            random seed (default 1)
  --scenes N          number of scenes, balanced over the 7 classes (default 546)
  --splits K          cross-validation splits of each kind (default 15)
  --test-share F      share of each class in a random split's test set (default 0.2)
  --held-out F        share of each object family held out in an
                      object-disjoint split (default 0.3)
  --spacing S         finest point spacing of the object clouds, m (default
                      0.002; coarser where an object would exceed --max-points)
  --max-points N      point budget per object (default 40000)
  --no-examples       do not write examples/
  -h, --help          this text
)";

int generate(spatialrel::cli::Args& args) {
  spatialrel::SynthOptions o;
  const auto out = args.value("out");
  o.seed = static_cast<std::uint64_t>(args.integer_or("seed", 1));
  o.num_scenes = static_cast<int>(args.integer_or("scenes", o.num_scenes));
  o.num_splits = static_cast<int>(args.integer_or("splits", o.num_splits));
  o.test_share = args.number_or("test-share", o.test_share);
  o.held_out_object_share = args.number_or("held-out", o.held_out_object_share);
  o.point_spacing = args.number_or("spacing", o.point_spacing);
  o.max_points_per_object = static_cast<int>(args.integer_or("max-points", o.max_points_per_object));
  o.write_examples = !args.flag("no-examples");
  args.positionals(0, 0);
  if (!out) throw spatialrel::cli::UsageError("--out DIR is required");
  std::string why;
  if (!o.IsValid(&why)) throw spatialrel::cli::UsageError(why);
  const spatialrel::SynthSummary summary = spatialrel::generate_dataset(*out, o);
  std::cout << "wrote " << *out << ": " << summary.BriefReport() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return spatialrel::cli::run(argc, argv, kUsage, generate); }
