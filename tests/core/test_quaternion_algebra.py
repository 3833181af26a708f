"""Quaternion algebra on general quaternions, against mpmath at 60 digits.

The oracle is written here from first principles: the Hamilton product from
the multiplication table of 1, i, j, k (not from the vector formula the core
uses), exp also as its Taylor series, power also as repeated products.
Tolerances are error bounds of the float64 computation, in units of
EPS = 2.2e-16 times the scale of the exact result.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from service.core import InvalidValueError
from service.core import quaternion as qa
from tests.geometry import EPS
from tests.strategies import exponents, general_quaternions, log_uniform, unit_vectors

mpmath.mp.dps = 60

# e_a e_b = sign · e_c for the basis (1, i, j, k) = (0, 1, 2, 3): Hamilton's rules.
_TABLE = {
    (0, 0): (1, 0), (0, 1): (1, 1), (0, 2): (1, 2), (0, 3): (1, 3),
    (1, 0): (1, 1), (1, 1): (-1, 0), (1, 2): (1, 3), (1, 3): (-1, 2),
    (2, 0): (1, 2), (2, 1): (-1, 3), (2, 2): (-1, 0), (2, 3): (1, 1),
    (3, 0): (1, 3), (3, 1): (1, 2), (3, 2): (-1, 1), (3, 3): (-1, 0),
}  # fmt: skip

MpQuat = list[mpmath.mpf]


def mp(q: np.ndarray) -> MpQuat:
    return [mpmath.mpf(float(x)) for x in q]


def mp_mul(p: MpQuat, q: MpQuat) -> MpQuat:
    out = [mpmath.mpf(0)] * 4
    for a in range(4):
        for b in range(4):
            sign, c = _TABLE[a, b]
            out[c] += sign * p[a] * q[b]
    return out


def mp_norm(q: MpQuat) -> mpmath.mpf:
    return mpmath.sqrt(mpmath.fsum(x * x for x in q))


def _axis(q: MpQuat) -> tuple[mpmath.mpf, MpQuat]:
    v_size = mpmath.sqrt(mpmath.fsum(x * x for x in q[1:]))
    if v_size == 0:
        return v_size, [mpmath.mpf(1), mpmath.mpf(0), mpmath.mpf(0)]
    return v_size, [x / v_size for x in q[1:]]


def mp_exp(q: MpQuat) -> MpQuat:
    v_size, u = _axis(q)
    scale = mpmath.exp(q[0])
    return [scale * mpmath.cos(v_size)] + [scale * mpmath.sin(v_size) * x for x in u]


def mp_exp_series(q: MpQuat) -> MpQuat:
    total = [mpmath.mpf(1), mpmath.mpf(0), mpmath.mpf(0), mpmath.mpf(0)]
    term = list(total)
    for n in range(1, 400):
        term = [x / n for x in mp_mul(term, q)]
        total = [a + b for a, b in zip(total, term, strict=True)]
        if mp_norm(term) < mpmath.mpf(10) ** -50 * mp_norm(total):
            break
    return total


def mp_log(q: MpQuat) -> MpQuat:
    size = mp_norm(q)
    _, u = _axis(q)
    theta = mpmath.acos(q[0] / size)
    return [mpmath.log(size)] + [theta * x for x in u]


def mp_power(q: MpQuat, rho: float) -> MpQuat:
    size = mp_norm(q)
    _, u = _axis(q)
    theta = mpmath.acos(q[0] / size)
    magnitude = size ** mpmath.mpf(rho)
    angle = mpmath.mpf(rho) * theta
    return [magnitude * mpmath.cos(angle)] + [magnitude * mpmath.sin(angle) * x for x in u]


def error(got: np.ndarray, exact: MpQuat) -> float:
    """max |got_i − exact_i|."""
    return float(max(abs(mpmath.mpf(float(g)) - e) for g, e in zip(got, exact, strict=True)))


def size_of(exact: MpQuat) -> float:
    return float(mp_norm(exact))


# --- add, multiply, conjugate ---------------------------------------------------------------------


@given(general_quaternions(), general_quaternions())
def test_add_is_componentwise(p: np.ndarray, q: np.ndarray) -> None:
    expected = [a + b for a, b in zip(p.tolist(), q.tolist(), strict=True)]
    assert qa.add(p, q).tolist() == expected


@given(general_quaternions(), general_quaternions())
def test_multiply_matches_multiplication_table(p: np.ndarray, q: np.ndarray) -> None:
    exact = mp_mul(mp(p), mp(q))
    # Each component is a sum of four products: error <= ~4 EPS · sum |p_a q_b| <= 4 EPS |p||q|.
    bound = 5 * EPS * float(np.linalg.norm(p) * np.linalg.norm(q))
    assert error(qa.multiply(p, q), exact) <= bound


@given(general_quaternions(), general_quaternions(), general_quaternions())
def test_multiply_is_associative_and_not_commutative(
    p: np.ndarray, q: np.ndarray, r: np.ndarray
) -> None:
    left = qa.multiply(qa.multiply(p, q), r)
    right = qa.multiply(p, qa.multiply(q, r))
    scale = float(np.linalg.norm(p) * np.linalg.norm(q) * np.linalg.norm(r))
    np.testing.assert_allclose(left, right, rtol=0, atol=20 * EPS * scale)
    # pq − qp = 2 p × q: the commutator is exactly twice the cross product.
    commutator = qa.multiply(p, q) - qa.multiply(q, p)
    cross = 2 * np.cross(p[1:], q[1:])
    bound = 20 * EPS * float(np.linalg.norm(p) * np.linalg.norm(q))
    np.testing.assert_allclose(commutator, np.concatenate(([0.0], cross)), rtol=0, atol=bound)


@given(st.lists(general_quaternions(), min_size=1, max_size=8).map(np.stack))
def test_total_is_the_componentwise_sum(terms: np.ndarray) -> None:
    exact = [math.fsum(terms[:, c]) for c in range(4)]
    bound = len(terms) * EPS * float(np.max(np.sum(np.abs(terms), axis=0)))
    np.testing.assert_allclose(qa.total(terms), exact, rtol=0, atol=bound)


def test_total_does_not_fail_on_intermediate_overflow() -> None:
    big = np.finfo(np.float64).max / 2
    terms = np.array([[big, 1.0, 0, 0], [big, 0, 1.0, 0], [-big, 0, 0, 1.0]])
    np.testing.assert_array_equal(qa.total(terms), [big, 1.0, 1.0, 1.0])


@pytest.mark.parametrize("scale", [1e200, 1e-200])
def test_product_does_not_fail_on_intermediate_overflow(scale: float) -> None:
    # (s i)(s j)(k / s) = s (ijk) = −s: the partial product s² is beyond float64.
    factors = np.array([[0, scale, 0, 0], [0, 0, scale, 0], [0, 0, 0, 1 / scale]])
    np.testing.assert_allclose(qa.product(factors), [-scale, 0, 0, 0], rtol=2 * EPS, atol=0)


@given(general_quaternions())
def test_conjugate_negates_the_vector_part(q: np.ndarray) -> None:
    assert qa.conjugate(q).tolist() == [q[0], -q[1], -q[2], -q[3]]


@given(general_quaternions())
def test_q_times_conjugate_is_the_squared_norm(q: np.ndarray) -> None:
    exact = mp_norm(mp(q)) ** 2
    for product in (qa.multiply(q, qa.conjugate(q)), qa.multiply(qa.conjugate(q), q)):
        assert error(product, [exact, 0, 0, 0]) <= 8 * EPS * float(exact)


# --- norm and inverse -----------------------------------------------------------------------------

extreme_quaternions = st.tuples(unit_vectors(4), log_uniform(1e-300, 1e300)).map(
    lambda t: t[0] * t[1]
)
any_scale = st.one_of(general_quaternions(), extreme_quaternions)


@given(any_scale)
def test_norm_is_exact_at_every_scale(q: np.ndarray) -> None:
    exact = mp_norm(mp(q))
    got = qa.norm(q)
    assert abs(mpmath.mpf(float(got)) - exact) <= 4 * EPS * exact


@pytest.mark.parametrize("scale", [1e-200, 1e200, 1e-300, 1e300])
def test_norm_does_not_overflow_or_underflow(scale: float) -> None:
    q = np.array([3.0, 4.0, 12.0, 84.0]) * scale  # |(3, 4, 12, 84)| = 85
    assert qa.norm(q) == pytest.approx(85 * scale, rel=2 * EPS)


@given(any_scale)
def test_inverse_is_conjugate_over_squared_norm(q: np.ndarray) -> None:
    qm = mp(q)
    n2 = mp_norm(qm) ** 2
    exact = [qm[0] / n2] + [-x / n2 for x in qm[1:]]
    assert error(qa.inverse(q), exact) <= 10 * EPS * size_of(exact)


@given(general_quaternions())
def test_inverse_times_q_is_one(q: np.ndarray) -> None:
    inv = qa.inverse(q)
    for product in (qa.multiply(q, inv), qa.multiply(inv, q)):
        np.testing.assert_allclose(product, [1.0, 0.0, 0.0, 0.0], rtol=0, atol=20 * EPS)


@pytest.mark.parametrize("scale", [1e-200, 1e200])
def test_inverse_at_extreme_scales(scale: float) -> None:
    q = np.array([1.0, -2.0, 2.0, 4.0]) * scale  # |q|² = 25 scale²
    expected = np.array([1.0, 2.0, -2.0, -4.0]) / 25 / scale
    np.testing.assert_allclose(qa.inverse(q), expected, rtol=4 * EPS, atol=0)


# --- exp and log ----------------------------------------------------------------------------------


@given(general_quaternions(1e-10, 50.0))
def test_exp_matches_closed_form(q: np.ndarray) -> None:
    exact = mp_exp(mp(q))
    v_size = float(np.linalg.norm(q[1:]))
    # cos|v| and sin|v| inherit |v|'s relative rounding as an absolute error ~EPS |v|.
    bound = 8 * EPS * (1 + v_size) * size_of(exact)
    assert error(qa.exp(q), exact) <= bound


@given(general_quaternions(1e-10, 3.0))
def test_exp_matches_taylor_series(q: np.ndarray) -> None:
    exact = mp_exp_series(mp(q))
    assert error(qa.exp(q), exact) <= 16 * EPS * size_of(exact)


@pytest.mark.parametrize(
    ("v_size"), [0.0, 1e-300, 1e-20, 1e-9, 1e-5, 0.9999e-4, 1e-4, 1.0001e-4, 1e-3]
)
def test_exp_near_zero_vector_part_is_exact(v_size: float) -> None:
    # The core switches sin(x)/x to a series below 1e-4: both sides of the switch.
    axis = np.array([2.0, -3.0, 6.0]) / 7.0
    q = np.concatenate(([0.25], v_size * axis))
    exact = mp_exp(mp(q))
    got = qa.exp(q)
    assert error(got, exact) <= 4 * EPS * size_of(exact)
    if v_size > 0:
        # the vector part must be accurate relative to itself, not just to |e^q|
        rel = np.abs(got[1:] - np.array([float(x) for x in exact[1:]])) / np.abs(got[1:])
        assert float(np.max(rel)) <= 4 * EPS


@given(any_scale)
def test_log_matches_closed_form(q: np.ndarray) -> None:
    exact = mp_log(mp(q))
    assert error(qa.log(q), exact) <= 8 * EPS * max(1.0, size_of(exact))


@pytest.mark.parametrize("scale", [1e-200, 1e200])
def test_log_at_extreme_scales(scale: float) -> None:
    q = np.array([0.0, 3.0, 0.0, 4.0]) * scale  # |q| = 5 scale, θ = π/2
    got = qa.log(q)
    assert got[0] == pytest.approx(math.log(5) + math.log(scale), rel=2 * EPS)
    np.testing.assert_allclose(got[1:], [0.6 * math.pi / 2, 0, 0.8 * math.pi / 2], rtol=2 * EPS)


@given(general_quaternions(1e-10, 1e10))
def test_exp_of_log_is_q(q: np.ndarray) -> None:
    np.testing.assert_allclose(
        qa.exp(qa.log(q)), q, rtol=0, atol=64 * EPS * float(np.linalg.norm(q))
    )


@pytest.mark.parametrize("r", [1.0, 2.0, 0.5, 1e-200, 1e200])
def test_log_of_negative_real_uses_x_axis(r: float) -> None:
    for q in (np.array([-r, 0.0, 0.0, 0.0]), np.array([-r, -0.0, -0.0, -0.0])):
        got = qa.log(q)
        assert got[0] == pytest.approx(math.log(r), rel=EPS, abs=EPS)
        assert got[1:].tolist() == [math.pi, 0.0, 0.0]


@pytest.mark.parametrize("r", [1.0, 3.0, 1e-200])
def test_log_of_positive_real_is_real(r: float) -> None:
    got = qa.log(np.array([r, 0.0, 0.0, 0.0]))
    assert got[0] == pytest.approx(math.log(r), rel=EPS, abs=EPS)
    assert got[1:].tolist() == [0.0, 0.0, 0.0]


def test_log_of_pure_unit_is_half_pi_times_axis() -> None:
    got = qa.log(np.array([0.0, 0.0, 0.0, -1.0]))
    np.testing.assert_array_equal(got, [0.0, 0.0, 0.0, -math.pi / 2])


# --- power ----------------------------------------------------------------------------------------


@given(general_quaternions(), exponents)
def test_power_matches_closed_form(q: np.ndarray, rho: float) -> None:
    exact = mp_power(mp(q), rho)
    assert error(qa.power(q, rho), exact) <= 32 * EPS * (1 + abs(rho)) * size_of(exact)


@given(general_quaternions(1e-3, 1e3), st.integers(-4, 5))
def test_integer_power_is_repeated_product(q: np.ndarray, n: int) -> None:
    qm = mp(q)
    base = qm if n >= 0 else mp_power(qm, -1)
    exact = [mpmath.mpf(1), mpmath.mpf(0), mpmath.mpf(0), mpmath.mpf(0)]
    for _ in range(abs(n)):
        exact = mp_mul(exact, base)
    assert error(qa.power(q, float(n)), exact) <= 32 * EPS * (1 + abs(n)) * size_of(exact)


@given(st.tuples(unit_vectors(4), log_uniform(1e-200, 1e200)).map(lambda t: t[0] * t[1]))
def test_power_at_extreme_scales(q: np.ndarray) -> None:
    for rho in (0.5, -0.5, 1.0, -1.0):
        exact = mp_power(mp(q), rho)
        assert error(qa.power(q, rho), exact) <= 64 * EPS * size_of(exact)


@given(general_quaternions(1e-3, 1e3), exponents, exponents)
def test_power_adds_exponents(q: np.ndarray, a: float, b: float) -> None:
    # q^a q^b = q^(a+b): all three share the axis u, so they commute.
    left = qa.multiply(qa.power(q, a), qa.power(q, b))
    right = qa.power(q, a + b)
    scale = float(np.linalg.norm(q)) ** (a + b)
    np.testing.assert_allclose(left, right, rtol=0, atol=200 * EPS * scale)


@pytest.mark.parametrize("rho", [0.0, -0.0])
@pytest.mark.parametrize(
    "q",
    [[0.0, 0.0, 0.0, 0.0], [-0.0, 0.0, -0.0, 0.0], [2.0, -1.0, 3.0, 0.5], [-5.0, 0, 0, 0]],
)
def test_zero_exponent_gives_one(q: list[float], rho: float) -> None:
    got = qa.power(np.array(q), rho)
    np.testing.assert_array_equal(got, [1.0, 0.0, 0.0, 0.0])


@pytest.mark.parametrize("rho", [0.5, 1.0, 3.0, 1e-300])
def test_zero_to_positive_power_is_zero(rho: float) -> None:
    np.testing.assert_array_equal(qa.power(np.zeros(4), rho), np.zeros(4))


def test_power_of_negative_real_uses_x_axis() -> None:
    got = qa.power(np.array([-4.0, 0.0, 0.0, 0.0]), 0.5)  # 2 (cos π/2 + i sin π/2)
    np.testing.assert_allclose(got, [0.0, 2.0, 0.0, 0.0], rtol=0, atol=4 * EPS)


def test_power_batched_exponent() -> None:
    q = np.array([0.0, 0.0, 2.0, 0.0])  # 2 j: θ = π/2
    got = qa.power(q, np.array([0.0, 1.0, 2.0, -1.0]))
    expected = [[1, 0, 0, 0], [0, 0, 2, 0], [-4, 0, 0, 0], [0, 0, -0.5, 0]]
    np.testing.assert_allclose(got, expected, rtol=0, atol=8 * EPS)


# --- zero quaternion ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("operation", "word"),
    [
        (qa.inverse, "inverse"),
        (qa.log, "logarithm"),
        (lambda q: qa.power(q, -1.0), "negative power"),
        (lambda q: qa.power(q, -1e-300), "negative power"),
    ],
)
def test_zero_quaternion_raises(operation: Callable[[np.ndarray], np.ndarray], word: str) -> None:
    with pytest.raises(InvalidValueError, match=word) as info:
        operation(np.array([0.0, -0.0, 0.0, 0.0]))
    assert "zero" in info.value.reason
    assert info.value.path == ()
    batch = np.array([[1.0, 0, 0, 0], [2.0, 1, 0, 0], [0.0, 0, 0, 0], [0.0, 0, 0, 0]])
    with pytest.raises(InvalidValueError, match=word) as info:
        operation(batch)
    assert info.value.path == (2,)
