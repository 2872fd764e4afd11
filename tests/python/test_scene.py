"""Poses, object clouds, scenes and their files."""

import math
import os

import numpy as np
import pytest

import spatialrel
from conftest import box_surface


def test_pose_matrix_quaternion_and_axis_angle():
    pose = spatialrel.Pose.from_axis_angle([0, 0, 1], math.pi / 2, translation=[1, 2, 3])
    m = pose.matrix
    assert m.shape == (4, 4)
    np.testing.assert_allclose(m[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12)
    np.testing.assert_allclose(m[:3, 3], [1, 2, 3])
    np.testing.assert_allclose(m[3], [0, 0, 0, 1])
    np.testing.assert_allclose(pose.quaternion, [math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)], atol=1e-12)
    back = spatialrel.Pose.from_matrix(m)
    np.testing.assert_allclose(back.matrix, m, atol=1e-12)


def test_pose_rotation_is_raw_and_normalised_on_use():
    pose = spatialrel.Pose(translation=[0.5, 0, 0], rotation=[2, 0, 0, 0])
    np.testing.assert_array_equal(pose.rotation, [2, 0, 0, 0])
    np.testing.assert_array_equal(pose.quaternion, [1, 0, 0, 0])
    np.testing.assert_allclose(pose.matrix[:3, :3], np.eye(3))
    pose.translation[1] = 4.0  # a view into the pose
    np.testing.assert_array_equal(pose.translation, [0.5, 4.0, 0])


def test_pose_from_matrix_refuses_a_non_rotation():
    m = np.eye(4)
    m[0, 0] = 2.0
    with pytest.raises(spatialrel.DataError, match="not a rotation"):
        spatialrel.Pose.from_matrix(m)


def test_scene_from_two_arrays_puts_each_frame_at_its_centroid(on_top):
    a = box_surface([0, 0, 0], [0.2, 0.2, 0.1], 0.004)
    scene = spatialrel.Scene(a, a + np.float32(0.5))
    np.testing.assert_allclose(scene.poses[0].translation, a.astype(np.float64).mean(axis=0), atol=1e-7)
    np.testing.assert_allclose(scene.objects[0].points.mean(axis=0), 0, atol=1e-6)
    np.testing.assert_allclose(scene.world_points(0), a, atol=1e-6)
    np.testing.assert_allclose(scene.world_points(1), a + 0.5, atol=1e-6)
    assert [o.name for o in on_top.objects] == ["base", "top"]
    assert len(on_top.objects[1]) == on_top.world_points(1).shape[0]


def test_scene_with_poses_takes_object_frame_points():
    cube = box_surface([-0.05, -0.05, -0.05], [0.05, 0.05, 0.05], 0.01)
    turn = spatialrel.Pose.from_axis_angle([0, 0, 1], math.pi / 2, translation=[0, 0, 0.05])
    shifted = np.eye(4)
    shifted[:3, 3] = [0.3, 0, 0.05]
    scene = spatialrel.Scene(cube, cube, poses=[turn, shifted])
    np.testing.assert_array_equal(scene.objects[0].points, cube)
    r = turn.matrix
    np.testing.assert_allclose(scene.world_points(0), cube @ r[:3, :3].T + r[:3, 3], atol=1e-6)
    np.testing.assert_allclose(scene.world_points(1), cube + [0.3, 0, 0.05], atol=1e-6)
    scene.set_pose(1, spatialrel.Pose(translation=[1, 0, 0]))
    np.testing.assert_allclose(scene.world_points(1), cube + [1, 0, 0], atol=1e-6)


def test_scene_from_labels_reads_as_load_scene(tmp_path, on_top):
    points = np.concatenate([on_top.world_points(0), on_top.world_points(1)])
    labels = np.repeat([0, 1], [len(on_top.objects[0]), len(on_top.objects[1])])
    scene = spatialrel.Scene.from_labels(points, labels)
    path = tmp_path / "on_top.pcd"
    spatialrel.save_scene(path, on_top)
    loaded = spatialrel.load_scene(path)
    for i in range(2):
        np.testing.assert_allclose(scene.poses[i].translation, loaded.poses[i].translation, atol=1e-9)
        np.testing.assert_array_equal(scene.objects[i].points, loaded.objects[i].points)
    with pytest.raises(spatialrel.DataError, match="label 2"):
        spatialrel.Scene.from_labels(points, np.where(labels == 1, 2, 0))


def test_points_are_read_only_views_without_a_copy(on_top):
    points = on_top.objects[1].points
    assert points.dtype == np.float32 and points.shape[1] == 3 and points.flags.c_contiguous
    assert not points.flags.writeable
    again = on_top.objects[1].points
    assert np.shares_memory(points, again)  # both view the C++ cloud
    with pytest.raises(ValueError):
        points[0, 0] = 1.0


def test_scene_refuses_bad_arrays():
    good = box_surface([0, 0, 0], [0.1, 0.1, 0.1], 0.02)
    with pytest.raises(spatialrel.DataError, match=r"expected an \(N, 3\) array, got shape \(5, 2\)"):
        spatialrel.Scene(np.zeros((5, 2)), good)
    bad = good.copy()
    bad[3, 1] = np.nan
    with pytest.raises(spatialrel.DataError, match="NaN|finite"):
        spatialrel.Scene(good, bad)
    with pytest.raises(ValueError):  # DataError is a ValueError
        spatialrel.Scene(good, np.zeros((0, 3), dtype=np.float32))


