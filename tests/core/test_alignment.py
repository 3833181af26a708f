"""Wahba's problem in the core: against scipy's align_vectors (rotation, rssd,
sensitivity; weights; a primary pair as its infinite weight; one pair), exact recovery
from noiseless vectors, uniqueness as data, and inputs at extreme scales."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from service.core import InvalidValueError
from service.core.alignment import align, shortest_arc
from service.core.arrays import checked_weights
from tests.geometry import geodesic_angle
from tests.strategies import log_uniform, unit_quaternions, unit_vectors

AGREE = 1e-13  # rad, and relative for rssd and sensitivity


def _w(values: np.ndarray | None, n: int) -> tuple[np.ndarray, int]:
    return checked_weights(values, n)


def _scipy_q(rotation: Rotation) -> np.ndarray:
    return rotation.as_quat(scalar_first=True)


@st.composite
def vector_sets(
    draw: st.DrawFn, min_size: int = 2
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """(rotation q, target, source, weights or None): N in min_size..10 source vectors of
    lengths 0.1 to 10, target = R source plus noise of 0, 1e-9 .. 1e-1 relative."""
    n = draw(st.integers(min_size, 10))
    q = draw(unit_quaternions())
    source = np.array([draw(unit_vectors(3)) * draw(log_uniform(0.1, 10)) for _ in range(n)])
    noise = draw(st.one_of(st.just(0.0), log_uniform(1e-9, 1e-1)))
    shifts = np.array([draw(unit_vectors(3)) for _ in range(n)]) * noise
    target = (
        Rotation.from_quat(q, scalar_first=True).apply(source)
        + shifts * np.linalg.norm(source, axis=1)[:, None]
    )
    weights = (
        np.array(draw(st.lists(st.floats(0.05, 20), min_size=n, max_size=n)))
        if draw(st.booleans())
        else None
    )
    return q, target, source, weights


def _well_posed(target: np.ndarray, source: np.ndarray, w: np.ndarray | None) -> bool:
    """s₂ + s₃ (s₃ signed as the determinant correction signs it) well above 0: the
    rotation is well determined, so two solvers agree to rounding."""
    weights = np.ones(len(target)) if w is None else w
    u, s, vh = np.linalg.svd((target * weights[:, None]).T @ source)
    sign = np.sign(np.linalg.det(u) * np.linalg.det(vh))
    return bool(s[1] + sign * s[2] > 1e-3 * s[0])


@given(vector_sets())
def test_the_rotation_rssd_and_sensitivity_are_scipys(data: tuple) -> None:
    _, target, source, w = data
    assume(_well_posed(target, source, w))
    found = align(target, source, _w(w, len(target)), sensitivity=True)
    expected, rssd, sensitivity = Rotation.align_vectors(target, source, w, return_sensitivity=True)
    # Each solver's rounding moves the rotation by up to ε s₁/(s₂ + s₃).
    weights = np.ones(len(target)) if w is None else w
    condition = _condition(target * weights[:, None], source)
    assert geodesic_angle(found.quaternion, _scipy_q(expected)) <= max(AGREE, 1e-15 * condition)
    # scipy's rssd is the root of a difference of large sums: compare the squares, to
    # within the cancellation error of scipy's sum.
    scale = float(np.sum(weights * np.sum(target**2 + source**2, axis=1)))
    assert abs(found.rssd**2 - rssd**2) <= AGREE * scale
    assert found.sensitivity is not None
    # Its 1/ζ amplifies the rounding of the singular values by s₁/(s₂ + s₃).
    s = np.linalg.svd((target * weights[:, None]).T @ source, compute_uv=False)
    condition = s[0] / (s[1] + np.sign(np.linalg.det(expected.as_matrix())) * s[2])
    worst = np.abs(found.sensitivity - sensitivity).max()
    assert worst <= AGREE * abs(condition) * np.abs(sensitivity).max()
    assert found.unique


@given(vector_sets(), st.data())
def test_a_primary_pair_is_scipys_infinite_weight(data: tuple, more: st.DataObject) -> None:
    _, target, source, w = data
    k = more.draw(st.integers(0, len(target) - 1))
    weights = np.ones(len(target)) if w is None else w.copy()
    found = align(target, source, _w(weights, len(target)), primary=k)
    weights[k] = np.inf
    expected, rssd = Rotation.align_vectors(target, source, weights)
    others = np.delete(np.arange(len(target)), k)
    c = Rotation.from_quat(found.quaternion, scalar_first=True).apply(source)
    # The primary pair is matched in direction, to the rounding of a matrix applied in
    # float64 (a few ulps of each of its entries).
    assert np.linalg.norm(np.cross(c[k], target[k])) <= 4e-15 * np.linalg.norm(
        c[k]
    ) * np.linalg.norm(target[k])

    # About the primary, φ is as well conditioned as the others' parts normal to it (of
    # target about âₖ, of source about b̂ₖ) are long: compare where they are not short.
    def normal_parts(vectors: np.ndarray, along: np.ndarray) -> np.ndarray:
        unit = along / np.linalg.norm(along)
        return np.linalg.norm(vectors - np.outer(vectors @ unit, unit), axis=1)

    axis = target[k] / np.linalg.norm(target[k])
    rest = weights[others]
    lengths = np.linalg.norm(target[others], axis=1) * np.linalg.norm(source[others], axis=1)
    share = np.dot(
        rest, normal_parts(target[others], target[k]) * normal_parts(source[others], source[k])
    )
    assume(share > 1e-2 * np.dot(rest, lengths))
    # The fit about the primary axis is stationary: Σ wᵢ (cᵢ × aᵢ)·â = 0, to rounding.
    torque = np.dot(weights[others], np.cross(c[others], target[others]) @ axis)
    scale = np.dot(
        weights[others], np.linalg.norm(c[others], axis=1) * np.linalg.norm(target[others], axis=1)
    )
    assert abs(torque) <= 1e-14 * scale
    assert found.unique
    # Never a worse fit than scipy's where scipy matches its primary pair (to ~1e-13,
    # which leaves the others that much more room; where it misses the pair, as in the
    # test below, its fit of the others can look better).
    if _angle_between(expected.apply(source[k]), target[k]) < 1e-12:
        assert found.rssd <= rssd + 1e-12 * np.abs(source).max()
    # Within 1e-2 rad of antiparallel primary vectors scipy turns by a flip and a Taylor
    # series; there it is off by up to 1e-13, and for a primary pair antiparallel but for
    # a 1e-161 component (tests/core/test_alignment.py::test_scipy_misses_...) by 4.6e-3
    # rad. Elsewhere the two agree.
    if _angle_between(source[k], target[k]) < math.pi - 1e-2:
        assert geodesic_angle(found.quaternion, _scipy_q(expected)) <= AGREE
        assert found.rssd == pytest.approx(rssd, rel=1e-11, abs=10 * AGREE * np.abs(source).max())


def _angle_between(u: np.ndarray, v: np.ndarray) -> float:
    return float(np.arctan2(np.linalg.norm(np.cross(u, v)), np.dot(u, v)))


def test_scipy_misses_a_primary_pair_antiparallel_but_for_a_tiny_component() -> None:
    """Found by the test above: scipy 1.17's align_vectors leaves its infinitely weighted
    pair 4.6e-3 rad apart; ours matches it and fits the other pair exactly."""
    tiny = 7.277213915207444e-162
    target = np.array([[tiny, 0, -1.0], [0, -1.0, 0]])
    source = np.array([[tiny, 0, 1.0], [0, 1.0, 0]])
    found = align(target, source, _w(None, 2), primary=0)
    assert found.rssd == 0 and found.unique
    moved = Rotation.from_quat(found.quaternion, scalar_first=True).apply(source)
    assert np.abs(moved - target).max() <= 1e-16
    expected, _ = Rotation.align_vectors(target, source, [np.inf, 1.0])
    assert _angle_between(expected.apply(source[0]), target[0]) > 1e-3


@given(unit_vectors(3), unit_vectors(3), log_uniform(0.1, 10), log_uniform(0.1, 10))
def test_one_pair_is_the_shortest_arc_as_scipys(
    s: np.ndarray, t: np.ndarray, ls: float, lt: float
) -> None:
    found = align(t[None] * lt, s[None] * ls, _w(None, 1))
    expected, rssd = Rotation.align_vectors(t[None] * lt, s[None] * ls)
    # Near antiparallel scipy's flip and Taylor series are good to about 1e-13 (its
    # residual then 1e-14 where ours is of rounding size): compare away from there.
    if _angle_between(s, t) < math.pi - 1e-2:
        assert geodesic_angle(found.quaternion, _scipy_q(expected)) <= AGREE
        assert found.rssd == pytest.approx(rssd, rel=1e-12, abs=1e-14 * (ls + lt))
    assert found.rssd <= rssd * (1 + 1e-12) + 4e-16 * (ls + lt)
    assert not found.unique  # one pair leaves the turn about it free
    moved = Rotation.from_quat(found.quaternion, scalar_first=True).apply(s)
    assert np.linalg.norm(moved - t) <= 4e-16 * (1 + 1 / max(np.linalg.norm(s + t), 1e-300))


@pytest.mark.parametrize(
    "vector", [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [1.0, 2, 3], [-3.0, 1, 1e-9], [1.0, 1, 1]]
)
def test_antiparallel_vectors_turn_exactly_half_about_the_documented_axis(vector: list) -> None:
    t = np.array(vector)
    q = shortest_arc(-t, t)
    assert q[0] == 0.0  # exactly a half turn
    j = int(np.argmin(np.abs(t)))
    axis = np.cross(np.eye(3)[j], t)
    assert np.allclose(q[1:], axis / np.linalg.norm(axis), rtol=0, atol=2.3e-16)
    expected, _ = Rotation.align_vectors(t[None], -t[None])
    assert geodesic_angle(q, _scipy_q(expected)) <= AGREE


def test_a_quarter_turn_is_exact() -> None:
    q = shortest_arc(np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))
    assert q[0] == q[3] and q[1] == q[2] == 0
    q = align(
        np.array([[0, 1.0, 0], [-1.0, 0, 0]]), np.array([[1.0, 0, 0], [0, 1.0, 0]]), _w(None, 2)
    ).quaternion
    assert abs(q[0]) == abs(q[3]) and q[1] == q[2] == 0


def _condition(target: np.ndarray, source: np.ndarray) -> float:
    """s₁ / (s₂ + s₃): how much the rounding of the inputs can move the best rotation."""
    u, s, vh = np.linalg.svd(target.T @ source)
    return float(s[0] / (s[1] + np.sign(np.linalg.det(u) * np.linalg.det(vh)) * s[2]))


@given(unit_quaternions(), st.integers(3, 30), st.integers(0, 2**32 - 1))
def test_noiseless_vectors_give_back_the_rotation_to_1e_15(
    q: np.ndarray, n: int, seed: int
) -> None:
    """target = R source as float64 holds it (rounded): where the vectors spread enough
    that this rounding cannot move the best fit (s₁/(s₂ + s₃) <= 10), R comes back."""
    rng = np.random.default_rng(seed)
    source = rng.normal(size=(n, 3))
    target = Rotation.from_quat(q, scalar_first=True).apply(source)
    assume(0 < _condition(target, source) <= 10)
    found = align(target, source, _w(None, n))
    assert geodesic_angle(found.quaternion, q) <= 1e-15
    assert found.unique and found.rssd <= 1e-14 * math.sqrt(n) * np.abs(source).max()


ctx = mpmath.MPContext()
ctx.dps = 40


def _exact_optimum(target: np.ndarray, source: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The best rotation of the given floats, in 40 digits: the polar factor of B with the
    determinant correction, by mpmath's SVD."""
    big_b = ctx.matrix(3, 3)
    for a, b, weight in zip(target, source, w, strict=True):
        for i in range(3):
            for j in range(3):
                big_b[i, j] += ctx.mpf(float(weight)) * ctx.mpf(float(a[i])) * ctx.mpf(float(b[j]))
    u, _, vt = ctx.svd_r(big_b)
    r = u * vt
    if ctx.det(r) < 0:
        r = u * ctx.diag([1, 1, -1]) * vt
    return np.array([[float(r[i, j]) for j in range(3)] for i in range(3)])


