"""imitate(): its summary, options and callback."""

import numpy as np
import pytest

import spatialrel
from conftest import calls_while_ticking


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
    assert summary.cost_evaluations > 0
    assert summary.chosen and summary.placements_ranked >= summary.placements_distinct > 0
    # the filters say what they removed before the ranking
    assert summary.filters and all(0 <= f.removed <= f.seen for f in summary.filters)
    assert "filter '" in summary.full_report()
    assert summary.settled and all(isinstance(c.feasible, bool) for c in summary.settled)
    # the best placements by score, best first; the settling took from them
    scores = [r.score for r in summary.ranked]
    assert 0 < len(summary.ranked) <= 10 and scores == sorted(scores)
    assert summary.settled[0].name == summary.ranked[0].name and summary.ranked[0].family
    # the stage times are there (their values are the machine's, not the imitation's)
    for stage in ("seconds", "ranking_seconds", "refinement_seconds", "settling_seconds"):
        assert isinstance(getattr(summary, stage), float) and getattr(summary, stage) >= 0, stage
    assert "stages: ranking" in summary.full_report()
    assert summary.selection and isinstance(summary.notes, list)
    assert summary.feasibility_checked and isinstance(summary.feasibility.feasible, bool)
    assert summary.relations_reported and summary.reference_relation.relation == "on_top"
    # object 1 stays on object 0, as in the reference; the imitator puts it
    # at the edge, which the oracle may name on_top_corner (this case is not
    # one it solves exactly: the bowl and can test below is)
    assert summary.reference_relation.base == 0 and summary.result_relation.base == 0
    assert summary.result_relation.relation in ("on_top", "on_top_corner")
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
    four = spatialrel.imitate(model, on_top, apart, ranking={"reference_turns": 4}, candidates={"enabled": False})
    assert spatialrel.metric_distance(model, on_top, four.result, reference_turns=4) == pytest.approx(
        four.final_distance, rel=1e-4, abs=1e-6)


def test_options_are_mapped_and_validated(model, on_top, apart):
    with pytest.raises(spatialrel.OptionsError) as info:
        spatialrel.imitate(model, on_top, apart, refinement={"starts": 0})
    assert isinstance(info.value, ValueError) and "starts" in str(info.value)
    with pytest.raises(TypeError, match="unknown option 'iterations'"):
        spatialrel.imitate(model, on_top, apart, iterations=3)
    with pytest.raises(TypeError, match="unknown option 'max_iterations'"):
        spatialrel.imitate(model, on_top, apart, max_iterations=3)
    with pytest.raises(spatialrel.OptionsError, match="'refinement.solver' takes one of ceres, adam"):
        spatialrel.imitate(model, on_top, apart, refinement={"solver": "newton"})
    with pytest.raises(spatialrel.OptionsError, match="'settling.enabled' takes true or false"):
        spatialrel.imitate(model, on_top, apart, settling={"enabled": "maybe"})
    with pytest.raises(TypeError, match="expected a dict"):
        spatialrel.imitate(model, on_top, apart, ranking=0.5)
    with pytest.raises(TypeError, match="unknown option 'candidates.grid'"):
        spatialrel.imitate(model, on_top, apart, candidates={"grid": 3})
    with pytest.raises(spatialrel.OptionsError, match="yaw_steps"):
        spatialrel.imitate(model, on_top, apart, candidates={"yaw_steps": 0})
    with pytest.raises(spatialrel.OptionsError, match="takes one of all, pose"):
        spatialrel.imitate(model, on_top, apart, candidates={"local_factors": "some"})
    with pytest.raises(spatialrel.OptionsError, match="first_lean_deg"):
        spatialrel.imitate(model, on_top, apart, candidates={"first_lean_deg": [35.0, 95.0]})
    for name in ("refinement.max_iterations", "selection.relation_check", "candidates.yaw_steps",
                 "filters.keep_supports", "execution.threads", "settling.check.friction"):
        assert name in spatialrel.IMITATION_OPTIONS


def test_every_setting_is_a_keyword(model, on_top, apart, summary):
    """The keywords are the library's table of settings: every setting, as
    poses.json records it, is accepted, and the defaults given as keywords
    imitate as the defaults do."""
    defaults = spatialrel.default_imitation_options()
    keys = set()
    for group, value in defaults.items():
        if isinstance(value, dict):
            stack = [(group, value)]
            while stack:
                prefix, d = stack.pop()
                for k, v in d.items():
                    (stack.append((f"{prefix}.{k}", v)) if isinstance(v, dict) else keys.add(f"{prefix}.{k}"))
        else:
            keys.add(group)
    assert keys == set(spatialrel.IMITATION_OPTIONS)
    defaults["execution"]["threads"] = 2
    again = spatialrel.imitate(model, on_top, apart, **defaults)
    assert again.final_distance == summary.final_distance and again.chosen == summary.chosen


