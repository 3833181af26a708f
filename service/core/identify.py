"""The convention finder: which readings of a tool's numbers reproduce what it meant.

The candidates are those of :mod:`.readings`. What the tool meant comes either as
a *known* rotation (the pose the numbers were printed for), or as *vectors*: some
vectors before and after the tool rotated them. A candidate's residual is the
angle by which its rotation misses: the geodesic distance to the known rotation,
or the largest angle between a rotated ``before`` and its ``after``. Every
candidate is evaluated in one batch.

Printed numbers are rounded, so the residual of the true reading is not 0. The
default tolerance of a candidate is the larger of :data:`TOLERANCE_FLOOR` and
how far rounding the numbers (and the vectors) to their printed digits can move
its rotation at most (:func:`rounding_bound`). The print's precision is read
from the numbers themselves (:func:`printed_half_units`): tools print short
(``tf2_echo`` 3 decimals, MATLAB's ``format short`` 4, many programs ``%.2f``),
and JSON drops trailing zeros, which only makes a print look shorter. Prints are
taken to show at least :data:`SHORTEST_DECIMALS` decimals or
:data:`SHORTEST_SIGNIFICANT` significant digits, so that 1, 0, 0, 0 is not read
as rounded by 0.5. A reading whose default tolerance exceeds
:data:`TOLERANCE_CEILING` is too coarse to tell from chance (degrees printed with
3 significant digits, read as radians): it matches only under a given tolerance.

The answer's *margin* says how sure the best match is: the smallest ratio of
residual to tolerance among the other candidates that may match (:func:`margin`).
Above 1 no other reading fits; the print's rounding would have to be ``margin``
times what its digits allow for the next reading to fit. At most 1: a tie.
"""

from __future__ import annotations

from dataclasses import dataclass
from decimal import Decimal

import numpy as np

from .arrays import FloatArray
from .errors import InvalidValueError
from .geodesic import distance
from .matrix import fast_matrix_from_quaternion
from .nearest import ORTHOGONALITY_TOLERANCE
from .quaternion import vector_norm
from .readings import Reading, candidates
from .readings_in_axes import candidates_in_axes

__all__ = [
    "MAX_VECTORS",
    "SHORTEST_DECIMALS",
    "SHORTEST_SIGNIFICANT",
    "TOLERANCE_CEILING",
    "TOLERANCE_FLOOR",
    "Candidate",
    "Identification",
    "identify",
    "margin",
    "printed_half_units",
    "rounding_bound",
]

#: The smallest default tolerance, rad: the rounding of 6 or 7 printed digits.
TOLERANCE_FLOOR = 1e-6
#: A reading whose rounding alone can move its rotation further than this (rad) is too
#: coarse to tell from chance (a ball of 0.05 rad holds 7e-6 of all rotations, and a
#: finder reading every named system tries 800 candidates; of the true readings of
#: prints with 2 decimals or 3 significant digits, the largest, MRPs of 2 decimals
#: near the identity, need 0.035): it matches only under a given ``tolerance``.
TOLERANCE_CEILING = 0.05
#: The shortest prints read without a tolerance: at least this many decimals, or at
#: least SHORTEST_SIGNIFICANT significant digits (whichever allows more rounding).
#: Fewer would read 1, 0, 0, 0 as anything within 0.5 of it; shorter prints need
#: ``tolerance``.
SHORTEST_DECIMALS = 2
SHORTEST_SIGNIFICANT = 3
#: How many of the nearest candidates are answered when none matches.
NEAREST = 5
#: The most vectors one identification takes: a few that are not parallel tell the
#: readings apart, and every reading rotates every vector (K × N × 3 numbers).
MAX_VECTORS = 1000
#: Beyond this, a quaternion's norm or a matrix's orthogonality is not rounding.
FAR_FROM_ROUNDING = 1e-3


@dataclass(frozen=True)
class Candidate:
    """One candidate: its equivalent readings, rotation, residual (rad), tolerance (rad)."""

    readings: tuple[Reading, ...]
    quaternion: FloatArray
    residual: float
    tolerance: float


@dataclass(frozen=True)
class Identification:
    """The matches (best first), or, when none, the nearest candidates and hints."""

    matches: list[Candidate]
    nearest: list[Candidate]
    tried: int
    hints: list[str]
    #: The before vectors span at most a line (vectors mode): turns about it all fit.
    one_direction: bool
    #: When something matches: the least residual / tolerance of the other candidates.
    margin: float | None = None