@given(vector_sets(min_size=3))
def test_the_rotation_is_the_exact_optimum_to_rounding(data: tuple) -> None:
    """Against the exact best rotation of the same floats (mpmath), at any noise."""
    _, target, source, w = data
    weights = np.ones(len(target)) if w is None else w
    assume(_well_posed(target, source, w))
    found = align(target, source, _w(w, len(target)))
    exact = Rotation.from_matrix(_exact_optimum(target, source, weights))
    # B and the gradient carry float64 rounding, which moves the optimum by up to
    # ε s₁/(s₂ + s₃): the accuracy promised is that of the data's own conditioning.
    condition = _condition(target * weights[:, None], source)
    error = float(geodesic_angle(found.quaternion, exact.as_quat(scalar_first=True)))
    assert error <= 5e-16 * (1 + condition), f"{error:.3g} rad at condition {condition:.3g}"


def test_parallel_vectors_do_not_fix_the_rotation() -> None:
    axis = np.array([1.0, 2.0, 2.0]) / 3
    source = np.outer([1.0, -2.0, 3.0], axis)
    target = Rotation.from_rotvec([0.3, -0.2, 0.1]).apply(source)
    found = align(target, source, _w(None, 3))
    assert not found.unique
    assert (
        np.linalg.norm(
            Rotation.from_quat(found.quaternion, scalar_first=True).apply(source) - target
        )
        < 1e-14
    )
    with pytest.raises(InvalidValueError) as error:
        align(target, source, _w(None, 3), sensitivity=True)
    assert error.value.path == ("sensitivity",)


