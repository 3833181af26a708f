"""Euler angles: all twelve sequences, intrinsic and extrinsic, against scipy.

Input (angles -> rotation) is checked against ``Rotation.from_euler`` and
against products of hand-written elementary matrices. Output (rotation ->
angles) is checked by what the contract promises: the angles reproduce the
rotation to 1e-12 rad, lie in the stated ranges, raise ``gimbal_lock`` within
1e-7 of the singular middle angle and set the third angle to 0 within 0.5e-15
of it; away from gimbal lock, where the angles are unique, they equal scipy's.
"""

from __future__ import annotations

import functools
import math
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import service.core as core
from tests.geometry import (
    EPS,
    EULER_REPRODUCE_TOL,
    angle_difference,
    assert_same_rotation,
    elementary_matrix,
    from_scipy,
    geodesic_angle,
    quaternion_of,
    scipy_sequence,
    to_scipy,
)
from tests.strategies import (
    PROPER_EULER,
    SEQUENCES,
    SHORT_SEQUENCES,
    TAIT_BRYAN,
    batches,
    euler_angles,
    euler_any_angles,
    euler_near_gimbal_lock,
    generic_euler,
    log_uniform,
    short_euler,
    singular_middles,
    unit_quaternions,
)

EulerCase = tuple[str, bool, np.ndarray]


def scipy_quaternion(
    sequence: str, angles: np.ndarray, intrinsic: bool, degrees: bool = False
) -> np.ndarray:
    r = Rotation.from_euler(scipy_sequence(sequence, intrinsic), angles, degrees=degrees)
    return from_scipy(r)


# --- input: angles -> quaternion ------------------------------------------------------------------


@given(st.one_of(euler_angles(), euler_any_angles()))
def test_quaternion_from_euler_matches_scipy(case: EulerCase) -> None:
    sequence, intrinsic, angles = case
    got = core.quaternion_from_euler(sequence, angles, intrinsic=intrinsic)
    assert_same_rotation(got, scipy_quaternion(sequence, angles, intrinsic))
    assert abs(float(np.linalg.norm(got)) - 1) <= 4 * EPS


@given(euler_angles().map(lambda c: (c[0], c[1], np.degrees(c[2]))))
def test_quaternion_from_euler_degrees_matches_scipy(case: EulerCase) -> None:
    sequence, intrinsic, degrees = case
    got = core.quaternion_from_euler(sequence, degrees, intrinsic=intrinsic, degrees=True)
    assert_same_rotation(got, scipy_quaternion(sequence, degrees, intrinsic, degrees=True))


@given(short_euler(), st.booleans())
def test_short_sequences_match_scipy(case: EulerCase, degrees: bool) -> None:
    sequence, intrinsic, angles = case
    if degrees:
        angles = np.degrees(angles)
    got = core.quaternion_from_euler(sequence, angles, intrinsic=intrinsic, degrees=degrees)
    assert_same_rotation(got, scipy_quaternion(sequence, angles, intrinsic, degrees))


@given(st.one_of(euler_angles(), short_euler()))
def test_euler_is_a_product_of_elementary_matrices(case: EulerCase) -> None:
    sequence, intrinsic, angles = case
    turns = [elementary_matrix(s, a) for s, a in zip(sequence, angles, strict=True)]
    # intrinsic: about the moving axes, R = R1 R2 R3; extrinsic: fixed axes, R = R3 R2 R1
    if not intrinsic:
        turns.reverse()
    expected = functools.reduce(np.matmul, turns)
    got = core.matrix_from_quaternion(
        core.quaternion_from_euler(sequence, angles, intrinsic=intrinsic)
    )
    np.testing.assert_allclose(got, expected, rtol=0, atol=32 * EPS)


@given(st.one_of(euler_angles(), short_euler()))
def test_intrinsic_equals_extrinsic_reversed(case: EulerCase) -> None:
    sequence, _, angles = case
    intrinsic = core.quaternion_from_euler(sequence, angles, intrinsic=True)
    extrinsic = core.quaternion_from_euler(sequence[::-1], angles[::-1], intrinsic=False)
    assert_same_rotation(intrinsic, extrinsic, tol=8 * EPS)


@given(st.sampled_from(SEQUENCES + SHORT_SEQUENCES), st.data())
def test_sequence_is_case_insensitive(sequence: str, data: st.DataObject) -> None:
    angles = np.array(
        data.draw(st.lists(st.floats(-4, 4), min_size=len(sequence), max_size=len(sequence)))
    )
    mixed = "".join(c.upper() if i % 2 else c for i, c in enumerate(sequence))
    for intrinsic in (True, False):
        lower = core.quaternion_from_euler(sequence, angles, intrinsic=intrinsic)
        np.testing.assert_array_equal(
            core.quaternion_from_euler(sequence.upper(), angles, intrinsic=intrinsic), lower
        )
        np.testing.assert_array_equal(
            core.quaternion_from_euler(mixed, angles, intrinsic=intrinsic), lower
        )
    assert core.parse_sequence(mixed) == sequence