def test_keep_supports(model, on_top, apart, summary):
    # object 1 rests on object 0 in the reference: every placement ranked
    # puts it over object 0, and the result keeps it there
    assert "filters.keep_supports" in spatialrel.IMITATION_OPTIONS
    supports = [f for f in summary.filters if f.name == "supports kept"]
    assert len(supports) == 1 and supports[0].removed > 0
    assert all(r.name == "given" or r.name.startswith("1 over 0") for r in summary.ranked)
    assert all(isinstance(c.keeps_supports, bool) for c in summary.settled)
    assert any(c.keeps_supports and c.feasible for c in summary.settled)
    # Settling one result of each of 8 placement families, all of them, shows
    # which kinds were ranked beyond the best 10 of summary.ranked.
    wide = {"per_family": 1, "count": 8, "stop_early": False}
    kept = spatialrel.imitate(model, on_top, apart, settling=wide, threads=2)
    free = spatialrel.imitate(model, on_top, apart, filters={"keep_supports": False}, settling=wide, threads=2)
    assert "supports kept" not in [f.name for f in free.filters]
    assert len(kept.settled) == len(free.settled) == 8
    # kept: only placements of object 1 over object 0, and the given scene
    # (the two side by side), which does not keep the supports
    assert all(c.name == "given" or c.name.startswith("1 over 0") for c in kept.settled)
    assert all(c.keeps_supports == (c.name != "given") for c in kept.settled)
    # not kept: the kinds keep_supports forbids are placed, ranked and
    # settled too - object 0 over object 1, the two beside each other - and
    # no result is held to the reference's supports
    assert free.placements_ranked > kept.placements_ranked
    assert any(c.name.startswith(("0 over 1", "1 beside 0", "0 beside 1")) for c in free.settled)
    assert all(c.keeps_supports for c in free.settled)


def test_adam_lowers_the_distance_from_the_given_arrangement(model, on_top, apart):
    # the paper's loop: Adam from the test scene as it is (no candidates), with
    # object 0 pinned and object 1 turning about the vertical only
    s = spatialrel.imitate(
        model, on_top, apart, objects=["pinned", {"translate": True, "rotation": "yaw_only"}],
        refinement={"solver": "adam", "max_iterations": 30}, candidates={"enabled": False},
        ranking={"feasibility_terms": False}, settling={"enabled": False}, threads=2,
    )
    assert not s.feasibility_checked
    assert len(s.starts) == 1 and s.starts[0].name == "given"
    assert s.starts[0].optimized_distance < s.starts[0].initial_distance
    # Adam has no tolerance to stop at (ceres' L-BFGS has): it takes every iteration
    assert s.termination == "max_iterations" and s.starts[0].iterations == 30
    np.testing.assert_allclose(s.motions[0].matrix, np.eye(4), atol=1e-12)
    turn = s.motions[1].matrix[:3, :3]
    np.testing.assert_allclose(turn[:, 2], [0, 0, 1], atol=1e-9)  # the vertical stays


def bundled_pair(data_dir, a, b, offset):
    """data/objects/<a>.obj at the origin and <b>.obj moved by `offset`, each
    sampled at 3 mm with its origin at its bounding box's bottom (as
    tests/imitation/bundled_scenes.hpp makes them)."""
    options = dict(point_spacing=0.003, origin="bounding_box_bottom")
    pa = spatialrel.load_object(data_dir / "objects" / f"{a}.obj", **options).points
    pb = spatialrel.load_object(data_dir / "objects" / f"{b}.obj", **options).points
    return spatialrel.Scene(pa, pb + np.asarray(offset, dtype=np.float32), names=[a, b])


def test_puts_the_can_into_the_bowl_like_the_reference(model, data_dir):
    # the README's demo: a can standing in a bowl; the test scene has the two side by side
    reference = bundled_pair(data_dir, "bowl", "can", [0.01, 0, 0.006])
    test = bundled_pair(data_dir, "bowl", "can", [0.16, 0.02, 0])
    assert spatialrel.judge_relation(reference).relation == "inside"
    assert spatialrel.judge_relation(test).relation == "next_to"
    s = spatialrel.imitate(model, reference, test, threads=2, report_relations=True)
    assert s.final_distance < 0.5 * s.initial_distance, s.full_report()
    # the oracle's verdicts, reported in the summary: the can is inside the bowl, as in the reference
    assert s.relations_reported
    assert s.reference_relation.relation == "inside" and s.reference_relation.base == 0
    assert s.result_relation.relation == "inside" and s.result_relation.base == 0, s.full_report()
    assert s.roles_kept
    assert spatialrel.relation_matches(s.reference_relation.relation, s.reference_relation.base, s.result_relation)
    assert spatialrel.judge_relation(s.result).relation == "inside"


def test_callback_sees_iterations_and_can_stop(model, on_top, apart):
    seen = []

    def callback(iteration):
        seen.append((iteration.start, iteration.iteration, iteration.distance))
        assert len(iteration.poses) == 2
        return True  # stop at once

    s = spatialrel.imitate(model, on_top, apart, refinement={"max_iterations": 20}, callback=callback, threads=2,
                           settling={"enabled": False})
    assert seen and s.termination == "user_stop"


def test_callback_exception_propagates(model, on_top, apart):
    def callback(iteration):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        spatialrel.imitate(model, on_top, apart, refinement={"max_iterations": 5}, callback=callback, threads=2)


def test_imitate_in_two_threads_gives_the_result_of_one(model, on_top, apart):
    """Two imitations in two Python threads at once (the GIL is released) give
    the result of one alone."""
    alone = spatialrel.imitate(model, on_top, apart, threads=1, settling={"enabled": False})

    def work():
        return spatialrel.imitate(model, on_top, apart, threads=1, settling={"enabled": False})

    for s, ticks in calls_while_ticking(work, work):
        # this thread kept running Python during each call
        assert ticks > 5, f"the main thread ran {ticks} times during an imitation"
        assert s.final_distance == alone.final_distance
        np.testing.assert_array_equal(s.final_poses[1].matrix, alone.final_poses[1].matrix)


def test_bad_scene_is_a_data_error(model, on_top):
    with pytest.raises(TypeError):
        spatialrel.imitate(model, on_top, "apart.pcd")
