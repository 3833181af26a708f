"""The convention finder's core: for numbers that a stand-in tool (scipy, tests/printing.py)
prints under every reading, the true reading is found, first or tied for first, at full
precision and rounded as tools print; ties, hints and the default tolerance."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from service.api.operations.conventions import SECOND_POSE
from service.core import InvalidValueError
from service.core.identify import (
    TOLERANCE_FLOOR,
    identify,
    printed_half_units,
)
from service.core.readings import Reading
from tests.printing import all_readings, decimals, printed, significant
from tests.strategies import unit_quaternions

POSES = {
    "zyx 30 -50 110": Rotation.from_euler("ZYX", [30, -50, 110], degrees=True),
    "second pose": Rotation.from_euler("xyz", SECOND_POSE["angles"], degrees=True),
    # small: every number below 0.03, so that 6 decimals show few significant digits
    "1.5 degrees": Rotation.from_rotvec([0.6, -0.9, 1.0], degrees=True),
}
READINGS = [r for count in (3, 4, 9) for r in all_readings(count)]
PRINTS = {
    "full": lambda n: np.asarray(n, dtype=float),
    "6 significant": lambda n: significant(n, 6),
    "7 significant": lambda n: significant(n, 7),
    "6 decimals": lambda n: decimals(n, 6),
}


def _label(reading: Reading) -> str:
    return " ".join(str(v) for v in vars(reading).values() if v is not None)


def _wxyz(pose: Rotation) -> np.ndarray:
    return pose.as_quat(scalar_first=True)


def _print(reading: Reading, pose: Rotation) -> np.ndarray:
    with warnings.catch_warnings():  # scipy warns of gimbal lock; its angles still hold
        warnings.simplefilter("ignore", UserWarning)
        return printed(reading, pose)


def test_the_table_has_every_kind_of_case() -> None:
    kinds = {r.kind for r in READINGS}
    assert kinds == {
        "quaternion",
        "matrix",
        "euler",
        "axis_angle",
        "rotation_vector",
        "mrp",
        "gibbs",
    }
    assert len(READINGS) == 16 + 4 + 104 and len({(r.sequence, r.intrinsic) for r in READINGS}) > 24


@pytest.mark.parametrize("pose", POSES, ids=list(POSES))
@pytest.mark.parametrize("how", PRINTS, ids=list(PRINTS))
@pytest.mark.parametrize("truth", READINGS, ids=[_label(r) for r in READINGS])
def test_the_true_reading_matches_first_or_tied(truth: Reading, how: str, pose: str) -> None:
    numbers = PRINTS[how](_print(truth, POSES[pose]))
    found = identify(numbers, known=_wxyz(POSES[pose]))
    ranks = [k for k, match in enumerate(found.matches) if truth in match.readings]
    assert ranks, f"not among {len(found.matches)} matches; nearest {found.nearest[:1]}"
    assert ranks == [0], [m.readings[0] for m in found.matches]  # ranked first
    if how == "full":
        assert found.matches[0].residual <= 2e-15
        # at full precision a pose without symmetry fits one candidate: its readings
        assert len(found.matches) == 1


@pytest.mark.parametrize("truth", READINGS, ids=[_label(r) for r in READINGS])
def test_the_second_pose_tells_every_reading_apart(truth: Reading) -> None:
    pose = POSES["second pose"]
    found = identify(significant(_print(truth, pose), 6), known=_wxyz(pose))
    assert [truth in m.readings for m in found.matches] == [True]


@given(
    q=unit_quaternions(),
    truth=st.sampled_from(READINGS),
    how=st.sampled_from(sorted(PRINTS)),
)
def test_rounding_to_printed_digits_stays_within_the_default_tolerance(
    q: np.ndarray, truth: Reading, how: str
) -> None:
    pose = Rotation.from_quat(q, scalar_first=True)
    numbers = PRINTS[how](_print(truth, pose))
    # a Gibbs vector of (nearly) a half turn is not printable
    assume(np.isfinite(numbers).all() and not (truth.kind == "gibbs" and abs(q[0]) < 1e-8))
    found = identify(numbers, known=_wxyz(pose))
    assert any(truth in m.readings for m in found.matches), found.nearest[:2]


@given(
    q=unit_quaternions(),
    truth=st.sampled_from(READINGS),
    seed=st.integers(0, 2**32 - 1),
    how=st.sampled_from(sorted(PRINTS)),
    scale=st.sampled_from([1.0, 3e-3, 1e3]),
)
def test_vectors_the_tool_rotated_identify_the_reading(
    q: np.ndarray, truth: Reading, seed: int, how: str, scale: float
) -> None:
    pose = Rotation.from_quat(q, scalar_first=True)
    numbers = significant(_print(truth, pose), 7)
    assume(np.isfinite(numbers).all() and not (truth.kind == "gibbs" and abs(q[0]) < 1e-8))
    before = scale * np.random.default_rng(seed).normal(size=(3, 3))
    after = PRINTS[how](pose.apply(before)).reshape(3, 3)
    assume(np.all(np.max(np.abs(after), axis=-1) > 0))  # 6 decimals may print 0, 0, 0
    found = identify(numbers, vectors=(PRINTS[how](before).reshape(3, 3), after))
    assert any(truth in m.readings for m in found.matches), found.nearest[:2]


def test_the_identity_fits_many_readings_and_says_so() -> None:
    found = identify(np.array([1.0, 0, 0, 0]), known=np.array([1.0, 0, 0, 0]))
    kinds = {
        (m.readings[0].kind, m.readings[0].order, m.readings[0].passive) for m in found.matches
    }
    assert kinds == {
        ("quaternion", "wxyz", False),
        ("quaternion", "wxyz", True),
        *{("axis_angle", "axis, angle", p) for p in (False, True)},
    }
    assert len(found.matches) == 6 and all(m.residual == 0 for m in found.matches)
    zero = identify(np.zeros(3), known=np.array([1.0, 0, 0, 0]))
    assert len(zero.matches) == zero.tried == 104  # every Euler angle, vector, MRP: zeros


def test_a_half_turn_about_a_coordinate_axis_is_its_own_inverse() -> None:
    found = identify(np.array([0.0, 1, 0, 0]), known=np.array([0.0, 1, 0, 0]))
    passive = {m.readings[0].passive for m in found.matches if m.readings[0].kind == "quaternion"}
    assert passive == {False, True} and len(found.matches) >= 2


def test_one_vector_fixes_no_turn_about_it() -> None:
    found = identify(
        np.array([0.0, 0, 90]), vectors=(np.array([[1.0, 0, 0]]), np.array([[0.0, 1, 0]]))
    )
    assert found.one_direction and len(found.matches) > 1
    two = identify(
        np.array([0.0, 0, 90]),
        vectors=(np.array([[1.0, 0, 0], [0, 0, 1]]), np.array([[0.0, 1, 0], [0, 0, 1]])),
    )
    assert not two.one_direction


def test_what_matches_nothing_gets_the_nearest_and_a_hint() -> None:
    q = np.array([1.0, 0, 0, 0])
    skewed = identify(np.array([1.0, 2, 0, 0, 1, 0, 0, 0, 1]), known=q)
    assert skewed.matches == [] and 0 < len(skewed.nearest) <= 5
    residuals = [c.residual for c in skewed.nearest]
    assert residuals == sorted(residuals)
    assert "not an orthogonal matrix" in skewed.hints[0]
    flipped = identify(np.diag([1.0, 1, -1]).ravel(), known=q)
    assert flipped.nearest == [] and "determinant -1" in flipped.hints[0]
    long = identify(np.array([2.0, 0.1, 0, 0]), kind="quaternion", known=np.array([0.0, 0, 0, 1]))
    assert "norm 2.0025" in long.hints[0]
    stretched = identify(
        np.array([0.0, 0, 90]),
        vectors=(np.array([[1.0, 0, 0], [0, 1, 0]]), np.array([[0.0, 3, 0], [0, 0, 3]])),
    )
    assert any("|after| / |before| = 3" in hint for hint in stretched.hints)


def test_the_default_tolerance_follows_the_printed_digits() -> None:
    assert list(printed_half_units(np.array([123.457, 0.0123457, 45.0]))) == pytest.approx(
        [5e-4, 5e-8, 5e-5]
    )
    # 0.50 arrives as 0.5: taken as printed with at least 2 decimals (the shortest print
    # read without tolerance; issue 25 replaced the 6 digits assumed before), not 1
    assert list(printed_half_units(np.array([0.5, 0.5, 0.5, 0.5]))) == pytest.approx([5e-3] * 4)
    # ... or 3 significant digits of the largest number, when that is coarser: 90.0
    assert list(printed_half_units(np.array([90.0, 0.0, 45.0]))) == pytest.approx([5e-2] * 3)
    # tf2_echo's 3 decimals, MATLAB's format short 4: the most decimals shown
    assert list(printed_half_units(np.array([0.707, 0.0, 0.5, 0.707]))) == pytest.approx([5e-4] * 4)
    assert list(printed_half_units(np.array([0.7071, 0.0, 0.0, 0.7071]))) == pytest.approx(
        [5e-5] * 4
    )
    assert printed_half_units(np.array([0.7071067811865476, 0.5])).max() < 1e-16
    half = 0.7071067811865476  # 16 digits: rounding is far below the floor
    exact = identify(np.array([half, 0, 0, half]), known=np.array([half, 0, 0, half]))
    assert exact.matches[0].tolerance == TOLERANCE_FLOOR
    # "1" may be 1.00 of a 2-decimal print: 5e-3 per number, twice |δ| for the rotation
    short = identify(np.array([0.0, 0, 0, 1]), known=np.array([0.0, 0, 0, 1]))
    assert short.matches[0].tolerance == pytest.approx(1.01 * 2 * np.arcsin(1e-2))
    given_one = identify(np.array([0.0, 0, 0, 1]), known=np.array([0.0, 0, 0, 1]), tolerance=0.5)
    assert {m.tolerance for m in given_one.matches} == {0.5}


def test_numbers_no_kind_reads_are_refused() -> None:
    with pytest.raises(InvalidValueError, match="5 numbers"):
        identify(np.ones(5), known=np.array([1.0, 0, 0, 0]))
    with pytest.raises(InvalidValueError, match="quaternion takes 4 numbers, got 3"):
        identify(np.ones(3), "quaternion", known=np.array([1.0, 0, 0, 0]))
    with pytest.raises(InvalidValueError) as zero:
        identify(np.ones(3), vectors=(np.array([[1.0, 0, 0]]), np.zeros((1, 3))))
    assert zero.value.path == ("after", 0)