# Intrinsic (90°, 90°, −90°), worked out by hand as R1(90°) R2(90°) R3(−90°) with the
# right-handed elementary matrices R_x(90°) = [[1,0,0],[0,0,−1],[0,1,0]] etc. (for xyz:
# R_x(90°) R_y(90°) = [[0,0,1],[1,0,0],[0,1,0]], times R_z(−90°) gives a quarter turn about y).
KNOWN_INTRINSIC_90_90_MINUS_90 = {
    "xyx": [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
    "xyz": [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],
    "xzx": [[0, 0, -1], [0, 1, 0], [1, 0, 0]],
    "xzy": [[0, -1, 0], [-1, 0, 0], [0, 0, -1]],
    "yxy": [[0, 1, 0], [-1, 0, 0], [0, 0, 1]],
    "yxz": [[-1, 0, 0], [0, 0, -1], [0, -1, 0]],
    "yzx": [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
    "yzy": [[1, 0, 0], [0, 0, -1], [0, 1, 0]],
    "zxy": [[1, 0, 0], [0, 0, -1], [0, 1, 0]],
    "zxz": [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],
    "zyx": [[0, 0, -1], [0, -1, 0], [-1, 0, 0]],
    "zyz": [[1, 0, 0], [0, 0, 1], [0, -1, 0]],
}


@pytest.mark.parametrize("sequence", SEQUENCES)
def test_known_matrix_per_sequence(sequence: str) -> None:
    expected = np.array(KNOWN_INTRINSIC_90_90_MINUS_90[sequence], dtype=float)
    q = core.quaternion_from_euler(
        sequence, np.array([90.0, 90.0, -90.0]), intrinsic=True, degrees=True
    )
    np.testing.assert_allclose(core.matrix_from_quaternion(q), expected, rtol=0, atol=4 * EPS)
    # the same turns about the fixed axes, in reverse order
    q_ext = core.quaternion_from_euler(
        sequence[::-1], np.array([-90.0, 90.0, 90.0]), intrinsic=False, degrees=True
    )
    np.testing.assert_allclose(core.matrix_from_quaternion(q_ext), expected, rtol=0, atol=4 * EPS)


def test_yaw_pitch_roll_by_hand() -> None:
    # zyx intrinsic: yaw 90° about z, then pitch about the new y, then roll about the new x.
    q = core.quaternion_from_euler("zyx", np.array([90.0, 0.0, 0.0]), intrinsic=True, degrees=True)
    np.testing.assert_allclose(core.apply(q, np.array([1.0, 0, 0])), [0, 1, 0], atol=4 * EPS)
    # yaw 90° then pitch 90°: the body x axis (now pointing along +y) tips down to −z
    q = core.quaternion_from_euler("zyx", np.array([90.0, 90.0, 0.0]), intrinsic=True, degrees=True)
    np.testing.assert_allclose(core.apply(q, np.array([1.0, 0, 0])), [0, 0, -1], atol=4 * EPS)
    np.testing.assert_allclose(core.apply(q, np.array([0, 1.0, 0])), [-1, 0, 0], atol=4 * EPS)
    # extrinsic xyz (90°, 0, 90°): about fixed x then fixed z: y -> z -> z, x -> x -> y
    q = core.quaternion_from_euler("xyz", np.array([90.0, 0, 90.0]), intrinsic=False, degrees=True)
    np.testing.assert_allclose(core.apply(q, np.array([0, 1.0, 0])), [0, 0, 1], atol=4 * EPS)
    np.testing.assert_allclose(core.apply(q, np.array([1.0, 0, 0])), [0, 1, 0], atol=4 * EPS)


@given(
    batches(euler_angles(TAIT_BRYAN).map(lambda c: c[2])),
    st.sampled_from(TAIT_BRYAN),
    st.booleans(),
)
def test_batched_angles(angles: np.ndarray, sequence: str, intrinsic: bool) -> None:
    got = core.quaternion_from_euler(sequence, angles, intrinsic=intrinsic)
    assert got.shape == (len(angles), 4)
    assert_same_rotation(got, scipy_quaternion(sequence, angles, intrinsic))


# --- output: quaternion -> angles -----------------------------------------------------------------


def check_euler_output(q: np.ndarray, sequence: str, intrinsic: bool) -> tuple[np.ndarray, bool]:
    """Every promise of the contract about Euler output; returns (angles, gimbal_lock)."""
    angles, lock = core.euler_from_quaternion(q, sequence, intrinsic=intrinsic)
    angles = np.asarray(angles)
    first, middle, third = (float(a) for a in angles)
    # ranges
    assert -math.pi < first <= math.pi
    assert -math.pi < third <= math.pi
    low, high = singular_middles(sequence)
    assert low <= middle <= high
    # reproduces the rotation (scipy builds it back)
    back = scipy_quaternion(sequence, angles, intrinsic)
    angle = float(geodesic_angle(back, q))
    assert angle <= EULER_REPRODUCE_TOL, f"angles {angles} miss the rotation by {angle:.3g} rad"
    # gimbal lock flag and the zero third angle
    distance = min(abs(middle - low), abs(middle - high))
    if abs(distance - 1e-7) > 1e-12:  # the boundary itself is a matter of rounding
        assert bool(lock) == (distance <= 1e-7), f"distance {distance:.3g}, gimbal_lock {lock}"
    if distance <= 0.5e-15:
        assert third == 0.0, f"middle within {distance:.3g} of lock, third angle {third!r}"
    assert not np.any(np.signbit(angles) & (angles == 0)), f"negative zero in {angles}"
    return angles, bool(lock)


@given(unit_quaternions(), st.sampled_from(SEQUENCES), st.booleans())
def test_euler_output_contract_for_any_rotation(
    q: np.ndarray, sequence: str, intrinsic: bool
) -> None:
    check_euler_output(q, sequence, intrinsic)


@given(generic_euler())
def test_euler_output_matches_scipy_away_from_gimbal_lock(case: EulerCase) -> None:
    sequence, intrinsic, angles = case
    q = scipy_quaternion(sequence, angles, intrinsic)
    got, lock = check_euler_output(q, sequence, intrinsic)
    assert not lock
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # scipy warns at gimbal lock; there is none here
        expected = to_scipy(q).as_euler(scipy_sequence(sequence, intrinsic))
    # unique here: the middle angle is >= 1e-2 from lock, conditioning <= ~100
    assert float(np.max(angle_difference(got, expected))) <= 1e-12
    assert float(np.max(angle_difference(got, angles))) <= 1e-12


@given(euler_near_gimbal_lock())
def test_euler_output_near_gimbal_lock(case: EulerCase) -> None:
    sequence, intrinsic, angles = case
    q = scipy_quaternion(sequence, angles, intrinsic)
    got, lock = check_euler_output(q, sequence, intrinsic)
    low, high = singular_middles(sequence)
    # The middle angle is well conditioned even here (it is read off with atan2).
    assert abs(got[1] - angles[1]) <= 8 * EPS
    distance = min(abs(got[1] - low), abs(got[1] - high))
    if distance >= 1e-10:
        # Inside the window but off the singular point the third angle is not
        # forced to 0: it is the input's, to the precision the conditioning allows.
        assert float(angle_difference(got[2], angles[2])) <= 1e-15 / distance + 1e-13
        assert float(angle_difference(got[0], angles[0])) <= 1e-15 / distance + 1e-13
    if distance < 0.99e-7:
        assert lock


@given(euler_near_gimbal_lock(), st.booleans())
def test_euler_output_round_trips_through_core(case: EulerCase, intrinsic_out: bool) -> None:
    sequence, intrinsic, angles = case
    q = core.quaternion_from_euler(sequence, angles, intrinsic=intrinsic)
    for out_sequence in (sequence, sequence[::-1], "zyx", "zxz"):
        got, _ = check_euler_output(q, out_sequence, intrinsic_out)
        back = core.quaternion_from_euler(out_sequence, got, intrinsic=intrinsic_out)
        assert_same_rotation(back, q, tol=EULER_REPRODUCE_TOL)


@pytest.mark.parametrize("sequence", TAIT_BRYAN)
@pytest.mark.parametrize("intrinsic", [True, False])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_exact_gimbal_lock_tait_bryan(sequence: str, intrinsic: bool, sign: float) -> None:
    # first angle a, middle exactly ±π/2 as an exact quaternion product; third 0.
    a = 0.7
    axes = {"x": np.eye(3)[0], "y": np.eye(3)[1], "z": np.eye(3)[2]}
    s = math.sqrt(0.5)
    middle = np.concatenate(([s], sign * s * axes[sequence[1]]))
    # (a, ±π/2, 0): intrinsic q = q1(a) q2(±π/2), extrinsic q = q2(±π/2) q1(a)
    outer = quaternion_of(axes[sequence[0]], a)
    pair = (outer, middle) if intrinsic else (middle, outer)
    q = core.quaternion.multiply(*pair)
    got, lock = check_euler_output(q, sequence, intrinsic)
    assert lock
    assert got[1] == pytest.approx(sign * math.pi / 2, abs=EPS)
    assert got[2] == 0.0
    assert got[0] == pytest.approx(a, abs=4 * EPS)


@pytest.mark.parametrize("sequence", PROPER_EULER)
@pytest.mark.parametrize("intrinsic", [True, False])
def test_exact_gimbal_lock_proper_euler(sequence: str, intrinsic: bool) -> None:
    a, c = 0.7, -0.4
    axes = {"x": np.eye(3)[0], "y": np.eye(3)[1], "z": np.eye(3)[2]}
    # middle 0: a turn about the first axis by a + c
    q = quaternion_of(axes[sequence[0]], a + c)
    got, lock = check_euler_output(q, sequence, intrinsic)
    assert lock
    assert got.tolist() == [pytest.approx(a + c, abs=4 * EPS), 0.0, 0.0]
    # middle π (w = 0 half turn about the middle axis, times turns about the outer axis)
    half_turn = np.concatenate(([0.0], axes[sequence[1]]))
    q = core.quaternion.multiply(
        core.quaternion.multiply(quaternion_of(axes[sequence[0]], a), half_turn),
        quaternion_of(axes[sequence[0]], c),
    )
    # as intrinsic angles that is (a, π, c); as extrinsic, (c, π, a)
    got, lock = check_euler_output(q, sequence, intrinsic)
    assert lock
    assert got[1] == pytest.approx(math.pi, abs=EPS)
    assert got[2] == 0.0
    # R1(x) R2(π) R1(y) = R1(x − y) R2(π): only the difference is defined
    expected_first = (a - c) if intrinsic else (c - a)
    assert float(angle_difference(got[0], expected_first)) <= 4 * EPS


def test_identity_gives_zero_angles() -> None:
    for sequence in TAIT_BRYAN:
        got, lock = core.euler_from_quaternion(np.array([1.0, 0, 0, 0]), sequence, intrinsic=True)
        assert got.tolist() == [0.0, 0.0, 0.0]
        assert not lock
    for sequence in PROPER_EULER:
        got, lock = core.euler_from_quaternion(np.array([-1.0, 0, 0, 0]), sequence, intrinsic=False)
        assert got.tolist() == [0.0, 0.0, 0.0]
        assert lock


@given(batches(unit_quaternions()), st.sampled_from(SEQUENCES), st.booleans())
def test_batched_output(q: np.ndarray, sequence: str, intrinsic: bool) -> None:
    angles, lock = core.euler_from_quaternion(q, sequence, intrinsic=intrinsic)
    assert angles.shape == (len(q), 3)
    assert lock.shape == (len(q),)
    back = scipy_quaternion(sequence, angles, intrinsic)
    assert float(np.max(geodesic_angle(back, q))) <= EULER_REPRODUCE_TOL


@given(
    st.sampled_from(SEQUENCES),
    st.booleans(),
    st.booleans(),
    log_uniform(1e-8, 1e-5),
    st.floats(-math.pi, math.pi),
    st.floats(-math.pi, math.pi),
)
def test_gimbal_lock_window_is_1e_minus_7(
    sequence: str, intrinsic: bool, high: bool, offset: float, first: float, third: float
) -> None:
    low_value, high_value = singular_middles(sequence)
    middle = high_value - offset if high else low_value + offset
    q = scipy_quaternion(sequence, np.array([first, middle, third]), intrinsic)
    _, lock = check_euler_output(q, sequence, intrinsic)
    if offset < 0.999e-7:
        assert lock
    elif offset > 1.001e-7:
        assert not lock


@pytest.mark.parametrize("sequence", ["zyx", "xzy", "zxz", "yxy"])
@pytest.mark.parametrize(
    ("offset", "locked"),
    [(0.0, True), (0.9e-7, True), (1.1e-7, False), (5e-7, False), (1e-3, False)],
)
def test_gimbal_lock_flag_by_hand(sequence: str, offset: float, locked: bool) -> None:
    for singular in singular_middles(sequence):
        middle = singular + offset if singular in (0.0, -math.pi / 2) else singular - offset
        q = scipy_quaternion(sequence, np.array([0.3, middle, -0.2]), True)
        _, lock = core.euler_from_quaternion(q, sequence, intrinsic=True)
        assert bool(lock) is locked
