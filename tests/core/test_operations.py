"""compose, inverse, power, apply and product, against scipy's Rotation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import service.core as core
from tests.geometry import (
    ANGLE_TOL,
    EPS,
    assert_same_rotation,
    from_scipy,
    geodesic_angle,
    hamilton,
    is_canonical,
    quaternion_of,
    rodrigues,
    to_scipy,
    unit,
)
from tests.strategies import (
    batches,
    exponents,
    general_quaternions,
    log_uniform,
    rotation_angles,
    small_offsets,
    unit_axes,
    unit_quaternions,
    unit_vectors,
    vectors,
)

rotation_lists = st.lists(unit_quaternions(), min_size=1, max_size=7).map(np.stack)

# --- compose --------------------------------------------------------------------------------------


@given(rotation_lists)
def test_compose_about_fixed_axes_matches_scipy(rotations: np.ndarray) -> None:
    # R1 first, then R2 about the fixed axes: scipy writes that r2 * r1.
    expected = to_scipy(rotations[0])
    for q in rotations[1:]:
        expected = to_scipy(q) * expected
    got = core.compose(rotations)
    assert_same_rotation(got, from_scipy(expected), tol=len(rotations) * ANGLE_TOL)
    assert abs(float(np.linalg.norm(got)) - 1) <= 4 * EPS


@given(rotation_lists)
def test_compose_about_moving_axes_matches_scipy(rotations: np.ndarray) -> None:
    expected = to_scipy(rotations[0])
    for q in rotations[1:]:
        expected = expected * to_scipy(q)
    got = core.compose(rotations, intrinsic=True)
    assert_same_rotation(got, from_scipy(expected), tol=len(rotations) * ANGLE_TOL)
    assert abs(float(np.linalg.norm(got)) - 1) <= 4 * EPS


@given(unit_quaternions(), unit_quaternions(), vectors())
def test_compose_applies_r1_first(q1: np.ndarray, q2: np.ndarray, v: np.ndarray) -> None:
    scale = max(1.0, float(np.linalg.norm(v)))
    fixed = core.compose(np.stack((q1, q2)))
    np.testing.assert_allclose(
        core.apply(fixed, v), core.apply(q2, core.apply(q1, v)), rtol=0, atol=32 * EPS * scale
    )
    # about the moving axes: R2 turns about the axes R1 has carried along, R = R1 R2
    moving = core.compose(np.stack((q1, q2)), intrinsic=True)
    np.testing.assert_allclose(
        core.apply(moving, v), core.apply(q1, core.apply(q2, v)), rtol=0, atol=32 * EPS * scale
    )


def test_compose_by_hand() -> None:
    # 90° about z, then 90° about the fixed x: x -> y -> z
    qz = quaternion_of([0, 0, 1.0], math.pi / 2)
    qx = quaternion_of([1.0, 0, 0], math.pi / 2)
    fixed = core.compose(np.stack((qz, qx)))
    np.testing.assert_allclose(core.apply(fixed, np.array([1.0, 0, 0])), [0, 0, 1], atol=4 * EPS)
    # 90° about z, then 90° about the new x (which is the old y): x -> y -> y
    moving = core.compose(np.stack((qz, qx)), intrinsic=True)
    np.testing.assert_allclose(core.apply(moving, np.array([1.0, 0, 0])), [0, 1, 0], atol=4 * EPS)
    # z -> −y (about x) -> x (about z)
    np.testing.assert_allclose(core.apply(moving, np.array([0, 0, 1.0])), [1, 0, 0], atol=4 * EPS)


@given(st.lists(batches(unit_quaternions(), 3, 3), min_size=1, max_size=5).map(np.stack))
def test_compose_batched_lists(rotations: np.ndarray) -> None:
    # rotations is (n, N, 4): n rotations, each a batch of N = 3
    got = core.compose(rotations)
    assert got.shape == (3, 4)
    for k in range(3):
        assert_same_rotation(got[k], core.compose(rotations[:, k]), tol=8 * EPS)


@given(st.lists(general_quaternions(1e-2, 1e2), min_size=1, max_size=9))
def test_product_is_the_written_order_product(factors: list[np.ndarray]) -> None:
    expected = factors[0]
    for f in factors[1:]:
        expected = hamilton(expected, f)
    scale = math.prod(float(np.linalg.norm(f)) for f in factors)
    got = core.product(np.stack(factors))
    np.testing.assert_allclose(got, expected, rtol=0, atol=8 * len(factors) * EPS * scale)


def test_product_is_not_normalised_and_keeps_order() -> None:
    i, j = np.array([0, 2.0, 0, 0]), np.array([0, 0, 3.0, 0])
    np.testing.assert_array_equal(core.product(np.stack((i, j))), [0, 0, 0, 6])
    np.testing.assert_array_equal(core.product(np.stack((j, i))), [0, 0, 0, -6])
    # (2i 3j)(2i 3j) 2i = (6k)(6k) 2i = −72 i
    np.testing.assert_array_equal(core.product(np.stack((i, j, i, j, i))), [0, -72, 0, 0])


# --- inverse --------------------------------------------------------------------------------------


@given(unit_quaternions())
def test_inverse_matches_scipy(q: np.ndarray) -> None:
    got = core.inverse(q)
    assert_same_rotation(got, from_scipy(to_scipy(q).inv()), tol=4 * EPS)
    assert_same_rotation(core.compose(np.stack((q, got))), [1.0, 0, 0, 0], tol=8 * EPS)
    np.testing.assert_allclose(
        core.matrix_from_quaternion(got), core.matrix_from_quaternion(q).T, rtol=0, atol=8 * EPS
    )


# --- power ----------------------------------------------------------------------------------------


def canonical_angle_axis(q: np.ndarray) -> tuple[float, np.ndarray]:
    """Angle in [0, π] and axis of the canonical one of ±q (axis (0,0,0) for the identity)."""
    c = q if is_canonical(q) else -q
    v_size = float(np.linalg.norm(c[1:]))
    angle = 2 * math.atan2(v_size, c[0])
    return angle, (c[1:] / v_size if v_size > 0 else np.zeros(3))


@given(unit_quaternions(), exponents)
def test_power_matches_scipy(q: np.ndarray, rho: float) -> None:
    # scipy's r ** p is the rotation vector (angle in [0, π]) scaled by p.
    expected = from_scipy(to_scipy(q) ** rho)
    got = core.power(q, rho)
    if q[0] != 0:  # at exactly π scipy's axis sign is not the contract's (below)
        assert_same_rotation(got, expected, tol=ANGLE_TOL * max(1.0, abs(rho)))
    assert abs(float(np.linalg.norm(got)) - 1) <= 4 * EPS


@given(unit_quaternions(), exponents)
def test_power_is_shortest_path(q: np.ndarray, rho: float) -> None:
    angle, axis = canonical_angle_axis(q)
    assert_same_rotation(
        core.power(q, rho), quaternion_of(axis, rho * angle), tol=8 * EPS * max(1, abs(rho))
    )
    # in particular ±q give the same power
    assert_same_rotation(core.power(-q, rho), core.power(q, rho), tol=4 * EPS)


@given(unit_axes, small_offsets(), st.floats(-1.0, 1.0))
def test_power_near_pi_keeps_shortest_path(axis: np.ndarray, offset: float, rho: float) -> None:
    # a rotation by π − δ about u: its power turns by ρ(π − δ) about u; −q is the same rotation.
    q = np.concatenate(([math.sin(offset / 2)], math.cos(offset / 2) * axis))
    expected = quaternion_of(axis, rho * (math.pi - offset))
    for sign in (1, -1):
        assert_same_rotation(core.power(sign * q, rho), expected, tol=8 * EPS)


@pytest.mark.parametrize(
    ("q", "axis"),
    [
        ([0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, -0.6, 0.0, 0.8], [0.6, 0.0, -0.8]),
        ([-0.0, 0.0, -0.0, -1.0], [0.0, 0.0, 1.0]),
    ],
)
@pytest.mark.parametrize("rho", [0.5, -0.5, 0.25, 1.5, 1.0 / 3.0])
def test_power_at_exactly_pi_uses_the_canonical_axis(
    q: list[float], axis: list[float], rho: float
) -> None:
    got = core.power(np.array(q), rho)
    assert_same_rotation(got, quaternion_of(np.array(axis), rho * math.pi), tol=4 * EPS)


@given(unit_quaternions())
def test_power_special_exponents(q: np.ndarray) -> None:
    assert_same_rotation(core.power(q, 0.0), [1.0, 0, 0, 0], tol=0.0)
    assert_same_rotation(core.power(q, -0.0), [1.0, 0, 0, 0], tol=0.0)
    assert_same_rotation(core.power(q, 1.0), q, tol=4 * EPS)
    assert_same_rotation(core.power(q, -1.0), core.inverse(q), tol=4 * EPS)
    assert_same_rotation(core.power(q, 2.0), core.compose(np.stack((q, q))), tol=16 * EPS)
    half = core.power(q, 0.5)
    assert_same_rotation(core.compose(np.stack((half, half))), q, tol=16 * EPS)


@given(unit_axes, rotation_angles, st.floats(-1.0, 1.0))
def test_power_by_angle_and_axis(axis: np.ndarray, angle: float, rho: float) -> None:
    q = quaternion_of(axis, angle)
    # at angle π, w = cos(π/2) is 6e-17, not 0: still the shortest path about axis
    assert_same_rotation(core.power(q, rho), quaternion_of(axis, rho * angle), tol=8 * EPS)


@given(unit_quaternions(), batches(exponents))
def test_power_batched_exponent(q: np.ndarray, rho: np.ndarray) -> None:
    got = core.power(q, rho)
    assert got.shape == (len(rho), 4)
    for k, r in enumerate(rho):
        assert_same_rotation(got[k], core.power(q, float(r)), tol=0.0)


# --- apply ----------------------------------------------------------------------------------------


@given(unit_quaternions(), vectors(1e-3, 1e3))
def test_apply_matches_scipy(q: np.ndarray, v: np.ndarray) -> None:
    r = to_scipy(q)
    atol = 16 * EPS * max(float(np.linalg.norm(v)), 1e-300)
    np.testing.assert_allclose(core.apply(q, v), r.apply(v), rtol=0, atol=atol)
    np.testing.assert_allclose(
        core.apply(q, v, passive=True), r.apply(v, inverse=True), rtol=0, atol=atol
    )


@given(unit_axes, st.floats(-2 * math.pi, 2 * math.pi), unit_vectors(3))
def test_apply_is_a_right_handed_rotation(axis: np.ndarray, angle: float, v: np.ndarray) -> None:
    q = quaternion_of(axis, angle)
    np.testing.assert_allclose(core.apply(q, v), rodrigues(axis, angle, v), rtol=0, atol=16 * EPS)
    # passive: the coordinates of the fixed v in the rotated frame, i.e. the inverse turn
    np.testing.assert_allclose(
        core.apply(q, v, passive=True), rodrigues(axis, -angle, v), rtol=0, atol=16 * EPS
    )


@given(unit_quaternions(), unit_vectors(3), log_uniform(1e-300, 1e300))
def test_apply_at_every_scale(q: np.ndarray, v: np.ndarray, scale: float) -> None:
    expected = to_scipy(q).apply(v) * scale
    for passive in (False, True):
        got = core.apply(q, v * scale, passive=passive)
        assert np.all(np.isfinite(got))
        ref = expected if not passive else to_scipy(q).apply(v, inverse=True) * scale
        np.testing.assert_allclose(got, ref, rtol=0, atol=16 * EPS * scale)


@pytest.mark.parametrize("scale", [1e-200, 1e200, 1e-310, 1e307])
def test_apply_extreme_vectors_exactly(scale: float) -> None:
    q = quaternion_of([0, 0, 1.0], math.pi / 2)  # x -> y, y -> −x
    got = core.apply(q, np.array([3.0, 4.0, 1.0]) * scale)
    np.testing.assert_allclose(got, np.array([-4.0, 3.0, 1.0]) * scale, rtol=4 * EPS, atol=0)


@given(unit_quaternions(), vectors())
def test_apply_preserves_length(q: np.ndarray, v: np.ndarray) -> None:
    n = float(np.linalg.norm(v))
    assert abs(float(np.linalg.norm(core.apply(q, v))) - n) <= 8 * EPS * n


@given(batches(unit_quaternions(), 2, 5), st.data())
def test_apply_shapes(q: np.ndarray, data: st.DataObject) -> None:
    n = len(q)
    vs = data.draw(batches(vectors(), n, n))
    r = to_scipy(q)
    # (N,4) with (N,3), (N,4) with (3,), (4,) with (N,3)
    np.testing.assert_allclose(core.apply(q, vs), r.apply(vs), rtol=0, atol=1e-12)
    np.testing.assert_allclose(core.apply(q, vs[0]), r.apply(vs[0]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(core.apply(q[0], vs), r[0].apply(vs), rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        core.apply(q, vs, passive=True), r.apply(vs, inverse=True), rtol=0, atol=1e-12
    )
    assert core.apply(q[0], vs).shape == (n, 3)
    assert core.apply(q, vs[0]).shape == (n, 3)


@given(unit_quaternions())
def test_geodesic_helper_is_a_metric_on_rotations(q: np.ndarray) -> None:
    # a guard on the test helper itself: it sees the angle of p* q, sign-blind
    p = quaternion_of(unit([1.0, 2.0, 2.0]), 0.3)
    assert float(geodesic_angle(q, q)) == 0.0
    assert float(geodesic_angle(q, -q)) == 0.0
    assert abs(float(geodesic_angle(p, [1, 0, 0, 0])) - 0.3) <= 4 * EPS
    assert float(geodesic_angle(hamilton(q, p), q)) == pytest.approx(0.3, abs=1e-14)


@given(st.lists(unit_quaternions(), min_size=50, max_size=200).map(np.stack), st.booleans())
def test_compose_of_many_rotations_is_unit(rotations: np.ndarray, intrinsic: bool) -> None:
    # n products drift from unit length by ~n ulps; the result is renormalised.
    got = core.compose(rotations, intrinsic=intrinsic)
    assert abs(float(np.linalg.norm(got)) - 1) <= 2 * EPS
    expected = to_scipy(rotations[0])
    for q in rotations[1:]:
        expected = expected * to_scipy(q) if intrinsic else to_scipy(q) * expected
    assert_same_rotation(got, from_scipy(expected), tol=1e-12)


def test_apply_of_a_large_batch_with_extreme_vectors_is_each_vectors_own() -> None:
    """Over several blocks of the checked product: the vectors at
    extreme scales are still rotated as the one-vector path rotates them."""
    from service.core.operations import _BLOCK_ROWS

    rng = np.random.default_rng(3)
    v = rng.normal(size=(2 * _BLOCK_ROWS + 5, 3))
    v[7] *= 2.0**1010
    v[8] *= 2.0**-1030
    v[9] = [1e-320, 0.0, -3e-322]
    v[-1] = 0.0
    q = core.quaternion_from_axis_angle([1.0, -2.0, 0.5], 2.0)
    batch = core.apply(q, v)
    for row in (0, 7, 8, 9, len(v) - 1):
        # A batch's product and one vector's may round differently (BLAS), by an ulp.
        size = float(np.max(np.abs(v[row])))
        np.testing.assert_allclose(batch[row], core.apply(q, v[row]), rtol=0, atol=4 * EPS * size)
    big = v.copy()
    big[11] = [1.7e308, 1.7e308, 0.0]
    turn = core.quaternion_from_axis_angle([0, 0, 1], 0.7)
    with pytest.raises(core.InvalidValueError) as overflow:
        core.apply(turn, big)
    assert overflow.value.path == (11,)
