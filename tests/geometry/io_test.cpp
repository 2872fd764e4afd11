// Tests of include/spatialrel/io.hpp (scene files, object files, meshes and
// sampling) and of the spatialrel_scene tool, on the real objects in the
// shared fixtures and on small files the tests write themselves.
#include "spatialrel/io.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spatialrel/error.hpp"
#include "spatialrel/scene.hpp"
#include "support/fixtures.hpp"
#include "support/run_tool.hpp"
#include "support/scaled_scene.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::real_cloud;
using testing::real_mesh;
using testing::source_path;

// A fresh folder per test, removed afterwards.
class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "spatialrel_io_" + std::string(info->test_suite_name()) + "_" +
                       info->name() + "_" + std::to_string(::getpid());
    std::replace(name.begin(), name.end(), '/', '_');  // parameterised test names
    dir_ = fs::path(::testing::TempDir()) / name;
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& bytes) const {
    std::ofstream out(path(name), std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path(name);
  }
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    return names;
  }

  fs::path dir_;
};

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `f` and returns the spatialrel::Error it throws; fails the test if it
// throws nothing or something else. Also checks what() = "path: problem".
template <typename E, typename F>
std::string expect_error(F&& f, const std::string& file) {
  try {
    f();
  } catch (const E& e) {
    const std::string what = e.what();
    if (!file.empty()) {
      EXPECT_EQ(e.path(), file);
      EXPECT_THAT(what, HasSubstr(file));
    }
    EXPECT_FALSE(e.problem().empty());
    return what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw the wrong exception: " << e.what();
    return std::string();
  }
  ADD_FAILURE() << "threw nothing";
  return std::string();
}

// Two small objects 5 cm apart.
Scene two_cubes() {
  Scene s;
  for (int k = 0; k < 2; ++k) {
    s.objects[k].name = "cube" + std::to_string(k);
    s.objects[k].points.resize(3, 8 + k);
    for (int i = 0; i < 8 + k; ++i) {
      s.objects[k].points.col(i) =
          Eigen::Vector3f((i & 1) * 0.02f, ((i >> 1) & 1) * 0.03f, ((i >> 2) & 1) * 0.01f * (k + 1));
    }
  }
  s.poses[1] = Pose::FromAxisAngle(Eigen::Vector3d::UnitZ(), 0.3, Eigen::Vector3d(0.05, 0, 0.01));
  return s;
}

// An ASCII PCD header for `n` points of the given fields.
std::string pcd_header(const std::string& fields, const std::string& sizes,
                       const std::string& types, std::uint64_t n, const std::string& data) {
  std::string counts;
  std::istringstream f(fields);
  for (std::string w; f >> w;) counts += counts.empty() ? "1" : " 1";
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields +
         "\nSIZE " + sizes + "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " +
         std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
         "\nDATA " + data + "\n";
}

std::string ascii_scene(const std::vector<std::string>& rows, const std::string& label_size = "4",
                        const std::string& label_type = "F") {
  std::string body;
  for (const auto& r : rows) body += r + "\n";
  return pcd_header("x y z label", "4 4 4 " + label_size, "F F F " + label_type, rows.size(),
                    "ascii") +
         body;
}

// ---------------------------------------------------------------- scene files

class SceneEncodingTest : public IoTest, public ::testing::WithParamInterface<PcdEncoding> {};

TEST_P(SceneEncodingTest, RoundTripKeepsWorldPointsAndCentresEachFrame) {
  const Scene s = two_cubes();
  const std::string p = path("scene.pcd");
  save_scene(p, s, GetParam());
  const Scene back = load_scene(p);
  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(back.objects[k].size(), s.objects[k].size());
    EXPECT_TRUE(back.world_points(k).isApprox(s.world_points(k), 1e-6f)) << "object " << k;
    // Frame at the centroid, identity rotation.
    const Eigen::Vector3d c = s.world_points(k).cast<double>().rowwise().mean();
    EXPECT_TRUE(back.poses[k].translation.isApprox(c, 1e-6));
    EXPECT_EQ(back.poses[k].wxyz(), Eigen::Vector4d(1, 0, 0, 0));
    EXPECT_LT(back.objects[k].points.cast<double>().rowwise().mean().norm(), 1e-7);
  }
  // Only the final file is left: the temporary one was renamed.
  EXPECT_THAT(files(), ::testing::ElementsAre("scene.pcd"));
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, SceneEncodingTest,
                         ::testing::Values(PcdEncoding::kAscii, PcdEncoding::kBinary,
                                           PcdEncoding::kBinaryCompressed));

// Scenes are in metres: a file in millimetres read as metres is refused
// with the scene's size and the unit to give; read with its unit it is
// converted.
TEST_F(IoTest, SceneUnitsAreCheckedAndConverted) {
  const Scene s = two_cubes();
  ASSERT_GE(s.extent(), kMinSceneExtent);
  ASSERT_LE(s.extent(), kMaxSceneExtent);
  const Scene mm = testing::scaled(s, 1000), tiny = testing::scaled(s, 0.01);
  save_scene(path("mm.pcd"), mm);
  save_scene(path("tiny.pcd"), tiny);
  try {
    load_scene(path("mm.pcd"));
    ADD_FAILURE() << "no error for a scene in millimetres";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path("mm.pcd")));
    EXPECT_THAT(e.what(), HasSubstr("m across"));
    EXPECT_THAT(e.what(), HasSubstr("--units mm"));
  }
  EXPECT_THROW(load_scene(path("tiny.pcd")), DataError);
  const Scene back = load_scene(path("mm.pcd"), LengthUnit::kMillimetre);
  EXPECT_NEAR(back.extent(), s.extent(), 1e-6);
  for (int k = 0; k < 2; ++k) EXPECT_TRUE(back.world_points(k).isApprox(s.world_points(k), 1e-5f));
  EXPECT_THROW(load_scene(path("tiny.pcd"), LengthUnit::kCentimetre), DataError);  // smaller still
  EXPECT_EQ(length_unit_from_name("mm"), LengthUnit::kMillimetre);
  EXPECT_DOUBLE_EQ(metres_per(length_unit_from_name("cm")), 0.01);
  EXPECT_THROW(length_unit_from_name("inch"), OptionsError);
}

TEST_F(IoTest, SaveSceneWritesBinaryByDefault) {
  const std::string p = path("scene.pcd");
  save_scene(p, two_cubes());
  const std::string bytes = read_all(p);
  EXPECT_THAT(bytes, HasSubstr("FIELDS x y z label\n"));
  EXPECT_THAT(bytes, HasSubstr("\nDATA binary\n"));
  EXPECT_THAT(bytes, HasSubstr("POINTS 17\n"));
}

struct LabelType {
  std::string size, type;
};
void PrintTo(const LabelType& t, std::ostream* os) { *os << t.type << t.size; }
class SceneLabelTypeTest : public IoTest, public ::testing::WithParamInterface<LabelType> {};

TEST_P(SceneLabelTypeTest, AsciiLabelOfAnyNumericType) {
  const std::string p = write("s.pcd", ascii_scene({"0 0 0 0", "0.1 0 0 0", "0 0.1 0 1",
                                                    "0 0 0.1 1", "0.1 0.1 0.1 1"},
                                                   GetParam().size, GetParam().type));
  const Scene s = load_scene(p);
  EXPECT_EQ(s.objects[0].size(), 2);
  EXPECT_EQ(s.objects[1].size(), 3);
  EXPECT_TRUE(s.poses[0].translation.isApprox(Eigen::Vector3d(0.05, 0, 0), 1e-6));
}

INSTANTIATE_TEST_SUITE_P(Types, SceneLabelTypeTest,
                         ::testing::Values(LabelType{"4", "F"}, LabelType{"8", "F"},
                                           LabelType{"1", "U"}, LabelType{"4", "I"},
                                           LabelType{"4", "U"}, LabelType{"2", "I"}));

// A binary PCD with double coordinates and a uint8 label, written by hand.
TEST_F(IoTest, BinarySceneWithDoubleCoordinatesAndUint8Label) {
  std::string bytes = pcd_header("x y z label", "8 8 8 1", "F F F U", 4, "binary");
  const double xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
  for (int i = 0; i < 4; ++i) {
    bytes.append(reinterpret_cast<const char*>(xyz[i]), 24);
    bytes.push_back(static_cast<char>(i < 2 ? 0 : 1));
  }
  const Scene s = load_scene(write("s.pcd", bytes));
  ASSERT_EQ(s.objects[0].size(), 2);
  ASSERT_EQ(s.objects[1].size(), 2);
  EXPECT_TRUE(s.world_points(1).col(1).isApprox(Eigen::Vector3f(0, 0, 3)));
}

