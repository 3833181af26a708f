"""Quaternion algebra on general (not necessarily unit) quaternions.

Layout: a quaternion is the last axis of an array, ``(..., 4)``, scalar first:
``[w, x, y, z]`` stands for ``w + x i + y j + z k`` (Hamilton's convention,
i² = j² = k² = ijk = −1). Leading axes are batch axes and broadcast as numpy does.

The definitions follow Ivanova, "Quaternions and Rotation Sequences" (after
Kuipers): write q = |q| (cos θ + u sin θ) with θ in [0, π] and u a unit vector;
then q^ρ = |q|^ρ (cos ρθ + u sin ρθ), e^q = e^{q0} (cos |v| + u sin |v|) and
ln q = ln |q| + u θ. Where the vector part is 0 and u is needed (ln of a
negative real) u = (1, 0, 0).

Numerics: norms are chained ``hypot`` calls, so quaternions near 1e-300 or
1e300 neither underflow nor overflow; θ is ``atan2(|v|, w)``, accurate at
every angle (``arccos(w/|q|)`` loses half the digits near 0 and π); the ratio
sin(ρθ)/sin θ is evaluated so it stays exact as |v| → 0.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .arrays import FloatArray
from .errors import InvalidValueError
from .kernels import ARRAYS, kernel
from .unit import norm_of

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def add(p: FloatArray, q: FloatArray) -> FloatArray:
    """p + q, component-wise."""
    return np.add(p, q)


def total(terms: FloatArray) -> FloatArray:
    """The sum of ``terms`` ``(n, ..., 4)`` over the first axis.

    Where a partial sum overflows but the terms are finite, the sum is taken
    again on the terms scaled down by a power of two (exact) and scaled back,
    so (1e308) + (1e308) + (−1e308) is 1e308, not infinity.
    """
    terms = np.asarray(terms)
    with np.errstate(over="ignore", invalid="ignore"):
        result = np.sum(terms, axis=0)
        if np.isfinite(result).all():
            return np.asarray(result)
        shift = int(np.ceil(np.log2(terms.shape[0]))) + 1
        return np.asarray(np.ldexp(np.sum(np.ldexp(terms, -shift), axis=0), shift))


def _split_scale(q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(m, e) with q = m · 2**e and the largest |component| of m in [0.5, 1) (m = 0 for 0)."""
    exponent = np.frexp(np.max(np.abs(q), axis=-1))[1].astype(np.int64)
    return np.ldexp(q, -exponent[..., None]), exponent


def product(factors: FloatArray) -> FloatArray:
    """The Hamilton product ``factors[0] factors[1] ⋯`` in written order.

    ``factors`` is ``(n, ..., 4)``. Reduced pairwise (O(log n) numpy calls,
    rounding growth logarithmic in n), each partial product carried as a
    mantissa quaternion and a power of two, so no partial product overflows
    or underflows unless the whole product does (1e200 · 1e200 · 1e-200).
    """
    mantissa, exponent = _split_scale(np.asarray(factors))
    while mantissa.shape[0] > 1:
        odd = mantissa.shape[0] % 2
        even = mantissa.shape[0] - odd
        paired, shift = _split_scale(multiply(mantissa[0:even:2], mantissa[1::2]))
        paired_exponent = exponent[0:even:2] + exponent[1::2] + shift
        if odd:
            paired = np.concatenate((paired, mantissa[-1:]), axis=0)
            paired_exponent = np.concatenate((paired_exponent, exponent[-1:]), axis=0)
        mantissa, exponent = paired, paired_exponent
    # Beyond ±2200 the result is infinite or 0 anyway; the clip keeps ldexp's int in range.
    with np.errstate(over="ignore", under="ignore"):
        return np.asarray(np.ldexp(mantissa[0], np.clip(exponent[0], -2200, 2200)[..., None]))


def jpl_product(factors: FloatArray) -> FloatArray:
    """The JPL product ``factors[0] ⊗ factors[1] ⊗ ⋯`` in written order, the same
    components read as Hamilton's (scalar first here): ij = −k, so p ⊗ q is the
    Hamilton product q p (Breckenridge 1979; Trawny and Roumeliotis 2005, eq. 8)."""
    return product(np.asarray(factors)[::-1])


def hamilton(xp: Any, p: tuple[Any, ...], q: tuple[Any, ...]) -> tuple[Any, ...]:
    """The Hamilton product p q = p0 q0 − p·q + p0 q + q0 p + p × q, by components."""
    p0, p1, p2, p3 = p
    q0, q1, q2, q3 = q
    return (
        p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3,
        p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
        p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1,
        p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0,
    )


#: p q of arrays ``(..., 4)`` (broadcasting); ``multiply.one`` of two 4-tuples.
multiply = kernel((4,), (4,), out=(4,))(hamilton)


def conjugate(q: FloatArray) -> FloatArray:
    """q* = q0 − q."""
    return np.asarray(q) * np.array([1.0, -1.0, -1.0, -1.0], dtype=np.float64)


def vector_norm(v: FloatArray) -> FloatArray:
    """|v| of the last axis (length 3 or 4) by chained hypot: no overflow, no underflow."""
    v = np.asarray(v)
    return np.asarray(norm_of(ARRAYS, tuple(v[..., k] for k in range(v.shape[-1]))))


