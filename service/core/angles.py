"""Sines and cosines of angles, in radians or exactly in degrees.

An angle in degrees is reduced exactly before any rounding: modulo 360
(``fmod`` is exact), then to the nearest multiple of 90° with an exact
remainder t in [−45°, 45°] (t = r − 90k needs no rounding: r and 90k are
within a factor of two of each other). So multiples of 90° give sines and
cosines of exactly 0 and ±1, and 180° is exactly a half turn. The
remainder is converted to radians as a double-double (:mod:`.exact`) and
its sine and cosine corrected to first order for the low part. At the
points where the exact values are known in float64, t = ±30° and ±45°,
those values are used: sin 30° = 1/2, cos 30° = fl(√3/2), and
sin 45° = cos 45° = fl(√½), so that 45° gives equal components (the
float64 sine and cosine of fl(π/4) differ in their last bit). This is the
approach of MATLAB's ``sind``/``cosd`` and Julia's ``sincosd``.
"""

from __future__ import annotations

import math
from typing import Any

from .exact import degrees_from_radians, radians_from_degrees

SQRT_HALF = math.sqrt(0.5)  # correctly rounded, as is every sqrt
HALF_SQRT3 = math.sqrt(3.0) / 2.0  # correctly rounded: 0.8660254037844386


def sincos(xp: Any, radians: Any) -> tuple[Any, Any]:
    """(sin, cos) of an angle in radians."""
    return xp.sin(radians), xp.cos(radians)


def sincos_degrees(xp: Any, degrees: Any, degrees_low: Any = 0.0) -> tuple[Any, Any]:
    """(sin, cos) of the angle ``degrees + degrees_low`` (degrees), reduced exactly.

    ``degrees_low`` is a low part below an ulp of ``degrees`` (a long rotation
    vector's length in double-double); 0 for an angle given as one float.
    """
    reduced = xp.fmod(degrees, 360.0)
    quadrant = xp.rint(reduced / 90.0)
    rest = reduced - 90.0 * quadrant  # exact, in [−45, 45]
    high, low = radians_from_degrees(rest, degrees_low)
    sin_high, cos_high = xp.sin(high), xp.cos(high)
    sine = sin_high + low * cos_high
    cosine = cos_high - low * sin_high
    exact_point = degrees_low == 0.0
    size = xp.abs(rest)
    at_45 = exact_point & (size == 45.0)
    at_30 = exact_point & (size == 30.0)
    sign = xp.where(rest < 0, -1.0, 1.0)
    sine = xp.where(at_45, sign * SQRT_HALF, xp.where(at_30, sign * 0.5, sine))
    cosine = xp.where(at_45, SQRT_HALF, xp.where(at_30, HALF_SQRT3, cosine))
    # sin(t + 90k), cos(t + 90k) for k mod 4 = 0, 1, 2, 3.
    k = quadrant % 4.0
    rotated_sine = xp.where(
        k == 0.0, sine, xp.where(k == 1.0, cosine, xp.where(k == 2.0, -sine, -cosine))
    )
    rotated_cosine = xp.where(
        k == 0.0, cosine, xp.where(k == 1.0, -sine, xp.where(k == 2.0, -cosine, sine))
    )
    return rotated_sine, rotated_cosine


def half_turn_sincos(xp: Any, angle: Any, *, degrees: bool) -> tuple[Any, Any]:
    """(sin, cos) of half the angle (radians, or degrees reduced exactly)."""
    if degrees:
        return sincos_degrees(xp, angle / 2.0)
    return sincos(xp, angle / 2.0)


def wrap(xp: Any, angle: Any) -> Any:
    """An angle in (−π, π], from one in (−3π, 3π]."""
    wrapped = xp.where(angle > math.pi, angle - 2 * math.pi, angle)
    return xp.where(wrapped <= -math.pi, wrapped + 2 * math.pi, wrapped)


def atan2_degrees(xp: Any, y: Any, x: Any) -> Any:
    """The angle of (x, y) in degrees, for unit (x, y): the inverse of :func:`sincos_degrees`.

    Of the float64 angle nearest atan2(y, x) in degrees and its two neighbours,
    the one whose sine and cosine (by :func:`sincos_degrees`) are nearest to
    (y, x), and of equally near ones the shorter binary number. So an angle in
    degrees that went in through :func:`sincos_degrees` mostly comes back bit
    for bit (22.5°, and every whole degree from 0° to 180° but 61° and 119°),
    where converting atan2's radians gives 22.500000000000004: the float64
    sine and cosine of 22.5° do not pin 22.5° down to the last bit, and of the
    angles they allow, the shortest is the likeliest to have been sent.
    """
    nearest = degrees_from_radians(xp.arctan2(y, x))
    best, best_error = nearest, _distance(xp, nearest, y, x)
    for neighbour in (xp.nextafter(nearest, -math.inf), xp.nextafter(nearest, math.inf)):
        error = _distance(xp, neighbour, y, x)
        closer = (error < best_error) | (
            (error == best_error) & (xp.lowest_bit(neighbour) > xp.lowest_bit(best))
        )
        best = xp.where(closer, neighbour, best)
        best_error = xp.where(closer, error, best_error)
    return best


def _distance(xp: Any, degrees: Any, y: Any, x: Any) -> Any:
    sine, cosine = sincos_degrees(xp, degrees)
    return xp.abs(sine - y) + xp.abs(cosine - x)


def half_of_atan2(xp: Any, y: Any, x: Any) -> tuple[Any, Any]:
    """(cos, sin) of φ/2, φ = atan2(y, x) in (−π, π], by algebra alone: the direction of
    (r + x, y) for x >= 0 and of sign(y) (y, r − x) for x < 0 (r = hypot(x, y)), each
    free of cancellation, normalised. A quarter turn (x = 0) gives equal components,
    bit for bit, where cos and sin of π/4 differ in the last bit; x = y = 0 gives (1, 0).
    """
    r = xp.hypot(x, y)
    right = x >= 0
    below = y < 0
    cosine = xp.where(right, r + x, xp.abs(y))
    sine = xp.where(right, y, xp.where(below, x - r, r - x))
    size = xp.hypot(cosine, sine)
    given = size > 0
    safe = xp.where(given, size, 1.0)
    return xp.where(given, cosine / safe, 1.0), xp.where(given, sine / safe, 0.0)