TEST_F(IoTest, SceneFileErrorsNameTheFileAndTheProblem) {
  struct Case {
    std::string name, content, expect;
  };
  const std::vector<Case> cases = {
      {"empty_cloud.pcd", ascii_scene({}), "no points"},
      {"one_object.pcd", ascii_scene({"0 0 0 0", "1 0 0 0"}), "label 1"},
      {"label_two.pcd", ascii_scene({"0 0 0 0", "1 0 0 1", "0 1 0 2"}), "label 2"},
      {"label_half.pcd", ascii_scene({"0 0 0 0", "1 0 0 0.5"}), "label 0.5"},
      {"label_negative.pcd", ascii_scene({"0 0 0 0", "1 0 0 -1"}, "4", "I"), "label -1"},
      {"nan.pcd", ascii_scene({"0 0 0 0", "nan 0 0 1"}), "NaN"},
      {"inf.pcd", ascii_scene({"0 0 0 0", "0 inf 0 1"}), "NaN or infinite"},
      {"coincide.pcd", ascii_scene({"0.5 0.5 0.5 0", "0.5 0.5 0.5 1"}), "coincide"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string p = write(c.name, c.content);
    EXPECT_THAT(expect_error<DataError>([&] { load_scene(p); }, p), HasSubstr(c.expect));
  }
}

TEST_F(IoTest, SceneFileWithoutLabelOrCoordinateFields) {
  const std::string no_label =
      write("no_label.pcd", pcd_header("x y z", "4 4 4", "F F F", 2, "ascii") + "0 0 0\n1 1 1\n");
  EXPECT_THAT(expect_error<FormatError>([&] { load_scene(no_label); }, no_label),
              HasSubstr("'label'"));
  const std::string no_z = write(
      "no_z.pcd", pcd_header("x y label", "4 4 4", "F F F", 2, "ascii") + "0 0 0\n1 1 1\n");
  EXPECT_THAT(expect_error<FormatError>([&] { load_scene(no_z); }, no_z), HasSubstr("'z'"));
}

TEST_F(IoTest, TruncatedBinaryAndCompressedScenes) {
  Scene big = two_cubes();
  for (int k = 0; k < 2; ++k) {
    big.objects[k].points = Eigen::Matrix3Xf::Random(3, 5000);
  }
  for (auto enc : {PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const std::string p = path(enc == PcdEncoding::kBinary ? "bin.pcd" : "lzf.pcd");
    save_scene(p, big, enc);
    const std::string full = read_all(p);
    // PCL pads its files to whole pages; cut relative to where the data ends.
    const std::size_t body = full.find("\nDATA ") + 1;
    const std::size_t header_end = full.find('\n', body) + 1;
    std::size_t data_end = header_end + 10000 * 16;
    if (enc == PcdEncoding::kBinaryCompressed) {
      std::uint32_t packed = 0;
      std::memcpy(&packed, full.data() + header_end, 4);
      data_end = header_end + 8 + packed;
    }
    ASSERT_LE(data_end, full.size());
    for (std::size_t keep : {header_end, header_end + 5, (header_end + data_end) / 2, data_end - 1}) {
      SCOPED_TRACE(p + " keeping " + std::to_string(keep) + " of " + std::to_string(data_end));
      write(fs::path(p).filename().string(), full.substr(0, keep));
      EXPECT_THAT(expect_error<FormatError>([&] { load_scene(p); }, p), HasSubstr("truncated"));
    }
  }
}

TEST_F(IoTest, CorruptCompressedBodyIsAFormatError) {
  Scene big = two_cubes();
  big.objects[0].points = Eigen::Matrix3Xf::Random(3, 3000);
  const std::string p = path("lzf.pcd");
  save_scene(p, big, PcdEncoding::kBinaryCompressed);
  std::string bytes = read_all(p);
  // Overwrite the middle of the compressed stream (past the two size words).
  const std::size_t body = bytes.find("DATA binary_compressed\n") + 23 + 8;
  for (std::size_t i = body + 10; i < bytes.size() - 10; i += 7) bytes[i] = static_cast<char>(0xE7);
  write("lzf.pcd", bytes);
  expect_error<FormatError>([&] { load_scene(p); }, p);
}

// PCL's header reader does not stop at DATA: body bytes that read as a
// header line redefine the cloud PCL reads, so it is no longer the one
// checked against the file size, and PCL read past its buffer (found by
// fuzz/fuzz_load_scene.cpp). Such files are refused before PCL sees them.
TEST_F(IoTest, BodyBytesThatReadAsHeaderLinesAreFormatErrors) {
  for (auto enc : {PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    for (const std::string line : {"COLUMNS x\n", "SIZE 4 4 4 4\n", "POINTS 99999999\n",
                                   "DATA ascii\n", "# a comment, then\nWIDTH 2\n"}) {
      const std::string p = path("scene.pcd");
      save_scene(p, two_cubes(), enc);
      std::string bytes = read_all(p);
      const std::size_t body = bytes.find('\n', bytes.find("\nDATA ") + 1) + 1;
      bytes.replace(body, line.size(), line);
      write("scene.pcd", bytes);
      SCOPED_TRACE(line);
      expect_error<FormatError>([&] { load_scene(p); }, p);
    }
  }
  // A comment-like first body byte alone changes nothing PCL reads: the file loads.
  const std::string p = path("hash.pcd");
  Scene s = two_cubes();
  float x = 0;
  const unsigned char hash_low_byte[4] = {'#', 0, 0, 0x3f};  // 0.5 + a little, starts with '#'
  std::memcpy(&x, hash_low_byte, 4);
  s.objects[0].points(0, 0) = x - static_cast<float>(s.poses[0].translation.x());
  save_scene(p, s, PcdEncoding::kBinary);
  const std::string bytes = read_all(p);
  ASSERT_EQ(bytes[bytes.find('\n', bytes.find("\nDATA ") + 1) + 1], '#');
  EXPECT_EQ(load_scene(p).objects[0].size(), s.objects[0].size());
}

// PCL stops reading a header at a line of blanks; a header with one is refused
// (found by fuzz/fuzz_load_scene.cpp: PCL then read the cloud as empty and
// crashed on a null buffer).
TEST_F(IoTest, BlankLineInAHeaderIsAFormatError) {
  for (auto enc : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    for (const std::string blank : {" \n", "\t\n", "\r\n"}) {
      const std::string p = path("scene.pcd");
      save_scene(p, two_cubes(), enc);
      std::string bytes = read_all(p);
      bytes.insert(bytes.find("WIDTH"), blank);
      write("scene.pcd", bytes);
      expect_error<FormatError>([&] { load_scene(p); }, p);
    }
  }
}

// The inputs the fuzz targets crashed on, as they were found.
TEST(FuzzFindings, CrashingInputsAreFormatErrors) {
  for (const char* name : {"scene_binary_body_redefines_fields.pcd", "scene_compressed_blank_first_line.pcd"}) {
    const std::string p = source_path(std::string("tests/fixtures/fuzz/") + name);
    ASSERT_TRUE(fs::is_regular_file(p)) << p;
    expect_error<FormatError>([&] { load_scene(p); }, p);
  }
  for (const char* name : {"object_face_without_vertices.ply", "object_end_header_vertical_tab.ply",
                           "object_cloud_vertex_list.ply", "object_ascii_list_count_huge.ply",
                           "object_ascii_nul_in_vertex.ply", "object_element_without_properties.ply",
                           "object_binary_vertex_element_twice.ply", "object_binary_float_list_size.ply",
                           "object_second_format_line.ply", "object_unknown_mesh_element.ply",
                           "object_colour_blue_before_red.ply"}) {
    const std::string p = source_path(std::string("tests/fixtures/fuzz/") + name);
    ASSERT_TRUE(fs::is_regular_file(p)) << p;
    // A hang is caught by ctest's TIMEOUT.
    expect_error<FormatError>([&] { load_object(p); }, p);
  }
}


TEST_F(IoTest, GarbageAndNonPcdFilesAreFormatErrors) {
  std::string garbage;
  for (int i = 0; i < 5000; ++i) garbage.push_back(static_cast<char>((i * 7919 + 13) % 256));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"garbage.pcd", garbage},
      {"empty.pcd", ""},
      {"text.pcd", "hello world\nthis is not a point cloud\n"},
      {"no_data_line.pcd", "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F F\n"},
      {"bad_type.pcd", pcd_header("x y z label", "4 4 4 3", "F F F F", 1, "ascii") + "0 0 0 0\n"},
      {"huge_count.pcd", "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F F\n"
                         "COUNT 1 1 1 100000\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n"},
      {"bad_encoding.pcd", pcd_header("x y z label", "4 4 4 4", "F F F F", 1, "zip") + "0 0 0 0"},
      {"points_mismatch.pcd",
       "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\n"
       "HEIGHT 1\nPOINTS 3\nDATA ascii\n0 0 0 0\n1 1 1 1\n"},
      {"truncated_ascii.pcd", pcd_header("x y z label", "4 4 4 4", "F F F F", 100, "ascii") +
                                  "0 0 0 0\n1 1 1 1\n"},
      // Enough bytes for the promised 3 points, but only 2 lines.
      {"few_lines.pcd", pcd_header("x y z label", "4 4 4 4", "F F F F", 3, "ascii") +
                            "0.000000000001 0.00000000001 0.000000000001 0\n"
                            "1.00000000000001 1.0000000000001 1.000000000001 1\n"},
      {"short_line.pcd", pcd_header("x y z label", "4 4 4 4", "F F F F", 3, "ascii") +
                             "0.5 0.5 0.5 0\n1 1 1\n1.5 1.5 1.5 1\n"},
      // PCL would read words as 0 and wrap 257 into a uint8 label of 1.
      {"words.pcd", pcd_header("x y z label", "4 4 4 4", "F F F F", 2, "ascii") +
                        "a b c d\ne f g h\n"},
      {"label_overflow.pcd", pcd_header("x y z label", "4 4 4 1", "F F F U", 2, "ascii") +
                                 "0 0 0 0\n1 1 1 257\n"},
      {"label_fraction.pcd", pcd_header("x y z label", "4 4 4 4", "F F F I", 2, "ascii") +
                                 "0 0 0 0\n1 1 1 0.5\n"},
  };
  for (const auto& [name, bytes] : cases) {
    SCOPED_TRACE(name);
    const std::string p = write(name, bytes);
    expect_error<FormatError>([&] { load_scene(p); }, p);
  }
}

// A header promising 10^12 points must be refused before anything is
// allocated, whatever the encoding.
TEST_F(IoTest, HugePointCountFailsFastWithoutAllocating) {
  const std::uint64_t n = 1'000'000'000'000ull;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"huge_ascii.pcd", pcd_header("x y z label", "4 4 4 4", "F F F F", n, "ascii") + "0 0 0 0\n"},
      {"huge_binary.pcd",
       pcd_header("x y z label", "4 4 4 4", "F F F F", n, "binary") + std::string(64, '\0')},
      {"huge_lzf.pcd", pcd_header("x y z label", "4 4 4 4", "F F F F", n, "binary_compressed") +
                           std::string(64, '\0')},
      // Fits PCL's 32-bit counters, still far more than the file holds.
      {"big_binary.pcd", pcd_header("x y z label", "4 4 4 4", "F F F F", 400'000'000, "binary") +
                             std::string(64, '\0')},
      {"big_ascii.pcd", pcd_header("x y z label", "4 4 4 4", "F F F F", 400'000'000, "ascii") +
                            "0 0 0 0\n"},
  };
  for (const auto& [name, bytes] : cases) {
    SCOPED_TRACE(name);
    const std::string p = write(name, bytes);
    const std::string what = expect_error<FormatError>([&] { load_scene(p); }, p);
    EXPECT_THAT(what, HasSubstr("promises"));
  }
  // The compressed header's own sizes are checked too: a tiny body cannot
  // unpack to gigabytes.
  std::string lzf = pcd_header("x y z label", "4 4 4 4", "F F F F", 100'000'000, "binary_compressed");
  const std::uint32_t sizes[2] = {16, 1'600'000'000u};
  lzf.append(reinterpret_cast<const char*>(sizes), 8).append(16, 'x');
  const std::string p = write("bomb.pcd", lzf);
  expect_error<FormatError>([&] { load_scene(p); }, p);
}

