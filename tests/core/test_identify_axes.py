"""The convention finder reads other axes (issue 25, part 3): with the known pose written
in one system, the numbers are read as written in each named system of its family,
Unity's and Unreal's own Euler angles among them; ties between systems the numbers
cannot tell apart are ties. The oracle prints with scipy in each system's axes, P from
the letters (tests/printing.py), apart from service.core.axes."""

from __future__ import annotations

from dataclasses import replace

import pytest
from scipy.spatial.transform import Rotation

from service.api.operations.conventions import SECOND_POSE
from service.core.identify import identify
from service.core.readings import Reading
from tests.finder_samples import (
    COUNTS,
    PRECISIONS,
    other_pose_prints,
    quietly_printed,
    random_poses,
    uniform_numbers,
)
from tests.printing import BODY_SYSTEMS, ENGINE_READINGS, all_readings, significant

BASE = [r for count in COUNTS for r in all_readings(count)]
#: Every reading in every body system, and the engines' Euler angles in theirs.
READINGS = [replace(r, axes=s) for s in BODY_SYSTEMS for r in BASE] + ENGINE_READINGS
POSE = random_poses(251, 1)[0]
SECOND = Rotation.from_euler("xyz", SECOND_POSE["angles"], degrees=True)


def _label(reading: Reading) -> str:
    return " ".join(str(v) for v in vars(reading).values() if v is not None)


@pytest.mark.parametrize("precision", ["2 decimals", "3 significant"])
@pytest.mark.parametrize("truth", READINGS, ids=[_label(r) for r in READINGS])
def test_a_reading_in_any_system_matches_first_with_no_tolerance(
    truth: Reading, precision: str
) -> None:
    numbers = PRECISIONS[precision](quietly_printed(truth, POSE))
    found = identify(numbers, known=POSE.as_quat(scalar_first=True), axes="ros")
    assert found.matches, f"{numbers}: nothing matches; nearest {found.nearest[:2]}"
    assert truth in found.matches[0].readings, [m.readings[0] for m in found.matches[:3]]


@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("truth", ENGINE_READINGS, ids=[_label(r) for r in ENGINE_READINGS])
def test_the_engines_euler_angles_match_at_every_precision(truth: Reading, precision: str) -> None:
    for pose in random_poses(7, 3):
        numbers = PRECISIONS[precision](quietly_printed(truth, pose, "gltf"))
        found = identify(numbers, known=pose.as_quat(scalar_first=True), axes="gltf")
        assert found.matches and truth in found.matches[0].readings


@pytest.mark.parametrize("truth", READINGS, ids=[_label(r) for r in READINGS])
def test_the_second_pose_tells_every_reading_in_every_system_apart(truth: Reading) -> None:
    numbers = significant(quietly_printed(truth, SECOND), 6)
    found = identify(numbers, known=SECOND.as_quat(scalar_first=True), axes="ros")
    assert [truth in m.readings for m in found.matches] == [True]


def test_a_turn_about_up_cannot_tell_ros_from_blender_and_says_so() -> None:
    # Blender's axes are ROS's turned a quarter about up: a yaw commutes with that turn,
    # so a quaternion of a yaw means the same written in either: a tie, margin <= 1.
    yaw = Rotation.from_euler("z", 40, degrees=True)
    numbers = significant(yaw.as_quat(), 6)
    found = identify(numbers, known=yaw.as_quat(scalar_first=True), axes="ros")
    systems = {m.readings[0].axes for m in found.matches}
    assert {"ros", "blender"} <= systems and found.matches[0].readings[0].axes == "ros"
    assert found.margin is not None and found.margin <= 1
    # the second pose separates them
    again = identify(
        significant(SECOND.as_quat(), 6), known=SECOND.as_quat(scalar_first=True), axes="ros"
    )
    assert [m.readings[0].axes for m in again.matches] == ["ros"] and again.margin > 1


def test_the_world_family_reads_enu_and_ned() -> None:
    truth = Reading("quaternion", False, "wxyz", "hamilton", axes="ned")
    numbers = PRECISIONS["3 decimals"](quietly_printed(truth, POSE, "enu"))
    found = identify(numbers, known=POSE.as_quat(scalar_first=True), axes="enu")
    assert truth in found.matches[0].readings and found.tried == 2 * 16
    assert {r.axes for r in found.matches[0].readings} == {"ned"}


def test_the_given_spelling_names_its_system_and_an_attitude_reads_its_own_pair() -> None:
    found = identify(POSE.as_quat(), known=POSE.as_quat(scalar_first=True), axes="flu")
    assert found.matches[0].readings[0].axes == "flu" and found.tried == 8 * 16
    pair = identify(POSE.as_quat(), known=POSE.as_quat(scalar_first=True), axes="ned/frd")
    assert pair.tried == 16 and pair.matches[0].readings[0].axes == "ned/frd"


@pytest.mark.parametrize("precision", ["2 decimals", "3 significant"])
@pytest.mark.parametrize("family", [other_pose_prints, uniform_numbers], ids=["other", "uniform"])
def test_no_reading_in_any_system_matches_numbers_of_another_pose(
    family: object, precision: str
) -> None:
    # Eight times the candidates: still no false match in a fixed seeded sample of 300
    # (benchmarks/finder_precision.py --axes ros measures the rate).
    assert callable(family)
    matched = [
        numbers
        for numbers, known in family(11, 300, precision)
        if identify(numbers, known=known.as_quat(scalar_first=True), axes="ros").matches
    ]
    assert matched == []
