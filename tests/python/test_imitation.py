"""imitate(): its summary, options and callback."""

import threading
import time

import numpy as np
import pytest

import spatialrel


@pytest.fixture(scope="module")
def summary(model, on_top, apart):
    return spatialrel.imitate(model, on_top, apart, threads=2)


def test_summary_has_the_cpp_names(summary, apart):
    # the selection keeps the nearest feasible settled result, not always the
    # nearest placement, so the final distance may exceed the initial
    assert 0 <= summary.final_distance < 10 and 0 <= summary.initial_distance < 10
    assert summary.distances.dtype == np.float64 and summary.distances[-1] == pytest.approx(summary.final_distance)
    assert len(summary.final_poses) == 2 and len(summary.motions) == 2 and len(summary.initial_poses) == 2
    assert summary.termination in {"converged", "max_iterations", "time_limit", "user_stop"}
    assert summary.cost_evaluations > 0 and summary.seconds > 0
    assert summary.chosen and summary.candidates >= summary.unique_candidates > 0
    assert summary.settled and all(isinstance(c.feasible, bool) for c in summary.settled)
    # the best placements by score, best first; the settling took from them
    scores = [r.score for r in summary.ranked]
    assert 0 < len(summary.ranked) <= 10 and scores == sorted(scores)
    assert summary.settled[0].name == summary.ranked[0].name and summary.ranked[0].family
    assert summary.ranking_seconds > 0 and summary.ranking_seconds + summary.settling_seconds <= summary.seconds
    assert summary.selection and isinstance(summary.notes, list)
    assert summary.feasibility_checked and isinstance(summary.feasibility.feasible, bool)
    assert summary.relations_reported and summary.reference_relation.relation == "on_top"
    assert summary.brief_report().startswith("distance ")
    assert summary.full_report().count("\n") > 3
    for i in range(2):
        np.testing.assert_allclose(summary.initial_poses[i].matrix, apart.poses[i].matrix, atol=1e-12)


def test_motions_take_the_test_objects_to_the_result(summary, apart):
    result = summary.result
    for i in range(2):
        motion = summary.motions[i].matrix
        np.testing.assert_allclose(motion @ summary.initial_poses[i].matrix, summary.final_poses[i].matrix, atol=1e-9)
        moved = apart.world_points(i).astype(np.float64) @ motion[:3, :3].T + motion[:3, 3]
        np.testing.assert_allclose(moved, result.world_points(i), atol=1e-5)
        q, t = summary.final_poses[i].quaternion, summary.final_poses[i].translation
        assert q.shape == (4,) and t.shape == (3,) and np.linalg.norm(q) == pytest.approx(1.0)


def test_reported_relations_and_distance_agree_with_the_library(summary, model, on_top, apart):
    result = spatialrel.judge_relation(summary.result)
    assert result.relation == summary.result_relation.relation and result.base == summary.result_relation.base
    reference = summary.reference_relation
    assert spatialrel.relation_matches(reference.relation, reference.base, result) == (
        result.relation == reference.relation
        and (not spatialrel.relation_has_base(reference.relation) or result.base == reference.base))
    assert model.distance(on_top, summary.result) == pytest.approx(summary.final_distance, rel=1e-4, abs=1e-6)
    # With the reference turned 4 times the distance is the mean over the turned copies.
    four = spatialrel.imitate(model, on_top, apart, reference_turns=4, candidates={"enabled": False})
    assert spatialrel.metric_distance(model, on_top, four.result, reference_turns=4) == pytest.approx(
        four.final_distance, rel=1e-4, abs=1e-6)