def test_save_and_load_scene_round_trip(tmp_path, on_top):
    for encoding in ["ascii", "binary", "binary_compressed"]:
        path = tmp_path / f"scene_{encoding}.pcd"
        spatialrel.save_scene(str(path), on_top, encoding=encoding)
        loaded = spatialrel.load_scene(path)
        assert [o.name for o in loaded.objects] == [f"scene_{encoding}#0", f"scene_{encoding}#1"]
        for i in range(2):
            np.testing.assert_allclose(loaded.world_points(i), on_top.world_points(i), atol=1e-6)


def test_load_scene_errors_name_the_file(tmp_path):
    missing = tmp_path / "missing.pcd"
    with pytest.raises(spatialrel.IoError) as info:
        spatialrel.load_scene(missing)
    assert isinstance(info.value, OSError) and isinstance(info.value, spatialrel.Error)
    assert str(info.value).startswith(f"{missing}: ")
    assert info.value.path == str(missing) and info.value.problem
    corrupt = tmp_path / "corrupt.pcd"
    corrupt.write_text("VERSION .7\nFIELDS x y z label\nPOINTS 1000\nDATA ascii\n1 2 3 0\n")
    with pytest.raises(spatialrel.Error) as info:
        spatialrel.load_scene(corrupt)
    assert isinstance(info.value, (spatialrel.FormatError, spatialrel.DataError))
    assert str(corrupt) in str(info.value)


def test_load_object_samples_a_mesh_with_its_options(data_dir):
    can, summary = spatialrel.load_object(
        data_dir / "objects" / "can.obj", fit_to_size=0.06, origin="bounding_box_bottom", point_spacing=0.003,
        summary=True,
    )
    assert summary.format == "mesh:obj" and summary.source_faces > 0
    extent = can.points.max(axis=0) - can.points.min(axis=0)
    assert extent.max() == pytest.approx(0.06, rel=0.05)
    assert can.points[:, 2].min() == pytest.approx(0.0, abs=1e-3)
    assert can.name == "can"
    options = spatialrel.ObjectLoadOptions(point_spacing=0.006, fit_to_size=0.06)
    coarse = spatialrel.load_object(data_dir / "objects" / "can.obj", options)
    assert len(coarse) < len(can)
    assert options.up_axis == spatialrel.UpAxis.z
    # the same options give the same cloud
    np.testing.assert_array_equal(coarse.points, spatialrel.load_object(data_dir / "objects" / "can.obj", options).points)


def test_load_object_reads_a_cloud(data_dir):
    teapot = spatialrel.load_object(data_dir / "objects" / "real" / "pcd" / "teapot.pcd")
    assert len(teapot) > 100 and np.isfinite(teapot.points).all()


def test_load_object_options_are_validated():
    with pytest.raises(spatialrel.OptionsError, match="point_spacing") as info:
        spatialrel.load_object("unused.obj", point_spacing=-1.0)
    assert isinstance(info.value, ValueError)
    with pytest.raises(TypeError, match="unknown option 'spacing'"):
        spatialrel.load_object("unused.obj", spacing=0.01)
    with pytest.raises(spatialrel.OptionsError, match="'sideways' is not one of"):
        spatialrel.load_object("unused.obj", up_axis="sideways")
    ok, why = spatialrel.ObjectLoadOptions(scale=0).is_valid()
    assert not ok and "scale" in why
    with pytest.raises(spatialrel.OptionsError, match=why):
        spatialrel.ObjectLoadOptions(scale=0).validate()


def test_load_object_missing_file_names_it(tmp_path):
    missing = tmp_path / "nowhere.obj"
    with pytest.raises(OSError, match=str(missing)):
        spatialrel.load_object(missing)


def test_load_mesh_and_sample_surface(data_dir):
    vertices, faces = spatialrel.load_mesh(data_dir / "objects" / "box.obj")
    assert vertices.shape[1] == 3 and faces.shape[1] == 3 and faces.dtype == np.int32
    assert faces.max() < len(vertices)
    points = spatialrel.sample_surface(vertices, faces, spacing=0.005, seed=3)
    assert points.shape[1] == 3 and points.dtype == np.float32
    np.testing.assert_array_equal(points, spatialrel.sample_surface(vertices, faces, spacing=0.005, seed=3))
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    assert (points >= lo - 1e-6).all() and (points <= hi + 1e-6).all()
    with pytest.raises(spatialrel.DataError, match="names vertex"):
        spatialrel.sample_surface(vertices, faces + len(vertices), spacing=0.005)


def test_save_object_cloud_round_trip(tmp_path, on_top):
    path = tmp_path / "top.pcd"
    spatialrel.save_object_cloud(path, on_top.objects[1])
    back = spatialrel.load_object(path)
    np.testing.assert_array_equal(back.points, on_top.objects[1].points)


def test_motion_between():
    a = spatialrel.Pose(translation=[1, 0, 0])
    b = spatialrel.Pose.from_axis_angle([0, 0, 1], 0.3, translation=[0, 1, 0])
    motion = spatialrel.motion_between(a, b)
    np.testing.assert_allclose(motion.matrix @ a.matrix, b.matrix, atol=1e-12)


def test_paths_accept_pathlike_and_str(tmp_path, on_top):
    spatialrel.save_scene(os.fspath(tmp_path / "a.pcd"), on_top)
    assert spatialrel.load_scene(tmp_path / "a.pcd").world_points(0).shape == on_top.world_points(0).shape
