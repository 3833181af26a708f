"""Coordinate systems other tools write their numbers in, and the change of basis between them.

A system says which physical direction each of its axes points along, as three
letters: of a body, F/B (forward, back), L/R (left, right), U/D (up, down); of the
world, E/W (east, west), N/S (north, south), U/D. Each of the three pairs appears
once, in any order; the handedness follows from the letters (``FLU``, ROS's body, is
right-handed; ``RUF``, Unity's, left-handed). Named systems are spellings with a name.

A rotation written in system A is the same physical rotation written in B as
R_B = P R_A Pᵀ, P the signed permutation that takes coordinates in A to coordinates
in B. R_B is a proper rotation even when P is not (det P = −1 between handednesses):
the quaternion (w, v) becomes (w, det P · P v). Every map here is a signed
permutation of the numbers, so it is exact: A to B and back is the identity, bit for
bit. Body and world systems share no directions but up and down, so none maps to the
other: that takes a pose, not a change of basis.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .arrays import FloatArray
from .errors import InvalidValueError
from .matrix import precise_from_matrix
from .unit import precise_multiply

#: The unit vector of each direction in the family's right-handed reference system
#: (FLU for a body, ENU for the world).
_BODY = {"F": (1, 0, 0), "B": (-1, 0, 0), "L": (0, 1, 0), "R": (0, -1, 0)}
_WORLD = {"E": (1, 0, 0), "W": (-1, 0, 0), "N": (0, 1, 0), "S": (0, -1, 0)}
_VERTICAL = {"U": (0, 0, 1), "D": (0, 0, -1)}
#: The three pairs of opposite directions of each family: a spelling has one of each.
LETTER_PAIRS = {"body": ("FB", "LR", "UD"), "world": ("EW", "NS", "UD")}
_WORDS = {
    "F": "forward",
    "B": "back",
    "L": "left",
    "R": "right",
    "U": "up",
    "D": "down",
    "E": "east",
    "W": "west",
    "N": "north",
    "S": "south",
}

#: Named systems: the letters of +x, +y, +z.
NAMED = {
    "ros": "FLU",  # REP 103, a body
    "flu": "FLU",
    "frd": "FRD",  # aircraft and PX4 bodies
    "enu": "ENU",  # REP 103's world
    "ned": "NED",  # aircraft and PX4's world
    "opencv": "RDF",  # a camera: x right, y down, looking along z
    "opengl": "RUB",  # a camera: x right, y up, looking along −z
    "unity": "RUF",  # left-handed
    "unreal": "FRU",  # left-handed
    "blender": "LBU",  # a model's own: its front faces −y, the front view looks along +y
    "gltf": "LUF",  # an asset's own: its front faces +z, its left side +x
}


@dataclass(frozen=True)
class AxisSystem:
    """A coordinate system: ``rows[i]`` is the reference-system unit vector of axis i,
    so that coordinates in it are ``rows @ v`` for coordinates v in the reference."""

    name: str
    letters: str
    family: str  # "body" or "world"
    rows: tuple[tuple[int, int, int], ...]

    @property
    def right_handed(self) -> bool:
        return round(float(np.linalg.det(np.array(self.rows)))) == 1

    @property
    def words(self) -> tuple[str, str, str]:
        """The direction of +x, +y and +z, as words: ``("right", "up", "forward")``."""
        first, second, third = (_WORDS[letter] for letter in self.letters)
        return first, second, third

    def describe(self) -> str:
        words = ", ".join(f"{axis} {word}" for axis, word in zip("xyz", self.words, strict=True))
        hand = "right-handed" if self.right_handed else "left-handed"
        return f"{self.name} ({words}; {hand})"


def axis_system(spelling: str) -> AxisSystem:
    """The system a name (``"ros"``, ``"unity"``, …) or three letters (``"RDF"``) stand
    for, case-insensitive; :class:`InvalidValueError` saying what is wrong otherwise."""
    key = spelling
    # ASCII letters only, as given: str.upper would read "ﬂu" (a ligature) as FLU.
    letters = NAMED.get(key.lower(), key.upper()) if key.isascii() else ""
    if len(letters) != 3 or any(letter not in _WORDS for letter in letters):
        raise InvalidValueError(
            f"unknown axes {spelling!r}: a name ({', '.join(sorted(NAMED))}) or three "
            "letters, one of each pair F/B, L/R, U/D (a body) or E/W, N/S, U/D (the world)"
        )
    horizontal = _BODY if any(letter in _BODY for letter in letters) else _WORLD
    family = "body" if horizontal is _BODY else "world"
    directions = {**horizontal, **_VERTICAL}
    if any(letter not in directions for letter in letters):
        raise InvalidValueError(
            f"axes {spelling!r} mix a body's directions (F/B, L/R) with the world's (E/W, N/S)"
        )
    rows = tuple(directions[letter] for letter in letters)
    if abs(round(float(np.linalg.det(np.array(rows))))) != 1:
        raise InvalidValueError(
            f"axes {spelling!r} name a direction twice: each pair once, as "
            + ("F/B, L/R, U/D" if family == "body" else "E/W, N/S, U/D")
        )
    name = key.lower() if key.lower() in NAMED else letters
    return AxisSystem(name, letters, family, rows)


@dataclass(frozen=True)
class ChangeOfBasis:
    """Coordinates in ``source`` to coordinates in ``target``: component i of the result
    is ``signs[i]`` times component ``order[i]`` of the input (P = the signed
    permutation matrix of that)."""

    source: AxisSystem
    target: AxisSystem
    order: tuple[int, int, int]
    signs: tuple[int, int, int]

    @property
    def determinant(self) -> int:
        # A permutation of three is even exactly when it is a cyclic shift of (0, 1, 2).
        even = self.order in ((0, 1, 2), (1, 2, 0), (2, 0, 1))
        return (1 if even else -1) * self.signs[0] * self.signs[1] * self.signs[2]

    @property
    def matrix(self) -> FloatArray:
        p = np.zeros((3, 3))
        for i, (j, sign) in enumerate(zip(self.order, self.signs, strict=True)):
            p[i, j] = sign
        return p

    def vectors(self, v: Any) -> FloatArray:
        """P v for vectors ``(..., 3)``: exact."""
        # np.take keeps the result C-contiguous (an index array there would not).
        result: FloatArray = np.take(np.asarray(v, dtype=np.float64), self.order, axis=-1)
        result *= np.array(self.signs, dtype=np.float64)
        return result

    def quaternions(self, q: Any, *, in_place: bool = False) -> FloatArray:
        """(w, det P · P v) for quaternions ``(..., 4)`` written w, x, y, z (or precise
        ones, ``(..., 4, 2)``, each part the same): exact. ``in_place``: ``q`` (a float64
        array the caller owns) may be overwritten, where the change only flips signs
        (OpenCV's camera to OpenGL's), and is then the answer: no new array."""
        q = np.asarray(q, dtype=np.float64)
        order = [0, *(1 + j for j in self.order)]
        signs = np.array([1, *(self.determinant * s for s in self.signs)], dtype=np.float64)
        precise = q.ndim >= 2 and q.shape[-2:] == (4, 2)
        if in_place and self.order == (0, 1, 2) and q.flags.writeable:
            result: FloatArray = q
        else:
            # np.take keeps the result C-contiguous (an index array there would not).
            result = np.take(q, order, axis=-2 if precise else -1)
        result *= signs[:, None] if precise else signs
        return result

    def vector_one(self, v: tuple[float, ...]) -> tuple[float, ...]:
        """:meth:`vectors` of one vector held as a 3-tuple."""
        return tuple(sign * v[j] for j, sign in zip(self.order, self.signs, strict=True))

    def quaternion_one(self, q: tuple[Any, ...]) -> tuple[Any, ...]:
        """:meth:`quaternions` of one quaternion held as a 4-tuple, of floats or of the
        (high, low) pairs of a precise one."""
        determinant = self.determinant
        picked = [(1, q[0])] + [
            (determinant * sign, q[1 + j]) for j, sign in zip(self.order, self.signs, strict=True)
        ]
        return tuple(
            tuple(sign * part for part in value) if isinstance(value, tuple) else sign * value
            for sign, value in picked
        )

    def axial_vectors(self, v: Any) -> FloatArray:
        """det P · P v for axial vectors ``(..., 3)`` (rotation vectors, angular
        velocities): exact. They keep their sense of turning in each system's own
        handedness, so a reflection of the axes flips them once more."""
        result: FloatArray = self.vectors(v) * self.determinant
        return result

    def axial_vector_one(self, v: tuple[float, ...]) -> tuple[float, ...]:
        """:meth:`axial_vectors` of one vector held as a 3-tuple."""
        return tuple(self.determinant * value for value in self.vector_one(v))

    @property
    def is_identity(self) -> bool:
        return self.order == (0, 1, 2) and self.signs == (1, 1, 1)

    def matrices(self, r: Any) -> FloatArray:
        """P R Pᵀ for matrices ``(..., 3, 3)``: exact."""
        r = np.asarray(r, dtype=np.float64)
        signs = np.array(self.signs, dtype=np.float64)
        picked = r[..., list(self.order), :][..., :, list(self.order)]
        result: FloatArray = picked * signs[:, None] * signs[None, :]
        return result

    def inverse(self) -> ChangeOfBasis:
        return change_of_basis(self.target, self.source)


def rotation_change(given: RotationAxes, wanted: RotationAxes) -> RotationChange:
    """The change from rotations written in ``given`` to rotations written in ``wanted``;
    :class:`InvalidValueError` where a target or a source would change between a
    body's system and the world's."""
    return RotationChange(
        change_of_basis(given.target, wanted.target), change_of_basis(given.source, wanted.source)
    )


def change_of_basis(source: AxisSystem | str, target: AxisSystem | str) -> ChangeOfBasis:
    """The change of basis from ``source`` to ``target`` (systems or their spellings);
    :class:`InvalidValueError` between a body's system and the world's."""
    a = source if isinstance(source, AxisSystem) else axis_system(source)
    b = target if isinstance(target, AxisSystem) else axis_system(target)
    if a.family != b.family:
        raise InvalidValueError(
            f"{a.describe()} is a {a.family}'s system and {b.describe()} a {b.family}'s: "
            "no change of basis relates them (a body's attitude in the world names both "
            "systems, world/body: ned/frd, enu/flu)"
        )
    p = np.array(b.rows) @ np.array(a.rows).T  # v_B = S_B S_Aᵀ v_A
    order = tuple(int(np.flatnonzero(row)[0]) for row in p)
    signs = tuple(int(row[j]) for row, j in zip(p, order, strict=True))
    return ChangeOfBasis(a, b, order, signs)  # type: ignore[arg-type]


@dataclass(frozen=True)
class RotationAxes:
    """The systems a rotation's numbers are written in: its matrix takes coordinates in
    ``source`` to coordinates in ``target`` (x_target = R x_source). Most rotations have
    one system for both; a body's attitude in the world has two, spelled world/body
    (``ned/frd``: PX4's; ``enu/flu``: ROS's)."""

    target: AxisSystem
    source: AxisSystem

    @property
    def one_system(self) -> bool:
        """Whether target and source are one system (``ros/flu`` is: both are FLU)."""
        return self.target.letters == self.source.letters

    @property
    def name(self) -> str:
        if self.one_system:
            return self.target.name
        return f"{self.target.name}/{self.source.name}"

    def inverse(self) -> RotationAxes:
        """The systems of the inverse rotation: source and target swapped."""
        return RotationAxes(self.source, self.target)


def rotation_axes(spelling: str) -> RotationAxes:
    """The systems ``spelling`` names: one system (``"unity"``, ``"RDF"``) or two,
    ``"target/source"`` (``"ned/frd"``); :class:`InvalidValueError` for two systems of
    different handedness (no rotation matrix maps coordinates between them)."""
    parts = spelling.split("/")
    if len(parts) > 2:
        raise InvalidValueError(f"axes {spelling!r}: one system, or two as target/source")
    target = axis_system(parts[0])
    source = axis_system(parts[-1])
    if target.right_handed != source.right_handed:
        raise InvalidValueError(
            f"axes {spelling!r}: {target.describe()} and {source.describe()} differ in "
            "handedness, so the matrix between their coordinates is a reflection, no rotation"
        )
    return RotationAxes(target, source)


@dataclass(frozen=True)
class RotationChange:
    """A rotation written in one :class:`RotationAxes` to the same one written in
    another: R' = P_t R P_sᵀ, P_t and P_s the changes of basis of the targets and of
    the sources. With P_t = P_s (one system to another) a signed permutation of the
    quaternion, exact; otherwise R' = (P_t P_sᵀ)(P_s R P_sᵀ), the second factor that
    permutation and the first a rotation by multiples of quarter turns, whose
    quaternion (components 0, ±1/2, ±√½, ±1) multiplies in double-double: the answer
    is rounded once."""

    target: ChangeOfBasis
    source: ChangeOfBasis

    @property
    def is_identity(self) -> bool:
        return self.target.is_identity and self.source.is_identity

    @property
    def _correction(self) -> FloatArray | None:
        """The precise quaternion ``(4, 2)`` of P_t P_sᵀ, or None where it is I."""
        if self.target.order == self.source.order and self.target.signs == self.source.signs:
            return None
        c = self.target.matrix @ self.source.matrix.T
        found: FloatArray = precise_from_matrix(c)
        return found

    def precise(self, q: Any, *, in_place: bool = False) -> Any:
        """Precise unit quaternion(s): 4 (high, low) pairs, or an array ``(..., 4, 2)``
        (``in_place``: as :meth:`ChangeOfBasis.quaternions`)."""
        single = isinstance(q, tuple)
        moved: Any = (
            self.source.quaternion_one(q)
            if single
            else self.source.quaternions(q, in_place=in_place)
        )
        correction = self._correction
        if correction is None:
            return moved
        if single:
            pairs = tuple(tuple(float(x) for x in part) for part in correction)
            return precise_multiply.one(pairs, moved)
        return precise_multiply(correction, moved)
