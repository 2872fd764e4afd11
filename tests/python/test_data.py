"""The synthetic dataset generator, the dataset reader and the kNN evaluation."""

import shutil

import numpy as np
import pytest

import spatialrel


@pytest.fixture(scope="module")
def dataset_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("synth")
    summary = spatialrel.generate_dataset(out, seed=3, num_scenes=14, num_splits=1, write_examples=False,
                                          point_spacing=0.004)
    assert summary.num_scenes == 14 and summary.scenes_per_label == [2] * 7
    assert summary.label_names[0] == "on_top" and "14 scenes" in summary.brief_report()
    return out


def test_generated_dataset_loads(dataset_dir):
    dataset = spatialrel.load_dataset(dataset_dir, num_splits=1)
    assert len(dataset) == 14 and dataset.num_labels == 7 and dataset.label_counts() == [2] * 7
    assert len(dataset.splits) == 1 and dataset.splits[0].test
    scene = dataset.make_scene(0)
    first = dataset.scenes[0]
    assert dataset.scene_index(first.name) == 0
    assert scene.objects[0].name == first.object_names[0]
    # the generator's scenes carry the relation the oracle sees
    assert spatialrel.judge_relation(scene).relation == dataset.label_names[first.label]
    ids = first.object_ids
    np.testing.assert_array_equal(dataset.objects[ids[0]].points, scene.objects[0].points)
    disjoint = spatialrel.load_dataset(dataset_dir, num_splits=1, splits="object_disjoint", load_clouds=False)
    assert not disjoint.objects or len(disjoint.objects[0]) == 0


def test_load_dataset_reads_the_splits_the_dataset_has(dataset_dir, tmp_path):
    # made with one split (as spatialrel_synth --splits 1 makes it): the defaults read that one
    dataset = spatialrel.load_dataset(dataset_dir)
    told = spatialrel.load_dataset(dataset_dir, num_splits=1)
    assert len(dataset.splits) == 1
    assert dataset.splits[0].train == told.splits[0].train and dataset.splits[0].test == told.splits[0].test
    assert len(spatialrel.load_dataset(dataset_dir, splits="object_disjoint", load_clouds=False).splits) == 1
    # asked for more than it has: the reader names the missing file
    with pytest.raises(spatialrel.IoError, match="split2_train.txt"):
        spatialrel.load_dataset(dataset_dir, num_splits=2, load_clouds=False)
    # a second complete split is read; a third without its test list is not a split
    copy = tmp_path / "copy"
    shutil.copytree(dataset_dir, copy)
    folder = copy / "cross_validation_splits"
    shutil.copy(folder / "split1_test.txt", folder / "split2_train.txt")
    shutil.copy(folder / "split1_train.txt", folder / "split2_test.txt")
    shutil.copy(folder / "split1_train.txt", folder / "split3_train.txt")
    two = spatialrel.load_dataset(copy, load_clouds=False)
    assert len(two.splits) == 2 and two.splits[1].train == dataset.splits[0].test
    # no folder of splits: none
    shutil.rmtree(folder)
    assert spatialrel.load_dataset(copy, load_clouds=False).splits == []


