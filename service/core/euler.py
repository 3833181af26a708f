"""Euler angles: sequences of rotations about coordinate axes.

A sequence is 1 to 3 letters of x, y, z (case-insensitive), no two
neighbours equal, with one angle per letter. ``intrinsic=True`` turns about
the moving axes, each next turn about an axis carried along by the turns
before it: q = q_a1 q_a2 q_a3. ``intrinsic=False`` turns about the fixed axes:
q = q_a3 q_a2 q_a1. So intrinsic "zyx" and extrinsic "xyz" with the angles
reversed are the same rotation.

Output needs three letters. Tait–Bryan sequences (all letters different,
e.g. zyx: yaw, pitch, roll) give the middle angle in [−π/2, π/2]; proper
Euler sequences (first = last, e.g. zxz) give it in [0, π]; the first and
third angles are in (−π, π]. Where the middle angle sits at its singular
value (±π/2, or 0 and π) only the sum or the difference of the other two is
defined: gimbal lock. The flag ``gimbal_lock`` is raised within
``GIMBAL_LOCK_WINDOW`` of it; where the middle angle is within
``THIRD_ANGLE_ZERO_WINDOW`` of it, the third angle is set to 0 and the first
carries the whole turn. The angles always reproduce the rotation.

Method: Bernardes & Viollet (2022), "Quaternion to Euler angles conversion:
A direct, general and computationally efficient method", PLoS ONE 17(11).
It reads all three angles off the quaternion with atan2, never asin, so it
is exact at and near gimbal lock and works for all twelve sequences alike.
"""

from __future__ import annotations

import math
from itertools import pairwise
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .angles import half_turn_sincos, wrap
from .arrays import FloatArray
from .errors import InvalidValueError
from .exact import degrees_from_radians
from .kernels import Kernel, kernel
from .quaternion import hamilton

GIMBAL_LOCK_WINDOW = 1e-7
THIRD_ANGLE_ZERO_WINDOW = 0.5e-15
_AXES = "xyz"


def parse_sequence(sequence: str, *, for_output: bool = False) -> str:
    """The lower-cased sequence, or :class:`InvalidValueError` saying what is wrong."""
    seq = sequence.lower()
    if not 1 <= len(seq) <= 3 or any(letter not in _AXES for letter in seq):
        raise InvalidValueError(
            f"sequence {sequence!r} must be 1 to 3 letters, each one of x, y, z"
        )
    for a, b in pairwise(seq):
        if a == b:
            raise InvalidValueError(
                f"sequence {sequence!r} turns twice in a row about {a}: neighbours must differ"
            )
    if for_output and len(seq) != 3:
        raise InvalidValueError(
            f"sequence {sequence!r} has {len(seq)} letters: Euler output needs 3, "
            "since not every rotation is a product of fewer turns"
        )
    return seq


def _from_euler(
    xp: Any, angles: tuple[Any, ...], *, sequence: str, intrinsic: bool, degrees: bool = False
) -> tuple[Any, ...]:
    turns = []
    for letter, angle in zip(sequence, angles, strict=True):
        sine, cosine = half_turn_sincos(xp, angle, degrees=degrees)
        parts = [cosine, 0.0, 0.0, 0.0]
        parts[1 + _AXES.index(letter)] = sine
        turns.append(tuple(parts))
    if not intrinsic:
        turns.reverse()
    q = turns[0]
    for turn in turns[1:]:
        q = hamilton(xp, q, turn)
    return q


#: Euler angles to unit quaternions: one kernel per number of angles (their item
#: shape), with options ``sequence`` (parsed), ``intrinsic`` and ``degrees``.
FROM_EULER: dict[int, Kernel] = {
    k: kernel((k,), out=(4,), names=("angles",))(_from_euler) for k in (1, 2, 3)
}


def quaternion_from_euler(
    sequence: str, angles: ArrayLike, *, intrinsic: bool, degrees: bool = False
) -> FloatArray:
    """Unit quaternion of an Euler sequence; ``angles`` is (k,) or (N, k), k = len(sequence)."""
    seq = parse_sequence(sequence)
    result: FloatArray = FROM_EULER[len(seq)](
        angles, sequence=seq, intrinsic=intrinsic, degrees=degrees
    )
    return result