def test_options_are_mapped_and_validated(model, on_top, apart):
    with pytest.raises(spatialrel.OptionsError) as info:
        spatialrel.imitate(model, on_top, apart, starts=0)
    assert isinstance(info.value, ValueError) and "starts" in str(info.value)
    with pytest.raises(TypeError, match="unknown option 'iterations'"):
        spatialrel.imitate(model, on_top, apart, iterations=3)
    with pytest.raises(spatialrel.OptionsError, match="'newton' is not one of adam, ceres"):
        spatialrel.imitate(model, on_top, apart, solver="newton")
    with pytest.raises(TypeError, match="feasibility.enabled"):
        spatialrel.imitate(model, on_top, apart, feasibility={"enabled": "maybe"})
    with pytest.raises(TypeError, match="unknown option 'candidates.grid'"):
        spatialrel.imitate(model, on_top, apart, candidates={"grid": 3})
    with pytest.raises(spatialrel.OptionsError, match="yaw_steps"):
        spatialrel.imitate(model, on_top, apart, candidates={"yaw_steps": 0})
    with pytest.raises(spatialrel.OptionsError, match="'some' is not one of all, pose"):
        spatialrel.imitate(model, on_top, apart, candidates={"local_factors": "some"})
    with pytest.raises(spatialrel.OptionsError, match="first_lean_deg"):
        spatialrel.imitate(model, on_top, apart, candidates={"first_lean_deg": [35.0, 95.0]})
    for name in ("max_iterations", "feasibility.relation_check", "candidates.yaw_steps", "callback"):
        assert name in spatialrel.IMITATION_OPTIONS


def test_keep_supports(model, on_top, apart, summary):
    # object 1 rests on object 0 in the reference: every placement ranked
    # puts it over object 0, and the result keeps it there
    assert "keep_supports" in spatialrel.IMITATION_OPTIONS
    assert all(r.name == "given" or r.name.startswith("1 over 0") for r in summary.ranked)
    assert all(isinstance(c.keeps_supports, bool) for c in summary.settled)
    assert any(c.keeps_supports and c.feasible for c in summary.settled)
    free = spatialrel.imitate(model, on_top, apart, keep_supports=False, threads=2)
    assert all(c.keeps_supports for c in free.settled)  # not asked: every result keeps them
    assert free.candidates > summary.candidates


def test_pinned_object_and_paper_loop(model, on_top, apart):
    s = spatialrel.imitate(
        model, on_top, apart, objects=["pinned", {"translate": True, "rotation": "yaw_only"}],
        candidates={"enabled": False}, max_iterations=2, feasibility={"enabled": False}, threads=2,
    )
    assert not s.feasibility_checked
    np.testing.assert_allclose(s.motions[0].matrix, np.eye(4), atol=1e-12)


def test_callback_sees_iterations_and_can_stop(model, on_top, apart):
    seen = []

    def callback(iteration):
        seen.append((iteration.start, iteration.iteration, iteration.distance))
        assert len(iteration.poses) == 2
        return True  # stop at once

    s = spatialrel.imitate(model, on_top, apart, max_iterations=20, callback=callback, threads=2,
                           feasibility={"enabled": False})
    assert seen and s.termination == "user_stop"


def test_callback_exception_propagates(model, on_top, apart):
    def callback(iteration):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        spatialrel.imitate(model, on_top, apart, max_iterations=5, callback=callback, threads=2)


def test_imitate_in_two_threads_gives_the_result_of_one(model, on_top, apart):
    """Two imitations in two Python threads at once (the GIL is released) give
    the result of one alone."""
    alone = spatialrel.imitate(model, on_top, apart, threads=1, feasibility={"enabled": False})
    out = [None, None]

    def work(k):
        out[k] = spatialrel.imitate(model, on_top, apart, threads=1, feasibility={"enabled": False})

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    start = time.perf_counter()
    for t in threads:
        t.start()
    # this thread keeps running Python meanwhile
    largest_gap, last = 0.0, time.perf_counter()
    while any(t.is_alive() for t in threads):
        now = time.perf_counter()
        largest_gap, last = max(largest_gap, now - last), now
        time.sleep(0.001)
    for t in threads:
        t.join()
    seconds = time.perf_counter() - start
    assert largest_gap < 0.5 * seconds + 0.05, (largest_gap, seconds)
    for s in out:
        assert s.final_distance == alone.final_distance
        np.testing.assert_array_equal(s.final_poses[1].matrix, alone.final_poses[1].matrix)


def test_bad_scene_is_a_data_error(model, on_top):
    with pytest.raises(TypeError):
        spatialrel.imitate(model, on_top, "apart.pcd")
