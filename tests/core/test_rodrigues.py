"""Modified Rodrigues parameters (scipy's as_mrp/from_mrp the oracle) and Gibbs vectors
(the published g = u tan(θ/2), in mpmath), near 0, near π and at π."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import service.core as core
from tests.geometry import geodesic_angle, to_scipy
from tests.strategies import (
    half_turn_quaternions,
    near_identity_quaternions,
    near_pi_quaternions,
    uniform_unit_quaternions,
    unit_axes,
)

quaternions = st.one_of(uniform_unit_quaternions, near_identity_quaternions, near_pi_quaternions)
ROUND_TRIP = 1e-15  # rad


@given(quaternions)
def test_mrp_out_is_scipys_short_set(q: np.ndarray) -> None:
    p = np.array(core.mrp_from_quaternion.one(tuple(q)))
    assert np.linalg.norm(p) <= 1 + 1e-15
    if core.canonical.one(tuple(q))[0] == 0:
        return  # at exactly π the canonical quaternion's set, not scipy's: see below
    assert np.abs(p - to_scipy(q).as_mrp()).max() <= 4e-16


@given(quaternions, st.booleans())
def test_mrp_in_gives_the_rotation_whichever_set(q: np.ndarray, shadow: bool) -> None:
    p = to_scipy(q).as_mrp()
    if shadow and np.dot(p, p) > 0:
        p = -p / np.dot(p, p)  # the long set: the same rotation
    back = np.array(core.quaternion_from_mrp.one(tuple(p)))
    assert abs(np.linalg.norm(back) - 1) <= 4e-16
    assert geodesic_angle(back, q) <= ROUND_TRIP
    expected = Rotation.from_mrp(p).as_quat(scalar_first=True)
    assert geodesic_angle(back, expected) <= ROUND_TRIP


@given(half_turn_quaternions)
def test_at_a_half_turn_the_mrp_is_the_canonical_quaternions(q: np.ndarray) -> None:
    p = core.mrp_from_quaternion.one(tuple(q))
    w, *v = core.canonical.one(tuple(q))
    assert w == 0 and tuple(p) == tuple(v)
    assert math.isclose(float(np.linalg.norm(p)), 1.0, rel_tol=4e-16)


def test_mrps_of_huge_and_tiny_sets_are_finite() -> None:
    for p in ([1e300, 0, 0], [0, -1e-300, 0], [1e-200, 1e200, 0]):
        q = np.array(core.quaternion_from_mrp.one(tuple(map(float, p))))
        assert np.isfinite(q).all() and abs(np.linalg.norm(q) - 1) <= 4e-16


def test_mrp_batches_equal_singles() -> None:
    q = Rotation.random(50, random_state=3).as_quat(scalar_first=True)
    batch = core.mrp_from_quaternion(q)
    singles = np.array([core.mrp_from_quaternion.one(tuple(row)) for row in q])
    assert batch.tobytes() == singles.tobytes()
    back = core.quaternion_from_mrp(batch)
    assert (
        back.tobytes()
        == np.array([core.quaternion_from_mrp.one(tuple(p)) for p in batch]).tobytes()
    )


def _exact_gibbs(q: np.ndarray) -> np.ndarray:
    """g = u tan(θ/2) of the rotation q stands for, in 50 digits (θ/2 = atan2(|v|, w))."""
    with mpmath.workdps(50):
        w, *v = (mpmath.mpf(float(x)) for x in q)
        size = mpmath.sqrt(sum(x * x for x in v))
        half = mpmath.atan2(size, w)
        return np.array([float(x / size * mpmath.tan(half)) if size else 0.0 for x in v])


@given(quaternions)
def test_gibbs_out_is_u_tan_half_the_angle(q: np.ndarray) -> None:
    q = np.array(core.canonical.one(tuple(q)))
    try:
        core.check_gibbs_exists(tuple(q))
    except core.InvalidValueError:
        assert q[0] < 1e-307  # a half turn, or a Gibbs vector beyond float64: see below
        return
    g = np.array(core.gibbs_from_quaternion.one(tuple(q)))
    exact = _exact_gibbs(q)
    scale = float(np.max(np.abs(exact)))
    if scale == 0:
        assert np.all(g == 0)
        return
    # Near π the error grows as 1/w (docs/conventions.md): relative 2.3e-16 / |w|.
    relative = float(np.max(np.abs(g - exact))) / scale
    assert relative <= 2.3e-16 * (1 + 1 / abs(q[0]))


@given(quaternions)
def test_gibbs_in_gives_the_rotation(q: np.ndarray) -> None:
    q = np.array(core.canonical.one(tuple(q)))
    if q[0] < 1e-300:
        return  # none, or beyond float64
    back = np.array(core.quaternion_from_gibbs.one(tuple(q[1:] / q[0])))
    assert abs(np.linalg.norm(back) - 1) <= 4e-16
    assert geodesic_angle(back, q) <= ROUND_TRIP


@given(unit_axes, st.floats(1e-300, 1e300))
def test_gibbs_vectors_of_any_size_are_rotations(axis: np.ndarray, size: float) -> None:
    g = tuple(float(x) for x in axis * size)
    q = np.array(core.quaternion_from_gibbs.one(g))
    assert np.isfinite(q).all() and abs(np.linalg.norm(q) - 1) <= 4e-16
    assert q[0] >= 0


def test_a_half_turn_has_no_gibbs_vector_and_the_error_names_it() -> None:
    q = np.array([[1.0, 0, 0, 0], [0.0, 0, 0, 1], [0.0, 1, 0, 0]])
    with pytest.raises(core.InvalidValueError) as raised:
        core.check_gibbs_exists(q)
    assert raised.value.path == (1,)
    with pytest.raises(core.InvalidValueError) as raised:
        core.check_gibbs_exists((0.0, 1.0, 0.0, 0.0))
    assert raised.value.path == ()
    core.check_gibbs_exists(q[:1])  # no half turn: no error
    beyond = (5e-324, 1.0, 0.0, 0.0)  # not a half turn, but v / w is beyond float64
    with pytest.raises(core.InvalidValueError, match="beyond float64"):
        core.check_gibbs_exists(beyond)
    core.check_gibbs_exists((1e-300, 1.0, 0.0, 0.0))  # 1e300: within float64


def test_golden_quarter_turns() -> None:
    quarter = (math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4))
    assert core.mrp_from_quaternion.one(quarter) == pytest.approx(
        (0, 0, math.tan(math.pi / 8)), abs=1e-16
    )
    assert core.gibbs_from_quaternion.one(quarter) == pytest.approx((0, 0, 1.0), abs=2e-16)
    assert core.quaternion_from_gibbs.one((0.0, 0.0, 1.0)) == pytest.approx(quarter, abs=2.3e-16)