TEST_F(IoTest, MissingFileDirectoryAndFifoAreIoErrors) {
  const std::string missing = path("nope.pcd");
  EXPECT_THAT(expect_error<IoError>([&] { load_scene(missing); }, missing), HasSubstr("no such"));
  fs::create_directory(path("folder.pcd"));
  const std::string folder = path("folder.pcd");
  EXPECT_THAT(expect_error<IoError>([&] { load_scene(folder); }, folder), HasSubstr("directory"));
  // Opening a FIFO for reading would block forever; it must be refused first.
  const std::string fifo = path("fifo.pcd");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_error<IoError>([&] { load_scene(fifo); }, fifo);
  expect_error<IoError>([&] { load_object(fifo); }, fifo);
}

// Returns how loading `file` fails for the current user: 0 for an IoError
// about permission, 1 for another error, 2 for none.
int load_outcome(const std::string& file) {
  try {
    load_scene(file);
  } catch (const IoError& e) {
    return std::string(e.what()).find("permission") != std::string::npos ? 0 : 1;
  } catch (...) {
    return 1;
  }
  return 2;
}

TEST_F(IoTest, UnreadableFileIsAnIoError) {
  const std::string p = write("locked.pcd", ascii_scene({"0 0 0 0", "1 1 1 1"}));
  ASSERT_EQ(::chmod(p.c_str(), 0), 0);
  if (::geteuid() != 0) {
    EXPECT_EQ(load_outcome(p), 0);
    expect_error<IoError>([&] { load_object(p); }, p);
    return;
  }
  // Root reads anything; try as an unprivileged user in a child process.
  ::chmod(dir_.c_str(), 0755);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(3);
    struct stat st;
    if (::stat(p.c_str(), &st) != 0) ::_exit(3);  // the temp folder is closed to that user
    ::_exit(load_outcome(p));
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_NE(WEXITSTATUS(status), 3) << "the unprivileged child cannot reach " << dir_
                                    << " (a temporary folder closed to other users?)";
  EXPECT_EQ(WEXITSTATUS(status), 0) << "0 = IoError naming the permission problem";
}

TEST_F(IoTest, FailedSaveLeavesNoFileBehind) {
  const std::string in_missing_folder = path("no/such/folder/scene.pcd");
  expect_error<IoError>([&] { save_scene(in_missing_folder, two_cubes()); }, in_missing_folder);
  EXPECT_FALSE(fs::exists(path("no")));

  // A scene that fails validation is refused before anything is written.
  Scene bad = two_cubes();
  bad.objects[1].points.resize(3, 0);
  const std::string p = path("bad.pcd");
  expect_error<DataError>([&] { save_scene(p, bad); }, p);
  bad = two_cubes();
  bad.objects[0].points(1, 3) = std::numeric_limits<float>::quiet_NaN();
  expect_error<DataError>([&] { save_scene(p, bad); }, p);
  EXPECT_TRUE(files().empty());

  // A destination that is a folder stays untouched.
  fs::create_directory(path("out.pcd"));
  expect_error<IoError>([&] { save_scene(path("out.pcd"), two_cubes()); }, path("out.pcd"));
  EXPECT_THAT(files(), ::testing::ElementsAre("out.pcd"));
  EXPECT_TRUE(fs::is_directory(path("out.pcd")));

  const std::string cloud = path("missing/obj.pcd");
  expect_error<IoError>([&] { save_object_cloud(cloud, two_cubes().objects[0]); }, cloud);
  EXPECT_THAT(files(), ::testing::ElementsAre("out.pcd"));
}

TEST_F(IoTest, SaveOverwritesAnExistingFileAtomically) {
  const std::string p = write("scene.pcd", "old contents");
  save_scene(p, two_cubes());
  EXPECT_EQ(load_scene(p).objects[1].size(), 9);
  EXPECT_THAT(files(), ::testing::ElementsAre("scene.pcd"));
}

// --------------------------------------------------------------- sampling

TriangleMesh unit_square() {
  TriangleMesh m;
  m.vertices.resize(3, 4);
  m.vertices << 0, 1, 1, 0, 0, 0, 1, 1, 0, 0, 0, 0;
  m.faces.resize(3, 2);
  m.faces << 0, 0, 1, 2, 2, 3;
  return m;
}

TEST(SampleSurface, CountIsAreaOverSpacingSquaredAndPointsLieOnTheSurface) {
  const TriangleMesh m = unit_square();
  EXPECT_DOUBLE_EQ(m.surface_area(), 1.0);
  const Eigen::Matrix3Xf p = sample_surface(m, 0.01, 7);
  EXPECT_EQ(p.cols(), 10000);
  EXPECT_EQ(p.row(2).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_GE(p.topRows(2).minCoeff(), 0.0f);
  EXPECT_LE(p.topRows(2).maxCoeff(), 1.0f);
  // Uniform by area: each quarter of the square gets a quarter of the points.
  int counts[4] = {0, 0, 0, 0};
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    ++counts[(p(0, i) < 0.5f ? 0 : 1) + (p(1, i) < 0.5f ? 0 : 2)];
  }
  for (int c : counts) EXPECT_NEAR(c, 2500, 150);
}

TEST(SampleSurface, TrianglesGetPointsInProportionToTheirArea) {
  // Two disjoint triangles, areas 0.5 and 4.5.
  TriangleMesh m;
  m.vertices.resize(3, 6);
  m.vertices << 0, 1, 0, 5, 8, 5, 0, 0, 1, 0, 0, 3, 0, 0, 0, 0, 0, 0;
  m.faces.resize(3, 2);
  m.faces << 0, 3, 1, 4, 2, 5;
  const Eigen::Matrix3Xf p = sample_surface(m, 0.05, 3);
  ASSERT_EQ(p.cols(), 2000);
  const auto small = (p.row(0).array() < 2.0f).count();
  // Systematic sampling: floor or ceil of the expected 200.
  EXPECT_NEAR(static_cast<double>(small), 200.0, 1.0);
}

