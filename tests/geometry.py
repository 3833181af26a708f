"""Test-side geometry, written independently of ``service.core``.

Everything here is plain numpy (or scipy, the oracle): the tests must be able
to catch a wrong convention in the core, so none of these helpers calls it.

Quaternions are ``(..., 4)`` arrays, scalar first ``[w, x, y, z]``, like the core's.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

FloatArray = NDArray[np.float64]

EPS = float(np.finfo(np.float64).eps)
#: Default tolerance for "the same rotation": a few hundred ulps of an angle of order 1.
ANGLE_TOL = 1e-13
#: The contract's promise for Euler output near gimbal lock.
EULER_REPRODUCE_TOL = 1e-12


def hamilton(p: ArrayLike, q: ArrayLike) -> FloatArray:
    """Hamilton product p q = p0 q0 − p·q + p0 q + q0 p + p × q (vector form)."""
    p = np.asarray(p, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    p0, pv = p[..., 0], p[..., 1:]
    q0, qv = q[..., 0], q[..., 1:]
    w = p0 * q0 - np.sum(pv * qv, axis=-1)
    v = p0[..., None] * qv + q0[..., None] * pv + np.cross(pv, qv)
    return np.concatenate((w[..., None], v), axis=-1)


def conj(q: ArrayLike) -> FloatArray:
    q = np.asarray(q, dtype=np.float64)
    return np.concatenate((q[..., :1], -q[..., 1:]), axis=-1)


def geodesic_angle(p: ArrayLike, q: ArrayLike) -> FloatArray:
    """Angle (in [0, π]) of the rotation taking p to q: 2 atan2(|vec r|, |w r|), r = p* q.

    Stable at every angle (an arccos of a dot product has a ~1e-8 floor near 0),
    blind to the sign of either quaternion and to their norms.
    """
    r = hamilton(conj(p), q)
    return np.asarray(2.0 * np.arctan2(np.linalg.norm(r[..., 1:], axis=-1), np.abs(r[..., 0])))


def assert_same_rotation(p: ArrayLike, q: ArrayLike, tol: float = ANGLE_TOL) -> None:
    angle = geodesic_angle(p, q)
    worst = float(np.max(angle))
    assert worst <= tol, f"rotations differ by {worst:.3g} rad (tolerance {tol:.3g}):\n{p}\n{q}"


def assert_equal_up_to_sign(p: ArrayLike, q: ArrayLike, atol: float) -> None:
    """p == ±q component-wise (one sign per quaternion), within ``atol``."""
    p = np.asarray(p, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    sign = np.where(np.sum(p * q, axis=-1) < 0, -1.0, 1.0)[..., None]
    np.testing.assert_allclose(p, sign * q, rtol=0, atol=atol)


def is_canonical(q: ArrayLike) -> NDArray[np.bool_]:
    """w > 0, or w = 0 and the first non-zero of x, y, z positive."""
    q = np.asarray(q, dtype=np.float64)
    w, x, y, z = np.moveaxis(q, -1, 0)
    leading = np.where(x != 0, x, np.where(y != 0, y, z))
    return np.asarray((w > 0) | ((w == 0) & (leading > 0)))


def unit(v: ArrayLike) -> FloatArray:
    v = np.asarray(v, dtype=np.float64)
    return np.asarray(v / np.linalg.norm(v, axis=-1, keepdims=True))


def quaternion_of(axis: ArrayLike, angle: ArrayLike) -> FloatArray:
    """cos(θ/2) + u sin(θ/2) for a unit axis u."""
    half = np.asarray(angle, dtype=np.float64) / 2
    return np.concatenate(
        (np.cos(half)[..., None], np.sin(half)[..., None] * np.asarray(axis)), axis=-1
    )


def rodrigues(axis: ArrayLike, angle: float, v: ArrayLike) -> FloatArray:
    """v rotated by ``angle`` about the unit ``axis`` (right hand), Rodrigues' formula."""
    k = np.asarray(axis, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    c, s = math.cos(angle), math.sin(angle)
    return np.asarray(v * c + np.cross(k, v) * s + k * np.dot(k, v) * (1 - c))


def elementary_matrix(letter: str, angle: float) -> FloatArray:
    """The active matrix of a right-handed turn by ``angle`` about the axis ``letter``."""
    c, s = math.cos(angle), math.sin(angle)
    if letter == "x":
        rows = [[1, 0, 0], [0, c, -s], [0, s, c]]
    elif letter == "y":
        rows = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    elif letter == "z":
        rows = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    else:
        raise AssertionError(letter)
    return np.array(rows, dtype=np.float64)


def angle_difference(a: ArrayLike, b: ArrayLike) -> FloatArray:
    """|a − b| modulo 2π, in [0, π]."""
    d = np.remainder(np.asarray(a, dtype=np.float64) - np.asarray(b) + np.pi, 2 * np.pi) - np.pi
    return np.asarray(np.abs(d))


# --- scipy, the oracle ---------------------------------------------------------


def to_scipy(q: ArrayLike) -> Rotation:
    return Rotation.from_quat(np.asarray(q, dtype=np.float64), scalar_first=True)


def from_scipy(r: Rotation) -> FloatArray:
    return np.asarray(r.as_quat(canonical=False, scalar_first=True))


def scipy_sequence(sequence: str, intrinsic: bool) -> str:
    """scipy spells intrinsic sequences in upper case, extrinsic in lower case."""
    return sequence.upper() if intrinsic else sequence.lower()
