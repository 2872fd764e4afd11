// Model files: round trip, exact training resumption, and every kind of bad
// file giving a clear FormatError/IoError that names the file.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "spatialrel/error.hpp"
#include "spatialrel/model_file.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;

NetworkArchitecture tiny() {
  NetworkArchitecture a;
  a.resolution = 8;
  a.view_layers = {LayerSpec::Conv(3, 3), LayerSpec::Elu(), LayerSpec::MaxPool(),
                   LayerSpec::Conv(4, 2), LayerSpec::Elu()};
  a.fusion_layers = {LayerSpec::Dense(5), LayerSpec::Elu(), LayerSpec::Dropout(0.5)};
  return a;
}

Eigen::MatrixXf scenes(const NetworkArchitecture& a, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 200);
  Eigen::MatrixXf s(a.input_size(), n);
  for (Eigen::Index i = 0; i < s.size(); ++i) s.data()[i] = u(rng) > 120 ? u(rng) : 0.f;
  return s;
}

class nn_ModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("spatialrel_nn_model_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }

  static std::string read(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }
  static void write(const std::string& p, const std::string& bytes) {
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f << bytes;
  }
  // Re-seals a modified file with a valid checksum (to reach the checks
  // behind the checksum).
  static void reseal(std::string* bytes) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (std::size_t i = 0; i + 8 < bytes->size(); ++i) {
      h ^= static_cast<unsigned char>((*bytes)[i]);
      h *= 0x100000001b3ULL;
    }
    for (int i = 0; i < 8; ++i) (*bytes)[bytes->size() - 8 + i] = static_cast<char>(h >> (8 * i));
  }

  ModelFile sample() const {
    ModelFile m{Network(tiny(), 3), {}, {}, std::nullopt, {}};
    m.settings["training.loss"] = "softmax";
    m.settings["note"] = "free-form";
    // Every projection field away from its default, so the round trip shows
    // each one is stored.
    m.projection.resolution = tiny().resolution;
    m.projection.depth_bias = 50.0f;
    m.projection.extent_quantum = 0.0;
    m.projection.gradient_kernel = GradientKernel::kSobel;
    m.projection.gradient_kernel_size = 3;
    m.projection.empty_threshold = 0.25f;
    m.projection.image_axis_gain = 10.0f;
    m.projection.differentiate_normalization = true;
    m.projection.metric_span = 0.45;
    m.training = {"toy", 17, 99};
    m.network.set_distance_mean(0.75, 17);
    OptimizerOptions o;
    o.type = OptimizerOptions::Type::kAdam;
    m.optimizer.emplace(o, m.network.parameter_count());
    Eigen::VectorXf w = m.network.parameters();
    m.optimizer->step(&w, Eigen::VectorXf::Constant(w.size(), 0.1f));
    m.network.set_parameters(w);
    return m;
  }

  // Expects load_model(p) to throw E whose message names the file and
  // contains `needle`.
  template <typename E>
  void expect_error(const std::string& p, const std::string& needle) {
    try {
      load_model(p);
      FAIL() << "no error for " << needle;
    } catch (const E& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(p), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  }

  fs::path dir_;
};

