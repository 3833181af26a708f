"""Unit quaternions: the one form every rotation is held in, and the rules for it.

A rotation of angle θ about the unit axis u is q = cos(θ/2) + u sin(θ/2),
``[w, x, y, z]`` scalar first (Hamilton). q and −q are the same rotation;
outputs are canonical (:func:`canonical`). Quaternion inputs are scaled to
unit length (:func:`unit_vector`), whatever their scale.
"""

from __future__ import annotations

from typing import Any

from .errors import InvalidValueError
from .kernels import kernel

#: Below this norm a quaternion or an axis has no direction to speak of.
MIN_NORM = 1e-12


def norm_of(xp: Any, parts: tuple[Any, ...]) -> Any:
    """|v| of components by chained hypot: no overflow, no underflow, within 1 ulp a step."""
    result = xp.hypot(parts[0], parts[1])
    for part in parts[2:]:
        result = xp.hypot(result, part)
    return result


def largest_magnitude(xp: Any, parts: tuple[Any, ...]) -> Any:
    largest = xp.abs(parts[0])
    for part in parts[1:]:
        largest = xp.maximum(largest, xp.abs(part))
    return largest


def unit_vector(xp: Any, parts: tuple[Any, ...], what: str) -> tuple[Any, ...]:
    """The components scaled to unit length, or :class:`InvalidValueError` below MIN_NORM.

    Each vector is first divided by its largest magnitude, so a finite one is
    normalised exactly whatever its scale (1e-300 or 1e300): the norm of
    the scaled vector lies in [1, 2].
    """
    largest = largest_magnitude(xp, parts)
    divisor = xp.where(largest > 0, largest, 1.0)
    scaled = tuple(part / divisor for part in parts)
    scaled_size = norm_of(xp, scaled)
    size = scaled_size * largest  # may overflow: a norm beyond float64 is large, not small
    where = xp.first(size < MIN_NORM)
    if where is not None:
        raise InvalidValueError(
            f"{what} has norm {xp.at(size, where):.3g}, below {MIN_NORM:g}", where
        )
    return tuple(part / scaled_size for part in scaled)


@kernel((4,), out=(4,), names=("quaternion",))
def quaternion_from_wxyz(xp: Any, q: tuple[Any, ...]) -> tuple[Any, ...]:
    """The unit quaternion of a (non-zero) quaternion given as [w, x, y, z]."""
    return unit_vector(xp, q, "quaternion")


@kernel((4,), out=(4,), names=("quaternion",))
def quaternion_from_xyzw(xp: Any, q: tuple[Any, ...]) -> tuple[Any, ...]:
    """The unit quaternion of a (non-zero) quaternion given as [x, y, z, w]."""
    x, y, z, w = q
    return unit_vector(xp, (w, x, y, z), "quaternion")


@kernel((4,), out=(4,))
def wxyz_to_xyzw(xp: Any, q: tuple[Any, ...]) -> tuple[Any, ...]:
    w, x, y, z = q
    return (x, y, z, w)


@kernel((4,), out=(4,))
def canonical(xp: Any, q: tuple[Any, ...]) -> tuple[Any, ...]:
    """The one of ±q with w > 0, or w = 0 and the first non-zero of x, y, z positive.

    Never −0.0 in the result (−0.0 + 0.0 is +0.0), so outputs do not print "-0.0".
    """
    w, x, y, z = q
    leading = xp.where(w != 0, w, xp.where(x != 0, x, xp.where(y != 0, y, z)))
    sign = xp.where(leading < 0, -1.0, 1.0)
    return (w * sign + 0.0, x * sign + 0.0, y * sign + 0.0, z * sign + 0.0)
