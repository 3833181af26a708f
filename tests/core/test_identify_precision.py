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