def quaternion_from_euler_one(
    sequence: str, angles: tuple[float, ...], *, intrinsic: bool, degrees: bool = False
) -> tuple[float, ...]:
    """:func:`quaternion_from_euler` of one list of angles (checked: one per letter, finite)."""
    seq = parse_sequence(sequence)
    result: tuple[float, ...] = FROM_EULER[len(seq)].one(
        angles, sequence=seq, intrinsic=intrinsic, degrees=degrees
    )
    return result


def _to_euler(
    xp: Any, q: tuple[Any, ...], *, sequence: str, intrinsic: bool, degrees: bool = False
) -> tuple[tuple[Any, Any, Any], Any]:
    # The method is stated for extrinsic sequences; an intrinsic sequence is the
    # extrinsic one reversed, with its angles reversed.
    ext = sequence if not intrinsic else sequence[::-1]
    i, j, k = (_AXES.index(letter) for letter in ext)
    proper = i == k
    if proper:
        k = 3 - i - j
    sign = (i - j) * (j - k) * (k - i) // 2  # +1 for an even permutation of xyz
    w = q[0]
    qi, qj, qk = q[1 + i], q[1 + j], q[1 + k] * sign
    if proper:
        a, b, c, d = w, qi, qj, qk
    else:
        a, b, c, d = w - qj, qi + qk, qj + w, qk - qi
    middle = 2 * xp.arctan2(xp.hypot(c, d), xp.hypot(a, b))  # in [0, π]
    half_sum = xp.arctan2(b, a)
    half_difference = xp.arctan2(d, c)
    if not proper:
        middle = middle - math.pi / 2
        singular_low, singular_high = -math.pi / 2, math.pi / 2
    else:
        singular_low, singular_high = 0.0, math.pi
    distance_low = xp.abs(middle - singular_low)
    distance_high = xp.abs(middle - singular_high)
    gimbal_lock = (distance_low <= GIMBAL_LOCK_WINDOW) | (distance_high <= GIMBAL_LOCK_WINDOW)
    at_low = distance_low <= THIRD_ANGLE_ZERO_WINDOW
    at_high = distance_high <= THIRD_ANGLE_ZERO_WINDOW

    # ext_first / ext_last are the angles about ext[0] / ext[2].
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
    if not proper:
        ext_last = sign * ext_last
    first, last = (ext_last, ext_first) if intrinsic else (ext_first, ext_last)
    angles = (wrap(xp, first), middle, wrap(xp, last))
    if degrees:
        angles = tuple(degrees_from_radians(angle) for angle in angles)
    first, middle, last = (angle + 0.0 for angle in angles)
    return (first, middle, last), gimbal_lock


#: Unit quaternions to (angles, gimbal_lock) of a 3-letter sequence (parsed, for output),
#: with options ``sequence``, ``intrinsic`` and ``degrees``.
TO_EULER = kernel((4,), out=[(3,), ()])(_to_euler)


def euler_from_quaternion(
    q: FloatArray, sequence: str, *, intrinsic: bool, degrees: bool = False
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """(angles (..., 3), gimbal_lock (...)) of a unit quaternion for a 3-letter sequence."""
    seq = parse_sequence(sequence, for_output=True)
    angles, lock = TO_EULER(q, sequence=seq, intrinsic=intrinsic, degrees=degrees)
    return angles, lock.astype(bool)


def euler_from_quaternion_one(
    q: tuple[float, ...], sequence: str, *, intrinsic: bool, degrees: bool = False
) -> tuple[tuple[float, float, float], bool]:
    """:func:`euler_from_quaternion` of one unit quaternion."""
    seq = parse_sequence(sequence, for_output=True)
    angles, lock = TO_EULER.one(q, sequence=seq, intrinsic=intrinsic, degrees=degrees)
    return angles, bool(lock)