def _decimal_digits(value: float) -> tuple[int, int]:
    """(significant digits, exponent of the last one) of the shortest repr of ``value``."""
    _, digits, exponent = Decimal(repr(value)).normalize().as_tuple()
    return len(digits), int(exponent)  # finite numbers only: the exponent is an int


def printed_half_units(values: FloatArray) -> FloatArray:
    """Half a unit in the last printed digit of each number, as far as they show it.

    A tool prints with fixed decimals (``%.3f``) or fixed significant digits
    (``%.4g``); which one is not known, so each number's rounding is taken as the
    larger the two allow: the most decimals any number shows, or the most
    significant digits any number shows (a print shows at least what its longest
    number shows: trailing zeros lost in JSON only hide digits). At least
    :data:`SHORTEST_DECIMALS` decimals or :data:`SHORTEST_SIGNIFICANT` significant
    digits of the largest number are taken as printed, whichever is coarser. A
    number's own digits bound it too: 0.5 cannot have been rounded by more than 0.05.
    """
    flat = np.asarray(values, dtype=np.float64).reshape(-1)
    shown = [_decimal_digits(float(x)) if x != 0 else None for x in flat]
    known = [s for s in shown if s is not None]
    if not known:
        return np.full(flat.shape, 0.5 * 10.0**-SHORTEST_DECIMALS)
    leading = [count - 1 + last for count, last in known]
    significant = max(SHORTEST_SIGNIFICANT, *(count for count, _ in known))
    shortest = min(SHORTEST_DECIMALS, SHORTEST_SIGNIFICANT - 1 - max(leading))
    decimals = max(shortest, *(-last for _, last in known))
    fixed = 10.0**-decimals
    half_units = []
    for s in shown:
        if s is None:
            half_units.append(0.5 * fixed)
            continue
        count, last = s
        relative = 10.0 ** (count - 1 + last - significant + 1)
        half_units.append(0.5 * min(10.0**last, max(fixed, relative)))
    return np.array(half_units)


def _length(v: FloatArray) -> float:
    """|v| of a flat array, by hypot: no overflow for numbers near 1e308."""
    return float(vector_norm(np.ravel(v)))


def _angle_of_tilt(error: float, length: float) -> float:
    """The largest angle a vector of ``length`` turns when moved by ``error``."""
    return float(np.arcsin(min(1.0, error / length))) if length > 0 else np.pi


def _least_length(numbers: FloatArray, error: float) -> float:
    """The shortest vector within ``error`` of ``numbers``: where MRPs and Gibbs vectors
    are the most sensitive of the rounding's reach."""
    return max(0.0, _length(numbers) - error)


def rounding_bound(reading: Reading, numbers: FloatArray, half_units: FloatArray) -> float:
    """How far (rad) rounding ``numbers`` by ``half_units`` can move ``reading``'s rotation.

    Each bound is the Lipschitz constant of the reading's map to SO(3) (first order,
    plus a margin): a quaternion's direction moves at most asin(|δ|/|q|) and its
    rotation twice that; a matrix's nearest rotation moves at most |δM|_F / σ_min; Euler
    angles move the rotation by at most the sum of their errors; a rotation vector
    by at most its error; MRPs p by 4|δ| / (1 + |p|²) and Gibbs vectors g by
    2|δ| / √(1 + |g|²) (the largest derivatives, along and across the vector, at the
    shortest vector within |δ|); an axis-angle by the angle's error plus twice the
    axis's tilt.
    """
    unit = np.pi / 180 if reading.degrees else 1.0
    size = _length(half_units)
    if reading.kind == "quaternion":
        bound = 2 * _angle_of_tilt(size, _length(numbers))
    elif reading.kind == "matrix":
        scale = float(np.max(np.abs(numbers)))
        smallest = float(np.linalg.svd(numbers.reshape(3, 3) / scale, compute_uv=False)[-1])
        bound = (size / scale) / smallest if smallest > 0 else np.pi
    elif reading.kind == "euler":
        bound = float(np.sum(half_units)) * unit
    elif reading.kind == "rotation_vector":
        bound = size * unit
    elif reading.kind == "mrp":
        scale = float(np.hypot(1, _least_length(numbers, size)))
        bound = 4 * (size / scale) / scale  # not / scale**2: it overflows for 1e300
    elif reading.kind == "gibbs":
        bound = 2 * size / np.hypot(1, _least_length(numbers, size))
    else:  # axis_angle
        axis, angle = (slice(0, 3), 3) if reading.order == "axis, angle" else (slice(1, 4), 0)
        tilt = _angle_of_tilt(_length(half_units[axis]), _length(numbers[axis]))
        bound = float(half_units[angle]) * unit + 2 * tilt
    # The margin covers second-order terms and float rounding; beyond π every rotation fits.
    return min(np.pi, 1.01 * bound)


