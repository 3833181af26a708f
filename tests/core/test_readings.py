"""The candidate readings of a tool's numbers: for numbers that scipy (the oracle) writes
under known conventions, the true reading is a candidate whose rotation is the known one,
at full precision and with the numbers rounded to 6 significant digits."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from service.core import InvalidValueError
from service.core.readings import Reading, candidates
from tests.geometry import geodesic_angle

KNOWN = Rotation.from_euler("ZYX", [30, -50, 110], degrees=True)
SEQUENCES = [a + b + c for a in "xyz" for b in "xyz" for c in "xyz" if a != b and b != c]


def _euler_cases() -> list[tuple[str, np.ndarray, Reading]]:
    cases = []
    for sequence in SEQUENCES:
        for intrinsic in (True, False):
            for degrees in (False, True):
                letters = sequence.upper() if intrinsic else sequence
                numbers = KNOWN.as_euler(letters, degrees=degrees)
                reading = Reading(
                    "euler", False, sequence=sequence, intrinsic=intrinsic, degrees=degrees
                )
                cases.append((f"euler {letters} {'deg' if degrees else 'rad'}", numbers, reading))
    return cases


CASES: list[tuple[str, np.ndarray, Reading]] = [
    ("scipy as_quat (xyzw)", KNOWN.as_quat(), Reading("quaternion", False, "xyzw", "hamilton")),
    (
        "scalar first",
        KNOWN.as_quat(scalar_first=True),
        Reading("quaternion", False, "wxyz", "hamilton"),
    ),
    ("JPL xyzw", KNOWN.as_quat(), Reading("quaternion", False, "xyzw", "jpl")),
    (
        "frame quaternion",
        KNOWN.inv().as_quat(scalar_first=True),
        Reading("quaternion", True, "wxyz", "hamilton"),
    ),
    ("matrix by rows", KNOWN.as_matrix().ravel(), Reading("matrix", False, "rows")),
    ("matrix by columns", KNOWN.as_matrix().T.ravel(), Reading("matrix", False, "columns")),
    ("passive matrix by rows", KNOWN.as_matrix().T.ravel(), Reading("matrix", True, "rows")),
    ("rotation vector", KNOWN.as_rotvec(), Reading("rotation_vector", False, degrees=False)),
    (
        "rotation vector, degrees",
        KNOWN.as_rotvec(degrees=True),
        Reading("rotation_vector", False, degrees=True),
    ),
    (
        "passive rotation vector",
        KNOWN.inv().as_rotvec(),
        Reading("rotation_vector", True, degrees=False),
    ),
    ("MRP", KNOWN.as_mrp(), Reading("mrp", False)),
    (
        "axis then angle, degrees",
        np.r_[KNOWN.as_rotvec() / KNOWN.magnitude(), np.degrees(KNOWN.magnitude())],
        Reading("axis_angle", False, "axis, angle", degrees=True),
    ),
    (
        "angle then axis",
        np.r_[KNOWN.magnitude(), KNOWN.as_rotvec() / KNOWN.magnitude()],
        Reading("axis_angle", False, "angle, axis", degrees=False),
    ),
    (
        "passive Euler zyx",
        KNOWN.inv().as_euler("ZYX", degrees=True),
        Reading("euler", True, sequence="zyx", intrinsic=True, degrees=True),
    ),
    *_euler_cases(),
]


def _significant(numbers: np.ndarray, digits: int = 6) -> np.ndarray:
    return np.array([float(f"{x:.{digits - 1}e}") for x in numbers])


@pytest.mark.parametrize(("digits", "tolerance"), [(17, 1e-13), (6, 2e-5)])
@pytest.mark.parametrize(("label", "numbers", "truth"), CASES, ids=[c[0] for c in CASES])
def test_the_true_reading_is_a_best_candidate(
    label: str, numbers: np.ndarray, truth: Reading, digits: int, tolerance: float
) -> None:
    shown = _significant(np.asarray(numbers, dtype=float).ravel(), digits)
    names, q = candidates(shown)
    residuals = geodesic_angle(q, KNOWN.as_quat(scalar_first=True))
    index = next(i for i, group in enumerate(names) if truth in group)
    assert residuals[index] <= tolerance, f"{label}: {residuals[index]:.3g} rad"
    assert residuals[index] <= residuals.min() + tolerance  # first, or tied for first


def test_there_are_at_least_40_cases_and_every_candidate_is_a_unit_quaternion() -> None:
    assert len(CASES) >= 40
    for counts in (3, 4, 9):
        names, q = candidates(np.linspace(0.1, 0.9, counts))
        assert len(names) == len(q) and np.allclose(np.linalg.norm(q, axis=1), 1)
    assert len(candidates(np.linspace(0.1, 0.3, 3))[0]) == 2 * (
        48 + 2 + 2
    )  # Euler, rotvec, MRP, Gibbs


def test_unreadable_numbers_give_no_candidate_of_that_kind() -> None:
    names, _ = candidates(np.zeros(4))
    assert names == []  # no quaternion, no axis
    names, _ = candidates(np.array([0.0, 0, 0, 1]), kind="quaternion")
    assert {group[0].order for group in names} == {"wxyz", "xyzw"}
    with pytest.raises(InvalidValueError, match="5 numbers"):
        candidates(np.ones(5))
    with pytest.raises(InvalidValueError):
        candidates(np.ones(3), kind="quaternion")
