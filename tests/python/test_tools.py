"""Files and results shared with the C++ tools of the same build."""

import json

import numpy as np
import pytest

import spatialrel
from conftest import run_tool


def test_scene_written_by_spatialrel_scene(tmp_path, data_dir):
    """spatialrel_scene composes a scene file; Python reads it and composes the same scene."""
    path = tmp_path / "can_in_bowl.pcd"
    bowl, can = data_dir / "objects" / "bowl.obj", data_dir / "objects" / "can.obj"
    run_tool("scene", bowl, can, "-o", path, "--fit1", "0.06", "--pose1", "0,0,0.004")
    from_tool = spatialrel.load_scene(path)
    options = dict(origin="bounding_box_bottom")
    ours = spatialrel.Scene(
        spatialrel.load_object(bowl, **options),
        spatialrel.load_object(can, fit_to_size=0.06, **options),
        poses=[spatialrel.Pose(), spatialrel.Pose(translation=[0, 0, 0.004])],
    )
    for i in range(2):
        np.testing.assert_allclose(from_tool.world_points(i), ours.world_points(i), atol=2e-7)
    assert spatialrel.judge_relation(from_tool).relation == "inside"


def test_imitation_matches_spatialrel_imitate(tmp_path, model, on_top, apart):
    """The same inputs and options give the tool's final poses and distance (the tool's
    --voxel thinning off: the library imitates the clouds as they are given)."""
    reference, test = tmp_path / "on_top.pcd", tmp_path / "apart.pcd"
    spatialrel.save_scene(reference, on_top)
    spatialrel.save_scene(test, apart)
    out = run_tool("imitate", reference, test, "--model", model.path, "-o", tmp_path / "out", "--json",
                   "--iterations", "3", "--starts", "2", "--threads", "2", "--seed", "7", "--voxel", "0")
    tool = json.loads(out.stdout)
    summary = spatialrel.imitate(model, spatialrel.load_scene(reference), spatialrel.load_scene(test),
                                 refinement={"max_iterations": 3, "starts": 2}, threads=2, seed=7)
    assert summary.final_distance == tool["final_distance"]
    assert summary.initial_distance == tool["initial_distance"]
    assert list(summary.distances) == tool["distances"]
    assert summary.best_start == tool["best_start"] and summary.chosen == tool["chosen"]
    for i, obj in enumerate(tool["objects"]):
        for name, poses in (("final", summary.final_poses), ("motion", summary.motions)):
            np.testing.assert_array_equal(poses[i].translation, obj[name]["translation"], err_msg=f"{name} {i}")
            # poses.json holds the summary's quaternion at unit length.
            q = np.asarray(poses[i].rotation)
            np.testing.assert_allclose(q / np.linalg.norm(q), obj[name]["quaternion_wxyz"], rtol=0, atol=1e-12,
                                       err_msg=f"{name} {i}")
    result_from_tool = spatialrel.load_scene(tmp_path / "out" / "result.pcd")
    for i in range(2):
        np.testing.assert_allclose(result_from_tool.world_points(i), summary.result.world_points(i), atol=1e-6)
