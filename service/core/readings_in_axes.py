"""The readings of a tool's numbers in every named coordinate system (issue 25, part 3).

A tool writes its numbers in its own axes: a quaternion printed by Unity is written
in Unity's (x right, y up, z forward, left-handed) and read with the same formulas
as any other. When the known pose is written in a system K, every candidate of
:mod:`.readings` is read in each named system S of K's family (a body's or the
world's: no change of basis crosses them), and its rotation changed from S into K
(:mod:`.axes`: a signed permutation of the quaternion, exact), all in one batch.

Engines' own Euler angles are readings of their own system alone, in degrees
(docs/conventions.md, "Coordinate systems of other tools"): Unity's
``Quaternion.Euler(x, y, z)`` turns z about z, x about x, y about y (extrinsic
``zxy``, the angles printed by axis, not in the order of the turns); Unreal's
``FRotator(Pitch, Yaw, Roll)`` is extrinsic ``xyz`` with angles (−Roll, −Pitch, Yaw).

Euler readings of two systems whose turns are the same turns about the known
system's axes, in the same order and senses, are one rotation for any numbers
(ROS's ``xyz`` is glTF's ``zxy``; FRD's intrinsic ``xyz`` is Blender's extrinsic
``yxz``, passive): one candidate, its readings ``equivalent``, not a tie to tell
apart.

A known pose written in two systems (target/source, an attitude) has its numbers
read in that pair alone: the pairs of a family's systems are too many to tell apart.
"""

from __future__ import annotations

from dataclasses import replace
from functools import cache

import numpy as np

from .arrays import FloatArray
from .axes import NAMED, AxisSystem, ChangeOfBasis, axis_system, change_of_basis, rotation_axes
from .davenport import precise_from_davenport
from .quaternion import conjugate
from .readings import Reading, candidates
from .unit import rounded

__all__ = ["ENGINE_EULER", "candidates_in_axes", "family_systems"]

#: An engine's Euler angles: (order, the sequence of the turns, extrinsic, and the turns'
#: angles as (index into the printed numbers, sign)).
ENGINE_EULER: dict[str, tuple[str, str, tuple[tuple[int, int], ...]]] = {
    "unity": ("x, y, z", "zxy", ((2, 1), (0, 1), (1, 1))),
    "unreal": ("pitch, yaw, roll", "xyz", ((2, -1), (0, -1), (1, 1))),
}


def family_systems(known: AxisSystem) -> list[AxisSystem]:
    """The named systems of ``known``'s family, one per spelling (``flu`` is ``ros``),
    ``known`` first and under the name it was given."""
    systems = {known.letters: known}
    for name in NAMED:
        system = axis_system(name)
        if system.family == known.family:
            systems.setdefault(system.letters, system)
    return list(systems.values())


@cache
def _in(reading: Reading, system: str) -> Reading:
    """``reading`` in ``system``: cached, as the same few hundred recur in every call."""
    return replace(reading, axes=system)


def _engine_euler(
    numbers: FloatArray, systems: list[str]
) -> dict[str, list[tuple[tuple[Reading, ...], FloatArray]]]:
    """Each engine's own Euler readings of 3 numbers (active and passive), in its axes,
    converted in one batch."""
    if not systems:
        return {}
    angles = [[sign * numbers[index] for index, sign in ENGINE_EULER[s][2]] for s in systems]
    axes = np.eye(3)[[["xyz".index(a) for a in ENGINE_EULER[s][1]] for s in systems]]
    q = np.asarray(rounded(precise_from_davenport(axes, angles, intrinsic=False, degrees=True)))
    found: dict[str, list[tuple[tuple[Reading, ...], FloatArray]]] = {}
    for system, one in zip(systems, q, strict=True):
        order, sequence, _ = ENGINE_EULER[system]
        reading = Reading(
            "euler", False, order, sequence=sequence, intrinsic=False, degrees=True, axes=system
        )
        found[system] = [((reading,), one), ((replace(reading, passive=True),), conjugate(one))]
    return found


def _turns(change: ChangeOfBasis) -> dict[str, tuple[str, int]]:
    """Each axis letter of the source, and the target's axis a turn about it is a turn
    about, with the sense (+1: by θ, −1: by −θ): the signed permutation's sign of that
    axis times det P (the reflection's, between handednesses)."""
    return {
        "xyz"[column]: ("xyz"[row], sign * change.determinant)
        for row, (column, sign) in enumerate(zip(change.order, change.signs, strict=True))
    }


def _euler_key(reading: Reading, turns: dict[str, tuple[str, int]]) -> tuple[object, ...] | None:
    """What makes ``reading`` (in a system whose turns are ``turns`` in the known one) the
    same rotation as another for all numbers: its product of turns, left to right, each
    (which angle, about which of the known system's axes, in which sense). Intrinsic
    angles multiply in their order, extrinsic in reverse; a passive reading is the
    inverse, its turns reversed and each the other way."""
    if reading.kind != "euler" or reading.order is not None:
        return None
    factors = [(k, *turns[axis]) for k, axis in enumerate(str(reading.sequence))]
    if not reading.intrinsic:
        factors.reverse()
    if reading.passive:
        factors = [(k, axis, -sense) for k, axis, sense in reversed(factors)]
    return (tuple(factors), reading.degrees)


def _merged(
    groups: list[tuple[Reading, ...]], keys: list[tuple[object, ...] | None], q: FloatArray
) -> tuple[list[tuple[Reading, ...]], FloatArray]:
    """Candidates of one key made one (the first's rotation; the others' readings its
    equivalents)."""
    first: dict[tuple[object, ...], int] = {}
    kept: list[list[Reading]] = []
    rows: list[int] = []
    for index, (names, key) in enumerate(zip(groups, keys, strict=True)):
        if key is not None and key in first:
            kept[first[key]] += names
            continue
        if key is not None:
            first[key] = len(kept)
        kept.append(list(names))
        rows.append(index)
    return [tuple(names) for names in kept], q[rows]


def candidates_in_axes(
    numbers: FloatArray, kind: str | None, axes: str
) -> tuple[list[tuple[Reading, ...]], FloatArray]:
    """:func:`.readings.candidates` of ``numbers`` read in each system of ``axes``'s family
    (``axes`` a spelling :func:`.axes.rotation_axes` takes), each reading saying its
    system, their rotations ``(K, 4)`` written in ``axes``: ``axes``'s own first."""
    groups, q = candidates(numbers, kind)
    known = rotation_axes(axes)
    if known.target != known.source:  # an attitude: read in its own pair only
        return [tuple(_in(r, known.name) for r in names) for names in groups], q
    flat = np.asarray(numbers, dtype=np.float64).reshape(-1)
    systems = family_systems(known.target)
    engines = _engine_euler(
        flat,
        [s.name for s in systems if s.name in ENGINE_EULER]
        if len(flat) == 3 and kind in (None, "euler")
        else [],
    )
    found: list[tuple[Reading, ...]] = []
    keys: list[tuple[object, ...] | None] = []
    rotations: list[FloatArray] = []
    for system in systems:
        into_known = change_of_basis(system, known.target)
        turns = _turns(into_known)
        extra = engines.get(system.name, [])
        named = [tuple(_in(r, system.name) for r in names) for names in groups]
        found += named + [names for names, _ in extra]
        keys += [_euler_key(names[0], turns) for names in groups] + [None] * len(extra)
        mine = np.concatenate([q.reshape(-1, 4), *(one[None] for _, one in extra)])
        rotations.append(into_known.quaternions(mine))
    return _merged(found, keys, np.concatenate(rotations))
