// The shared plumbing: atomic output files and the typed errors.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/atomic_file.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("atomic_file_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  int files() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir_)) n += e.is_regular_file();
    return n;
  }
  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesThroughATemporaryFileWithTheSameExtension) {
  const std::string target = (dir_ / "out.png").string();
  {
    core::AtomicFile f(target);
    EXPECT_NE(f.temp_path(), target);
    EXPECT_EQ(fs::path(f.temp_path()).extension(), ".png");
    EXPECT_EQ(fs::path(f.temp_path()).parent_path(), dir_);
    std::ofstream(f.temp_path()) << "data";
    EXPECT_FALSE(fs::exists(target));  // nothing visible before commit
    f.commit();
  }
  EXPECT_TRUE(fs::exists(target));
  EXPECT_EQ(files(), 1);
}

TEST_F(AtomicFileTest, AnAbandonedWriteLeavesNothingAndKeepsTheOldFile) {
  const std::string target = (dir_ / "model.srm").string();
  std::ofstream(target) << "old";
  {
    core::AtomicFile f(target);
    std::ofstream(f.temp_path()) << "half";
    // No commit: e.g. an exception while writing.
  }
  EXPECT_EQ(files(), 1);
  EXPECT_EQ(core::read_file(target, 100), "old");
}

TEST_F(AtomicFileTest, RefusesMissingFoldersAndDirectories) {
  EXPECT_THROW(core::AtomicFile((dir_ / "no" / "x.pcd").string()), IoError);
  EXPECT_THROW(core::AtomicFile(dir_.string()), IoError);
  EXPECT_THROW(core::write_file_atomically((dir_ / "no" / "x").string(), "abc"), IoError);
  EXPECT_EQ(files(), 0);
}

TEST_F(AtomicFileTest, ReadFileChecksKindAndSize) {
  const std::string p = (dir_ / "a.txt").string();
  core::write_file_atomically(p, "hello");
  EXPECT_EQ(core::read_file(p, 5), "hello");
  EXPECT_THROW(core::read_file(p, 4), FormatError);
  EXPECT_THROW(core::read_file(dir_.string(), 100), IoError);
  EXPECT_THROW(core::read_file((dir_ / "missing").string(), 100), IoError);
}

TEST_F(AtomicFileTest, AFileSetAppearsWholeOnCommit) {
  const fs::path out = dir_ / "new" / "out";
  {
    core::AtomicFileSet set(out.string());
    EXPECT_TRUE(fs::is_directory(out));
    std::ofstream(set.stage("a.png")) << "image";
    set.write("b.json", "{}");
    EXPECT_EQ(set.paths(), (std::vector<std::string>{(out / "a.png").string(), (out / "b.json").string()}));
    EXPECT_FALSE(fs::exists(out / "a.png"));  // nothing visible before commit
    EXPECT_FALSE(fs::exists(out / "b.json"));
    set.commit();
  }
  EXPECT_EQ(core::read_file((out / "a.png").string(), 100), "image");
  EXPECT_EQ(core::read_file((out / "b.json").string(), 100), "{}");
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(out)) ++n;
  EXPECT_EQ(n, 2);  // no temporary file left
}

TEST_F(AtomicFileTest, AnAbandonedFileSetLeavesNoFolderItCreated) {
  const fs::path out = dir_ / "new" / "out";
  {
    core::AtomicFileSet set(out.string());
    set.write("a.txt", "first");
    std::ofstream(set.stage("b.txt")) << "half";
    // No commit: e.g. an exception while writing the second file.
  }
  EXPECT_FALSE(fs::exists(dir_ / "new"));  // both folders the set made are gone
  // In an existing folder the old files stay and nothing is added.
  std::ofstream(dir_ / "a.txt") << "old";
  {
    core::AtomicFileSet set(dir_.string());
    set.write("a.txt", "new");
    set.write("c.txt", "new");
  }
  EXPECT_EQ(files(), 1);
  EXPECT_EQ(core::read_file((dir_ / "a.txt").string(), 100), "old");
}

TEST_F(AtomicFileTest, AFileSetRefusesAFileInPlaceOfItsFolder) {
  std::ofstream(dir_ / "a_file") << "x";
  EXPECT_THROW(core::AtomicFileSet((dir_ / "a_file").string()), IoError);
  EXPECT_THROW(core::AtomicFileSet((dir_ / "a_file" / "out").string()), IoError);
  EXPECT_EQ(files(), 1);
}

TEST(Errors, WhatNamesTheFileAndTheProblem) {
  const FormatError e("scene.pcd", "truncated binary data");
  EXPECT_STREQ(e.what(), "scene.pcd: truncated binary data");
  EXPECT_EQ(e.path(), "scene.pcd");
  EXPECT_EQ(e.problem(), "truncated binary data");
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  const DataError no_file("empty object");
  EXPECT_STREQ(no_file.what(), "empty object");
  try {
    SPATIALREL_CHECK(1 + 1 == 3, "arithmetic");
    FAIL() << "check passed";
  } catch (const InternalError& ie) {
    EXPECT_THAT(ie.what(), ::testing::HasSubstr("arithmetic"));
  }
}

}  // namespace
}  // namespace spatialrel
