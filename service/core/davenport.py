"""Davenport angles: turns about any given axes, consecutive axes orthogonal.

A set of 1 to 3 axes n1, n2, n3 (normalised here; each next one orthogonal
to the one before it, within ``ORTHOGONAL_WITHIN``) with one angle each.
``intrinsic=False`` turns about the fixed axes, q = q3 q2 q1;
``intrinsic=True`` about the moving axes, q = q1 q2 q3 (as Euler angles,
which are the case of coordinate axes: :mod:`.euler`).

Output needs three axes. The method is that of Shuster and Markley (2003,
"Generalization of the Euler angles") in the form of Bernardes and Viollet
(2022): with e3 = n1 × n2 and λ the angle from n1 to n3 about e3
(λ = atan2(n3·e3, n3·n1)), the third turn is the first one carried by a
turn of λ about n2, so r q, for r the turn of λ about n2, is a proper Euler
sequence (n1, n2, n1) in the frame (n1, n2, e3), whose angles are read off
with atan2 (:func:`angles_in_frame`), and the middle angle is that one's
minus λ. For λ < 0 the third axis is taken as −n3 (its angle negated), so
that λ is in [0, π] (a sin λ below 0 by less than ``SIN_LAMBDA_ZERO`` is kept:
a third axis that is the first one to rounding makes a proper Euler set).
Ranges: the first and third angles in (−π, π]; the middle one in
[−λ, π − λ] for λ ≥ 0 and in [−π − λ, −λ] for λ < 0: for Tait–Bryan
axes (λ = ±π/2) [−π/2, π/2], for proper Euler axes (n3 = n1) [0, π].
Gimbal lock is flagged and resolved as for Euler angles.

For coordinate axes every step is exact where it differs from the Euler
path's (products with 0 and 1, r with components 0 and 1), and both read
the angles with :func:`angles_in_frame`: Davenport angles about coordinate
axes are the Euler angles, bit for bit.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .angles import half_turn_sincos, wrap
from .arrays import FloatArray
from .errors import InvalidValueError
from .exact import degrees_from_radians
from .kernels import Kernel, kernel
from .quaternion import hamilton
from .unit import unit_vector

GIMBAL_LOCK_WINDOW = 1e-7
THIRD_ANGLE_ZERO_WINDOW = 0.5e-15
#: Consecutive unit axes whose cosine is within this of 0 count as orthogonal (scipy's).
ORTHOGONAL_WITHIN = 1e-7
#: A sin λ down to −SIN_LAMBDA_ZERO keeps its third axis: λ within rounding below 0 or
#: above π (a repeated axis gives n1·(n1 × n2) of a few ulps, of either sign) keeps the
#: middle angle's range that of λ = 0 or π, rather than flip it.
SIN_LAMBDA_ZERO = 1e-15


def _dot(xp: Any, u: tuple[Any, ...], v: tuple[Any, ...]) -> Any:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _cross(xp: Any, u: tuple[Any, ...], v: tuple[Any, ...]) -> tuple[Any, ...]:
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def unit_axes(xp: Any, axes: tuple[tuple[Any, ...], ...]) -> tuple[tuple[Any, ...], ...]:
    """The axes normalised; :class:`InvalidValueError` at a zero axis (its index last in
    the path) or at a set whose consecutive axes are not orthogonal (naming the pair)."""
    units = []
    for index, axis in enumerate(axes):
        try:
            units.append(unit_vector(xp, axis, f"axis {index}"))
        except InvalidValueError as error:
            raise InvalidValueError(error.reason, (*error.path, index)) from None
    for index in range(len(units) - 1):
        cosine = _dot(xp, units[index], units[index + 1])
        where = xp.first(xp.abs(cosine) > ORTHOGONAL_WITHIN)
        if where is not None:
            raise InvalidValueError(
                f"axes {index} and {index + 1} are not orthogonal: the cosine between them "
                f"is {xp.at(cosine, where):.3g}, beyond ±{ORTHOGONAL_WITHIN:g}",
                where,
            )
    return tuple(units)


def product_of_turns(xp: Any, turns: list[tuple[Any, ...]], *, intrinsic: bool) -> tuple[Any, ...]:
    """q1 q2 ⋯ of the turns in order (intrinsic), or ⋯ q2 q1 (extrinsic); no −0.0."""
    ordered = turns if intrinsic else turns[::-1]
    q = ordered[0]
    for turn in ordered[1:]:
        q = hamilton(xp, q, turn)
    return tuple(part + 0.0 for part in q)


def _from_davenport(
    xp: Any,
    axes: tuple[tuple[Any, ...], ...],
    angles: tuple[Any, ...],
    *,
    intrinsic: bool,
    degrees: bool = False,
) -> tuple[Any, ...]:
    turns = []
    for unit, angle in zip(unit_axes(xp, axes), angles, strict=True):
        sine, cosine = half_turn_sincos(xp, angle, degrees=degrees)
        turns.append((cosine, sine * unit[0], sine * unit[1], sine * unit[2]))
    return product_of_turns(xp, turns, intrinsic=intrinsic)


#: Davenport angles to unit quaternions: one kernel per number of axes k, inputs the
#: axes (k × 3) and the angles (k), options ``intrinsic`` and ``degrees``.
FROM_DAVENPORT: dict[int, Kernel] = {
    k: kernel((k, 3), (k,), out=(4,), names=("axes", "angles"))(_from_davenport) for k in (1, 2, 3)
}


def angles_in_frame(
    xp: Any,
    q: tuple[Any, Any, Any, Any],
    cos_lambda: Any,
    sin_lambda: Any,
    flip: Any,
    *,
    intrinsic: bool,
    degrees: bool,
) -> tuple[tuple[Any, Any, Any], Any]:
    """(angles, gimbal_lock) of a unit quaternion written in the frame (n1, n2, e3).

    ``q`` is (w, q·n1, q·n2, q·e3); n3 = flip (cos λ n1 + sin λ e3), λ in [0, π]
    to rounding (sin λ >= −SIN_LAMBDA_ZERO); the axes in extrinsic order (an
    intrinsic sequence is the extrinsic one reversed, with its angles reversed).
    Shared by Euler angles.
    """
    w, p1, p2, p3 = q
    # r ∝ (cos λ/2, sin λ/2 n2) with a component of exactly 1: the larger of the two.
    safe_plus = xp.where(cos_lambda >= 0, 1.0 + cos_lambda, 1.0)
    safe_minus = xp.where(cos_lambda < 0, 1.0 - cos_lambda, 1.0)
    r0 = xp.where(cos_lambda >= 0, 1.0, sin_lambda / safe_minus)
    r2 = xp.where(cos_lambda >= 0, sin_lambda / safe_plus, 1.0)
    # r q in the frame, each part + 0.0: no −0.0 to steer an atan2 across its branch cut.
    a = r0 * w - r2 * p2 + 0.0
    b = r0 * p1 + r2 * p3 + 0.0
    c = r0 * p2 + r2 * w + 0.0
    d = r0 * p3 - r2 * p1 + 0.0
    # Just above π (sin λ a rounding below 0, cos λ < 0), not just above −π; and a
    # sin λ of −0.0 is 0 (λ = π, not −π).
    sin_lambda = sin_lambda + 0.0
    beyond_pi = (sin_lambda < 0) & (cos_lambda < 0)
    lam = xp.where(
        beyond_pi,
        math.pi + xp.arctan2(-sin_lambda, -cos_lambda),
        xp.arctan2(sin_lambda, cos_lambda),
    )
    middle = 2 * xp.arctan2(xp.hypot(c, d), xp.hypot(a, b)) - lam
    half_sum = xp.arctan2(b, a)
    half_difference = xp.arctan2(d, c)
    distance_low = xp.abs(middle + lam)
    distance_high = xp.abs(middle - (math.pi - lam))
    gimbal_lock = (distance_low <= GIMBAL_LOCK_WINDOW) | (distance_high <= GIMBAL_LOCK_WINDOW)
    at_low = distance_low <= THIRD_ANGLE_ZERO_WINDOW
    at_high = distance_high <= THIRD_ANGLE_ZERO_WINDOW

    # ext_first / ext_last are the angles about the first / third axis in extrinsic order.
    ext_first = half_sum - half_difference
    ext_last = half_sum + half_difference
    # At the singular point only first + last (low) or last − first (high)
    # is defined; the angle that is reported third is set to 0. Reported
    # third is ext_last for an extrinsic sequence, ext_first for an intrinsic one.
    locked = at_low | at_high
    if intrinsic:
        ext_last = xp.where(at_low, 2 * half_sum, xp.where(at_high, 2 * half_difference, ext_last))
        ext_first = xp.where(locked, 0.0, ext_first)
    else:
        ext_first = xp.where(
            at_low, 2 * half_sum, xp.where(at_high, -2 * half_difference, ext_first)
        )
        ext_last = xp.where(locked, 0.0, ext_last)
    ext_last = flip * ext_last
    first, last = (ext_last, ext_first) if intrinsic else (ext_first, ext_last)
    angles = (wrap(xp, first), middle, wrap(xp, last))
    if degrees:
        angles = tuple(degrees_from_radians(angle) for angle in angles)
    first, middle, last = (angle + 0.0 for angle in angles)
    return (first, middle, last), gimbal_lock


def _to_davenport(
    xp: Any,
    q: tuple[Any, ...],
    axes: tuple[tuple[Any, ...], ...],
    *,
    intrinsic: bool,
    degrees: bool = False,
) -> tuple[tuple[Any, Any, Any], Any]:
    n1, n2, n3 = axes if not intrinsic else axes[::-1]
    e3 = _cross(xp, n1, n2)
    vector = q[1:]
    frame_q = (q[0], _dot(xp, vector, n1), _dot(xp, vector, n2), _dot(xp, vector, e3))
    sin_lambda = _dot(xp, n3, e3)
    flip = xp.where(sin_lambda < -SIN_LAMBDA_ZERO, -1.0, 1.0)
    return angles_in_frame(
        xp,
        frame_q,
        flip * _dot(xp, n3, n1),
        flip * sin_lambda,
        flip,
        intrinsic=intrinsic,
        degrees=degrees,
    )


#: Unit quaternions and a set of 3 unit axes (checked: :func:`unit_axes`) to
#: (angles, gimbal_lock), with options ``intrinsic`` and ``degrees``.
TO_DAVENPORT = kernel((4,), (3, 3), out=[(3,), ()])(_to_davenport)


#: A set of 3 axes (3 × 3, or N × 3 × 3) normalised and checked, for output.
output_axes = kernel((3, 3), out=(3, 3), names=("axes",))(unit_axes)


def quaternion_from_davenport(
    axes: ArrayLike, angles: ArrayLike, *, intrinsic: bool, degrees: bool = False
) -> FloatArray:
    """Unit quaternion(s) of Davenport angles: ``axes`` (k, 3) or (N, k, 3), ``angles``
    (k,) or (N, k), k from 1 to 3; singles broadcast against batches."""
    count = np.shape(axes)[-2] if np.ndim(axes) >= 2 else 0
    if count not in FROM_DAVENPORT:
        raise InvalidValueError(f"expected 1 to 3 axes, got {count}")
    result: FloatArray = FROM_DAVENPORT[count](axes, angles, intrinsic=intrinsic, degrees=degrees)
    return result


def davenport_from_quaternion(
    q: ArrayLike, axes: ArrayLike, *, intrinsic: bool, degrees: bool = False
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """(angles (..., 3), gimbal_lock (...)) of unit quaternion(s) about 3 axes
    ((3, 3) or (N, 3, 3), normalised and checked here)."""
    angles, lock = TO_DAVENPORT(q, output_axes(axes), intrinsic=intrinsic, degrees=degrees)
    return angles, lock.astype(bool)
