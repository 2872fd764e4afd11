// The forward projection rho: golden images from the paper's reference
// implementation, hand-made axis golden tests, movement directions, batching
// and bad input (docs/method.md §2).
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>
#include <tuple>

#include <gtest/gtest.h>

#include "projection/projection_test_util.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/projection.hpp"
#include "support/fixtures.hpp"

namespace spatialrel {
namespace {

using testing::box_surface;
using testing::channel_stats;
using testing::scene_from_world;
using testing::solid_box;

// ---------------------------------------------------------------- golden files

struct GoldenCase {
  Scene scene;
  std::map<std::tuple<int, int, int>, float> nonzero;  // (channel, row, col) -> value
};

GoldenCase load_golden(const std::string& name) {
  const std::string dir = spatialrel::testing::source_path("tests/fixtures/golden/projection/" + name);
  std::ifstream pts(dir + "/points.txt");
  if (!pts) throw std::runtime_error("missing golden fixture " + dir + "/points.txt");
  std::vector<Eigen::Vector3f> objects[2];
  float x, y, z;
  int label;
  while (pts >> x >> y >> z >> label) objects[label].emplace_back(x, y, z);
  GoldenCase g;
  for (int i = 0; i < 2; ++i) {
    g.scene.objects[i].points.resize(3, static_cast<Eigen::Index>(objects[i].size()));
    for (std::size_t k = 0; k < objects[i].size(); ++k)
      g.scene.objects[i].points.col(static_cast<Eigen::Index>(k)) = objects[i][k];
  }
  std::ifstream img(dir + "/projection_nonzero.txt");
  if (!img) throw std::runtime_error("missing golden fixture " + dir + "/projection_nonzero.txt");
  std::string line;
  while (std::getline(img, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    int c, r, col;
    float v;
    ls >> c >> r >> col >> v;
    g.nonzero[{c, r, col}] = v;
  }
  return g;
}

class GoldenProjection : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenProjection, MatchesReferenceImplementationPixelForPixel) {
  const GoldenCase g = load_golden(GetParam());
  ASSERT_GT(g.scene.objects[0].size(), 0);
  ASSERT_GT(g.scene.objects[1].size(), 0);
  ASSERT_GT(g.nonzero.size(), 1000u);
  const Projector projector;  // defaults = the reference's settings
  const Projection p = projector.project(g.scene);
  int only_ours = 0, only_golden = 0;
  float max_diff = 0;
  for (int c = 0; c < 6; ++c)
    for (int r = 0; r < 100; ++r)
      for (int col = 0; col < 100; ++col) {
        const float ours = p.at(c, r, col);
        const auto it = g.nonzero.find({c, r, col});
        if (it == g.nonzero.end()) {
          only_ours += ours != 0.0f;
        } else if (ours == 0.0f) {
          ++only_golden;
        } else {
          max_diff = std::max(max_diff, std::abs(ours - it->second));
        }
      }
  EXPECT_EQ(only_ours, 0);
  EXPECT_EQ(only_golden, 0);
  EXPECT_LT(max_diff, 1e-3f);
}

INSTANTIATE_TEST_SUITE_P(Reference, GoldenProjection,
                         ::testing::Values("box_on_box", "teapot_on_box"));

TEST(GoldenProjection, ExactExtremesDifferFromReferenceQuantisation) {
  // The reference truncates coordinates to 1e-4 before taking the extent;
  // without that rule the images differ. This guards the option's meaning.
  const GoldenCase g = load_golden("box_on_box");
  ProjectionOptions exact;
  exact.extent_quantum = 0.0;
  const Projection p = Projector(exact).project(g.scene);
  int mismatched = 0;
  for (int c = 0; c < 6; ++c)
    for (int r = 0; r < 100; ++r)
      for (int col = 0; col < 100; ++col)
        mismatched += (p.at(c, r, col) != 0.0f) != (g.nonzero.count({c, r, col}) == 1);
  EXPECT_GT(mismatched, 0);
}

// ---------------------------------------------------------- hand-made golden

// Two solid boxes given in scaled units: with the scene spanning [0, 1]^3 and
// H = 100, s = 98 and shift = 0, so p' = 98 p and grid points land on whole
// pixels.
Scene two_boxes_in_pixels(const Eigen::Vector3f& lo0, const Eigen::Vector3f& hi0,
                          const Eigen::Vector3f& lo1, const Eigen::Vector3f& hi1) {
  Scene s;
  s.objects[0].points = solid_box(lo0 / 98.0f, hi0 / 98.0f, 1.0f / 98.0f);
  s.objects[1].points = solid_box(lo1 / 98.0f, hi1 / 98.0f, 1.0f / 98.0f);
  return s;
}

struct Rect {
  int row0, row1, col0, col1;  // inclusive
  float value;                 // expected value inside
};

void expect_channel_is(const Projection& p, int channel, const Rect& rect) {
  int wrong_inside = 0, wrong_outside = 0;
  for (int r = 0; r < 100; ++r)
    for (int c = 0; c < 100; ++c) {
      const bool inside = r >= rect.row0 && r <= rect.row1 && c >= rect.col0 && c <= rect.col1;
      const float v = p.at(channel, r, c);
      if (inside) {
        wrong_inside += std::abs(v - rect.value) > 1e-3f;
      } else {
        wrong_outside += v != 0.0f;
      }
    }
  EXPECT_EQ(wrong_inside, 0) << "channel " << channel;
  EXPECT_EQ(wrong_outside, 0) << "channel " << channel;
}

TEST(AxisConventions, AxisAlignedBoxesLandOnKnownPixels) {
  // Object 0: x' in [49, 98], y' in [0, 24], z' in [0, 49].
  // Object 1: x' in [0, 24],  y' in [49, 98], z' in [49, 98].
  const Scene s = two_boxes_in_pixels({49, 0, 0}, {98, 24, 49}, {0, 49, 49}, {24, 98, 98});
  ProjectionOptions o;
  o.extent_quantum = 0.0;
  const Projection p = Projector(o).project(s);
  ASSERT_NEAR(p.scale(), 98.0f, 1e-4f);
  // U0 top: row = x', col = y', depth = 99 - z' (the highest point wins).
  expect_channel_is(p, 0, {49, 98, 0, 24, 100 + 99 - 49});
  expect_channel_is(p, 1, {0, 24, 49, 98, 100 + 99 - 98});
  // U1 side: row = 99 - z', col = x', depth = y' (smallest y wins).
  expect_channel_is(p, 2, {50, 99, 49, 98, 100 + 0});
  expect_channel_is(p, 3, {1, 50, 0, 24, 100 + 49});
  // U2 side: row = 99 - z', col = 99 - y', depth = x' (smallest x wins).
  expect_channel_is(p, 4, {50, 99, 75, 99, 100 + 49});
  expect_channel_is(p, 5, {1, 50, 1, 50, 100 + 0});
}

TEST(AxisConventions, RoundsHalfToEvenLikeTheReference) {
  // y' = 24.5 must round to 24 in U0 (col) and 99 - 24.5 = 74.5 to 74 in U2.
  Scene s = two_boxes_in_pixels({49, 0, 0}, {98, 24, 49}, {0, 49, 49}, {24, 98, 98});
  Eigen::Matrix3Xf& pts = s.objects[0].points;
  pts.conservativeResize(3, pts.cols() + 1);
  pts.col(pts.cols() - 1) = Eigen::Vector3f(60, 24.5f, 10) / 98.0f;
  ProjectionOptions o;
  o.extent_quantum = 0.0;
  const Projection p = Projector(o).project(s);
  for (int c = 25; c < 100; ++c) EXPECT_EQ(p.at(0, 60, c), 0.0f) << c;
  EXPECT_GT(p.at(4, 89, 74), 0.0f);
}

TEST(AxisConventions, ScaleAndCentringFollowTheLargestSpan) {
  // A 2 x 1 x 0.5 box: s = 98 / 2, the shorter axes are centred.
  Scene s;
  s.objects[0].points = solid_box({0, 0, 0}, {2, 1, 0.5f}, 0.05f);
  s.objects[1].points = solid_box({0, 0, 0}, {0.1f, 0.1f, 0.1f}, 0.05f);
  ProjectionOptions o;
  o.extent_quantum = 0.0;
  const Projection p = Projector(o).project(s);
  EXPECT_NEAR(p.scale(), 49.0f, 1e-4f);
  EXPECT_NEAR(p.shift()[0], 0.0f, 1e-4f);
  EXPECT_NEAR(p.shift()[1], (98 - 49) / 2.0f, 1e-4f);
  EXPECT_NEAR(p.shift()[2], (98 - 24.5f) / 2.0f, 1e-4f);
}

// ------------------------------------------------------------- movement

// A small cube inside the hollow frame of a unit box; moving the cube keeps
// the scene's extent, so its pixels move and nothing else changes.
Scene cube_in_frame(const Eigen::Vector3f& offset) {
  const Eigen::Matrix3Xf frame = box_surface({0, 0, 0}, {1, 1, 1}, 0.02f);
  const Eigen::Matrix3Xf cube =
      solid_box(Eigen::Vector3f(0.4f, 0.4f, 0.4f) + offset, Eigen::Vector3f(0.6f, 0.6f, 0.6f) + offset,
                0.01f);
  return scene_from_world(frame, cube);
}

TEST(AxisConventions, MovingAnObjectMovesItsPixelsAsDocumented) {
  const Projector projector;
  const Projection base = projector.project(cube_in_frame({0, 0, 0}));
  const float d = 0.1f;  // 9.8 pixels
  struct Expect {
    Eigen::Vector3f move;
    // d(row), d(col), d(value) of object 1 in views U0, U1, U2: +1, -1 or 0.
    int u[3][3];
  };
  const Expect cases[] = {
      {{d, 0, 0}, {{+1, 0, 0}, {0, +1, 0}, {0, 0, +1}}},   // +x: U0 rows, U1 cols, U2 depth
      {{0, d, 0}, {{0, +1, 0}, {0, 0, +1}, {0, -1, 0}}},   // +y: U0 cols, U1 depth, U2 cols down
      {{0, 0, d}, {{0, 0, -1}, {-1, 0, 0}, {-1, 0, 0}}},   // +z: U0 nearer, U1/U2 rows up
  };
  for (const Expect& e : cases) {
    const Projection moved = projector.project(cube_in_frame(e.move));
    for (int v = 0; v < 3; ++v) {
      const auto a = channel_stats(base, 2 * v + 1);
      const auto b = channel_stats(moved, 2 * v + 1);
      const double deltas[3] = {b.row - a.row, b.col - a.col, b.value - a.value};
      for (int k = 0; k < 3; ++k) {
        if (e.u[v][k] == 0) {
          EXPECT_NEAR(deltas[k], 0.0, 0.6) << "view " << v << " component " << k;
        } else {
          EXPECT_NEAR(deltas[k], e.u[v][k] * 9.8, 1.0) << "view " << v << " component " << k;
        }
      }
      // The frame (object 0) is unchanged.
      EXPECT_EQ(channel_stats(base, 2 * v).pixels, channel_stats(moved, 2 * v).pixels);
    }
  }
}

// ---------------------------------------------------------- batch, threads

TEST(Projector, BatchAndThreadsGiveTheSameImagesAsSerial) {
  const Projector projector;
  std::vector<Scene> scenes;
  for (int k = 0; k < 6; ++k) scenes.push_back(cube_in_frame({0.05f * k - 0.15f, 0.02f * k, 0}));
  std::vector<float> batch(scenes.size() * projector.image_size());
  projector.project_batch(scenes, batch.data());
  std::vector<std::vector<float>> threaded(scenes.size());
  std::vector<std::thread> workers;
  for (std::size_t k = 0; k < scenes.size(); ++k)
    workers.emplace_back([&, k] { threaded[k] = projector.project(scenes[k]).images(); });
  for (auto& w : workers) w.join();
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    const std::vector<float> serial = projector.project(scenes[k]).images();
    std::vector<float> only(projector.image_size());
    projector.project_images(scenes[k], only.data());
    EXPECT_EQ(serial, threaded[k]);
    EXPECT_EQ(serial, only);
    EXPECT_TRUE(std::equal(serial.begin(), serial.end(), batch.begin() + k * projector.image_size()));
  }
}

TEST(Projector, ResolutionIsConfigurable) {
  ProjectionOptions o;
  o.resolution = 64;
  const Projector projector(o);
  const Projection p = projector.project(cube_in_frame({0, 0, 0}));
  EXPECT_EQ(p.images().size(), 6u * 64 * 64);
  // The frame spans the whole cube [0, 62]: pixel 62 is used, 63 is not.
  bool row62 = false, row63 = false;
  for (int c = 0; c < 64; ++c) {
    row62 |= p.at(0, 62, c) > 0;
    row63 |= p.at(0, 63, c) > 0;
  }
  EXPECT_TRUE(row62);
  EXPECT_FALSE(row63);
}

// ------------------------------------------------------------- bad input

TEST(Projector, RejectsBadScenesWithDataError) {
  const Projector projector;
  Scene ok = cube_in_frame({0, 0, 0});
  {
    Scene s = ok;
    s.objects[1].points.resize(3, 0);
    EXPECT_THROW(projector.project(s), DataError);
  }
  {
    Scene s = ok;
    s.objects[0].points(1, 3) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(projector.project(s), DataError);
  }
  {
    Scene s = ok;
    s.objects[0].points(2, 0) = std::numeric_limits<float>::infinity();
    EXPECT_THROW(projector.project_images(s, std::vector<float>(projector.image_size()).data()),
                 DataError);
  }
  {
    Scene s;
    s.objects[0].points = Eigen::Matrix3Xf::Constant(3, 5, 0.25f);
    s.objects[1].points = Eigen::Matrix3Xf::Constant(3, 2, 0.25f);
    try {
      projector.project(s);
      FAIL() << "zero span accepted";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find("no extent"), std::string::npos) << e.what();
    }
  }
  {
    Scene s = ok;
    s.poses[0].rotation.coeffs().setZero();
    EXPECT_THROW(projector.project(s), DataError);
  }
  {
    std::vector<Scene> scenes = {ok, ok};
    scenes[1].objects[0].points.resize(3, 0);
    std::vector<float> out(2 * projector.image_size());
    try {
      projector.project_batch(scenes, out.data());
      FAIL() << "bad scene in batch accepted";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find("scene 1"), std::string::npos) << e.what();
    }
  }
}

