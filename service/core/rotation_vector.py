"""Rotation vectors (direction = axis, length = angle): to unit quaternions.

The way back, axis times angle, is :data:`.axis_angle.rotation_vector_from_quaternion`.

A long rotation vector's angle must be known beyond float64 before it is
halved and reduced modulo a full turn: one ulp of a 1e6 rad angle is
1e-10 rad. Above 1 rad its length is computed in double-double
(:func:`half_length`), so the result stays within 1e-13 rad of exact for
lengths up to about 1e18 rad; below, float64 is exact enough (error
< 2e-16 rad). In degrees, the length is reduced exactly (:mod:`.angles`),
so a vector of length 90 along an axis is exactly a quarter turn.
"""

from __future__ import annotations

from typing import Any

from .angles import sincos_degrees
from .exact import two_square, two_sum
from .kernels import kernel
from .quaternion import sinc
from .unit import largest_magnitude, norm_of

#: Below this length the float64 length is exact enough; above it, double-double.
LONG_ROTATION_VECTOR = 1.0


def half_length(xp: Any, v: tuple[Any, ...]) -> tuple[Any, Any, tuple[Any, ...]]:
    """(hi, lo, u): |v|/2 as the unevaluated sum hi + lo (about 2**-104 relative), and v/|v|.

    The vector is scaled by a power of two first (exact), so squares cannot
    overflow and even |v| beyond the float64 range gives a finite half-length.
    The zero vector gives (0, 0, (0, 0, 0)).
    """
    largest = largest_magnitude(xp, v)
    exponent = xp.frexp_exponent(xp.where(largest > 0, largest, 1.0))
    scaled = tuple(xp.ldexp(part, -exponent) for part in v)
    total, total_low = two_square(scaled[0])
    for part in scaled[1:]:
        square, square_low = two_square(part)
        total, carry = two_sum(total, square)
        total_low = total_low + square_low + carry
    high = xp.sqrt(total)
    high_squared, high_squared_low = two_square(high)
    safe = xp.where(high > 0, high, 1.0)
    low = ((total - high_squared) - high_squared_low + total_low) / (2 * safe)
    unit = tuple(part / safe for part in scaled)
    return xp.ldexp(high, exponent - 1), xp.ldexp(low, exponent - 1), unit


def _from_rotation_vector(xp: Any, v: tuple[Any, ...], *, degrees: bool = False) -> tuple[Any, ...]:
    """q = (cos(θ/2), sin(θ/2) v/|v|), θ = |v|.

    Short vectors (radians): q = (cos(θ/2), v · ½ sinc(θ/2)), the stable sinc
    keeping this exact as θ → 0, where the direction of v is ill-defined but
    v/2 is not. Long ones, and every one in degrees: θ/2 in double-double,
    its sine and cosine by the angle-sum formulas (or reduced exactly).
    """
    if degrees:
        high, low, unit = half_length(xp, v)
        sine, cosine = sincos_degrees(xp, high, low)
        return (cosine, sine * unit[0], sine * unit[1], sine * unit[2])
    half = norm_of(xp, v) / 2  # beyond float64 (inf) for some: they take the long path
    long = half > LONG_ROTATION_VECTOR / 2
    short_half = xp.where(long, 0.0, half)
    k = 0.5 * sinc(xp, short_half)
    short = (xp.cos(short_half), k * v[0], k * v[1], k * v[2])
    if not xp.any(long):
        return short
    half_high, half_low, unit = half_length(xp, v)
    cos_high, sin_high = xp.cos(half_high), xp.sin(half_high)
    cos_low, sin_low = xp.cos(half_low), xp.sin(half_low)
    w = cos_high * cos_low - sin_high * sin_low
    s = sin_high * cos_low + cos_high * sin_low
    precise = (w, s * unit[0], s * unit[1], s * unit[2])
    return tuple(xp.where(long, p, q) for p, q in zip(precise, short, strict=True))


#: Unit quaternion of a rotation vector (direction = axis, length = angle).
quaternion_from_rotation_vector = kernel((3,), out=(4,), names=("rotation vector",))(
    _from_rotation_vector
)
