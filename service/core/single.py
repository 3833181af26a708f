"""One rotation at a time, in Python floats: the array functions' arithmetic, op for op.

A numpy call on a 3- or 4-element array costs about a microsecond whatever it
computes, so one rotation through the vectorised functions costs ~100 µs of
call overhead for ~1 µs of arithmetic. Each function here is the single-item
case of its array counterpart (named in its docstring), performing the same
IEEE operations in the same order: +, −, ×, ÷ and sqrt are correctly rounded
in Python floats and numpy alike, and the functions whose last bit depends on
numpy's own kernels (cos, sin, arctan2, hypot; the matrix product of
``apply``) are still called through numpy, on Python floats. The results are
therefore bit for bit those of the array path (``tests/test_single_path.py``
checks it on generated inputs), and so those of a batch holding the item.

Every function returns ``None`` where it declines: any input the array path
would reject (it then raises the located error), and inputs at extreme
scales (beyond ``SAFE_MAGNITUDE`` or below ``1 / SAFE_MAGNITUDE``), where the
array path's scaling by powers of two and its overflow handling matter. The
caller then takes the array path, so declining costs speed, never results.
(NaN compares false, so a NaN anywhere makes a guard decline.)
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .errors import InvalidValueError
from .euler import GIMBAL_LOCK_WINDOW, THIRD_ANGLE_ZERO_WINDOW, parse_sequence
from .operations import _SAFE_HIGH, _SAFE_LOW
from .rotation import (
    _LONG_ROTATION_VECTOR,
    _VELTKAMP,
    MIN_NORM,
    ORTHOGONALITY_TOLERANCE,
    RADIANS_PER_DEGREE,
)

Quaternion = tuple[float, float, float, float]
Vector = tuple[float, float, float]
Matrix = tuple[Vector, Vector, Vector]

#: Components beyond this magnitude (or non-zero below its inverse) go to the array path.
SAFE_MAGNITUDE = 1e150

_cos, _sin, _arctan2, _hypot = np.cos, np.sin, np.arctan2, np.hypot
_AXES = "xyz"


def _in_range(values: Sequence[float]) -> bool:
    """Finite, and neither so large nor so small that scaling matters."""
    for value in values:
        size = abs(value)
        if not size <= SAFE_MAGNITUDE or (0.0 < size < 1.0 / SAFE_MAGNITUDE):
            return False
    return True


def _norm(values: Sequence[float]) -> float:
    """quaternion.vector_norm: chained hypot."""
    result = float(_hypot(values[0], values[1]))
    for value in values[2:]:
        result = float(_hypot(result, value))
    return result


def _normalized(values: Sequence[float]) -> list[float] | None:
    """rotation.normalized of one row; None where its norm is below MIN_NORM."""
    largest = max(abs(value) for value in values)
    divisor = largest if largest > 0 else 1.0
    scaled = [value / divisor for value in values]
    scaled_size = _norm(scaled)
    if scaled_size * largest < MIN_NORM:
        return None
    return [value / scaled_size for value in scaled]


# --- into unit quaternions ------------------------------------------------------------


def quaternion_from_wxyz(q: Sequence[float]) -> Quaternion | None:
    """rotation.quaternion_from_wxyz."""
    if len(q) != 4 or not _in_range(q):
        return None
    unit = _normalized(q)
    return None if unit is None else (unit[0], unit[1], unit[2], unit[3])


def quaternion_from_xyzw(q: Sequence[float]) -> Quaternion | None:
    """rotation.quaternion_from_xyzw."""
    if len(q) != 4:
        return None
    return quaternion_from_wxyz((q[3], q[0], q[1], q[2]))


def quaternion_from_axis_angle(
    axis: Sequence[float], angle: float, *, degrees: bool = False
) -> Quaternion | None:
    """rotation.quaternion_from_axis_angle of one axis and one angle."""
    if len(axis) != 3 or not _in_range(axis) or not math.isfinite(angle):
        return None
    unit = _normalized(axis)
    if unit is None:
        return None
    half = angle * (RADIANS_PER_DEGREE if degrees else 1.0) / 2
    s = float(_sin(half))
    return (float(_cos(half)), s * unit[0], s * unit[1], s * unit[2])


def _sinc(x: float) -> float:
    """quaternion.sinc."""
    if abs(x) < 1e-4:
        x2 = x * x
        return 1.0 - x2 / 6.0 + x2 * x2 / 120.0
    return float(_sin(x)) / x


def _two_sum(a: float, b: float) -> tuple[float, float]:
    s = a + b
    b_virtual = s - a
    return s, (a - (s - b_virtual)) + (b - b_virtual)


def _two_square(a: float) -> tuple[float, float]:
    p = a * a
    c = _VELTKAMP * a
    high = c - (c - a)
    low = a - high
    return p, ((high * high - p) + 2 * high * low) + low * low


def quaternion_from_rotation_vector(
    vector: Sequence[float], *, degrees: bool = False
) -> Quaternion | None:
    """rotation.quaternion_from_rotation_vector, the double-double length included."""
    if len(vector) != 3 or not _in_range(vector):
        return None
    factor = RADIANS_PER_DEGREE if degrees else 1.0
    r = [value * factor for value in vector]
    half = _norm(r) / 2
    if half <= _LONG_ROTATION_VECTOR / 2:
        k = 0.5 * _sinc(half)
        return (float(_cos(half)), k * r[0], k * r[1], k * r[2])
    # rotation._half_length_double_double of one row.
    largest = max(abs(value) for value in r)
    exponent = math.frexp(largest if largest > 0 else 1.0)[1]
    scaled = [math.ldexp(value, -exponent) for value in r]
    total, total_low = _two_square(scaled[0])
    for value in scaled[1:]:
        square, square_low = _two_square(value)
        total, carry = _two_sum(total, square)
        total_low = total_low + square_low + carry
    high = math.sqrt(total)
    high_squared, high_squared_low = _two_square(high)
    safe = high if high > 0 else 1.0
    low = ((total - high_squared) - high_squared_low + total_low) / (2 * safe)
    half_high = math.ldexp(high, exponent - 1)
    half_low = math.ldexp(low, exponent - 1)
    cos_high, sin_high = float(_cos(half_high)), float(_sin(half_high))
    cos_low, sin_low = float(_cos(half_low)), float(_sin(half_low))
    w = cos_high * cos_low - sin_high * sin_low
    s = sin_high * cos_low + cos_high * sin_low
    return (w, s * (scaled[0] / safe), s * (scaled[1] / safe), s * (scaled[2] / safe))


def multiply(p: Sequence[float], q: Sequence[float]) -> Quaternion:
    """quaternion.multiply: the Hamilton product p q."""
    p0, p1, p2, p3 = p
    q0, q1, q2, q3 = q
    return (
        p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3,
        p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
        p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1,
        p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0,
    )


def quaternion_from_euler(
    sequence: str, angles: Sequence[float], *, intrinsic: bool, degrees: bool = False
) -> Quaternion | None:
    """euler.quaternion_from_euler of one list of angles."""
    try:
        seq = parse_sequence(sequence)
    except InvalidValueError:
        return None
    if len(angles) != len(seq) or not all(math.isfinite(a) for a in angles):
        return None
    if degrees:
        angles = [a * (np.pi / 180.0) for a in angles]
    turns: list[Quaternion] = []
    for letter, angle in zip(seq, angles, strict=True):
        half = angle / 2
        parts = [float(_cos(half)), 0.0, 0.0, 0.0]
        parts[1 + _AXES.index(letter)] = float(_sin(half))
        turns.append((parts[0], parts[1], parts[2], parts[3]))
    if not intrinsic:
        turns.reverse()
    q = turns[0]
    for turn in turns[1:]:
        q = multiply(q, turn)
    return q


def quaternion_from_matrix(
    m: Sequence[Sequence[float]], *, orthonormalize: bool = False, passive: bool = False
) -> Quaternion | None:
    """rotation.quaternion_from_matrix of one 3×3 matrix (rows).

    The Gram matrix, the SVD and U Vᵀ are numpy's (LAPACK and BLAS, on arrays
    laid out as the array path lays them out); the rest is Python floats.
    """
    if len(m) != 3 or any(len(row) != 3 for row in m):
        return None
    values = [value for row in m for value in row]
    if not _in_range(values):
        return None
    # rotation.nearest_rotation
    scale = max(abs(value) for value in values)
    divisor = scale if scale > 0 else 1.0
    u00, u01, u02, u10, u11, u12, u20, u21, u22 = (value / divisor for value in values)
    det = (
        u00 * (u11 * u22 - u12 * u21)
        - u01 * (u10 * u22 - u12 * u20)
        + u02 * (u10 * u21 - u11 * u20)
    )
    if not det > 0:
        return None
    if not orthonormalize:
        matrix = np.array(m, dtype=np.float64)
        gram = np.swapaxes(matrix, -1, -2) @ matrix
        if float(np.max(np.abs(gram - np.eye(3)))) > ORTHOGONALITY_TOLERANCE:
            return None
    unit = np.array(((u00, u01, u02), (u10, u11, u12), (u20, u21, u22)))
    u, _, vt = np.linalg.svd(unit)
    r = u @ vt
    rows: list[list[float]] = (r.T if passive else r).tolist()
    return _quaternion_from_rotation_matrix(rows)


def _quaternion_from_rotation_matrix(r: list[list[float]]) -> Quaternion:
    """rotation.quaternion_from_rotation_matrix: Shepperd's method in Markley's form."""
    (r11, r12, r13), (r21, r22, r23), (r31, r32, r33) = r
    trace = r11 + r22 + r33
    candidates = (
        (1 + trace, r32 - r23, r13 - r31, r21 - r12),
        (r32 - r23, 1 + 2 * r11 - trace, r12 + r21, r13 + r31),
        (r13 - r31, r12 + r21, 1 + 2 * r22 - trace, r23 + r32),
        (r21 - r12, r13 + r31, r23 + r32, 1 + 2 * r33 - trace),
    )
    keys = (trace, r11, r22, r33)
    best = 0
    for index in (1, 2, 3):  # np.argmax: the first of equal maxima
        if keys[index] > keys[best]:
            best = index
    chosen = candidates[best]
    size = _norm(chosen)
    return (chosen[0] / size, chosen[1] / size, chosen[2] / size, chosen[3] / size)


# --- out of unit quaternions ----------------------------------------------------------


def canonical(q: Quaternion) -> Quaternion:
    """rotation.canonical."""
    w, x, y, z = q
    leading = w if w != 0 else (x if x != 0 else (y if y != 0 else z))
    if leading < 0:
        w, x, y, z = -w, -x, -y, -z
    return (w + 0.0, x + 0.0, y + 0.0, z + 0.0)


def matrix_from_quaternion(q: Quaternion) -> Matrix:
    """rotation.matrix_from_quaternion, active (the passive matrix is its transpose)."""
    w, x, y, z = q
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    return (
        (1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)),
        (2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)),
        (2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)),
    )


def transpose(m: Matrix) -> Matrix:
    return (
        (m[0][0], m[1][0], m[2][0]),
        (m[0][1], m[1][1], m[2][1]),
        (m[0][2], m[1][2], m[2][2]),
    )


def axis_angle_from_quaternion(q: Quaternion) -> tuple[Vector, float]:
    """rotation.axis_angle_from_quaternion."""
    w, x, y, z = canonical(q)
    v_size = _norm((x, y, z))
    angle = 2 * float(_arctan2(v_size, w))
    if v_size > 0:
        return (x / v_size + 0.0, y / v_size + 0.0, z / v_size + 0.0), angle
    return (1.0, 0.0, 0.0), angle


def _wrap(angle: float) -> float:
    """euler._wrap: into (−π, π]."""
    wrapped = angle - 2 * np.pi if angle > np.pi else angle
    return wrapped + 2 * np.pi if wrapped <= -np.pi else wrapped


def euler_from_quaternion(q: Quaternion, sequence: str, *, intrinsic: bool) -> tuple[Vector, bool]:
    """euler.euler_from_quaternion (raises InvalidValueError for a bad sequence, as it does)."""
    seq = parse_sequence(sequence, for_output=True)
    ext = seq if not intrinsic else seq[::-1]
    i, j, k = (_AXES.index(letter) for letter in ext)
    proper = i == k
    if proper:
        k = 3 - i - j
    sign = (i - j) * (j - k) * (k - i) // 2
    w = q[0]
    qi, qj, qk = q[1 + i], q[1 + j], q[1 + k] * sign
    if proper:
        a, b, c, d = w, qi, qj, qk
    else:
        a, b, c, d = w - qj, qi + qk, qj + w, qk - qi
    middle = 2 * float(_arctan2(float(_hypot(c, d)), float(_hypot(a, b))))
    half_sum = float(_arctan2(b, a))
    half_difference = float(_arctan2(d, c))
    if not proper:
        middle = middle - np.pi / 2
        singular_low, singular_high = -np.pi / 2, np.pi / 2
    else:
        singular_low, singular_high = 0.0, np.pi
    distance_low = abs(middle - singular_low)
    distance_high = abs(middle - singular_high)
    gimbal_lock = min(distance_low, distance_high) <= GIMBAL_LOCK_WINDOW
    at_low = distance_low <= THIRD_ANGLE_ZERO_WINDOW
    at_high = distance_high <= THIRD_ANGLE_ZERO_WINDOW
    ext_first = half_sum - half_difference
    ext_last = half_sum + half_difference
    if intrinsic:
        ext_last = 2 * half_sum if at_low else (2 * half_difference if at_high else ext_last)
        ext_first = 0.0 if at_low or at_high else ext_first
    else:
        ext_first = 2 * half_sum if at_low else (-2 * half_difference if at_high else ext_first)
        ext_last = 0.0 if at_low or at_high else ext_last
    if not proper:
        ext_last = sign * ext_last
    first, last = (ext_last, ext_first) if intrinsic else (ext_first, ext_last)
    return (_wrap(first) + 0.0, middle + 0.0, _wrap(last) + 0.0), gimbal_lock


# --- operations -----------------------------------------------------------------------


def inverse(q: Quaternion) -> Quaternion:
    """operations.inverse: the conjugate."""
    return (q[0] * 1.0, q[1] * -1.0, q[2] * -1.0, q[3] * -1.0)


def power(q: Quaternion, exponent: float) -> Quaternion | None:
    """operations.power; None where exponent × angle is not finite."""
    w, x, y, z = canonical(q)
    v_size = _norm((x, y, z))
    scaled = exponent * float(_arctan2(v_size, w))
    if not math.isfinite(scaled):
        return None
    s = float(_sin(scaled))
    if v_size > 0:
        return (float(_cos(scaled)), s * (x / v_size), s * (y / v_size), s * (z / v_size))
    return (float(_cos(scaled)), s * 0.0, s * 0.0, s * 0.0)


def apply(q: Quaternion, vector: Sequence[float], *, passive: bool = False) -> list[float] | None:
    """operations.apply of one rotation to one vector; None at extreme scales.

    The 3×3 product itself is numpy's (a BLAS call whose summation order,
    FMA or not, is the library's), on arrays laid out as the array path lays
    them out, so that it rounds the same.
    """
    if len(vector) != 3 or not all(math.isfinite(value) for value in vector):
        return None
    largest = max(abs(value) for value in vector)
    if largest > _SAFE_HIGH or 0 < largest < _SAFE_LOW:
        return None
    r = np.array(matrix_from_quaternion(q))
    if passive:
        r = r.T
    rotated: list[float] = (np.array(vector, dtype=np.float64) @ r.T).tolist()
    return rotated