TEST(SampleSurface, SameSeedSameCloudOtherSeedOtherCloud) {
  const TriangleMesh m = unit_square();
  const Eigen::Matrix3Xf a = sample_surface(m, 0.05, 42);
  const Eigen::Matrix3Xf b = sample_surface(m, 0.05, 42);
  const Eigen::Matrix3Xf c = sample_surface(m, 0.05, 43);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.cols(), c.cols());
  EXPECT_NE(a, c);
}

TEST(SampleSurface, BadInputs) {
  const TriangleMesh m = unit_square();
  EXPECT_THROW(sample_surface(m, 0.0, 1), OptionsError);
  EXPECT_THROW(sample_surface(m, -1.0, 1), OptionsError);
  EXPECT_THROW(sample_surface(m, std::nan(""), 1), OptionsError);
  EXPECT_THROW(sample_surface(m, 1e-6, 1), OptionsError);  // 10^12 points > max_points
  EXPECT_THROW(sample_surface(m, 0.01, 1, 100), OptionsError);
  EXPECT_THROW(sample_surface(TriangleMesh{}, 0.01, 1), DataError);
  TriangleMesh flat = m;
  flat.vertices.row(1).setZero();  // every triangle degenerate
  EXPECT_THROW(sample_surface(flat, 0.01, 1), DataError);
  TriangleMesh broken = m;
  broken.faces(2, 1) = 9;
  EXPECT_THROW(sample_surface(broken, 0.01, 1), DataError);
  // A tiny mesh still gives one point.
  EXPECT_EQ(sample_surface(m, 100.0, 1).cols(), 1);
}

// ------------------------------------------------------------ object files

Eigen::Vector3f extent(const Eigen::Matrix3Xf& p) {
  return p.rowwise().maxCoeff() - p.rowwise().minCoeff();
}

// Volume enclosed by a closed mesh (divergence theorem); positive when the
// triangles are counter-clockwise seen from outside.
double signed_volume(const TriangleMesh& m) {
  double v = 0.0;
  for (Eigen::Index f = 0; f < m.faces.cols(); ++f) {
    v += m.vertices.col(m.faces(0, f))
             .dot(m.vertices.col(m.faces(1, f)).cross(m.vertices.col(m.faces(2, f)))) /
         6.0;
  }
  return v;
}

TEST(LoadObject, StlMeshSampledAtAreaOverSpacingSquared) {
  ObjectLoadSummary mesh_info;
  const TriangleMesh mesh = load_mesh(real_mesh("can.stl"), &mesh_info);
  EXPECT_EQ(mesh_info.format, "mesh:stl");
  EXPECT_GT(mesh_info.source_faces, 100u);
  // JoinIdenticalVertices shares the corners of the STL's triangle soup.
  EXPECT_LT(mesh_info.source_vertices, 3 * mesh_info.source_faces);
  EXPECT_TRUE(mesh_info.warnings.empty());

  for (double spacing : {0.002, 0.004}) {
    ObjectLoadOptions o;
    o.point_spacing = spacing;
    ObjectLoadSummary s;
    const ObjectCloud can = load_object(real_mesh("can.stl"), o, &s);
    EXPECT_EQ(can.name, "can");
    EXPECT_NEAR(s.surface_area, mesh.surface_area(), 1e-9);
    EXPECT_EQ(can.size(), static_cast<Eigen::Index>(std::round(s.surface_area / (spacing * spacing))));
    EXPECT_TRUE(can.points.allFinite());
  }
}

TEST(LoadObject, ObjAndStlOfTheSameObjectAgree) {
  for (const char* name : {"bottle", "can", "cereal", "milk"}) {
    SCOPED_TRACE(name);
    ObjectLoadSummary obj, stl;
    const ObjectCloud a = load_object(real_mesh(std::string(name) + ".obj"), {}, &obj);
    const ObjectCloud b = load_object(real_mesh(std::string(name) + ".stl"), {}, &stl);
    EXPECT_NEAR(obj.surface_area, stl.surface_area, 0.02 * stl.surface_area);
    EXPECT_TRUE(extent(a.points).isApprox(extent(b.points), 0.05f));
    // Kitchen objects in metres.
    EXPECT_LT(extent(a.points).maxCoeff(), 0.5f);
    EXPECT_GT(extent(a.points).maxCoeff(), 0.03f);
  }
}

TEST(LoadObject, MissingMtlGivesOneWarning) {
  ObjectLoadSummary s;
  const ObjectCloud jenga = load_object(real_mesh("jenga.obj"), {}, &s);
  EXPECT_GT(jenga.size(), 0);
  EXPECT_EQ(s.format, "mesh:obj");
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_THAT(s.warnings[0], HasSubstr("jenga.mtl"));
  EXPECT_THAT(s.warnings[0], HasSubstr("not found"));

  ObjectLoadSummary mug;
  load_object(real_mesh("mug.obj"), {}, &mug);  // names no material file
  EXPECT_TRUE(mug.warnings.empty());
}

TEST(LoadObject, FitToSizeBridgesOrdersOfMagnitude) {
  struct Case {
    const char* file;
    double size;
  };
  for (const Case& c : {Case{"tray.obj", 0.3}, Case{"jenga.obj", 0.05},
                        Case{"concave_box.obj", 0.25}, Case{"mug.obj", 0.12}}) {
    SCOPED_TRACE(c.file);
    ObjectLoadOptions o;
    o.fit_to_size = c.size;
    o.point_spacing = 0.004;
    ObjectLoadSummary s;
    const ObjectCloud obj = load_object(real_mesh(c.file), o, &s);
    const TriangleMesh raw = load_mesh(real_mesh(c.file));
    const Eigen::Vector3d raw_extent =
        raw.vertices.rowwise().maxCoeff() - raw.vertices.rowwise().minCoeff();
    EXPECT_NEAR(s.applied_scale, c.size / raw_extent.maxCoeff(), 1e-6 * s.applied_scale);
    const float side = extent(obj.points).maxCoeff();
    EXPECT_LE(side, c.size * (1 + 1e-5));
    EXPECT_GE(side, c.size * 0.97);
  }
  // The tray is 1.18 m wide as stored, jenga one unit.
  const TriangleMesh tray = load_mesh(real_mesh("tray.obj"));
  EXPECT_NEAR((tray.vertices.rowwise().maxCoeff() - tray.vertices.rowwise().minCoeff()).maxCoeff(),
              1.18, 0.02);
}

TEST(LoadObject, ScaleMultipliesCoordinatesAndArea) {
  ObjectLoadOptions o;
  o.point_spacing = 0.004;
  ObjectLoadSummary one, two;
  const ObjectCloud a = load_object(real_mesh("milk.stl"), o, &one);
  o.scale = 2.0;
  o.point_spacing = 0.008;  // same number of points
  const ObjectCloud b = load_object(real_mesh("milk.stl"), o, &two);
  EXPECT_NEAR(two.surface_area, 4.0 * one.surface_area, 1e-9);
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(extent(b.points).isApprox(2.0f * extent(a.points), 0.02f));
  EXPECT_DOUBLE_EQ(two.applied_scale, 2.0);
}

TEST(LoadObject, UpAxisTurnsTheNamedAxisToPlusZ) {
  ObjectLoadOptions o;
  o.point_spacing = 0.004;
  const ObjectCloud z_up = load_object(real_mesh("bottle.stl"), o);
  const Eigen::Vector3f e = extent(z_up.points);
  const Eigen::Vector3f lo = z_up.points.rowwise().minCoeff();
  const Eigen::Vector3f hi = z_up.points.rowwise().maxCoeff();
  auto load = [&](UpAxis up) {
    ObjectLoadOptions u = o;
    u.up_axis = up;
    return load_object(real_mesh("bottle.stl"), u).points;
  };
  // The same seed samples the same surface points, so the clouds are exact
  // rotations of each other: check the map of every axis.
  const Eigen::Matrix3Xf y = load(UpAxis::kY);  // (x, y, z) -> (x, -z, y)
  EXPECT_TRUE(y.row(2).isApprox(z_up.points.row(1), 1e-5f));
  EXPECT_TRUE(y.row(1).isApprox(-z_up.points.row(2), 1e-5f));
  const Eigen::Matrix3Xf x = load(UpAxis::kX);  // x becomes up
  EXPECT_TRUE(x.row(2).isApprox(z_up.points.row(0), 1e-5f));
  EXPECT_NEAR(extent(x).z(), e.x(), 1e-5);
  const Eigen::Matrix3Xf mz = load(UpAxis::kMinusZ);
  EXPECT_NEAR(mz.row(2).maxCoeff(), -lo.z(), 1e-5);
  EXPECT_NEAR(mz.row(2).minCoeff(), -hi.z(), 1e-5);
  EXPECT_TRUE(load(UpAxis::kMinusY).row(2).isApprox(-z_up.points.row(1), 1e-5f));
  EXPECT_TRUE(load(UpAxis::kMinusX).row(2).isApprox(-z_up.points.row(0), 1e-5f));
  // The bottle is tall along its file's z.
  EXPECT_GT(e.z(), 1.5f * e.x());
}