def _vector_angles(rotated: FloatArray, after: FloatArray) -> FloatArray:
    """The angle between each rotated vector and its after vector, (..., N) rad."""
    cross = np.linalg.norm(np.cross(rotated, after), axis=-1)
    angles: FloatArray = np.arctan2(cross, np.sum(rotated * after, axis=-1))
    return angles


def _vectors_rounding(before: FloatArray, after: FloatArray) -> float:
    """How far rounding the vectors to their printed digits can turn an after vector
    from its rotated before vector, rad: the tilts of the two add."""

    def tilts(vectors: FloatArray) -> FloatArray:
        errors = vector_norm(printed_half_units(vectors).reshape(-1, 3))
        lengths = vector_norm(vectors)
        return np.arcsin(np.minimum(1.0, errors / lengths))

    return float(np.max(tilts(before) + tilts(after)))


def _residuals(
    q: FloatArray, known: FloatArray | None, vectors: tuple[FloatArray, FloatArray] | None
) -> FloatArray:
    if known is not None:
        return np.asarray(distance(q, known[None, :]))
    assert vectors is not None
    before, after = vectors
    rotated = np.einsum("kij,nj->kni", fast_matrix_from_quaternion(q), before)
    worst: FloatArray = np.max(_vector_angles(rotated, after[None]), axis=-1)
    return worst


def _hints(
    numbers: FloatArray,
    kind: str | None,
    vectors: tuple[FloatArray, FloatArray] | None,
    coarse: list[Candidate],
) -> list[str]:
    """What about the numbers (or vectors) explains that nothing fits; ``coarse``: the
    candidates that fit only within a tolerance beyond the ceiling."""
    hints = []
    if coarse:
        hints.append(
            f"{len(coarse)} interpretations fit only because the numbers are too coarse for "
            f"them to tell (their rounding allows more than {TOLERANCE_CEILING:g} rad): give "
            "more digits, or tolerance to accept them"
        )
    size = len(numbers)
    if size == 9 and kind in (None, "matrix"):
        m = numbers.reshape(3, 3)
        with np.errstate(over="ignore", invalid="ignore"):  # 1e300 entries: inf says it
            determinant = float(np.linalg.det(m))
            error = float(np.max(np.abs(m.T @ m - np.eye(3))))
        if determinant <= 0:
            hints.append(
                f"the 9 numbers have determinant {determinant:.6g}: a reflection (or singular), "
                "not a rotation; a left-handed frame, or one axis flipped?"
            )
        elif error > FAR_FROM_ROUNDING:
            hints.append(
                f"the 9 numbers are not an orthogonal matrix (max |MᵀM − I| = {error:.3g}, "
                f"a rotation's is below {ORTHOGONALITY_TOLERANCE:g}): are they a rotation, "
                "or scaled, or part of a transform with translation?"
            )
    if size == 4 and kind in (None, "quaternion"):
        length = _length(numbers)
        if abs(length - 1) > FAR_FROM_ROUNDING:
            hints.append(
                f"the 4 numbers have norm {length:.6g}, not 1: as a quaternion they were not "
                "normalized (they are read normalized); or they are an axis and an angle"
            )
    if vectors is not None:
        before, after = (vector_norm(v) for v in vectors)
        with np.errstate(over="ignore", under="ignore", divide="ignore"):
            ratio = after / before  # may overflow for 1e308 against 1e-308: inf says it
            worst = float(ratio[np.argmax(np.abs(np.log(ratio)))])
        if abs(worst - 1) > FAR_FROM_ROUNDING:
            hints.append(
                f"a rotation keeps lengths, but |after| / |before| = {worst:.6g}: are these "
                "the same vectors, in the same units?"
            )
    hints.append(
        "the tool may use a convention not enumerated here (a left-handed frame, a "
        "different pose than the one given, or numbers printed with fewer than "
        f"{SHORTEST_DECIMALS} decimals and {SHORTEST_SIGNIFICANT} significant digits: "
        "then give tolerance)"
    )
    return hints