// ------------------------------------------------------------ metric scale

// Two boxes 0.1 x 0.1 x 0.1 with a gap of `gap` along y, all lengths times
// `k`.
Scene two_cubes(float gap, float k) {
  return scene_from_world(solid_box(Eigen::Vector3f(0, 0, 0) * k, Eigen::Vector3f(0.1f, 0.1f, 0.1f) * k, 0.004f * k),
                          solid_box(Eigen::Vector3f(0, 0.1f + gap, 0) * k,
                                    Eigen::Vector3f(0.1f, 0.2f + gap, 0.1f) * k, 0.004f * k));
}

// The first and last non-empty column of row `row` of a channel (-1 if none).
std::pair<int, int> columns_of_row(const Projection& p, int channel, int row) {
  int first = -1, last = -1;
  for (int c = 0; c < p.resolution(); ++c)
    if (p.at(channel, row, c) > 0) {
      if (first < 0) first = c;
      last = c;
    }
  return {first, last};
}

TEST(MetricSpan, KeepsAbsoluteSizeAndDistance) {
  // The scene's own scale: a scene and the same scene twice as large give
  // the same images. A metric span of 0.98 m (1 px = 1 cm): the gap and the
  // sizes come out in centimetres.
  ProjectionOptions own;
  own.extent_quantum = 0.0;
  ProjectionOptions metric = own;
  metric.metric_span = 0.98;
  const Scene small = two_cubes(0.05f, 1.0f), large = two_cubes(0.05f, 2.0f);
  EXPECT_EQ(Projector(own).project(small).images(), Projector(own).project(large).images());
  const Projection ps = Projector(metric).project(small), pl = Projector(metric).project(large);
  EXPECT_NEAR(ps.scale(), 100.0f, 1e-3f);
  EXPECT_NE(ps.images(), pl.images());
  // U0 (top): columns are y. The middle row of the objects: object 0 spans
  // 10 px, the gap 5 px; twice as large, 20 and 10.
  const int row = static_cast<int>(std::lround(ps.scale() * 0.05f + ps.shift()[0]));
  const auto [a0, a1] = columns_of_row(ps, 0, row);
  const auto [b0, b1] = columns_of_row(ps, 1, row);
  EXPECT_NEAR(a1 - a0, 10, 1);
  EXPECT_NEAR(b0 - a1, 5, 1);
  const int row_l = static_cast<int>(std::lround(pl.scale() * 0.1f + pl.shift()[0]));
  const auto [c0, c1] = columns_of_row(pl, 0, row_l);
  const auto [d0, d1] = columns_of_row(pl, 1, row_l);
  EXPECT_NEAR(c1 - c0, 20, 1);
  EXPECT_NEAR(d0 - c1, 10, 1);
  (void)b1;
  (void)d1;
  // Both scenes sit centred in the cube: the centre of the scene's box is
  // pixel (H - 2) / 2 = 49.
  EXPECT_NEAR(ps.scale() * 0.125f + ps.shift()[1], 49.0f, 1e-3f);
  EXPECT_NEAR(pl.scale() * 0.25f + pl.shift()[1], 49.0f, 1e-3f);
}