TEST(LoadObject, OriginBottomAndCenter) {
  ObjectLoadOptions o;
  o.point_spacing = 0.003;
  o.origin = ObjectOrigin::kBoundingBoxBottom;
  const TriangleMesh raw = load_mesh(real_mesh("cereal.stl"));
  const Eigen::Vector3d rlo = raw.vertices.rowwise().minCoeff();
  const Eigen::Vector3d rhi = raw.vertices.rowwise().maxCoeff();
  const ObjectCloud bottom = load_object(real_mesh("cereal.stl"), o);
  const Eigen::Vector3f lo = bottom.points.rowwise().minCoeff();
  const Eigen::Vector3f hi = bottom.points.rowwise().maxCoeff();
  EXPECT_NEAR(lo.z(), 0.0, 1e-5);  // the box's bottom face is sampled
  EXPECT_NEAR(hi.z(), rhi.z() - rlo.z(), 1e-5);
  EXPECT_NEAR(lo.x() + hi.x(), 0.0, 1e-3);
  EXPECT_NEAR(lo.y() + hi.y(), 0.0, 1e-3);
  o.origin = ObjectOrigin::kBoundingBoxCenter;
  const ObjectCloud center = load_object(real_mesh("cereal.stl"), o);
  EXPECT_LT((center.points.rowwise().maxCoeff() + center.points.rowwise().minCoeff()).norm(), 2e-3);
  // As-is keeps the file's coordinates.
  o.origin = ObjectOrigin::kAsIs;
  const ObjectCloud asis = load_object(real_mesh("cereal.stl"), o);
  EXPECT_NEAR(asis.points.row(2).minCoeff(), rlo.z(), 1e-5);
}

TEST(LoadObject, PcdCloudIsUsedAsIs) {
  ObjectLoadSummary s;
  const ObjectCloud teapot = load_object(real_cloud("teapot.pcd"), {}, &s);
  EXPECT_EQ(s.format, "pcd");
  EXPECT_EQ(teapot.size(), 67026);
  EXPECT_EQ(s.source_vertices, 67026u);
  EXPECT_EQ(s.source_faces, 0u);
  EXPECT_NEAR(teapot.points(0, 0), -0.010150865f, 1e-7f);
  EXPECT_NEAR(teapot.points(2, 0), -0.63003868f, 1e-7f);

  ObjectLoadOptions o;
  o.fit_to_size = 0.2;
  o.origin = ObjectOrigin::kBoundingBoxBottom;
  const ObjectCloud fitted = load_object(real_cloud("teapot.pcd"), o, &s);
  EXPECT_NEAR(extent(fitted.points).maxCoeff(), 0.2, 1e-6);
  EXPECT_NEAR(fitted.points.row(2).minCoeff(), 0.0, 1e-6);
}

TEST_F(IoTest, SavedObjectCloudLoadsBack) {
  const ObjectCloud can = load_object(real_mesh("can.stl"));
  for (auto enc : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    save_object_cloud(path("can.pcd"), can, enc);
    const ObjectCloud back = load_object(path("can.pcd"));
    EXPECT_EQ(back.points, can.points);
  }
  ObjectCloud empty;
  empty.name = "nothing";
  expect_error<DataError>([&] { save_object_cloud(path("e.pcd"), empty); }, path("e.pcd"));
  EXPECT_THAT(files(), ::testing::ElementsAre("can.pcd"));
}

const char* const kTetraPlyHeader =
    "ply\nformat ascii 1.0\ncomment a tetrahedron\nelement vertex 4\nproperty float x\n"
    "property float y\nproperty float z\n";
const char* const kTetraVertices = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";

