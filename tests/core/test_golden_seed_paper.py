"""Golden cases from the seed paper.

Source: M. T. Ivanova, "Quaternions and Rotation Sequences" (after Kuipers,
Princeton University Press, 1999), /work/shared/seed/quaternions-and-rotation-sequences.txt:
Hamilton's rules, the product formula, conjugate, norm and inverse
identities, exp and ln, Theorem 1 (q v q* rotates v by 2θ about u), the
rotation-operator formula and the two-rotation tracking sequence (Figure 4).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given

import service.core as core
from service.core import quaternion as qa
from tests.geometry import EPS, assert_equal_up_to_sign, rodrigues
from tests.strategies import (
    all_angles,
    general_quaternions,
    unit_axes,
    unit_quaternions,
    vectors,
)

ONE = np.array([1.0, 0.0, 0.0, 0.0])
QI = np.array([0.0, 1.0, 0.0, 0.0])
QJ = np.array([0.0, 0.0, 1.0, 0.0])
QK = np.array([0.0, 0.0, 0.0, 1.0])


def pure(v: np.ndarray) -> np.ndarray:
    return np.concatenate(([0.0], v))


# --- Hamilton's rules -----------------------------------------------------------------------------


def test_squares_of_the_units_are_minus_one() -> None:
    for unit in (QI, QJ, QK):
        assert qa.multiply(unit, unit).tolist() == (-ONE).tolist()


def test_ijk_is_minus_one() -> None:
    assert qa.multiply(qa.multiply(QI, QJ), QK).tolist() == (-ONE).tolist()
    assert qa.multiply(QI, qa.multiply(QJ, QK)).tolist() == (-ONE).tolist()
    assert core.product(np.stack((QI, QJ, QK))).tolist() == (-ONE).tolist()


@pytest.mark.parametrize(
    ("a", "b", "c"),
    [(QI, QJ, QK), (QJ, QK, QI), (QK, QI, QJ)],
    ids=["ij=k=-ji", "jk=i=-kj", "ki=j=-ik"],
)
def test_cyclic_products(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> None:
    assert qa.multiply(a, b).tolist() == c.tolist()
    assert qa.multiply(b, a).tolist() == (-c).tolist()


def test_one_is_the_unit() -> None:
    for unit in (ONE, QI, QJ, QK):
        assert qa.multiply(ONE, unit).tolist() == unit.tolist()
        assert qa.multiply(unit, ONE).tolist() == unit.tolist()


@given(general_quaternions(), general_quaternions())
def test_product_formula(p: np.ndarray, q: np.ndarray) -> None:
    # pq = p0 q0 − p·q + p0 q + q0 p + p × q
    p0, pv, q0, qv = p[0], p[1:], q[0], q[1:]
    expected = np.concatenate(([p0 * q0 - pv @ qv], p0 * qv + q0 * pv + np.cross(pv, qv)))
    bound = 8 * EPS * float(np.linalg.norm(p) * np.linalg.norm(q))
    np.testing.assert_allclose(qa.multiply(p, q), expected, rtol=0, atol=bound)


# --- conjugate, norm, inverse ---------------------------------------------------------------------


@given(general_quaternions())
def test_conjugate_identities(q: np.ndarray) -> None:
    assert qa.conjugate(qa.conjugate(q)).tolist() == q.tolist()  # (q*)* = q
    assert qa.add(q, qa.conjugate(q)).tolist() == [2 * q[0], 0.0, 0.0, 0.0]  # q + q* = 2 q0
    # q* q = q q* = |q|² (to rounding: the vector parts cancel only in exact arithmetic)
    n2 = float(q @ q)
    for product in (qa.multiply(qa.conjugate(q), q), qa.multiply(q, qa.conjugate(q))):
        np.testing.assert_allclose(product, [n2, 0, 0, 0], rtol=0, atol=8 * EPS * n2)


@given(general_quaternions(), general_quaternions())
def test_conjugate_of_product_reverses(p: np.ndarray, q: np.ndarray) -> None:
    # (pq)* = q* p*
    left = qa.conjugate(qa.multiply(p, q))
    right = qa.multiply(qa.conjugate(q), qa.conjugate(p))
    bound = 8 * EPS * float(np.linalg.norm(p) * np.linalg.norm(q))
    np.testing.assert_allclose(left, right, rtol=0, atol=bound)


@given(general_quaternions(), general_quaternions())
def test_norm_is_multiplicative(p: np.ndarray, q: np.ndarray) -> None:
    # |pq| = |p||q|
    assert float(qa.norm(qa.multiply(p, q))) == pytest.approx(
        float(qa.norm(p) * qa.norm(q)), rel=16 * EPS
    )


@given(general_quaternions())
def test_norm_is_sqrt_of_q_star_q(q: np.ndarray) -> None:
    q_star_q = qa.multiply(qa.conjugate(q), q)
    assert float(qa.norm(q)) == pytest.approx(math.sqrt(q_star_q[0]), rel=8 * EPS)


@given(general_quaternions())
def test_inverse_both_sides(q: np.ndarray) -> None:
    # q⁻¹ q = q q⁻¹ = 1
    for product in (qa.multiply(qa.inverse(q), q), qa.multiply(q, qa.inverse(q))):
        np.testing.assert_allclose(product, ONE, rtol=0, atol=16 * EPS)


@given(unit_quaternions())
def test_inverse_of_unit_is_conjugate(q: np.ndarray) -> None:
    np.testing.assert_allclose(qa.inverse(q), qa.conjugate(q), rtol=0, atol=4 * EPS)


# --- power, exp, ln -------------------------------------------------------------------------------


@given(general_quaternions(1e-10, 1e10))
def test_exp_of_ln_is_q(q: np.ndarray) -> None:
    np.testing.assert_allclose(
        qa.exp(qa.log(q)), q, rtol=0, atol=64 * EPS * float(np.linalg.norm(q))
    )


@given(unit_axes, all_angles)
def test_exp_of_u_theta_is_cos_plus_u_sin(u: np.ndarray, theta: float) -> None:
    # |q| e^{uθ} = |q| (cos θ + u sin θ)
    got = qa.exp(pure(theta * u))
    expected = np.concatenate(([math.cos(theta)], math.sin(theta) * u))
    np.testing.assert_allclose(got, expected, rtol=0, atol=8 * EPS * max(1.0, abs(theta)))


@given(unit_quaternions(signed=True))
def test_polar_form_of_power(q: np.ndarray) -> None:
    # q^ρ = |q|^ρ (cos ρθ + u sin ρθ), θ = arccos(q0/|q|) in [0, π]: for unit q
    # and ρ = 1/2 the square root, whose square is q again.
    root = qa.power(q, 0.5)
    np.testing.assert_allclose(qa.multiply(root, root), q, rtol=0, atol=16 * EPS)
    assert root[0] >= 0  # θ/2 in [0, π/2]


# --- Theorem 1 and the rotation operator ----------------------------------------------------------


@given(unit_axes, all_angles, vectors())
def test_theorem_1_rotates_by_twice_theta(u: np.ndarray, theta: float, v: np.ndarray) -> None:
    # q = cos θ + u sin θ: q v q* is v turned by 2θ about u
    q = np.concatenate(([math.cos(theta)], math.sin(theta) * u))
    turned = qa.multiply(qa.multiply(q, pure(v)), qa.conjugate(q))
    scale = max(1.0, float(np.linalg.norm(v)))
    expected = rodrigues(u, 2 * theta, v)
    np.testing.assert_allclose(turned[0], 0.0, atol=16 * EPS * scale)
    np.testing.assert_allclose(turned[1:], expected, rtol=0, atol=16 * EPS * scale)
    # and the service's active apply is that operator
    np.testing.assert_allclose(core.apply(q, v), expected, rtol=0, atol=16 * EPS * scale)
    # passive apply is q* v q, the inverse turn
    np.testing.assert_allclose(
        core.apply(q, v, passive=True), rodrigues(u, -2 * theta, v), rtol=0, atol=16 * EPS * scale
    )


@given(unit_quaternions(), vectors())
def test_rotation_operator_formula(q: np.ndarray, v: np.ndarray) -> None:
    # w = q v q* = (q0² − |q|²) v + 2 (q·v) q + 2 q0 (q × v)
    q0, qv = q[0], q[1:]
    formula = (q0 * q0 - qv @ qv) * v + 2 * (qv @ v) * qv + 2 * q0 * np.cross(qv, v)
    operator = qa.multiply(qa.multiply(q, pure(v)), qa.conjugate(q))[1:]
    scale = max(1.0, float(np.linalg.norm(v)))
    np.testing.assert_allclose(operator, formula, rtol=0, atol=16 * EPS * scale)
    np.testing.assert_allclose(core.apply(q, v), formula, rtol=0, atol=16 * EPS * scale)


def test_theorem_1_by_hand() -> None:
    # θ = 45° about z: q = cos 45° + k sin 45° turns x by 90° to y
    q = np.array([math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)])
    np.testing.assert_allclose(core.apply(q, np.array([1.0, 0, 0])), [0, 1, 0], atol=4 * EPS)
    np.testing.assert_allclose(core.apply(q, np.array([0, 1.0, 0])), [-1, 0, 0], atol=4 * EPS)
    np.testing.assert_allclose(core.apply(q, np.array([0, 0, 1.0])), [0, 0, 1], atol=4 * EPS)


# --- two-rotation tracking sequence (Figure 4) ----------------------------------------------------


def tracking_matrix(alpha: float, beta: float) -> np.ndarray:
    """R = R_β^y R_α^z, as printed in the paper."""
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    return np.array(
        [
            [ca * cb, sa * cb, -sb],
            [-sa, ca, 0.0],
            [ca * sb, sa * sb, cb],
        ]
    )


@given(all_angles, all_angles)
def test_tracking_sequence_passive_matrix(alpha: float, beta: float) -> None:
    # A frame turned about z by α, then about the new y by β: Euler "zy", intrinsic.
    q = core.quaternion_from_euler("zy", np.array([alpha, beta]), intrinsic=True)
    got = core.matrix_from_quaternion(q, passive=True)
    np.testing.assert_allclose(got, tracking_matrix(alpha, beta), rtol=0, atol=16 * EPS)
    # the factors as printed:
    # R_β^y = [[cb, 0, −sb], [0, 1, 0], [sb, 0, cb]], R_α^z = [[ca, sa, 0], [−sa, ca, 0], [0, 0, 1]]
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    r_beta = np.array([[cb, 0, -sb], [0, 1, 0], [sb, 0, cb]])
    r_alpha = np.array([[ca, sa, 0], [-sa, ca, 0], [0, 0, 1]])
    np.testing.assert_allclose(got, r_beta @ r_alpha, rtol=0, atol=16 * EPS)
    # the same frame from the passive matrix, back to the quaternion
    back = core.quaternion_from_matrix(tracking_matrix(alpha, beta), passive=True)
    assert_equal_up_to_sign(back, q, atol=16 * EPS)


@pytest.mark.parametrize(
    ("alpha", "beta", "expected"),
    [
        (math.pi / 2, 0.0, [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]),
        (0.0, math.pi / 2, [[0, 0, -1], [0, 1, 0], [1, 0, 0]]),
        (math.pi / 2, math.pi / 2, [[0, 0, -1], [-1, 0, 0], [0, 1, 0]]),
    ],
)
def test_tracking_sequence_by_hand(alpha: float, beta: float, expected: list[list[int]]) -> None:
    q = core.quaternion_from_euler("zy", np.array([alpha, beta]), intrinsic=True)
    np.testing.assert_allclose(
        core.matrix_from_quaternion(q, passive=True), expected, rtol=0, atol=4 * EPS
    )
    # the passive matrix gives the frame's coordinates of a fixed vector
    v = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(
        core.apply(q, v, passive=True), np.array(expected) @ v, rtol=0, atol=16 * EPS
    )
