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
``GIMBAL_LOCK_WINDOW`` (:mod:`.davenport`) of it; where the middle angle is
within ``THIRD_ANGLE_ZERO_WINDOW`` of it, the third angle is set to 0 and
the first carries the whole turn. The angles always reproduce the rotation.

Method: Bernardes & Viollet (2022), "Quaternion to Euler angles conversion:
A direct, general and computationally efficient method", PLoS ONE 17(11).
It reads all three angles off the quaternion with atan2, never asin, so it
is exact at and near gimbal lock and works for all twelve sequences alike.
Euler angles are Davenport angles about coordinate axes (:mod:`.davenport`),
and are read by its code, with the quaternion's components in the axes'
frame picked instead of computed.
"""

from __future__ import annotations

from itertools import pairwise
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .angles import half_turn_sincos
from .arrays import FloatArray
from .davenport import angles_in_frame, product_of_turns
from .errors import InvalidValueError
from .kernels import Kernel, kernel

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
    return product_of_turns(xp, turns, intrinsic=intrinsic)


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
    # Davenport angles about coordinate axes, their frame components picked rather
    # than computed. An intrinsic sequence is the extrinsic one reversed.
    ext = sequence if not intrinsic else sequence[::-1]
    i, j, k = (_AXES.index(letter) for letter in ext)
    proper = i == k
    if proper:
        k = 3 - i - j
    sign = (i - j) * (j - k) * (k - i) // 2  # e_i × e_j = sign e_k
    frame_q = (q[0], q[1 + i], q[1 + j], q[1 + k] * sign)
    if proper:  # n3 = n1: λ = 0
        cos_lambda, sin_lambda, flip = 1.0, 0.0, 1.0
    else:  # n3 = e_k = sign e3: λ = π/2 about sign e3
        cos_lambda, sin_lambda, flip = 0.0, 1.0, float(sign)
    return angles_in_frame(
        xp, frame_q, cos_lambda, sin_lambda, flip, intrinsic=intrinsic, degrees=degrees
    )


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