TEST_F(IoTest, PlyWithFacesIsAMeshWithoutFacesACloud) {
  const std::string mesh = write(
      "tetra.ply", std::string(kTetraPlyHeader) +
                       "element face 4\nproperty list uchar int vertex_indices\nend_header\n" +
                       kTetraVertices + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  ObjectLoadSummary s;
  ObjectLoadOptions o;
  o.point_spacing = 0.01;
  const ObjectCloud tetra = load_object(mesh, o, &s);
  EXPECT_EQ(s.format, "mesh:ply");
  EXPECT_EQ(s.source_faces, 4u);
  const double area = 1.5 + std::sqrt(3.0) / 2.0;
  EXPECT_NEAR(s.surface_area, area, 1e-9);
  EXPECT_EQ(tetra.size(), static_cast<Eigen::Index>(std::round(area / 1e-4)));
  EXPECT_NEAR(signed_volume(load_mesh(mesh)), 1.0 / 6.0, 1e-9);

  const std::string ascii_cloud =
      write("cloud.ply", std::string(kTetraPlyHeader) + "end_header\n" + kTetraVertices);
  const ObjectCloud c = load_object(ascii_cloud, o, &s);
  EXPECT_EQ(s.format, "ply-cloud");
  ASSERT_EQ(c.size(), 4);
  EXPECT_EQ(c.points.col(3), Eigen::Vector3f(0, 0, 1));

  // Binary little-endian, double coordinates.
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nend_header\n";
  const double xyz[9] = {0.5, 0, 0, 0, 0.25, 0, 0, 0, 0.125};
  bin.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  const ObjectCloud b = load_object(write("bin.ply", bin), o, &s);
  EXPECT_EQ(s.format, "ply-cloud");
  ASSERT_EQ(b.size(), 3);
  EXPECT_EQ(b.points.col(2), Eigen::Vector3f(0, 0, 0.125f));
}

// A binary PLY mesh: the header checks walk its face lists (count, then
// that many indices) in either byte order.
std::string binary_tetra(bool big_endian, std::uint8_t first_count = 3, std::int32_t second_count = 3) {
  std::string bytes = std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
                      " 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                      "element face 4\nproperty list uchar int vertex_indices\n"
                      "element edge 1\nproperty list int uchar ends\nend_header\n";
  const auto put = [&](const void* v, std::size_t n) {
    const char* c = static_cast<const char*>(v);
    for (std::size_t i = 0; i < n; ++i) bytes.push_back(c[big_endian ? n - 1 - i : i]);
  };
  const float xyz[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (float f : xyz) put(&f, 4);
  const std::int32_t faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (int f = 0; f < 4; ++f) {
    const std::uint8_t n = f == 0 ? first_count : 3;
    put(&n, 1);
    for (std::int32_t i : faces[f]) put(&i, 4);
  }
  put(&second_count, 4);
  for (int i = 0; i < 3; ++i) bytes.push_back(static_cast<char>(i));
  return bytes;
}

TEST_F(IoTest, BinaryPlyMeshesInBothByteOrders) {
  ObjectLoadOptions o;
  o.point_spacing = 0.01;
  for (bool big : {false, true}) {
    SCOPED_TRACE(big ? "big endian" : "little endian");
    ObjectLoadSummary s;
    const ObjectCloud tetra = load_object(write("bin_tetra.ply", binary_tetra(big)), o, &s);
    EXPECT_EQ(s.format, "mesh:ply");
    EXPECT_EQ(s.source_faces, 4u);
    EXPECT_NEAR(s.surface_area, 1.5 + std::sqrt(3.0) / 2.0, 1e-6);
    EXPECT_GT(tetra.size(), 100);
  }
}

TEST_F(IoTest, BinaryPlyListsLongerThanTheFileAreRefused) {
  for (bool big : {false, true}) {
    SCOPED_TRACE(big ? "big endian" : "little endian");
    // A face announcing 200 indices, and an edge announcing 10^9 (or a
    // negative number of) values: the file holds far fewer bytes.
    for (const auto& [bytes, what] :
         {std::pair{binary_tetra(big, 200), std::string("face element 0")},
          std::pair{binary_tetra(big, 3, 1000000000), std::string("edge element 0")},
          std::pair{binary_tetra(big, 3, -5), std::string("negative size")}}) {
      const std::string p = write("bad_list.ply", bytes);
      EXPECT_THAT(expect_error<FormatError>([&] { load_object(p); }, p), HasSubstr(what));
    }
  }
}

TEST_F(IoTest, BadPlyFiles) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"huge_cloud.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
                         "property float x\nproperty float y\nproperty float z\nend_header\n" +
                             std::string(100, '\0')},
      {"huge_mesh.ply", std::string(kTetraPlyHeader) +
                            "element face 1000000000000\nproperty list uchar int vertex_indices\n"
                            "end_header\n" + kTetraVertices + "3 0 1 2\n"},
      {"truncated.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 100\n"
                        "property float x\nproperty float y\nproperty float z\nend_header\n" +
                            std::string(600, '\0')},
      {"no_end.ply", std::string(kTetraPlyHeader)},
      {"bad_format.ply", "ply\nformat zip 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n"},
      {"not_ply.ply", "solid nothing\nendsolid\n"},
      // Two vertex elements (assimp's heap was corrupted).
      {"two_vertex_elements.ply", std::string(kTetraPlyHeader) + "element vertex 1\nproperty float x\n"
                                  "end_header\n" + kTetraVertices + "0\n"},
      // No properties, so no body size bounds the count (PCL looped over all).
      {"no_properties.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1\n"
                            "property float x\nproperty float y\nproperty float z\n"
                            "element junk 11111111111111114\nend_header\n" + std::string(12, '\0')},
      // The format line must come second and only once; assimp and this
      // check read a second one differently (assimp allocated 7.5 GB).
      {"late_format.ply", "ply\nelement vertex 1\nformat ascii 1.0\nproperty float x\nend_header\n0\n"},
      {"two_formats.ply", "ply\nformat ascii 1.0\nformat binary_little_endian 1.0\nelement vertex 1\n"
                          "property float x\nend_header\n0\n"},
      {"format_without_version.ply", "ply\nformat ascii\nelement vertex 1\nproperty float x\nend_header\n0\n"},
      // Elements other than vertex and face in a mesh (assimp read the body
      // out of step and allocated 10 GB).
      {"unknown_mesh_element.ply", "ply\nformat ascii 1.0\nelement vertez 4\nproperty float x\nproperty float y\n"
                                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                   "end_header\n 9999999999920 0 0\n0 1 0\n0 0.1 0\n0 0 0.1\n3 0 2 1\n"},
      {"not_ascii_property.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\xff\nend_header\n0\n"},
  };
  for (const auto& [name, bytes] : cases) {
    SCOPED_TRACE(name);
    const std::string p = write(name, bytes);
    expect_error<FormatError>([&] { load_object(p); }, p);
  }
  // Bytes outside ASCII are fine in a comment.
  const std::string accented = write("accented_comment.ply",
                                     "ply\nformat ascii 1.0\ncomment cr\xc3\xa9\xc3\xa9\nelement vertex 4\n"
                                     "property float x\nproperty float y\nproperty float z\nend_header\n"
                                     "0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
  EXPECT_EQ(load_object(accented).points.cols(), 4);
  // A cloud without z.
  const std::string no_z = write("no_z.ply",
                                 "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                                 "property float y\nend_header\n0 0\n1 1\n");
  EXPECT_THAT(expect_error<FormatError>([&] { load_object(no_z); }, no_z), HasSubstr("'z'"));
}

// Found by fuzz/fuzz_load_object_ply.cpp: a PLY mesh whose header is sound but
// whose vertex list holds a malformed number makes assimp's PLY reader give
// up mid-file (and, in assimp 5.2.5, leak the mesh it was building; see
// scripts/lsan.supp). spatialrel must still report it as a FormatError
// naming the file, not crash or return a partial mesh.
TEST_F(IoTest, MalformedPlyMeshBodyIsAFormatError) {
  const std::string p = write("bad_vertex.ply",
                              "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                              "property float y\nproperty float z\nelement face 4\n"
                              "property list uchar int vertex_indices\nend_header\n0 0 0\n"
                              "0.1f\xff\xff\xff\xff 0 0\n0 0.1 ply\n0\n");
  expect_error<FormatError>([&] { load_object(p); }, p);
}

// Found by fuzz/fuzz_load_object_ply.cpp: a face without vertices passed
// assimp's validation and made its triangulation abort the process (an
// assertion compiled into Debian's assimp). It is a FormatError.
TEST_F(IoTest, PlyFaceWithoutVerticesIsAFormatError) {
  const std::string p = write("empty_face.ply", std::string(kTetraPlyHeader) +
                                                    "element face 4\nproperty list uchar int vertex_indices\n"
                                                    "end_header\n" + kTetraVertices +
                                                    "0\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  EXPECT_THAT(expect_error<FormatError>([&] { load_object(p); }, p), HasSubstr("no vertices"));
}

// Found by fuzz/fuzz_load_object_ply.cpp: assimp's PLY reader never returned
// from a file whose end_header line went on with a vertical tab. The header
// must be plain text ending in "end_header" alone.
TEST_F(IoTest, PlyHeaderWithControlCharactersIsAFormatError) {
  const std::string body = std::string(kTetraVertices) + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const std::string faces = "element face 4\nproperty list uchar int vertex_indices\n";
  for (const char* end : {"end_header\x0b\n", "end_header x\n"}) {
    const std::string p = write("bad_end.ply", std::string(kTetraPlyHeader) + faces + end + body);
    expect_error<FormatError>([&] { load_object(p); }, p);
  }
  const std::string p = write("vt.ply", std::string(kTetraPlyHeader) + "comment a\x0btab\n" + faces +
                                            "end_header\n" + body);
  EXPECT_THAT(expect_error<FormatError>([&] { load_object(p); }, p), HasSubstr("control character"));
  // CRLF line ends are fine.
  std::string crlf = std::string(kTetraPlyHeader) + faces + "end_header\n";
  std::string with_cr;
  for (char c : crlf) with_cr += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const std::string ok = write("crlf.ply", with_cr + body);
  EXPECT_EQ(load_object(ok).size() > 0, true);
}

// Found by fuzz/fuzz_load_object_ply.cpp: a list property in the vertex
// element of a PLY cloud made PCL's reader abort on an assertion.
TEST_F(IoTest, PlyCloudWithAVertexListIsAFormatError) {
  const std::string p = write("vertex_list.ply",
                              "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                              "property float y\nproperty float z\n"
                              "property list uchar int neighbours\nend_header\n"
                              "0 0 0 1 1\n1 1 1 1 0\n");
  EXPECT_THAT(expect_error<FormatError>([&] { load_object(p); }, p), HasSubstr("list"));
}

// Found by fuzz/fuzz_load_object_ply.cpp: a blue (or green) colour
// property before any red one made PCL's reader write past the point and
// abort. It is refused naming the property; colours in the usual order load.
TEST_F(IoTest, PlyCloudColoursMustStartWithRed) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                           "property float z\n";
  for (const char* props : {"blue\nproperty uchar other", "green\nproperty uchar blue\nproperty uchar other",
                            "diffuse_blue\nproperty uchar other"}) {
    const std::string body = std::string(props).find("green") != std::string::npos ? "0 0 0 1 2 3\n1 1 1 3 4 5\n"
                                                                                    : "0 0 0 1 2\n1 1 1 3 4\n";
    const std::string p = write("colour.ply", head + "property uchar " + props + "\nend_header\n" + body);
    EXPECT_THAT(expect_error<FormatError>([&] { load_object(p); }, p), HasSubstr("comes before any red one"))
        << props;
  }
  const std::string rgb = write("rgb.ply", head + "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                                                  "property uchar other\nend_header\n0 0 0 1 2 3 4\n1 1 1 5 6 7 8\n");
  const ObjectCloud c = load_object(rgb);
  ASSERT_EQ(c.size(), 2);
  EXPECT_EQ(c.points.col(1), Eigen::Vector3f(1, 1, 1));
}

// Found by fuzz/fuzz_load_object_ply.cpp: an ASCII face whose vertex count
// read as a huge number made assimp try to allocate gigabytes. List counts
// must fit their type and the body.
TEST_F(IoTest, PlyListCountsMustFitTheirTypeAndTheBody) {
  const std::string faces = "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  for (const char* first_face : {"38888888888888 0 2 1\n", "256 0 2 1\n", "-3 0 2 1\n",
                                        "x 0 2 1\n", "9 0 2 1\n"}) {
    const std::string p = write("counts.ply", std::string(kTetraPlyHeader) + faces + kTetraVertices +
                                                  first_face + "3 0 1 3\n");
    SCOPED_TRACE(first_face);
    expect_error<FormatError>([&] { load_object(p); }, p);
  }
  // The same file with sound counts loads.
  const std::string ok = write("ok.ply", std::string(kTetraPlyHeader) + faces + kTetraVertices +
                                             "3 0 2 1\n3 0 1 3\n");
  EXPECT_GT(load_object(ok).size(), 0);
}

// Found by UBSan in fuzz/fuzz_load_object_ply.cpp: a mesh with a vertex at
// 10^23 has an area whose point count overflows every integer type, and the
// message that refuses it converted that count to an integer (undefined
// behaviour). The count is now printed as a floating-point number.
TEST(FuzzFindings, HugeMeshAreaIsRefusedWithItsMagnitude) {
  const std::string p = source_path("tests/fixtures/fuzz/object_huge_coordinate.ply");
  ASSERT_TRUE(fs::is_regular_file(p)) << p;
  try {
    load_object(p);
    FAIL() << "no exception";
  } catch (const OptionsError& e) {
    EXPECT_THAT(e.what(), HasSubstr("e+"));
    EXPECT_THAT(e.what(), HasSubstr("object_huge_coordinate.ply"));
  }
}