def test_merge_datasets(dataset_dir, tmp_path):
    # A second dataset of two objects, "aaa" sorting before and "zzz" after the catalogue's.
    other_dir = tmp_path / "other"
    for name, z in (("aaa", 0.05), ("zzz", 0.2)):
        points = np.array([[0, 0, 0], [0.03, 0, 0], [0, 0.03, 0], [0, 0, z]])
        (other_dir / "objects" / name).mkdir(parents=True)
        with open(other_dir / "objects" / name / f"{name}_uniform_leafzise_0.003.pcd", "w") as f:
            f.write("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 1\n"
                    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n")
            f.writelines(" ".join(str(c) for c in p) + "\n" for p in points)
    (other_dir / "scenes.txt").write_text("scene;t;q2;q1\naaa_zzz_1;0,0,0.05;1,0,0,0;\nzzz_aaa_2;0.1,0,0;1,0,0,0;\n")
    (other_dir / "labels.tsv").write_text("scene\tlabel\tbase\naaa_zzz_1\t0\t0\nzzz_aaa_2\t6\t-1\n")
    (other_dir / "label_names.txt").write_text((dataset_dir / "label_names.txt").read_text())
    first = spatialrel.load_dataset(dataset_dir, num_splits=1)
    other = spatialrel.load_dataset(other_dir, num_splits=0)
    merged = spatialrel.merge_datasets([first, other])
    assert len(merged) == 16 and not merged.splits and len(first) == 14 and len(first.splits) == 1
    names = [o.name for o in merged.objects]
    assert names == sorted(names) and names[0] == "aaa" and names[-1] == "zzz"
    assert len(names) == len(first.objects) + 2
    assert [s.name for s in merged.scenes] == [s.name for s in first.scenes] + ["aaa_zzz_1", "zzz_aaa_2"]
    assert merged.scenes[14].base == 0 and merged.scenes[15].label == 6
    scene = merged.make_scene(15)
    assert scene.objects[0].name == "zzz"
    np.testing.assert_array_equal(scene.objects[0].points, other.make_scene(1).objects[0].points)
    np.testing.assert_array_equal(merged.make_scene(3).objects[1].points, first.make_scene(3).objects[1].points)
    with pytest.raises(spatialrel.DataError, match="is in an earlier dataset too"):
        spatialrel.merge_datasets([first, other, first])


def test_evaluate_scenes(dataset_dir, model):
    dataset = spatialrel.load_dataset(dataset_dir, num_splits=1)
    everything = list(range(len(dataset)))
    evaluation = spatialrel.evaluate_scenes(dataset, everything, model)
    assert evaluation.embeddings.shape == (14, 64)
    assert evaluation.labels == [s.label for s in dataset.scenes]
    assert evaluation.learned.scenes == 14 and 0 <= evaluation.learned.three_of_five <= 1
    assert evaluation.learned.confusion.shape == (7, 7) and evaluation.learned.confusion.sum() == 14
    assert evaluation.mean_dissimilar > 0
    if evaluation.has_roles:
        assert evaluation.learned_roles.scenes == 14
    np.testing.assert_allclose(evaluation.embeddings[3], model.embed(dataset.make_scene(3)), rtol=1e-4, atol=1e-5)
    with pytest.raises(spatialrel.DataError, match="scene index 99"):
        spatialrel.evaluate_scenes(dataset, [99], model)


def test_neighbour_stats_of_separated_clusters():
    rng = np.random.default_rng(1)
    centres = np.array([[0, 0], [10, 0], [0, 10]], dtype=float)
    labels = np.repeat([0, 1, 2], 8)
    points = centres[labels] + rng.normal(scale=0.1, size=(24, 2))
    stats = spatialrel.neighbour_stats(points, labels, 3)
    assert stats.scenes == 24 and stats.three_of_five == 1.0 and stats.five_of_five == 1.0
    np.testing.assert_array_equal(stats.confusion, np.diag([8, 8, 8]))
    with pytest.raises(spatialrel.DataError, match="24 points but 3 labels"):
        spatialrel.neighbour_stats(points, [0, 1, 2], 3)


def test_baseline_features(on_top):
    features = spatialrel.baseline_features(on_top)
    assert len(features) == len(spatialrel.baseline_feature_names()) and np.isfinite(features).all()


def test_generator_options_are_validated(tmp_path):
    with pytest.raises(spatialrel.OptionsError):
        spatialrel.generate_dataset(tmp_path, num_scenes=3)
    assert spatialrel.SynthOptions(feasibility="report").feasibility == spatialrel.SynthOptions.Feasibility.report


def test_missing_dataset_names_the_folder(tmp_path):
    with pytest.raises(spatialrel.IoError, match=str(tmp_path / "none")):
        spatialrel.load_dataset(tmp_path / "none")