TEST_F(nn_ModelFile, RoundTripKeepsEverything) {
  const ModelFile m = sample();
  save_model(path("m.srnet"), m);
  const ModelFile l = load_model(path("m.srnet"), tiny());
  EXPECT_EQ(l.network.architecture(), tiny());
  EXPECT_EQ(l.network.parameters(), m.network.parameters());
  EXPECT_EQ(l.settings, m.settings);
  EXPECT_EQ(l.projection.resolution, tiny().resolution);
  EXPECT_EQ(l.projection.depth_bias, 50.0f);
  EXPECT_EQ(l.projection.extent_quantum, 0.0);
  EXPECT_EQ(l.projection.gradient_kernel, GradientKernel::kSobel);
  EXPECT_EQ(l.projection.gradient_kernel_size, 3);
  EXPECT_EQ(l.projection.empty_threshold, 0.25f);
  EXPECT_EQ(l.projection.image_axis_gain, 10.0f);
  EXPECT_TRUE(l.projection.differentiate_normalization);
  EXPECT_EQ(l.projection.metric_span, 0.45);
  EXPECT_EQ(l.training.dataset, "toy");
  EXPECT_EQ(l.training.iterations, 17u);
  EXPECT_EQ(l.training.seed, 99u);
  EXPECT_EQ(l.network.distance_mean(), 0.75);
  EXPECT_EQ(l.network.distance_mean_updates(), 17u);
  ASSERT_TRUE(l.optimizer.has_value());
  EXPECT_EQ(l.optimizer->steps(), 1u);
  EXPECT_EQ(l.optimizer->options().type, OptimizerOptions::Type::kAdam);
  EXPECT_EQ(l.optimizer->first_moment(), m.optimizer->first_moment());
  EXPECT_EQ(l.optimizer->second_moment(), m.optimizer->second_moment());
  const Eigen::MatrixXf s = scenes(tiny(), 3, 1);
  EXPECT_EQ(l.network.embed(s), m.network.embed(s));
  // No temporary files are left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(nn_ModelFile, TrainingResumesExactly) {
  const Eigen::MatrixXf batch = scenes(tiny(), 6, 2);
  TrainStepOptions opts;
  auto run = [&](Network* net, Optimizer* opt, int from, int to) {
    for (int i = from; i < to; ++i) train_step(batch, opts, 1000 + i, net, opt);
  };
  OptimizerOptions oo;
  oo.learning_rate = 0.01;
  Network straight(tiny(), 4);
  Optimizer so(oo, straight.parameter_count());
  run(&straight, &so, 0, 6);

  ModelFile m{Network(tiny(), 4), {}, {}, std::nullopt, {}};
  m.projection.resolution = tiny().resolution;
  m.optimizer.emplace(oo, straight.parameter_count());
  run(&m.network, &*m.optimizer, 0, 3);
  save_model(path("half.srnet"), m);
  ModelFile r = load_model(path("half.srnet"));
  run(&r.network, &*r.optimizer, 3, 6);
  EXPECT_EQ(r.network.parameters(), straight.parameters());
  EXPECT_EQ(r.optimizer->first_moment(), so.first_moment());
  EXPECT_EQ(r.network.distance_mean(), straight.distance_mean());
}

TEST_F(nn_ModelFile, MissingFileIsAnIoError) {
  EXPECT_THROW(load_model(path("absent.srnet")), IoError);
}

TEST_F(nn_ModelFile, TruncatedFilesAreRejected) {
  save_model(path("m.srnet"), sample());
  const std::string bytes = read(path("m.srnet"));
  for (std::size_t n : {std::size_t(0), std::size_t(5), std::size_t(20), bytes.size() / 2,
                        bytes.size() - 1}) {
    write(path("t.srnet"), bytes.substr(0, n));
    expect_error<FormatError>(path("t.srnet"), "truncated");
  }
}

TEST_F(nn_ModelFile, CorruptFilesFailTheChecksum) {
  save_model(path("m.srnet"), sample());
  std::string bytes = read(path("m.srnet"));
  bytes[bytes.size() / 2] ^= 0x10;
  write(path("c.srnet"), bytes);
  expect_error<FormatError>(path("c.srnet"), "checksum");
}

TEST_F(nn_ModelFile, WrongMagicAndVersionAreRejected) {
  save_model(path("m.srnet"), sample());
  std::string bytes = read(path("m.srnet"));
  std::string magic = bytes;
  magic[0] = 'X';
  write(path("x.srnet"), magic);
  expect_error<FormatError>(path("x.srnet"), "not a spatialrel model file");
  std::string version = bytes;
  version[8] = 7;
  reseal(&version);
  write(path("v.srnet"), version);
  expect_error<FormatError>(path("v.srnet"), "version 7");
}

