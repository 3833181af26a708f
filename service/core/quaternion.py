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

import numpy as np

from .arrays import FloatArray
from .errors import InvalidValueError

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def add(p: FloatArray, q: FloatArray) -> FloatArray:
    """p + q, component-wise."""
    return np.add(p, q)


def multiply(p: FloatArray, q: FloatArray) -> FloatArray:
    """The Hamilton product p q = p0 q0 − p·q + p0 q + q0 p + p × q.

    Written out per component: ``np.cross`` costs more than the whole product
    for small arrays.
    """
    p0, p1, p2, p3 = np.moveaxis(np.asarray(p), -1, 0)
    q0, q1, q2, q3 = np.moveaxis(np.asarray(q), -1, 0)
    return np.stack(
        (
            p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3,
            p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
            p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1,
            p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0,
        ),
        axis=-1,
    )


def conjugate(q: FloatArray) -> FloatArray:
    """q* = q0 − q."""
    return np.asarray(q) * np.array([1.0, -1.0, -1.0, -1.0], dtype=np.float64)


def vector_norm(v: FloatArray) -> FloatArray:
    """|v| of the last axis (length 3 or 4) by chained hypot: no overflow, no underflow."""
    v = np.asarray(v)
    result = np.hypot(v[..., 0], v[..., 1])
    for k in range(2, v.shape[-1]):
        result = np.hypot(result, v[..., k])
    return result


def norm(q: FloatArray) -> FloatArray:
    """|q| = sqrt(q* q), computed without squaring (see :func:`vector_norm`)."""
    return vector_norm(q)


def _require_nonzero(size: FloatArray, operation: str) -> None:
    zero = size == 0
    if np.any(zero):
        index = int(np.argmax(np.ravel(zero)))
        path = tuple(int(i) for i in np.unravel_index(index, np.shape(size)))
        raise InvalidValueError(f"the zero quaternion has no {operation}", path)


def inverse(q: FloatArray) -> FloatArray:
    """q⁻¹ = q* / |q|², as (q*/|q|)/|q| so that |q|² never under- or overflows."""
    q = np.asarray(q)
    size = norm(q)
    _require_nonzero(size, "inverse")
    return conjugate(q) / size[..., None] / size[..., None]


def _polar(q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(|q|, |v|, θ, u) with q = |q| (cos θ + u sin θ), θ = atan2(|v|, w) in [0, π].

    Where v = 0, u = (1, 0, 0).
    """
    q = np.asarray(q)
    w, v = q[..., 0], q[..., 1:]
    size = norm(q)
    v_size = vector_norm(v)
    theta = np.arctan2(v_size, w)
    safe = np.where(v_size > 0, v_size, 1.0)
    u = np.where((v_size > 0)[..., None], v / safe[..., None], np.array([1.0, 0.0, 0.0]))
    return size, v_size, theta, u


def exp(q: FloatArray) -> FloatArray:
    """e^q = e^{q0} (cos |v| + u sin |v|)."""
    q = np.asarray(q)
    v = q[..., 1:]
    angle = vector_norm(v)
    scale = np.exp(q[..., 0])
    return np.concatenate(
        (
            (scale * np.cos(angle))[..., None],
            (scale * sinc(angle))[..., None] * v,
        ),
        axis=-1,
    )


def log(q: FloatArray) -> FloatArray:
    """ln q = ln |q| + u θ, θ = atan2(|v|, q0) in [0, π]; u = (1, 0, 0) where v = 0."""
    size, _, theta, u = _polar(q)
    _require_nonzero(size, "logarithm")
    return np.concatenate((np.log(size)[..., None], theta[..., None] * u), axis=-1)


def power(q: FloatArray, exponent: FloatArray | float) -> FloatArray:
    """q^ρ = |q|^ρ (cos ρθ + u sin ρθ), with 0^0 = 1 and q^0 = 1 for every q.

    The zero quaternion to a negative power raises :class:`InvalidValueError`.
    """
    q = np.asarray(q)
    rho = np.asarray(exponent, dtype=np.float64)
    size, _, theta, u = _polar(q)
    size, rho_b = np.broadcast_arrays(size, rho)
    bad = (size == 0) & (rho_b < 0)
    if np.any(bad):
        index = int(np.argmax(np.ravel(bad)))
        path = tuple(int(i) for i in np.unravel_index(index, bad.shape))
        raise InvalidValueError("the zero quaternion has no negative power", path)
    with np.errstate(divide="ignore"):
        # 0**0 is 1 in numpy, as the contract wants; 0**positive is 0.
        magnitude = np.power(size, rho_b)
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


def sinc(x: FloatArray) -> FloatArray:
    """sin(x)/x, with the Taylor series 1 − x²/6 + x⁴/120 below |x| = 1e-4.

    There the series' first omitted term (x⁶/5040 < 2e-28) is far below one ulp,
    and the 0/0 at x = 0 never arises. (``np.sinc`` is sin(πx)/(πx) and rounds
    x/π·π, so it is not used.)
    """
    x = np.asarray(x, dtype=np.float64)
    small = np.abs(x) < 1e-4
    x2 = x * x
    safe = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x2 / 6.0 + x2 * x2 / 120.0, np.sin(safe) / safe)
