// The bundled default model (data/models/default.srm, data/models/README.md): it loads with
// the projection it was trained for, and on scenes it never saw - a small
// dataset generated with another seed than its training data - its metric
// finds neighbours of the same relation far more often than an untrained
// network of the same architecture does.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "spatialrel/dataset.hpp"
#include "spatialrel/evaluation.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/synth.hpp"
#include "support/fixtures.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;

TEST(DefaultModel, RetrievesRelationsOnScenesItNeverSaw) {
  const ModelFile model = load_model(testing::source_path("data/models/default.srm"));
  const int resolution = model.network.architecture().resolution;
  ASSERT_EQ(model.projection.resolution, resolution);
  EXPECT_EQ(model.projection.depth_bias, 100.0f);
  EXPECT_EQ(model.settings.count("projection.resolution"), 0u);  // read into the typed field
  EXPECT_GT(model.training.iterations, 0u);

  const fs::path dir = fs::path(::testing::TempDir()) / ("default_model_" + std::to_string(::getpid()));
  SynthOptions so;
  so.seed = 3;  // trained on seed 1
  so.num_scenes = 140;
  so.num_splits = 1;
  so.write_examples = false;
  generate_dataset(dir.string(), so);
  DatasetLoadOptions lo;
  lo.num_splits = 0;
  const Dataset dataset = load_dataset(dir.string(), lo);
  std::vector<int> all(dataset.scenes.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);

  ProjectionOptions po;
  po.resolution = resolution;
  const Projector projector(po);
  const SplitEvaluation learned = evaluate_scenes(dataset, all, model.network, projector);
  const Network untrained(model.network.architecture(), 1);
  const SplitEvaluation chance = evaluate_scenes(dataset, all, untrained, projector);
  ASSERT_EQ(learned.learned.scenes, 140);
  EXPECT_GT(learned.learned.three_of_five, 0.75)
      << "untrained " << chance.learned.three_of_five << ", distances similar "
      << learned.mean_similar << " / dissimilar " << learned.mean_dissimilar;
  EXPECT_GT(learned.learned.three_of_five, chance.learned.three_of_five + 0.3)
      << "untrained " << chance.learned.three_of_five;
  EXPECT_GT(learned.mean_dissimilar, 2 * learned.mean_similar);
  // Trained keeping the roles, with same-object contrasts, lean near misses
  // and pose contrasts (data/models/README.md, stages 3 to 6): by relation
  // and base object it retrieves far more than the hand-made baseline,
  // which is blind to the object order, and the file says how it was
  // trained.
  ASSERT_TRUE(learned.has_roles);
  EXPECT_GT(learned.learned_roles.three_of_five, 0.75);
  EXPECT_GT(learned.learned_roles.three_of_five, learned.baseline_roles.three_of_five + 0.15)
      << "baseline " << learned.baseline_roles.three_of_five;
  EXPECT_EQ(model.settings.count("training.roles"), 1u);
  if (model.settings.count("training.roles")) {
    EXPECT_EQ(model.settings.at("training.roles"), "keep");
  }
  EXPECT_EQ(model.settings.count("training.same_objects"), 1u);
  if (model.settings.count("training.same_objects")) {
    EXPECT_EQ(model.settings.at("training.same_objects"), "0.4/0.5/lean");
  }
  EXPECT_EQ(model.settings.count("training.pose_contrasts"), 1u);
  if (model.settings.count("training.pose_contrasts")) {
    EXPECT_EQ(model.settings.at("training.pose_contrasts"), "0.8");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spatialrel