def _directions(vectors: FloatArray) -> FloatArray:
    """Each vector scaled to length 1 (vectors of 1e-300 or 1e300 included)."""
    scaled: FloatArray = vectors / vector_norm(vectors)[:, None]
    return scaled


def _spans_one_direction(units: FloatArray) -> bool:
    singular = np.linalg.svd(units, compute_uv=False)
    return len(singular) < 2 or bool(singular[1] <= 1e-6 * singular[0])


def margin(
    residuals: FloatArray, tolerances: FloatArray, best: int, ceiling: float = np.inf
) -> float | None:
    """How far candidate ``best`` stands from the rest: the least residual / tolerance of
    the other candidates whose tolerance is within ``ceiling`` (those beyond it are too
    coarse to tell anything, and never match). None when there is none; at most 1
    exactly when another candidate matches too."""
    ratios = np.where(tolerances <= ceiling, residuals / tolerances, np.inf)
    others = np.delete(ratios, best)
    least = float(np.min(others)) if len(others) else np.inf
    return least if np.isfinite(least) else None


def identify(
    numbers: FloatArray,
    kind: str | None = None,
    *,
    known: FloatArray | None = None,
    vectors: tuple[FloatArray, FloatArray] | None = None,
    tolerance: float | None = None,
    axes: str | None = None,
) -> Identification:
    """Every candidate reading of ``numbers`` that reproduces ``known`` (a unit
    quaternion) or maps ``vectors`` = (before, after), each ``(N, 3)``, within its
    tolerance (``tolerance``, or the default of the module docstring), best first.
    ``axes``: the coordinate system ``known`` (or the vectors) is written in; the
    numbers are then read in every system of its family too
    (:func:`.readings_in_axes.candidates_in_axes`).

    :class:`InvalidValueError` for a count no kind reads (see :func:`.readings.candidates`)
    or vectors that cannot be compared (zero, non-finite): the path names the field.
    """
    flat = np.asarray(numbers, dtype=np.float64).reshape(-1)
    if vectors is not None:
        for name, v in zip(("before", "after"), vectors, strict=True):
            zero = np.flatnonzero(np.max(np.abs(v), axis=-1) == 0)
            if len(zero):
                raise InvalidValueError("a zero vector has no direction", (name, int(zero[0])))
    groups, q = candidates(flat, kind) if axes is None else candidates_in_axes(flat, kind, axes)
    directions = None if vectors is None else (_directions(vectors[0]), _directions(vectors[1]))
    residuals = _residuals(q, known, directions) if len(q) else np.empty(0)
    extra = _vectors_rounding(*vectors) if vectors is not None else 0.0
    half_units = printed_half_units(flat)
    bounds: dict[tuple[object, ...], float] = {}  # one per kind, order and unit
    keys = [(names[0].kind, names[0].order, names[0].degrees) for names in groups]
    for key, names in zip(keys, groups, strict=True):
        if key not in bounds:
            bound = rounding_bound(names[0], flat, half_units) + extra
            bounds[key] = min(np.pi, max(TOLERANCE_FLOOR, bound))
    limits = np.array([tolerance if tolerance is not None else bounds[key] for key in keys])
    limits = limits.reshape(len(groups))

    def candidate(k: int) -> Candidate:  # made for the answered ones only: K may be 1000
        return Candidate(groups[k], q[k], float(residuals[k]), float(limits[k]))

    order = np.argsort(residuals, kind="stable")  # stable: ties keep the readings' order
    # Without a given tolerance, a reading too coarse to tell is never a match.
    ceiling = np.inf if tolerance is not None else TOLERANCE_CEILING
    fits = (residuals <= limits) & (limits <= ceiling)
    matches = [candidate(int(k)) for k in order if fits[k]]
    one_direction = directions is not None and _spans_one_direction(directions[0])
    tried = sum(len(names) for names in groups)
    if matches:
        sure = margin(residuals, limits, int(order[0]), ceiling)
        return Identification(matches, [], tried, [], one_direction, sure)
    coarse = [candidate(int(k)) for k in order if residuals[k] <= limits[k]]
    ranked = [candidate(int(k)) for k in order[:NEAREST]]
    return Identification([], ranked, tried, _hints(flat, kind, vectors, coarse), False)
