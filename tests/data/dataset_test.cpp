// The dataset reader on tiny fake datasets in the Freiburg layout.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "synth/test_util.hpp"

namespace spatialrel {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;
using testing::write_text;

std::string pcd(const std::vector<Eigen::Vector3f>& points) {
  std::string s = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
                  "TYPE F F F\nCOUNT 1 1 1\nWIDTH " + std::to_string(points.size()) +
                  "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points.size()) +
                  "\nDATA ascii\n";
  for (const auto& p : points) {
    s += std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
  }
  return s;
}

// A valid two-object, three-scene dataset with `splits` splits.
void write_dataset(const TempDir& d, int splits = 15) {
  write_text(d / "objects/boxes/box_uniform_leafzise_0.001.pcd",
             pcd({{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, {0, 0, 0.1f}}));
  write_text(d / "objects/cans/deep/can_uniform_leafzise_0.003.pcd", pcd({{0, 0, 0}, {0.02f, 0, 0.05f}}));
  write_text(d / "labels.tsv", "scene\tlabel\nbox_can_1\t0\nbox_can_2\t3\r\ncan_box_3\t1\n");
  write_text(d / "scenes.txt",
             "scene;t;q2;q1\n"
             "box_can_1;0,0,0.1;1,0,0,0;\n"
             "box_can_2;0.2,0,0;0.7071068,0,0,0.7071068;1,0,0,0\n"
             "can_box_3;0,0.3,0;1,0,0,0\n");
  for (int k = 1; k <= splits; ++k) {
    write_text(d / ("cross_validation_splits/split" + std::to_string(k) + "_train.txt"), "box_can_1\nbox_can_2\n");
    write_text(d / ("cross_validation_splits/split" + std::to_string(k) + "_test.txt"), "can_box_3\n");
  }
}

template <typename E>
std::string error_of(const std::string& root, const DatasetLoadOptions& o = {}) {
  try {
    load_dataset(root, o);
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "no exception";
}

TEST(Dataset, ReadsTheFreiburgLayout) {
  const TempDir d("ds_ok");
  write_dataset(d);
  const Dataset ds = load_dataset(d.path());
  ASSERT_EQ(ds.objects.size(), 2u);
  EXPECT_EQ(ds.objects[0].name, "box");  // sorted by name
  EXPECT_EQ(ds.objects[0].size(), 4);
  EXPECT_DOUBLE_EQ(ds.object_spacings[1], 0.003);
  ASSERT_EQ(ds.scenes.size(), 3u);
  const DatasetScene& s = ds.scenes[1];
  EXPECT_EQ(s.name, "box_can_2");
  EXPECT_EQ(s.object_names[0], "box");
  EXPECT_EQ(s.object_ids[1], ds.object_index("can"));
  EXPECT_EQ(s.label, 3);
  EXPECT_EQ(s.poses[0].translation, Eigen::Vector3d::Zero());
  EXPECT_TRUE(s.poses[1].translation.isApprox(Eigen::Vector3d(0.2, 0, 0)));
  EXPECT_NEAR(s.poses[1].rotation.z(), 0.7071068, 1e-12);
  // q1 empty or absent: identity.
  EXPECT_EQ(ds.scenes[0].poses[0].wxyz(), Eigen::Vector4d(1, 0, 0, 0));
  EXPECT_EQ(ds.scenes[2].poses[0].wxyz(), Eigen::Vector4d(1, 0, 0, 0));
  EXPECT_EQ(ds.num_labels(), 4);
  EXPECT_EQ(ds.label_names[3], "label 3");
  ASSERT_EQ(ds.splits.size(), 15u);
  EXPECT_EQ(ds.splits[14].train, (std::vector<int>{0, 1}));
  EXPECT_EQ(ds.splits[14].test, (std::vector<int>{2}));
  // The scene: object 2 rotated 90 degrees about z, then moved by t.
  const Scene scene = ds.make_scene(1);
  const Eigen::Matrix3Xf w = scene.world_points(1);
  EXPECT_TRUE(w.col(1).isApprox(Eigen::Vector3f(0.2f, 0.02f, 0.05f), 1e-5f)) << w.col(1).transpose();
}

TEST(Dataset, LabelNamesFileNamesTheLabels) {
  const TempDir d("ds_names");
  write_dataset(d);
  write_text(d / "label_names.txt", "on_top\non_top_corner\ninside\ninside_inclined\n");
  EXPECT_EQ(load_dataset(d.path()).label_names[2], "inside");
  write_text(d / "label_names.txt", "on_top\n");
  EXPECT_THAT(error_of<FormatError>(d.path()), HasSubstr("label_names.txt"));
}

TEST(Dataset, MissingFilesAreIoErrors) {
  for (const char* gone : {"labels.tsv", "scenes.txt", "cross_validation_splits/split7_test.txt", "objects"}) {
    const TempDir d("ds_missing");
    write_dataset(d);
    std::filesystem::remove_all(d / gone);
    EXPECT_THAT(error_of<IoError>(d.path()), HasSubstr(gone)) << gone;
  }
  EXPECT_THAT(error_of<IoError>("/nonexistent/dataset/root"), HasSubstr("not a folder"));
}

TEST(Dataset, UnknownObjectIsADataErrorWithTheLine) {
  const TempDir d("ds_unknown");
  write_dataset(d);
  write_text(d / "scenes.txt", "h\nbox_can_1;0,0,0;1,0,0,0;\nbox_mug_2;0,0,0;1,0,0,0;\ncan_box_3;0,0,0;1,0,0,0\n");
  const std::string e = error_of<DataError>(d.path());
  EXPECT_THAT(e, HasSubstr("scenes.txt:3"));
  EXPECT_THAT(e, HasSubstr("'mug'"));
}

TEST(Dataset, MalformedLinesAreFormatErrorsWithTheLine) {
  const struct {
    std::string file, text, expect;
  } cases[] = {
      {"scenes.txt", "h\nbox_can_1;0,0;1,0,0,0;\n", "scenes.txt:2"},             // two numbers
      {"scenes.txt", "h\nbox_can_1;0,0,0;1,0,zero,0;\n", "bad number 'zero'"},   // not a number
      {"scenes.txt", "h\nbox_can_1;0,0,0;1,0,0,0;\nbox_can_2;0,0,nan;1,0,0,0\n", "scenes.txt:3"},
      {"scenes.txt", "h\nbox_can_1;0,0,0\n", "scenes.txt:2"},                    // missing q2
      {"scenes.txt", "h\nboxcan;0,0,0;1,0,0,0;\n", "not OBJ1_OBJ2_ID"},
      {"labels.tsv", "h\nbox_can_1\tzero\n", "labels.tsv:2"},
      {"labels.tsv", "h\nbox_can_1\t0\nbox_can_2 3\n", "labels.tsv:3"},
      {"labels.tsv", "h\nbox_can_1\t0\t2\n", "base '2' is not 0, 1 or -1"},
      {"labels.tsv", "h\nbox_can_1\t0\t1\t1\n", "labels.tsv:2"},
  };
  for (const auto& c : cases) {
    const TempDir d("ds_malformed");
    write_dataset(d);
    write_text(d / c.file, c.text);
    EXPECT_THAT(error_of<FormatError>(d.path()), HasSubstr(c.expect)) << c.text;
  }
}

TEST(Dataset, ReadsTheBaseColumnAndDefaultsItWhereAbsent) {
  const TempDir d("ds_base");
  write_dataset(d);
  const Dataset without = load_dataset(d.path());
  for (const DatasetScene& s : without.scenes) EXPECT_EQ(s.base, -1) << s.name;
  write_text(d / "labels.tsv", "scene\tlabel\tbase\nbox_can_1\t0\t1\nbox_can_2\t3\t-1\r\ncan_box_3\t1\t0\n");
  const Dataset with = load_dataset(d.path());
  EXPECT_EQ(with.scenes[0].base, 1);
  EXPECT_EQ(with.scenes[1].base, -1);
  EXPECT_EQ(with.scenes[2].base, 0);
}

TEST(Dataset, SceneWithoutLabelIsADataError) {
  const TempDir d("ds_nolabel");
  write_dataset(d);
  write_text(d / "labels.tsv", "scene\tlabel\nbox_can_1\t0\ncan_box_3\t1\n");
  EXPECT_THAT(error_of<DataError>(d.path()), HasSubstr("no label for scene 'box_can_2'"));
  // A label for a scene that does not exist is only a warning.
  write_text(d / "labels.tsv", "scene\tlabel\nbox_can_1\t0\nbox_can_2\t0\ncan_box_3\t1\nbox_box_9\t2\n");
  EXPECT_EQ(load_dataset(d.path()).warnings.size(), 1u);
}

TEST(Dataset, EmptyOrBrokenSplitsAreDataErrors) {
  const TempDir d("ds_split");
  write_dataset(d);
  write_text(d / "cross_validation_splits/split4_test.txt", "\n\n");
  EXPECT_THAT(error_of<DataError>(d.path()), HasSubstr("split4_test.txt: empty split"));
  write_text(d / "cross_validation_splits/split4_test.txt", "can_box_3\nbox_can_7\n");
  EXPECT_THAT(error_of<DataError>(d.path()), HasSubstr("split4_test.txt:2: unknown scene 'box_can_7'"));
}

TEST(Dataset, ObjectDisjointSplitsLoadFromTheirOwnFolder) {
  const TempDir d("ds_disjoint");
  write_dataset(d, 2);
  DatasetLoadOptions o;
  o.splits = SplitKind::kObjectDisjoint;
  o.num_splits = 2;
  EXPECT_THAT(error_of<IoError>(d.path(), o), HasSubstr("cross_validation_splits_object_disjoint"));
  write_text(d / "cross_validation_splits_object_disjoint/split1_train.txt", "box_can_1\n");
  write_text(d / "cross_validation_splits_object_disjoint/split1_test.txt", "can_box_3\n");
  write_text(d / "cross_validation_splits_object_disjoint/split2_train.txt", "box_can_2\n");
  write_text(d / "cross_validation_splits_object_disjoint/split2_test.txt", "can_box_3\n");
  const Dataset ds = load_dataset(d.path(), o);
  ASSERT_EQ(ds.splits.size(), 2u);
  EXPECT_EQ(ds.splits[1].train, std::vector<int>{1});
}

TEST(Dataset, NoCloudsOrDuplicateCloudsAreDataErrors) {
  const TempDir d("ds_clouds");
  write_dataset(d);
  write_text(d / "objects/more/box_uniform_leafzise_0.002.pcd", pcd({{0, 0, 0}}));
  EXPECT_THAT(error_of<DataError>(d.path()), HasSubstr("second cloud for object 'box'"));
  std::filesystem::remove_all(d / "objects");
  std::filesystem::create_directories(d / "objects");
  EXPECT_THAT(error_of<DataError>(d.path()), HasSubstr("no object clouds"));
}

// A second dataset whose objects sort around the first one's: ant before
// box, zebra after can.
void write_other_dataset(const TempDir& d) {
  write_text(d / "objects/a/ant_uniform_leafzise_0.002.pcd", pcd({{0, 0, 0}, {0.01f, 0, 0}, {0, 0.01f, 0}}));
  write_text(d / "objects/z/zebra_uniform_leafzise_0.004.pcd", pcd({{0, 0, 0}, {0, 0, 0.2f}}));
  write_text(d / "labels.tsv", "scene\tlabel\tbase\nant_zebra_1\t3\t1\nzebra_ant_2\t0\t0\n");
  write_text(d / "scenes.txt", "scene;t;q2;q1\nant_zebra_1;0,0,0.2;1,0,0,0;\nzebra_ant_2;0.1,0,0;0,1,0,0;1,0,0,0\n");
}

TEST(Dataset, MergedDatasetsAreTheDatasetOfTheirJoinedFolders) {
  const TempDir a("ds_merge_a"), b("ds_merge_b"), joined("ds_merge_ab");
  write_dataset(a);
  write_other_dataset(b);
  // The joined folder: both object trees, the tables' rows a's first.
  write_dataset(joined, 0);
  write_text(joined / "objects/a/ant_uniform_leafzise_0.002.pcd", testing::read_text(b / "objects/a/ant_uniform_leafzise_0.002.pcd"));
  write_text(joined / "objects/z/zebra_uniform_leafzise_0.004.pcd", testing::read_text(b / "objects/z/zebra_uniform_leafzise_0.004.pcd"));
  write_text(joined / "labels.tsv", testing::read_text(a / "labels.tsv") + "ant_zebra_1\t3\nzebra_ant_2\t0\n");
  write_text(joined / "scenes.txt", testing::read_text(a / "scenes.txt") + "ant_zebra_1;0,0,0.2;1,0,0,0;\nzebra_ant_2;0.1,0,0;0,1,0,0;1,0,0,0\n");
  DatasetLoadOptions lo;
  lo.num_splits = 0;
  const Dataset expected = load_dataset(joined.path(), lo);
  const Dataset merged = merge_datasets({load_dataset(a.path()), load_dataset(b.path(), lo)});
  EXPECT_EQ(merged.root, a.path() + " + " + b.path());
  EXPECT_TRUE(merged.splits.empty());
  ASSERT_EQ(merged.objects.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(merged.objects[i].name, expected.objects[i].name);
    EXPECT_EQ(merged.objects[i].points, expected.objects[i].points);
    EXPECT_EQ(merged.object_spacings[i], expected.object_spacings[i]);
    EXPECT_EQ(merged.object_index(merged.objects[i].name), static_cast<int>(i));
  }
  EXPECT_EQ(merged.objects[0].name, "ant");
  EXPECT_EQ(merged.objects[3].name, "zebra");
  EXPECT_EQ(merged.object_paths[0], b / "objects/a/ant_uniform_leafzise_0.002.pcd");
  ASSERT_EQ(merged.scenes.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const DatasetScene &m = merged.scenes[i], &e = expected.scenes[i];
    EXPECT_EQ(m.name, e.name);
    EXPECT_EQ(m.object_ids, e.object_ids) << m.name;
    EXPECT_EQ(m.label, e.label);
    EXPECT_EQ(m.poses, e.poses);
    EXPECT_EQ(merged.scene_index(m.name), static_cast<int>(i));
  }
  // The base column is each dataset's own (the joined folder's labels.tsv
  // has a's header, without it).
  EXPECT_EQ(merged.scenes[3].base, 1);
  EXPECT_EQ(merged.scenes[4].base, 0);
  EXPECT_EQ(merged.label_names, expected.label_names);
  const Scene s = merged.make_scene(4);
  EXPECT_EQ(s.objects[0].name, "zebra");
  EXPECT_EQ(s.objects[1].name, "ant");
}

TEST(Dataset, MergingRefusesSharedObjectsAndOtherLabels) {
  const TempDir a("ds_merge_same"), b("ds_merge_named");
  write_dataset(a);
  write_other_dataset(b);
  DatasetLoadOptions lo;
  lo.num_splits = 0;  // b has none
  try {
    merge_datasets({load_dataset(a.path()), load_dataset(b.path(), lo), load_dataset(a.path())});
    ADD_FAILURE() << "no exception";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(), HasSubstr(a.path()));
    EXPECT_THAT(e.what(), HasSubstr("object 'box' is in an earlier dataset too"));
  }
  write_text(b / "label_names.txt", "on\nin\nby\nat\n");
  try {
    merge_datasets({load_dataset(a.path()), load_dataset(b.path(), lo)});
    ADD_FAILURE() << "no exception";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(), HasSubstr(b.path()));
    EXPECT_THAT(e.what(), HasSubstr("labels are named otherwise"));
  }
  EXPECT_THROW(merge_datasets({}), OptionsError);
  // One dataset: itself, without its splits.
  const Dataset one = merge_datasets({load_dataset(a.path())});
  EXPECT_EQ(one.scenes.size(), 3u);
  EXPECT_TRUE(one.splits.empty());
  EXPECT_EQ(one.scene_index("can_box_3"), 2);
}

TEST(Dataset, ObjectFileNames) {
  std::string name;
  double spacing = 0;
  EXPECT_TRUE(parse_object_file_name("cerealbox_uniform_leafzise_0.001.pcd", &name, &spacing));
  EXPECT_EQ(name, "cerealbox");
  EXPECT_DOUBLE_EQ(spacing, 0.001);
  EXPECT_TRUE(parse_object_file_name("a_uniform_leafzise_0.003.pcd", &name, &spacing));
  EXPECT_DOUBLE_EQ(spacing, 0.003);
  EXPECT_FALSE(parse_object_file_name("a_uniform_leafzise_.pcd", &name, &spacing));
  EXPECT_FALSE(parse_object_file_name("a_uniform_leafzise_x.pcd", &name, &spacing));
  EXPECT_FALSE(parse_object_file_name("a_uniform_leafzise_0.001.ply", &name, &spacing));
  EXPECT_FALSE(parse_object_file_name("a.pcd", &name, &spacing));
  EXPECT_FALSE(parse_object_file_name("_uniform_leafzise_0.001.pcd", &name, &spacing));
}

TEST(Dataset, InvalidOptions) {
  DatasetLoadOptions o;
  o.num_splits = -1;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(load_dataset(".", o), OptionsError);
}

}  // namespace
}  // namespace spatialrel