std::string base64(const void* data, std::size_t n) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* b = static_cast<const unsigned char*>(data);
  std::string out;
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t v = (b[i] << 16) | ((i + 1 < n ? b[i + 1] : 0) << 8) | (i + 2 < n ? b[i + 2] : 0);
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += i + 1 < n ? kDigits[(v >> 6) & 63] : '=';
    out += i + 2 < n ? kDigits[v & 63] : '=';
  }
  return out;
}

TEST_F(IoTest, GltfWithEmbeddedBufferAndNodeTransform) {
  // A tetrahedron, indexed, moved by its node to z = 2.
  const float positions[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  const std::uint16_t indices[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  std::string buffer(reinterpret_cast<const char*>(positions), sizeof(positions));
  buffer.append(reinterpret_cast<const char*>(indices), sizeof(indices));
  const std::string gltf = R"({
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0, "translation": [0, 0, 2]}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
  "buffers": [{"byteLength": 72, "uri": "data:application/octet-stream;base64,)" +
                           base64(buffer.data(), buffer.size()) + R"("}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                  {"buffer": 0, "byteOffset": 48, "byteLength": 24}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
     "min": [0, 0, 0], "max": [1, 1, 1]},
    {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}]
})";
  const std::string p = write("tetra.gltf", gltf);
  ObjectLoadSummary s;
  ObjectLoadOptions o;
  o.point_spacing = 0.02;
  const ObjectCloud t = load_object(p, o, &s);
  EXPECT_EQ(s.format, "mesh:gltf");
  EXPECT_EQ(s.source_faces, 4u);
  EXPECT_NEAR(s.surface_area, 1.5 + std::sqrt(3.0) / 2.0, 1e-6);
  EXPECT_NEAR(t.points.row(2).minCoeff(), 2.0, 1e-5);
  EXPECT_LE(t.points.row(2).maxCoeff(), 3.0f);  // the apex itself is hardly ever drawn
  EXPECT_GT(t.points.row(2).maxCoeff(), 2.9f);
  EXPECT_NEAR(std::abs(signed_volume(load_mesh(p))), 1.0 / 6.0, 1e-6);
}

// The same tetrahedron as a binary glTF: a JSON chunk and a BIN chunk.
TEST_F(IoTest, GlbLoads) {
  const float positions[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  const std::uint16_t indices[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  std::string bin(reinterpret_cast<const char*>(positions), sizeof(positions));
  bin.append(reinterpret_cast<const char*>(indices), sizeof(indices));
  std::string json = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
  "buffers": [{"byteLength": 72}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                  {"buffer": 0, "byteOffset": 48, "byteLength": 24}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
     "min": [0, 0, 0], "max": [1, 1, 1]},
    {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}]})";
  while (json.size() % 4 != 0) json += ' ';
  while (bin.size() % 4 != 0) bin += '\0';
  auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const std::string glb = u32(0x46546C67) + u32(2) +
                          u32(static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size())) +
                          u32(static_cast<std::uint32_t>(json.size())) + u32(0x4E4F534A) + json +
                          u32(static_cast<std::uint32_t>(bin.size())) + u32(0x004E4942) + bin;
  ObjectLoadSummary s;
  const TriangleMesh m = load_mesh(write("tetra.glb", glb), &s);
  EXPECT_EQ(s.format, "mesh:glb");
  EXPECT_EQ(m.faces.cols(), 4);
  EXPECT_NEAR(m.surface_area(), 1.5 + std::sqrt(3.0) / 2.0, 1e-6);
  // A GLB cut short is refused.
  const std::string cut = write("cut.glb", glb.substr(0, glb.size() - 30));
  expect_error<FormatError>([&] { load_mesh(cut); }, cut);
}

TEST_F(IoTest, ColladaTriangleLoads) {
  const std::string dae = R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="tri" name="tri">
      <mesh>
        <source id="tri-pos">
          <float_array id="tri-pos-array" count="12">0 0 0 2 0 0 0 2 0 2 2 0</float_array>
          <technique_common>
            <accessor source="#tri-pos-array" count="4" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="tri-vtx"><input semantic="POSITION" source="#tri-pos"/></vertices>
        <triangles count="2">
          <input semantic="VERTEX" source="#tri-vtx" offset="0"/>
          <p>0 1 2 1 3 2</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="Scene" name="Scene">
      <node id="square" name="square"><instance_geometry url="#tri"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#Scene"/></scene>
</COLLADA>
)";
  const std::string p = write("square.dae", dae);
  ObjectLoadSummary s;
  ObjectLoadOptions o;
  o.point_spacing = 0.05;
  const ObjectCloud sq = load_object(p, o, &s);
  EXPECT_EQ(s.format, "mesh:dae");
  EXPECT_EQ(s.source_faces, 2u);
  EXPECT_NEAR(s.surface_area, 4.0, 1e-6);
  EXPECT_EQ(sq.size(), 1600);
  // Z_UP is kept as the file states it: the square lies in z = 0.
  EXPECT_LT(sq.points.row(2).cwiseAbs().maxCoeff(), 1e-6f);
  // assimp applies COLLADA's <unit>: a file in centimetres comes out in metres.
  std::string cm = dae;
  cm.replace(cm.find("meter=\"1\""), 9, "meter=\"0.01\"");
  const TriangleMesh small = load_mesh(write("square_cm.dae", cm));
  EXPECT_NEAR(small.surface_area(), 4e-4, 1e-9);
}

TEST_F(IoTest, BadMeshFiles) {
  std::string garbage;
  for (int i = 0; i < 3000; ++i) garbage.push_back(static_cast<char>((i * 104729 + 7) % 256));
  // No faces: an OBJ with vertices only, an empty OBJ.
  const std::string verts_only = write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  expect_error<Error>([&] { load_object(verts_only); }, verts_only);
  const std::string empty = write("empty.obj", "");
  expect_error<Error>([&] { load_object(empty); }, empty);
  const std::string empty_ply_mesh =
      write("noface.ply", std::string(kTetraPlyHeader) +
                              "element face 0\nproperty list uchar int vertex_indices\nend_header\n" +
                              kTetraVertices);
  // A PLY announcing zero faces is a cloud for load_object, and no mesh.
  EXPECT_EQ(load_object(empty_ply_mesh).size(), 4);
  expect_error<Error>([&] { load_mesh(empty_ply_mesh); }, empty_ply_mesh);

  const std::string bad_stl = write("garbage.stl", garbage);
  expect_error<Error>([&] { load_object(bad_stl); }, bad_stl);
  const std::string bad_dae = write("garbage.dae", "<COLLADA><library_geometries>");
  expect_error<Error>([&] { load_object(bad_dae); }, bad_dae);
  const std::string bad_gltf = write("garbage.gltf", "{\"asset\": ");
  expect_error<Error>([&] { load_object(bad_gltf); }, bad_gltf);
  // Truncated binary STL: the header promises more triangles than it holds.
  std::string stl(80, ' ');
  const std::uint32_t n = 1000;
  stl.append(reinterpret_cast<const char*>(&n), 4).append(50 * 10, '\0');
  const std::string short_stl = write("short.stl", stl);
  expect_error<Error>([&] { load_object(short_stl); }, short_stl);

  const std::string unsupported = write("thing.xyzw", "1 2 3\n");
  EXPECT_THAT(expect_error<FormatError>([&] { load_object(unsupported); }, unsupported),
              HasSubstr("unsupported"));
  const std::string cloud_as_mesh = real_cloud("teapot.pcd");
  expect_error<FormatError>([&] { load_mesh(cloud_as_mesh); }, cloud_as_mesh);

  fs::create_directory(path("dir.obj"));
  expect_error<IoError>([&] { load_object(path("dir.obj")); }, path("dir.obj"));
  expect_error<IoError>([&] { load_mesh(path("dir.obj")); }, path("dir.obj"));
  expect_error<IoError>([&] { load_object(path("missing.stl")); }, path("missing.stl"));
}

TEST_F(IoTest, BadObjectClouds) {
  const std::string empty = write("empty.pcd", pcd_header("x y z", "4 4 4", "F F F", 0, "ascii"));
  EXPECT_THAT(expect_error<DataError>([&] { load_object(empty); }, empty), HasSubstr("no points"));
  const std::string nan =
      write("nan.pcd", pcd_header("x y z", "4 4 4", "F F F", 2, "ascii") + "0 0 0\nnan 1 1\n");
  expect_error<DataError>([&] { load_object(nan); }, nan);
  const std::string same =
      write("same.pcd", pcd_header("x y z", "4 4 4", "F F F", 2, "ascii") + "1 1 1\n1 1 1\n");
  ObjectLoadOptions fit;
  fit.fit_to_size = 0.1;
  expect_error<DataError>([&] { load_object(same, fit); }, same);
}

