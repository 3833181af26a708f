"""The convention finder on numbers as tools print them (issue 25, part 4): the print's
precision is read from the numbers, so that prints of 2 to 7 decimals and 3 to 7
significant digits are identified with no tolerance given; the margin says how sure;
numbers that are no reading of the pose do not match.

The poses and the non-readings come from seeded generators (tests/finder_samples.py,
shared with benchmarks/finder_precision.py, which measures the rates these bound)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from service.core.identify import TOLERANCE_CEILING, identify, margin
from service.core.readings import Reading
from tests.finder_samples import (
    COUNTS,
    PRECISIONS,
    other_pose_prints,
    quietly_printed,
    random_poses,
    uniform_numbers,
)
from tests.printing import all_readings

READINGS = [r for count in COUNTS for r in all_readings(count)]
POSES = random_poses(25, 2)


def _label(reading: Reading) -> str:
    return " ".join(str(v) for v in vars(reading).values() if v is not None)


@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("truth", READINGS, ids=[_label(r) for r in READINGS])
def test_a_short_print_of_the_true_reading_matches_first_with_no_tolerance(
    truth: Reading, precision: str
) -> None:
    for pose in POSES:
        numbers = PRECISIONS[precision](quietly_printed(truth, pose))
        found = identify(numbers, known=pose.as_quat(scalar_first=True))
        assert found.matches, f"{numbers}: nothing matches; nearest {found.nearest[:2]}"
        assert truth in found.matches[0].readings, [m.readings[0] for m in found.matches[:3]]
        assert found.margin is not None and np.isfinite(found.margin)
        # a tie (margin at most 1) only where another reading fits as well
        assert (found.margin <= 1) == (len(found.matches) > 1)


@pytest.mark.parametrize("precision", ["2 decimals", "3 significant"])
@pytest.mark.parametrize("family", [other_pose_prints, uniform_numbers], ids=["other", "uniform"])
def test_numbers_that_are_no_reading_of_the_pose_match_nothing(
    family: object, precision: str
) -> None:
    # The coarsest prints read without tolerance, where chance matches are likeliest. A
    # fixed seeded sample: zero false matches of 300 each (the benchmark measured none
    # in 6000 of each family at either precision).
    assert callable(family)
    matched = [
        numbers
        for numbers, known in family(7, 300, precision)
        if identify(numbers, known=known.as_quat(scalar_first=True)).matches
    ]
    assert matched == []


def test_the_margin_is_the_least_residual_to_tolerance_of_the_others() -> None:
    residuals = np.array([0.001, 0.3, 0.05, 0.02])
    tolerances = np.array([0.002, 0.02, 0.01, 0.5])
    # 0.05 / 0.01 = 5 beats 0.3 / 0.02 = 15; 0.02 / 0.5 is too coarse to count
    assert margin(residuals, tolerances, 0, TOLERANCE_CEILING) == pytest.approx(5)
    assert margin(residuals, tolerances, 0) == pytest.approx(0.04)
    assert margin(residuals[:1], tolerances[:1], 0) is None


def test_tf2_echos_three_decimals_are_identified_far_ahead_of_the_rest() -> None:
    half = np.sqrt(0.5)
    found = identify(np.array([0.0, 0, 0.707, 0.707]), known=np.array([half, 0, 0, half]))
    assert [m.readings[0].order for m in found.matches] == ["xyzw"]
    # 5e-4 on each of the four (a 0 was rounded too), against |q| = 0.707 √2
    bound = 2 * np.arcsin(2 * 5e-4 / (0.707 * np.sqrt(2)))
    assert found.matches[0].tolerance == pytest.approx(1.01 * bound)
    assert found.margin is not None and found.margin > 100


def test_few_digits_that_may_be_exact_are_read_coarse_and_the_margin_says_so() -> None:
    # 0.5, 0.5, 0.5, 0.5 may be exact or %.2f's: read as the coarser, 2 decimals, and
    # its two orders give one rotation: a tie, margin 0.
    found = identify(np.full(4, 0.5), known=np.full(4, 0.5))
    assert len(found.matches) == 2 and found.margin == 0
    assert found.matches[0].tolerance == pytest.approx(1.01 * 2 * np.arcsin(0.01))
    # 3 decimals printed for the pose 1.5 rad about (1, 1, 1)/√3 (wxyz): the xyzw reading,
    # 1.6 rad away, stands far out; at 2 decimals too, less far.
    q = np.r_[np.cos(0.75), np.full(3, np.sin(0.75) / np.sqrt(3))]
    margins = [identify(np.round(q, places), known=q).margin for places in (3, 2)]
    assert margins[0] is not None and margins[1] is not None
    assert margins[0] > margins[1] > 10


def test_degrees_read_as_radians_are_too_coarse_to_match_without_tolerance() -> None:
    # 3 significant digits of degrees as radians: rounding of 0.5 rad each, no evidence
    numbers = np.array([-145.0, 132.0, -112.0])
    known = Rotation.from_euler("xyz", numbers).as_quat(scalar_first=True)  # exactly so
    found = identify(numbers, kind="euler", known=known)
    assert found.matches == [] and "too coarse" in found.hints[0]
    given = identify(numbers, kind="euler", known=known, tolerance=0.1)
    assert given.matches[0].residual < 1e-15


def test_a_chance_fit_beyond_the_ceiling_does_not_match() -> None:
    # A seeded sample's one false match before the ceiling was lowered to 0.05 rad: an
    # axis-angle in degrees of another pose, read as radians in glTF's axes (49.5 rad
    # printed to 3 significant digits: 0.05 rad of rounding), fit by chance within it.
    numbers = np.array([49.5, -0.923, -0.0947, -0.372])
    known = np.array([0.9246096403126378, 0.15341498537216466, 0.3468749457350749,
                      0.035194137657880396])  # fmt: skip
    found = identify(numbers, known=known, axes="ros")
    assert found.matches == []
    assert found.nearest[0].residual < found.nearest[0].tolerance  # it would fit, but
    assert found.nearest[0].tolerance > TOLERANCE_CEILING  # is too coarse to say so


def test_the_coarsest_true_reading_stays_below_the_ceiling() -> None:
    # MRPs printed with 2 decimals near the identity: 4 |δ| / (1 + |p|²) with |δ| = √3 ×
    # 0.005, the largest rounding any reading of a 2-decimal print has.
    known = Rotation.from_rotvec([0.04, -0.03, 0.05])
    numbers = np.round(known.as_mrp(), 2)
    found = identify(numbers, known=known.as_quat(scalar_first=True))
    assert found.matches and found.matches[0].readings[0].kind == "mrp"
    assert 0.03 < found.matches[0].tolerance < TOLERANCE_CEILING
