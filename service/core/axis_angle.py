"""Axis and angle: to and from unit quaternions.

In: a rotation by ``angle`` about ``axis`` (normalised here; right-hand
rule), the angle in radians or, with ``degrees``, in degrees reduced exactly
(:mod:`.angles`). Out: the angle in [0, π] (or [0°, 180°]) and, for the
identity, the axis (1, 0, 0); at exactly π the axis is the canonical
quaternion's vector part.
"""

from __future__ import annotations

from typing import Any

from .angles import atan2_degrees, half_turn_sincos
from .kernels import kernel
from .unit import canonical, norm_of, unit_vector


def _from_axis_angle(
    xp: Any, axis: tuple[Any, ...], angle: Any, *, degrees: bool = False
) -> tuple[Any, ...]:
    unit = unit_vector(xp, axis, "axis")
    sine, cosine = half_turn_sincos(xp, angle, degrees=degrees)
    return (cosine, sine * unit[0], sine * unit[1], sine * unit[2])


#: Unit quaternion of a rotation by ``angle`` about ``axis``: one axis and many angles,
#: many axes and one angle, or N of each.
quaternion_from_axis_angle = kernel((3,), (), out=(4,), names=("axis", "angle"))(_from_axis_angle)


def half_angle(xp: Any, w: Any, v_size: Any, *, degrees: bool) -> Any:
    """θ/2 = atan2(|v|, w), accurate near 0 and π alike (arccos(w) is not).

    In degrees, the inverse of the exact conversion of inputs
    (:func:`.angles.atan2_degrees`), so that a quarter turn reads 90 and a
    45° turn about an axis reads 45, bit for bit.
    """
    if degrees:
        return atan2_degrees(xp, v_size, w)
    return xp.arctan2(v_size, w)


def axis_and_angle(xp: Any, q: tuple[Any, ...], *, degrees: bool = False) -> Any:
    """(axis, angle) of a unit quaternion, angle in [0, π]; the identity gives ((1, 0, 0), 0)."""
    w, x, y, z = canonical.function(xp, q)
    v_size = norm_of(xp, (x, y, z))
    angle = 2 * half_angle(xp, w, v_size, degrees=degrees)
    positive = v_size > 0
    safe = xp.where(positive, v_size, 1.0)
    axis = (
        xp.where(positive, x / safe, 1.0) + 0.0,
        xp.where(positive, y / safe, 0.0) + 0.0,
        xp.where(positive, z / safe, 0.0) + 0.0,
    )
    return axis, angle


axis_angle_from_quaternion = kernel((4,), out=[(3,), ()])(axis_and_angle)


def _rotation_vector(xp: Any, q: tuple[Any, ...], *, degrees: bool = False) -> tuple[Any, ...]:
    axis, angle = axis_and_angle(xp, q, degrees=degrees)
    return tuple(part * angle + 0.0 for part in axis)


#: axis · angle, angle in [0, π] (or degrees); the zero vector for the identity.
rotation_vector_from_quaternion = kernel((4,), out=(3,))(_rotation_vector)