TEST_F(nn_ModelFile, WrongArchitectureIsRejected) {
  save_model(path("m.srnet"), sample());
  NetworkArchitecture other = tiny();
  other.fusion_layers[0].units = 6;
  try {
    load_model(path("m.srnet"), other);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("wrong architecture"), std::string::npos) << e.what();
  }
  // An architecture that does not fit the stored weights: change the first
  // conv's filter count (resolution, views, channels, 2 doubles, layer
  // count, then type and units of layer 0).
  std::string bytes = read(path("m.srnet"));
  const std::size_t units_at = 24 + 3 * 4 + 2 * 8 + 4 + 4;
  bytes[units_at] = 9;
  reseal(&bytes);
  write(path("a.srnet"), bytes);
  expect_error<FormatError>(path("a.srnet"), "wrong architecture");
  // An architecture that is invalid in itself.
  bytes[units_at] = 0;
  reseal(&bytes);
  write(path("b.srnet"), bytes);
  expect_error<FormatError>(path("b.srnet"), "invalid architecture");
}

TEST_F(nn_ModelFile, HugeCountsAreCaughtBeforeAllocating) {
  save_model(path("m.srnet"), sample());
  std::string bytes = read(path("m.srnet"));
  // The layer count of the view layers: make it 2^32 - 1.
  const std::size_t count_at = 24 + 3 * 4 + 2 * 8;
  for (int i = 0; i < 4; ++i) bytes[count_at + i] = static_cast<char>(0xff);
  reseal(&bytes);
  write(path("h.srnet"), bytes);
  expect_error<FormatError>(path("h.srnet"), "layer count");
}

TEST_F(nn_ModelFile, ProjectionBlockIsValidated) {
  ModelFile m = sample();
  m.projection.resolution = tiny().resolution + 1;
  try {
    save_model(path("r.srnet"), m);
    FAIL() << "a projection of another resolution than the network's was saved";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("resolution"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path("r.srnet")));
  // An unknown gradient kernel in the stored block: the u32 after the depth
  // bias and extent quantum, which follow the two layer lists.
  save_model(path("m.srnet"), sample());
  std::string bytes = read(path("m.srnet"));
  const NetworkArchitecture a = tiny();
  const std::size_t layers_at = 24 + 3 * 4 + 2 * 8;
  const std::size_t kernel_at = layers_at + 4 + a.view_layers.size() * 20 + 4 +
                                a.fusion_layers.size() * 20 + 2 * 8;
  ASSERT_EQ(bytes[kernel_at], static_cast<char>(GradientKernel::kSobel));
  bytes[kernel_at] = 9;
  reseal(&bytes);
  write(path("k.srnet"), bytes);
  expect_error<FormatError>(path("k.srnet"), "unknown gradient kernel 9");
}

TEST_F(nn_ModelFile, VersionTwoFilesReadAsEachSceneAtItsOwnScale) {
  // A version 2 file is a version 3 file without the metric span (the last
  // f64 of the projection block): rewrite one so and read it back.
  save_model(path("m.srnet"), sample());
  std::string bytes = read(path("m.srnet"));
  const NetworkArchitecture a = tiny();
  const std::size_t block_at =
      24 + 3 * 4 + 2 * 8 + 4 + a.view_layers.size() * 20 + 4 + a.fusion_layers.size() * 20;
  const std::size_t span_at = block_at + 8 + 8 + 4 + 4 + 8 + 8 + 1;
  double span = 0;
  std::memcpy(&span, bytes.data() + span_at, 8);
  ASSERT_EQ(span, 0.45);  // the field is where the format says
  bytes.erase(span_at, 8);
  bytes[8] = 2;
  std::uint64_t payload = 0;
  std::memcpy(&payload, bytes.data() + 16, 8);
  payload -= 8;
  std::memcpy(bytes.data() + 16, &payload, 8);
  reseal(&bytes);
  write(path("v2.srnet"), bytes);
  const ModelFile l = load_model(path("v2.srnet"), tiny());
  EXPECT_EQ(l.projection.metric_span, 0.0);
  EXPECT_EQ(l.projection.image_axis_gain, 10.0f);
  EXPECT_EQ(l.training.dataset, "toy");
  EXPECT_EQ(l.network.parameters(), sample().network.parameters());
}

TEST_F(nn_ModelFile, SavingIntoAMissingFolderIsAnIoError) {
  EXPECT_THROW(save_model(path("no/such/dir/m.srnet"), sample()), IoError);
}

}  // namespace
}  // namespace spatialrel