def test_extreme_scales_give_the_same_rotation() -> None:
    """Scaled by powers of two the inputs give the same bits (the scaling is exact, and
    undone exactly); scaled by 1e±200 the same rotation, to rounding."""
    rng = np.random.default_rng(5)
    source = rng.normal(size=(6, 3))
    target = Rotation.from_rotvec([0.4, 0.1, -1.0]).apply(source) + 1e-3 * rng.normal(size=(6, 3))
    base = align(target, source, _w(None, 6), sensitivity=True)
    assert base.sensitivity is not None
    for a_exp, b_exp, w_exp in [(-700, 700, 900), (700, 700, -900), (-1000, 0, 0)]:
        weights = np.full(6, 2.0**w_exp)
        found = align(
            np.ldexp(target, a_exp), np.ldexp(source, b_exp), _w(weights, 6), sensitivity=True
        )
        assert np.array_equal(found.quaternion, base.quaternion)
        assert found.rssd == np.ldexp(base.rssd, a_exp + w_exp // 2) or a_exp != b_exp
        assert np.array_equal(found.sensitivity, np.ldexp(base.sensitivity, -(a_exp + b_exp)))
    for scale in (1e-200, 1e200):
        found = align(target * scale, source * scale, _w(None, 6))
        assert geodesic_angle(found.quaternion, base.quaternion) <= 1e-15
        assert found.rssd == pytest.approx(base.rssd * scale, rel=1e-11)


def test_a_zero_vector_is_named() -> None:
    source = np.array([[1.0, 0, 0], [0, 0, 0]])
    with pytest.raises(InvalidValueError) as error:
        align(np.eye(3)[:2], source, _w(None, 2))
    assert error.value.path == ("source", 1)


def test_a_sensitivity_of_tiny_singular_values_is_finite() -> None:
    """ζ ∝ s₁³ would underflow at s ≈ 1e-120; the sensitivity (≈ 1e119) does not."""
    target = np.array([[1.0, 0, 0], [0, 1e-120, 0], [0, 0, 1e-120]])
    found = align(target, np.eye(3), _w(np.array([2.0**-900, 1, 1]), 3), sensitivity=True)
    assert found.sensitivity is not None and np.isfinite(found.sensitivity).all()
    assert found.sensitivity[0, 0] == pytest.approx(1e120 / 3, rel=1e-12)