TEST(MetricSpan, PointsBeyondTheCubeAreNotDrawnAndGetNoGradient) {
  // A 2 m bar along y beside a small cube, seen through a 1 m cube: only the
  // middle metre of the bar is drawn, and no pixel of the border row or
  // column is filled by the clipped ends (clamping would pile them there).
  const Scene s = scene_from_world(solid_box({0, -1, 0}, {0.05f, 1, 0.05f}, 0.01f),
                                   solid_box({0.1f, -0.05f, 0}, {0.2f, 0.05f, 0.1f}, 0.01f));
  ProjectionOptions o;
  o.extent_quantum = 0.0;
  o.metric_span = 1.0;
  const Projector projector(o);
  const Projection p = projector.project(s);
  int bar_pixels = 0;
  for (int r = 0; r < 100; ++r)
    for (int c = 0; c < 100; ++c) {
      if (p.at(0, r, c) > 0) ++bar_pixels;
      EXPECT_EQ(p.at(0, r, 99), 0.0f) << r;  // y' <= 98: column 99 is never reached
    }
  // The bar's middle metre: 99 columns (0..98) by 5 or 6 rows.
  EXPECT_GE(bar_pixels, 99 * 5);
  EXPECT_LE(bar_pixels, 99 * 7);
  // An image gradient everywhere: the clipped points get none.
  std::vector<float> g(p.images().size(), 1.0f);
  const ProjectionGradient grad = projector.backward(s, p, testing::as_vector(g));
  const Eigen::Matrix3Xf world = s.world_points(0);
  for (Eigen::Index i = 0; i < world.cols(); ++i) {
    if (std::abs(world(1, i)) > 0.5f + 0.011f) {
      ASSERT_EQ(grad.world_points.col(i).norm(), 0.0f) << "point " << i << " at y " << world(1, i);
    }
  }
}

TEST(ProjectionOptions, ValidatesRanges) {
  std::string why;
  ProjectionOptions o;
  EXPECT_TRUE(o.IsValid(&why));
  o.gradient_kernel_size = 4;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("odd"), std::string::npos);
  o = ProjectionOptions();
  o.gradient_kernel = GradientKernel::kSobel;
  EXPECT_FALSE(o.IsValid(&why));
  o.gradient_kernel_size = 3;
  EXPECT_TRUE(o.IsValid(&why));
  o = ProjectionOptions();
  o.resolution = 2;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(Projector{o}, OptionsError);
  o = ProjectionOptions();
  o.metric_span = -0.3;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("metric_span"), std::string::npos);
  o.metric_span = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.IsValid(&why));
  o.metric_span = 0.6;
  EXPECT_TRUE(o.IsValid(&why));
}

}  // namespace
}  // namespace spatialrel