// ------------------------------------------------------------- views

namespace spatialrel {
namespace {

// A view of scene box_can_2 (object 2 at (0.2, 0, 0) turned 90 degrees
// about z): two points of object 1, one of object 2, one of the table
// (dropped), world frame, VIEWPOINT at (0, -1, 0.5).
void write_view(const TempDir& d, const std::string& counts = "2\t1") {
  write_text(d / "views.tsv", "scene\tcamera_position\tcamera_rotation_wxyz\tpoints0\tpoints1\n"
                              "box_can_2\t0,-1,0.5\t0.5,-0.5,0.5,-0.5\t" + counts + "\n");
  write_text(d / "views/box_can_2.pcd",
             "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F I\nCOUNT 1 1 1 1\n"
             "WIDTH 4\nHEIGHT 1\nVIEWPOINT 0 -1 0.5 0.5 -0.5 0.5 -0.5\nPOINTS 4\nDATA ascii\n"
             "0 0 0 0\n0.1 0 0 0\n0.2 0.02 0 1\n0.5 0.5 -0.1 2\n");
}

TEST(DatasetViews, ViewsLoadInTheScenesPosesBesideTheCompleteScenes) {
  const TempDir d("ds_views");
  write_dataset(d);
  write_view(d);
  const Dataset ds = load_dataset(d.path());
  ASSERT_TRUE(ds.has_views());
  const int i = ds.scene_index("box_can_2");
  EXPECT_EQ(ds.scenes[static_cast<std::size_t>(i)].view, 0);
  EXPECT_EQ(ds.scenes[static_cast<std::size_t>(ds.scene_index("box_can_1"))].view, -1);
  EXPECT_EQ(ds.scenes_with_views({0, 1, 2}), std::vector<int>{i});
  const Scene complete = ds.make_scene(static_cast<std::size_t>(i));
  const Scene view = ds.make_view_scene(static_cast<std::size_t>(i));
  EXPECT_EQ(view.poses, complete.poses);
  EXPECT_EQ(view.objects[0].name, "box");
  ASSERT_EQ(view.objects[0].size(), 2);
  ASSERT_EQ(view.objects[1].size(), 1);
  // The world points are those of the file.
  EXPECT_LT((view.world_points(1).col(0) - Eigen::Vector3f(0.2f, 0.02f, 0)).norm(), 1e-6f);
  EXPECT_LT((view.objects[1].points.col(0) - Eigen::Vector3f(0.02f, 0, 0)).norm(), 1e-6f);  // turned back
  EXPECT_EQ(complete.objects[0].size(), 4);
  const Pose& camera = ds.views[0].world_T_camera;
  EXPECT_EQ(camera.translation, Eigen::Vector3d(0, -1, 0.5));
  // Without the clouds: the camera poses alone.
  DatasetLoadOptions names;
  names.load_clouds = false;
  const Dataset listed = load_dataset(d.path(), names);
  EXPECT_EQ(listed.views.size(), 1u);
  EXPECT_EQ(listed.views[0].objects[0].size(), 0);
  EXPECT_THROW(listed.make_view_scene(static_cast<std::size_t>(i)), DataError);
  EXPECT_THROW(ds.make_view_scene(0), DataError);
}

TEST(DatasetViews, BadIndexLinesAndMismatchedFilesAreErrorsNamingThem) {
  const TempDir d("ds_views_bad");
  write_dataset(d);
  write_view(d, "3\t1");
  EXPECT_THAT(error_of<DataError>(d.path()), HasSubstr("box_can_2.pcd: object 0 has 2 points, views.tsv says 3"));
  write_view(d, "2");
  EXPECT_THAT(error_of<FormatError>(d.path()), HasSubstr("views.tsv:2: expected SCENE"));
  write_view(d, "2\t0");
  EXPECT_THAT(error_of<DataError>(d.path()), HasSubstr("views.tsv:2: point count '0'"));
  write_text(d / "views.tsv", "h\nnone_such_7\t0,0,0\t1,0,0,0\t1\t1\n");
  EXPECT_THAT(error_of<DataError>(d.path()), HasSubstr("views.tsv:2: view of unknown scene 'none_such_7'"));
  write_text(d / "views.tsv", "h\nbox_can_2\t0,0,0\t1,0,0,0\t2\t1\nbox_can_2\t0,0,0\t1,0,0,0\t2\t1\n");
  EXPECT_THAT(error_of<DataError>(d.path()), HasSubstr("views.tsv:3: scene 'box_can_2' has a second view"));
  write_text(d / "views.tsv", "h\nbox_can_1\t0,0,0\t1,0,0,0\t2\t1\n");
  EXPECT_THAT(error_of<IoError>(d.path()), HasSubstr("views/box_can_1.pcd: missing"));
  // Told to skip the views, the dataset loads.
  DatasetLoadOptions skip;
  skip.load_views = false;
  EXPECT_FALSE(load_dataset(d.path(), skip).has_views());
}

}  // namespace
}  // namespace spatialrel
