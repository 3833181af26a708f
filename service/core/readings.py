"""Every reading of a few numbers as a rotation: the candidates of the convention finder.

A tool prints a rotation as numbers under its own conventions. A *reading* is one
set of those conventions: what the numbers are (a quaternion, a matrix, Euler
angles, ...), their order, their units, the quaternion algebra, and whether they
describe the rotation itself (active) or the frame transformation (passive). Each
reading gives the rotation the tool meant, as this service's unit quaternion
(active, Hamilton, as everywhere in the core).

Readings that give the same rotation whatever the numbers are one *candidate*
with several names: a JPL quaternion has the components of the Hamilton one of
the same rotation (docs/conventions.md, "JPL quaternions"), and a row-major
matrix of the frame transformation is a column-major matrix of the rotation.
The passive reading of any kind is the inverse rotation of its active reading
(the frame transformation undoes the rotation).

Counts: 3 numbers are Euler angles (12 sequences, intrinsic or extrinsic), a
rotation vector (radians or degrees), modified Rodrigues parameters or a Gibbs
vector; 4 are a quaternion (scalar first or last) or an axis and an angle (the
angle last or first, radians or degrees); 9 are a matrix (rows or columns).
Numbers that cannot be read so (a zero quaternion or axis, a Gibbs vector...)
simply give no candidate of that kind.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial

import numpy as np

from .arrays import FloatArray
from .axis_angle import precise_from_axis_angle
from .davenport import precise_from_davenport
from .errors import InvalidValueError
from .gibbs import precise_from_gibbs
from .matrix import precise_from_matrix
from .mrp import precise_from_mrp
from .quaternion import conjugate
from .rotation_vector import precise_from_rotation_vector
from .unit import precise_from_wxyz, rounded

__all__ = ["COUNT_WORDS", "KINDS", "Reading", "candidates"]

#: The kinds of reading, by how many numbers they take.
KINDS = {
    3: ("euler", "rotation_vector", "mrp", "gibbs"),
    4: ("quaternion", "axis_angle"),
    9: ("matrix",),
}
#: The counts of numbers some kind reads, in words.
COUNT_WORDS = "3, 4 or 9"
_SEQUENCES = tuple(a + b + c for a in "xyz" for b in "xyz" for c in "xyz" if a != b and b != c)


@dataclass(frozen=True)
class Reading:
    """One set of conventions for a tool's numbers (fields that do not apply are None).

    ``order``: a quaternion's ``wxyz`` or ``xyzw``; axis-angle's ``axis, angle`` or
    ``angle, axis``; a matrix's ``rows`` or ``columns`` (the nine numbers row by row,
    or column by column); an engine's Euler angles, ``x, y, z`` (Unity's, about the
    axes in that order) or ``pitch, yaw, roll`` (Unreal's), not in the order of the
    turns (:mod:`.readings_in_axes`). ``passive``: the numbers describe the frame
    transformation. ``axes``: the coordinate system the numbers are written in (None:
    the known pose's, or none named).
    """

    kind: str
    passive: bool
    order: str | None = None
    algebra: str | None = None
    sequence: str | None = None
    intrinsic: bool | None = None
    degrees: bool | None = None
    axes: str | None = None


Found = list[tuple[tuple[Reading, ...], FloatArray]]


def _attempt(make: Callable[[], FloatArray]) -> FloatArray | None:
    """A reading's rotation (float64 unit quaternions, from the precise ones), or None
    where the numbers cannot be so read."""
    try:
        return np.asarray(rounded(make()))
    except InvalidValueError:
        return None


def _quaternions(n: FloatArray) -> Found:
    found: Found = []
    for order, wxyz in (("wxyz", n), ("xyzw", n[[3, 0, 1, 2]])):
        q = _attempt(partial(precise_from_wxyz, wxyz))
        if q is None:
            continue
        hamilton = Reading("quaternion", False, order, "hamilton")
        # A JPL quaternion has the components of the Hamilton quaternion of the same
        # rotation (its C(q) is that rotation's frame transformation): the algebras
        # differ in products, not in what one quaternion's numbers mean.
        found.append(((hamilton, replace(hamilton, algebra="jpl")), q))
        passive = replace(hamilton, passive=True)
        found.append(((passive, replace(passive, algebra="jpl")), conjugate(q)))
    return found


def _matrices(n: FloatArray) -> Found:
    q = _attempt(partial(precise_from_matrix, n.reshape(3, 3), orthonormalize=True))
    if q is None:
        return []
    by_rows = Reading("matrix", False, "rows")
    # Columns read as rows are the transpose: the frame transformation's matrix.
    return [
        ((by_rows, Reading("matrix", True, "columns")), q),
        ((replace(by_rows, passive=True), Reading("matrix", False, "columns")), conjugate(q)),
    ]


#: The coordinate axes of every Euler sequence, (12, 3, 3): Euler angles are Davenport
#: angles about them, so that all 12 sequences convert in one batch.
_SEQUENCE_AXES = np.eye(3)[[["xyz".index(axis) for axis in sequence] for sequence in _SEQUENCES]]


def _singles(n: FloatArray) -> list[tuple[list[Reading], Callable[[], FloatArray]]]:
    """The active readings of the kinds that have no equivalent names, in batches, and how
    to make each batch's rotations ``(k, 4)``."""
    found: list[tuple[list[Reading], Callable[[], FloatArray]]] = []
    for degrees in (False, True):
        if len(n) == 4:
            for order, axis, angle in (("axis, angle", n[:3], n[3]), ("angle, axis", n[1:], n[0])):
                reading = Reading("axis_angle", False, order, degrees=degrees)
                make = partial(precise_from_axis_angle, axis[None], angle[None], degrees=degrees)
                found.append(([reading], make))
            continue
        for intrinsic in (True, False):
            readings = [
                Reading("euler", False, sequence=sequence, intrinsic=intrinsic, degrees=degrees)
                for sequence in _SEQUENCES
            ]
            make = partial(
                precise_from_davenport, _SEQUENCE_AXES, n, intrinsic=intrinsic, degrees=degrees
            )
            found.append((readings, make))
        vector = partial(precise_from_rotation_vector, n[None], degrees=degrees)
        found.append(([Reading("rotation_vector", False, degrees=degrees)], vector))
    if len(n) == 3:
        found.append(([Reading("mrp", False)], partial(precise_from_mrp, n[None])))
        found.append(([Reading("gibbs", False)], partial(precise_from_gibbs, n[None])))
    return found


def candidates(
    numbers: FloatArray, kind: str | None = None
) -> tuple[list[tuple[Reading, ...]], FloatArray]:
    """Every candidate reading of ``numbers`` (3, 4 or 9 finite floats; ``kind`` limits
    them to one kind), each a tuple of equivalent readings, and their rotations as
    unit quaternions ``(K, 4)``, in one fixed order.

    :class:`InvalidValueError` when no kind takes that many numbers.
    """
    n = np.asarray(numbers, dtype=np.float64).reshape(-1)
    kinds = KINDS.get(len(n), ())
    if kind is not None:
        kinds = tuple(k for k in kinds if k == kind)
    if kind is not None and kind not in kinds:
        counts = [count for count, names in KINDS.items() if kind in names]
        raise InvalidValueError(f"{kind} takes {counts[0]} numbers, got {len(n)}")
    if not kinds:
        wanted = "; ".join(f"{count}: {', '.join(k)}" for count, k in KINDS.items())
        raise InvalidValueError(f"expected {COUNT_WORDS} numbers, got {len(n)} numbers ({wanted})")
    groups: Found = []
    if "quaternion" in kinds:
        groups += _quaternions(n)
    if "matrix" in kinds:
        groups += _matrices(n)
    for readings, make in _singles(n):
        q = _attempt(make) if readings[0].kind in kinds else None
        if q is None:
            continue
        inverse = conjugate(q)
        for reading, one, inverted in zip(readings, q, inverse, strict=True):
            # the active reading, and the passive one: its inverse
            groups.append(((reading,), one))
            groups.append(((replace(reading, passive=True),), inverted))
    if not groups:
        return [], np.empty((0, 4))
    return [names for names, _ in groups], np.stack([np.asarray(q) for _, q in groups])