TEST(LoadObject, InvalidOptionsAreOptionsErrors) {
  auto bad = [](auto change) {
    ObjectLoadOptions o;
    change(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_FALSE(why.empty());
    EXPECT_THROW(load_object(real_mesh("jenga.obj"), o), OptionsError);
  };
  bad([](ObjectLoadOptions& o) { o.point_spacing = 0; });
  bad([](ObjectLoadOptions& o) { o.point_spacing = -0.1; });
  bad([](ObjectLoadOptions& o) { o.scale = 0; });
  bad([](ObjectLoadOptions& o) { o.scale = std::numeric_limits<double>::infinity(); });
  bad([](ObjectLoadOptions& o) { o.fit_to_size = -1; });
  bad([](ObjectLoadOptions& o) { o.max_points = 0; });
  std::string why;
  EXPECT_TRUE(ObjectLoadOptions{}.IsValid(&why));
  // Too fine a spacing for the mesh's area is refused, naming the file.
  ObjectLoadOptions fine;
  fine.point_spacing = 1e-5;
  try {
    load_object(real_mesh("tray.obj"), fine);
    ADD_FAILURE() << "no error";
  } catch (const OptionsError& e) {
    EXPECT_THAT(e.what(), HasSubstr("tray.obj"));
    EXPECT_THAT(e.what(), HasSubstr("max_points"));
  }
}

TEST(LoadObject, BundledExampleObjectsAreClosedKitchenSizedMeshes) {
  for (const char* name : {"box", "can", "bowl"}) {
    SCOPED_TRACE(name);
    const std::string p = source_path(std::string("data/objects/") + name + ".obj");
    ObjectLoadSummary s;
    const ObjectCloud obj = load_object(p, {}, &s);
    EXPECT_TRUE(s.warnings.empty());
    const Eigen::Vector3f e = extent(obj.points);
    EXPECT_GT(e.minCoeff(), 0.05f);
    EXPECT_LT(e.maxCoeff(), 0.2f);
    // Made with z up and the bottom at z = 0.
    EXPECT_NEAR(obj.points.row(2).minCoeff(), 0.0f, 1e-4f);
    // Outward-facing triangles enclose a positive volume.
    EXPECT_GT(signed_volume(load_mesh(p)), 0.0);
  }
  const double can_volume = signed_volume(load_mesh(source_path("data/objects/can.obj")));
  EXPECT_NEAR(can_volume, M_PI * 0.033 * 0.033 * 0.122, 0.01 * can_volume);
  const double box_volume = signed_volume(load_mesh(source_path("data/objects/box.obj")));
  EXPECT_NEAR(box_volume, 0.16 * 0.10 * 0.06, 1e-9);
}

// ------------------------------------------------------ the spatialrel_scene tool

#ifdef SPATIALREL_SCENE_APP
class SceneToolTest : public IoTest {
 protected:
  // Runs the tool (arguments split at spaces, single quotes group words);
  // returns its exit status, stderr in `err`.
  int run(const std::string& args, std::string* err = nullptr) {
    std::vector<std::string> words;
    std::string word;
    bool quoted = false, any = false;
    for (char c : args) {
      if (c == '\'') {
        quoted = !quoted;
        any = true;
      } else if (c == ' ' && !quoted) {
        if (any) words.push_back(word);
        word.clear();
        any = false;
      } else {
        word += c;
        any = true;
      }
    }
    if (any) words.push_back(word);
    const testing::ToolResult r = testing::run_tool(SPATIALREL_SCENE_APP, words, dir_.string());
    if (err) *err = r.err;
    return r.exit_code;
  }
};

TEST_F(SceneToolTest, ComposesASceneFromTwoObjects) {
  const std::string out = path("scene.pcd");
  std::string err;
  ASSERT_EQ(run("'" + real_mesh("jenga.obj") + "' '" + real_mesh("can.stl") + "' -o '" + out +
                    "' --fit0 0.1 --pose1 0.2,0,0,0.7071068,0,0,0.7071068 --spacing 0.004",
                &err),
            0)
      << err;
  // The missing .mtl is reported once.
  EXPECT_THAT(err, HasSubstr("jenga.mtl"));
  EXPECT_EQ(err.find("jenga.mtl"), err.rfind("jenga.mtl"));
  const Scene s = load_scene(out);
  const Eigen::Matrix3Xf w0 = s.world_points(0), w1 = s.world_points(1);
  // Object 0 fitted to 10 cm, standing on z = 0 at the origin.
  EXPECT_NEAR(extent(w0).maxCoeff(), 0.1, 1e-5);
  EXPECT_NEAR(w0.row(2).minCoeff(), 0.0, 1e-5);
  // Object 1 at x = 0.2.
  EXPECT_NEAR(0.5 * (w1.row(0).maxCoeff() + w1.row(0).minCoeff()), 0.2, 2e-3);
  EXPECT_NEAR(w1.row(2).minCoeff(), 0.0, 1e-5);
  EXPECT_EQ(read_all(out).find("DATA binary\n") != std::string::npos, true);
}

TEST_F(SceneToolTest, PlaceComposesARelationBeyondTheClasses) {
  // A can lying on its side 10 cm in front of (-y) a box fitted to 10 cm.
  const std::string out = path("placed.pcd");
  std::string err;
  ASSERT_EQ(run("'" + real_mesh("jenga.obj") + "' '" + real_mesh("can.stl") + "' -o '" + out +
                    "' --fit0 0.1 --fit1 0.08 --spacing 0.004 --place beside,gap=0.1,direction=270,up=side",
                &err),
            0)
      << err;
  const Scene s = load_scene(out);
  const Eigen::Matrix3Xf w0 = s.world_points(0), w1 = s.world_points(1);
  EXPECT_NEAR(w0.row(1).minCoeff() - w1.row(1).maxCoeff(), 0.1, 2e-3);
  EXPECT_NEAR(w0.row(2).minCoeff(), 0.0, 1e-5);
  EXPECT_NEAR(w1.row(2).minCoeff(), 0.0, 1e-5);
  // On its side: the can's 8 cm length now lies horizontally.
  EXPECT_LT(extent(w1).z(), 0.07);
  EXPECT_EQ(run("'" + real_mesh("can.stl") + "' '" + real_mesh("can.stl") + "' -o '" + out +
                    "' --place beside,gap=far",
                &err),
            2);
  EXPECT_THAT(err, HasSubstr("gap 'far' is not a number"));
  EXPECT_EQ(run("'" + real_mesh("can.stl") + "' '" + real_mesh("can.stl") + "' -o '" + path("p2.pcd") +
                    "' --place on --pose1 0,0,1",
                &err),
            2);
  EXPECT_THAT(err, HasSubstr("--place sets both poses"));
  EXPECT_FALSE(fs::exists(path("p2.pcd")));
}

TEST_F(SceneToolTest, BadInputExitsWithOneAndWritesNothing) {
  const std::string out = path("scene.pcd");
  const std::string good = "'" + real_mesh("can.stl") + "'";
  std::string err;
  // A missing object file.
  EXPECT_EQ(run(good + " '" + path("missing.obj") + "' -o '" + out + "'", &err), 1);
  EXPECT_THAT(err, HasSubstr("missing.obj"));
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  // A corrupt cloud.
  const std::string bad = write("bad.pcd", pcd_header("x y z", "4 4 4", "F F F", 1000, "binary"));
  EXPECT_EQ(run(good + " '" + bad + "' -o '" + out + "'", &err), 1);
  EXPECT_THAT(err, HasSubstr("bad.pcd"));
  // An output folder that does not exist.
  EXPECT_EQ(run(good + " " + good + " -o '" + path("none/scene.pcd") + "'", &err), 1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_THAT(files(), ::testing::ElementsAre("bad.pcd"));
}

TEST_F(SceneToolTest, UsageErrorsExitWithTwo) {
  const std::string good = "'" + real_mesh("can.stl") + "'";
  const std::string out = path("scene.pcd");
  EXPECT_EQ(run(good + " -o '" + out + "'"), 2);                          // one object
  EXPECT_EQ(run(good + " " + good), 2);                                   // no output
  EXPECT_EQ(run(good + " " + good + " -o '" + out + "' --pose0 1,2"), 2);  // bad pose
  EXPECT_EQ(run(good + " " + good + " -o '" + out + "' --up0 w"), 2);
  EXPECT_EQ(run(good + " " + good + " -o '" + out + "' --frobnicate"), 2);
  EXPECT_EQ(run(good + " " + good + " -o '" + out + "' --spacing -1"), 2);
  EXPECT_FALSE(fs::exists(out));
  std::string err;
  EXPECT_EQ(run("--help", &err), 0);
}
#endif

}  // namespace
}  // namespace spatialrel
