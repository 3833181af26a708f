"""Rotations as unit quaternions, and the conversions to and from them.

Every rotation is held as a unit quaternion ``(..., 4)``, scalar first
(``[w, x, y, z]``, Hamilton), the rotation of angle ``θ`` about the unit axis
``u`` being ``q = cos(θ/2) + u sin(θ/2)``. It acts on vectors actively:
``v' = q v q*`` (Theorem 1 of the seed paper: a rotation of v by θ about u,
right-handed).

Matrices are active by default (``v' = R v``); ``passive=True`` reads and writes
the frame-transformation matrix instead, the transpose. A matrix is accepted
when it is a rotation to 1e-6 (``max |MᵀM − I|``) or when the caller asks for
``orthonormalize``; either way it stands for its nearest rotation, the
orthogonal polar factor, found by SVD. A determinant ``<= 0`` is never a rotation.

Output quaternions are canonical: w > 0, or w = 0 and the first non-zero of
x, y, z positive. Output axis-angle has the angle in [0, π] and, for the
identity, the axis (1, 0, 0).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .arrays import FloatArray, checked_array, non_negative_zero
from .errors import InvalidValueError
from .quaternion import sinc, vector_norm

#: Below this norm a quaternion or an axis has no direction to speak of.
MIN_NORM = 1e-12
#: Largest ``max |MᵀM − I|`` of a matrix taken as a rotation without ``orthonormalize``.
ORTHOGONALITY_TOLERANCE = 1e-6
RADIANS_PER_DEGREE = np.pi / 180.0  # x * (π/180): 180° lands one ulp below π
DEGREES_PER_RADIAN = 180.0 / np.pi


def _first_index(mask: np.ndarray) -> tuple[int, ...]:
    index = int(np.argmax(np.ravel(mask)))
    return tuple(int(i) for i in np.unravel_index(index, mask.shape))


def normalized(vectors: FloatArray, what: str) -> FloatArray:
    """Rows of ``vectors`` (last axis) scaled to unit length.

    Each row is first divided by its largest magnitude, so a finite row is
    normalised exactly whatever its scale (1e-300 or 1e300). A norm below
    ``MIN_NORM`` raises :class:`InvalidValueError` at that row.
    """
    largest = np.max(np.abs(vectors), axis=-1, keepdims=True)
    scaled = vectors / np.where(largest > 0, largest, 1.0)
    scaled_size = vector_norm(scaled)  # in [1, 2] for a non-zero row
    with np.errstate(over="ignore"):  # a norm beyond float64 is large, not small
        size = scaled_size * largest[..., 0]
    small = size < MIN_NORM
    if np.any(small):
        path = _first_index(small) if small.ndim else ()
        raise InvalidValueError(
            f"{what} has norm {float(size[path]):.3g}, below {MIN_NORM:g}", path
        )
    return np.asarray(scaled / scaled_size[..., None])


# --- quaternions -------------------------------------------------------------


def quaternion_from_wxyz(q: ArrayLike) -> FloatArray:
    """The unit quaternion of a (non-zero) quaternion given as [w, x, y, z]."""
    return normalized(checked_array(q, (4,), "quaternion"), "quaternion")


def quaternion_from_xyzw(q: ArrayLike) -> FloatArray:
    """The unit quaternion of a (non-zero) quaternion given as [x, y, z, w]."""
    return normalized(np.roll(checked_array(q, (4,), "quaternion"), 1, axis=-1), "quaternion")


def canonical(q: FloatArray) -> FloatArray:
    """The one of ±q with w > 0, or w = 0 and the first non-zero of x, y, z positive."""
    w, x, y, z = np.moveaxis(q, -1, 0)
    leading = np.where(w != 0, w, np.where(x != 0, x, np.where(y != 0, y, z)))
    return np.asarray(non_negative_zero(np.where((leading < 0)[..., None], -q, q)))


def wxyz_to_xyzw(q: FloatArray) -> FloatArray:
    return np.roll(q, -1, axis=-1)


# --- matrices ----------------------------------------------------------------


def matrix_from_quaternion(q: FloatArray, *, passive: bool = False) -> FloatArray:
    """The rotation matrix (active, or its transpose if ``passive``) of a unit quaternion."""
    w, x, y, z = np.moveaxis(q, -1, 0)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    rows = (
        (1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)),
        (2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)),
        (2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)),
    )
    matrix = np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)
    return np.swapaxes(matrix, -1, -2) if passive else matrix


def determinant(m: FloatArray) -> FloatArray:
    """det of ``(..., 3, 3)`` by the rule of Sarrus (no LAPACK call per matrix)."""
    return np.asarray(
        m[..., 0, 0] * (m[..., 1, 1] * m[..., 2, 2] - m[..., 1, 2] * m[..., 2, 1])
        - m[..., 0, 1] * (m[..., 1, 0] * m[..., 2, 2] - m[..., 1, 2] * m[..., 2, 0])
        + m[..., 0, 2] * (m[..., 1, 0] * m[..., 2, 1] - m[..., 1, 1] * m[..., 2, 0])
    )


def nearest_rotation(m: FloatArray, *, orthonormalize: bool = False) -> FloatArray:
    """The rotation a matrix stands for: its orthogonal polar factor U Vᵀ (M = U Σ Vᵀ).

    Raises :class:`InvalidValueError` when det(M) <= 0 (a reflection or a
    singular matrix), or, unless ``orthonormalize``, when ``max |MᵀM − I|``
    exceeds ``ORTHOGONALITY_TOLERANCE``.
    """
    # The sign of det is read off the matrix scaled to entries of order 1, so a
    # rotation scaled by 1e-200 (accepted with orthonormalize) does not
    # underflow to det = 0.
    scale = np.max(np.abs(m), axis=(-2, -1), keepdims=True)
    unit_scale = m / np.where(scale > 0, scale, 1.0)
    det = determinant(unit_scale)
    bad = ~(det > 0)
    if np.any(bad):
        path = _first_index(bad) if bad.ndim else ()
        raise InvalidValueError(
            f"determinant is {float(determinant(m[path])):.6g}: a matrix with det <= 0 "
            "is not a rotation (a reflection or a singular matrix)",
            path,
        )
    if not orthonormalize:
        gram = np.swapaxes(m, -1, -2) @ m
        error = np.max(np.abs(gram - np.eye(3)), axis=(-2, -1))
        bad = error > ORTHOGONALITY_TOLERANCE
        if np.any(bad):
            path = _first_index(bad) if bad.ndim else ()
            raise InvalidValueError(
                f"not a rotation: max |MᵀM − I| is {float(error[path]):.3g}, above "
                f"{ORTHOGONALITY_TOLERANCE:g} (set orthonormalize to use the nearest rotation)",
                path,
            )
    u, _, vt = np.linalg.svd(unit_scale)
    return np.asarray(u @ vt)


def quaternion_from_rotation_matrix(r: FloatArray) -> FloatArray:
    """Unit quaternion of a rotation matrix, by Shepperd's method in Markley's form.

    Of the four vectors 4·q_k·q (k = w, x, y, z), each computable from sums and
    differences of R's entries, take the one whose k-th entry, 4 q_k², is the
    largest (that entry is 1 + trace or 1 + 2 r_kk − trace): it is at least 1,
    so no division by a small number happens and the result is accurate to a
    few ulps at every angle, including π. Normalising it gives q.
    Shepperd (1978), J. Guidance and Control 1(3); Markley (2008), JGCD 31(2).
    """
    r11, r12, r13 = r[..., 0, 0], r[..., 0, 1], r[..., 0, 2]
    r21, r22, r23 = r[..., 1, 0], r[..., 1, 1], r[..., 1, 2]
    r31, r32, r33 = r[..., 2, 0], r[..., 2, 1], r[..., 2, 2]
    trace = r11 + r22 + r33
    candidates = np.stack(
        (
            np.stack((1 + trace, r32 - r23, r13 - r31, r21 - r12), axis=-1),
            np.stack((r32 - r23, 1 + 2 * r11 - trace, r12 + r21, r13 + r31), axis=-1),
            np.stack((r13 - r31, r12 + r21, 1 + 2 * r22 - trace, r23 + r32), axis=-1),
            np.stack((r21 - r12, r13 + r31, r23 + r32, 1 + 2 * r33 - trace), axis=-1),
        ),
        axis=-2,
    )
    best = np.argmax(np.stack((trace, r11, r22, r33), axis=-1), axis=-1)
    chosen = np.take_along_axis(candidates, best[..., None, None], axis=-2)[..., 0, :]
    return np.asarray(chosen / vector_norm(chosen)[..., None])


def quaternion_from_matrix(
    m: ArrayLike, *, orthonormalize: bool = False, passive: bool = False
) -> FloatArray:
    """Unit quaternion of a matrix (active, or the frame transformation if ``passive``)."""
    r = nearest_rotation(checked_array(m, (3, 3), "matrix"), orthonormalize=orthonormalize)
    return quaternion_from_rotation_matrix(np.swapaxes(r, -1, -2) if passive else r)


# --- axis-angle and rotation vectors -------------------------------------------


def quaternion_from_axis_angle(
    axis: ArrayLike, angle: ArrayLike, *, degrees: bool = False
) -> FloatArray:
    """Unit quaternion of a rotation by ``angle`` about ``axis`` (normalised here).

    One axis and many angles, many axes and one angle, or N of each.
    """
    unit = normalized(checked_array(axis, (3,), "axis"), "axis")
    half = checked_array(angle, (), "angle") * (RADIANS_PER_DEGREE if degrees else 1.0) / 2
    shape = np.broadcast_shapes(unit.shape[:-1], half.shape)  # one axis, many angles, or both
    unit = np.broadcast_to(unit, (*shape, 3))
    half = np.broadcast_to(half, shape)
    return np.concatenate((np.cos(half)[..., None], np.sin(half)[..., None] * unit), axis=-1)


def _two_sum(a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """a + b = s + e exactly (Knuth's TwoSum)."""
    s = a + b
    b_virtual = s - a
    return s, (a - (s - b_virtual)) + (b - b_virtual)


_VELTKAMP = 134217729.0  # 2**27 + 1: splits a double into two 26-bit halves


def _two_square(a: FloatArray) -> tuple[FloatArray, FloatArray]:
    """a² = p + e exactly (Dekker's product with Veltkamp's split), for |a| < 2**996."""
    p = a * a
    c = _VELTKAMP * a
    high = c - (c - a)
    low = a - high
    return p, ((high * high - p) + 2 * high * low) + low * low


def _half_length_double_double(
    vectors: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(hi, lo, u): |v|/2 as the unevaluated sum hi + lo (about 2**-104 relative), and v/|v|.

    A long rotation vector's angle must be known beyond float64 before it is
    halved and reduced mod 2π: one ulp of a 1e6 rad angle is 1e-10 rad. Rows
    are scaled by a power of two first (exact), so squares cannot overflow and
    even |v| above the float64 range gives a finite half-length.
    """
    largest = np.max(np.abs(vectors), axis=-1)
    exponent = np.frexp(np.where(largest > 0, largest, 1.0))[1]
    scaled = np.ldexp(vectors, -exponent[..., None])
    total, total_low = _two_square(scaled[..., 0])
    for k in (1, 2):
        square, square_low = _two_square(scaled[..., k])
        total, carry = _two_sum(total, square)
        total_low = total_low + square_low + carry
    high = np.sqrt(total)
    high_squared, high_squared_low = _two_square(high)
    safe = np.where(high > 0, high, 1.0)
    low = ((total - high_squared) - high_squared_low + total_low) / (2 * safe)
    unit = scaled / safe[..., None]
    return np.ldexp(high, exponent - 1), np.ldexp(low, exponent - 1), unit


#: Below this angle (rad) the float64 length is exact enough (error < 2e-16 rad);
#: above it, the double-double length is used.
_LONG_ROTATION_VECTOR = 1.0


def quaternion_from_rotation_vector(vector: ArrayLike, *, degrees: bool = False) -> FloatArray:
    """Unit quaternion of a rotation vector (direction = axis, length = angle).

    Short vectors: q = (cos(θ/2), r · ½ sinc(θ/2)), the stable sinc keeping this
    exact as θ → 0, where the direction of r is ill-defined but r/2 is not.
    Long vectors: θ in double-double (see :func:`_length_double_double`), then
    cos and sin of θ/2 = h + l by the angle-sum formulas, so the result stays
    within 1e-13 rad of exact for lengths up to about 1e18 rad.
    """
    r = checked_array(vector, (3,), "rotation vector") * (RADIANS_PER_DEGREE if degrees else 1.0)
    with np.errstate(over="ignore", invalid="ignore"):  # overflowed rows take the long path
        half = vector_norm(r) / 2
        short = np.concatenate(
            (np.cos(half)[..., None], (0.5 * sinc(half))[..., None] * r), axis=-1
        )
    long = ~(half <= _LONG_ROTATION_VECTOR / 2)
    if not np.any(long):
        return short
    half_high, half_low, unit = _half_length_double_double(r)
    cos_high, sin_high = np.cos(half_high), np.sin(half_high)
    cos_low, sin_low = np.cos(half_low), np.sin(half_low)
    w = cos_high * cos_low - sin_high * sin_low
    s = sin_high * cos_low + cos_high * sin_low
    precise = np.concatenate((w[..., None], s[..., None] * unit), axis=-1)
    return np.asarray(np.where(long[..., None], precise, short))


def axis_angle_from_quaternion(q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(axis, angle) with angle in [0, π]; the identity gives ((1, 0, 0), 0).

    angle = 2 atan2(|v|, w) of the canonical quaternion, accurate near 0 and
    near π alike (arccos(w) is not); at exactly π the axis is the canonical
    quaternion's vector part.
    """
    q = canonical(q)
    v = q[..., 1:]
    v_size = vector_norm(v)
    angle = 2 * np.arctan2(v_size, q[..., 0])
    safe = np.where(v_size > 0, v_size, 1.0)
    axis = np.where((v_size > 0)[..., None], v / safe[..., None], np.array([1.0, 0.0, 0.0]))
    return np.asarray(non_negative_zero(axis)), angle


def rotation_vector_from_quaternion(q: FloatArray) -> FloatArray:
    """axis · angle, angle in [0, π]; the zero vector for the identity."""
    axis, angle = axis_angle_from_quaternion(q)
    return np.asarray(non_negative_zero(axis * angle[..., None]))