def _magnitude(q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(L, s) with |q| = L·s: L the largest |component|, s = |q/L| in [1, 2].

    Kept apart, the two never overflow or underflow for finite q, even where
    |q| itself is beyond float64 (|q| = 2e308 for q = (1e308, 1e308, 1e308, 1e308)).
    """
    q = np.asarray(q)
    largest = np.max(np.abs(q), axis=-1)
    scaled = q / np.where(largest > 0, largest, 1.0)[..., None]
    return largest, vector_norm(scaled)


def norm(q: FloatArray) -> FloatArray:
    """|q| = sqrt(q* q), computed without squaring; infinite only if |q| exceeds float64."""
    largest, scaled_size = _magnitude(q)
    with np.errstate(over="ignore"):
        return np.asarray(largest * scaled_size)


def _require_nonzero(size: FloatArray, operation: str) -> None:
    zero = size == 0
    if np.any(zero):
        index = int(np.argmax(np.ravel(zero)))
        path = tuple(int(i) for i in np.unravel_index(index, np.shape(size)))
        raise InvalidValueError(f"the zero quaternion has no {operation}", path)


def inverse(q: FloatArray) -> FloatArray:
    """q⁻¹ = q* / |q|², as ((q*/L)/s²)/L with |q| = L·s, so |q|² is never formed."""
    q = np.asarray(q)
    largest, scaled_size = _magnitude(q)
    _require_nonzero(largest, "inverse")
    safe = np.where(largest > 0, largest, 1.0)[..., None]
    return np.asarray(conjugate(q) / safe / (scaled_size * scaled_size)[..., None] / safe)


def _polar(q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(L, s, θ, u) with q = L·s (cos θ + u sin θ), θ = atan2(|v|, w) in [0, π].

    Read off q/L, so that nothing overflows; where v = 0, u = (1, 0, 0).
    """
    q = np.asarray(q)
    largest = np.max(np.abs(q), axis=-1)
    scaled = q / np.where(largest > 0, largest, 1.0)[..., None]
    w, v = scaled[..., 0], scaled[..., 1:]
    v_size = vector_norm(v)
    theta = np.arctan2(v_size, w)
    safe = np.where(v_size > 0, v_size, 1.0)
    u = np.where((v_size > 0)[..., None], v / safe[..., None], np.array([1.0, 0.0, 0.0]))
    return largest, vector_norm(scaled), theta, u


def exp(q: FloatArray) -> FloatArray:
    """e^q = e^{q0} (cos |v| + u sin |v|)."""
    q = np.asarray(q)
    v = q[..., 1:]
    angle = vector_norm(v)
    scale = np.exp(q[..., 0])
    return np.concatenate(
        (
            (scale * np.cos(angle))[..., None],
            (scale * sinc(ARRAYS, angle))[..., None] * v,
        ),
        axis=-1,
    )


def log(q: FloatArray) -> FloatArray:
    """ln q = ln |q| + u θ, θ = atan2(|v|, q0) in [0, π]; u = (1, 0, 0) where v = 0."""
    largest, scaled_size, theta, u = _polar(q)
    _require_nonzero(largest, "logarithm")
    log_size = np.log(np.where(largest > 0, largest, 1.0)) + np.log(scaled_size)
    return np.concatenate((log_size[..., None], theta[..., None] * u), axis=-1)


def power(q: FloatArray, exponent: FloatArray | float) -> FloatArray:
    """q^ρ = |q|^ρ (cos ρθ + u sin ρθ), with 0^0 = 1 and q^0 = 1 for every q.

    The zero quaternion to a negative power raises :class:`InvalidValueError`.
    """
    q = np.asarray(q)
    rho = np.asarray(exponent, dtype=np.float64)
    largest, scaled_size, theta, u = _polar(q)
    largest, rho_b = np.broadcast_arrays(largest, rho)
    bad = (largest == 0) & (rho_b < 0)
    if np.any(bad):
        index = int(np.argmax(np.ravel(bad)))
        path = tuple(int(i) for i in np.unravel_index(index, bad.shape))
        raise InvalidValueError("the zero quaternion has no negative power", path)
    with np.errstate(divide="ignore", over="ignore"):
        # |q|^ρ = L^ρ s^ρ: each factor is in range wherever the result is.
        # (0**0 is 1 in numpy, as the contract wants; 0**positive is 0.)
        # numpy picks its power loop by shape and strides (0-d, broadcast and
        # contiguous inputs can differ by an ulp); flat contiguous operands make
        # a single give the same bits as a batch holding it.
        shape = largest.shape
        rho_flat = _flat(rho_b, shape)
        magnitude = (
            np.power(_flat(largest, shape), rho_flat)
            * np.power(_flat(scaled_size, shape), rho_flat)
        ).reshape(shape)
    angle = rho_b * theta
    result = np.concatenate(
        (
            (magnitude * np.cos(angle))[..., None],
            (magnitude * np.sin(angle))[..., None] * u,
        ),
        axis=-1,
    )
    # An exponent of exactly 0 (−0.0 too) gives 1, whatever q is.
    return np.where((rho_b == 0)[..., None], IDENTITY, result)


def _flat(values: FloatArray, shape: tuple[int, ...]) -> FloatArray:
    return np.ascontiguousarray(np.broadcast_to(values, shape), dtype=np.float64).reshape(-1)


def sinc(xp: Any, x: Any) -> Any:
    """sin(x)/x, with the Taylor series 1 − x²/6 + x⁴/120 below |x| = 1e-4.

    There the series' first omitted term (x⁶/5040 < 2e-28) is far below one ulp,
    and the 0/0 at x = 0 never arises. (``np.sinc`` is sin(πx)/(πx) and rounds
    x/π·π, so it is not used.)
    """
    small = xp.abs(x) < 1e-4
    x2 = x * x
    safe = xp.where(small, 1.0, x)
    return xp.where(small, 1.0 - x2 / 6.0 + x2 * x2 / 120.0, xp.sin(safe) / safe)
