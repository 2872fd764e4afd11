"""The relation oracle, plausibility and feasibility."""

import pytest

import spatialrel
from conftest import box_surface


def test_judge_relation_on_top(on_top):
    report = spatialrel.judge_relation(on_top)
    assert report.relation == "on_top" and report.label == spatialrel.relation_from_name("on_top")
    assert report.base == 0
    assert report.reason and report.contact
    assert report.brief_report().startswith("on_top")
    assert report.full_report().startswith("relation: on_top\nbase: 0\nreason: ")
    assert report.plausibility.plausible
    assert len(report.objects) == 2 and report.objects[1].num_points == len(on_top.objects[1])
    assert report.pair[1].rests_on


def test_judge_relation_next_to_and_options(apart):
    assert spatialrel.judge_relation(apart).relation == "next_to"
    assert spatialrel.judge_relation(apart).base == -1
    # 6 cm apart is beyond an adjacency distance of 3 cm
    far = spatialrel.judge_relation(apart, adjacency_distance=0.03)
    assert far.relation == "none" and far.options.adjacency_distance == 0.03
    nested = spatialrel.judge_relation(apart, sampling={"gap_factor": 3.0})
    assert nested.options.sampling.gap_factor == 3.0


def test_judge_relation_of_two_arrays(on_top):
    report = spatialrel.judge_relation(on_top.world_points(0), on_top.world_points(1))
    assert report.relation == "on_top" and report.base == 0


def test_relation_options_are_validated(on_top):
    with pytest.raises(spatialrel.OptionsError) as info:
        spatialrel.judge_relation(on_top, contact_distance=-1.0)
    ok, why = spatialrel.RelationOptions(contact_distance=-1.0).is_valid()
    assert not ok and str(info.value) == why
    with pytest.raises(TypeError, match="unknown option 'contact'"):
        spatialrel.judge_relation(on_top, contact=0.1)


def test_relation_names():
    assert spatialrel.RELATION_NAMES[0] == "on_top" and len(spatialrel.RELATION_NAMES) == 7
    assert spatialrel.relation_name(-1) == "none"
    with pytest.raises(spatialrel.OptionsError, match="sideways"):
        spatialrel.relation_from_name("sideways")


def test_plausibility_and_feasibility(on_top):
    assert spatialrel.judge_relation(on_top).plausibility.plausible
    report = spatialrel.assess_feasibility(on_top)
    assert report.feasible and report.simulated and not report.reasons
    assert report.brief_report() == "feasible"
    floating = spatialrel.Scene(
        box_surface([0, 0, 0], [0.2, 0.2, 0.1], 0.004), box_surface([0.07, 0.07, 0.2], [0.13, 0.13, 0.26], 0.004)
    )
    bad = spatialrel.assess_feasibility(floating, simulate=False)
    assert not bad.feasible and bad.reasons and not bad.simulated
    assert "infeasible" in bad.brief_report()
