"""/v1/conventions/identify: which conventions another tool's numbers follow."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...core import InvalidValueError
from ...core.identify import (
    MAX_VECTORS,
    TOLERANCE_CEILING,
    Candidate,
    Identification,
    identify,
)
from ...core.readings import COUNT_WORDS
from ...wire.problems import invalid, problem_from_core
from ..axes import system_of
from ..endpoint import Operation
from ..interpretations import description, interpretation, rotation_object
from ..rotations import Batches, rotation_quaternion
from ..schemas import conventions as cs
from .rotations import require_finite

PREFIX = "/v1/conventions"

#: The pose suggested to tell tied interpretations apart: turns about all three axes
#: by different angles, no two of them related by a symmetry of the candidates
#: (tests/core/test_identify.py checks that it separates every reading).
SECOND_POSE: dict[str, Any] = {
    "type": "euler",
    "sequence": "xyz",
    "angles": [30, 20, 10],
    "intrinsic": False,
    "degrees": True,
}


#: Ties whose tolerance reaches this (rad) come from coarse numbers (or a given tolerance
#: as large), not from symmetry: the tolerance beyond which a default one never matches.
COARSE = TOLERANCE_CEILING


def _numbers(value: Any) -> Any:
    """The flat numbers, from a flat list or from 3 rows of 3."""
    array = np.asarray(value, dtype=np.float64)
    if array.size == 0:
        raise invalid(("numbers",), f"expected {COUNT_WORDS} numbers, got none")
    if array.ndim == 2 and array.shape != (3, 3):
        got = " × ".join(map(str, array.shape))
        raise invalid(
            ("numbers",), f"expected {COUNT_WORDS} numbers, flat or as 3 rows of 3, got {got}"
        )
    return array.reshape(-1)  # the count is the core's to check (readings.candidates)


def _vectors(request: cs.IdentifyRequest, batches: Batches) -> tuple[Any, Any]:
    assert request.vectors is not None
    arrays = []
    for name in ("before", "after"):
        value = getattr(request.vectors, name)
        batches.record(("vectors", name), value)
        array = np.atleast_2d(np.asarray(value, dtype=np.float64))
        require_finite(array, ("vectors", name), "must be finite numbers")
        arrays.append(array)
    before, after = arrays
    if before.shape != after.shape:
        raise invalid(
            ("vectors", "after"), f"expected {len(before)} vectors, as before has, got {len(after)}"
        )
    if len(before) == 0:
        raise invalid(("vectors", "before"), "needs at least one vector")
    if len(before) > MAX_VECTORS:
        raise invalid(
            ("vectors", "before"),
            f"at most {MAX_VECTORS} vectors, got {len(before)}: a few that are not parallel "
            "tell the conventions apart",
        )
    return before, after


def _match(candidate: Candidate, numbers: Any) -> dict[str, Any]:
    first, *others = candidate.readings
    return {
        "interpretation": interpretation(first),
        "equivalent": [interpretation(r) for r in others],
        "residual": candidate.residual,
        "tolerance": candidate.tolerance,
        "rotation": rotation_object(first, numbers),
        "description": description(candidate.readings),
    }


def _tie_advice(found: Identification, known: bool) -> str:
    count = len(found.matches)
    widest = max(c.tolerance for c in found.matches)
    if widest >= COARSE:
        return (
            f"{count} interpretations fit within tolerances up to {widest:.3g} rad: the numbers "
            "are too coarse (or tolerance too large) to tell them apart; give more digits or a "
            "smaller tolerance."
        )
    if found.one_direction:
        return (
            f"{count} interpretations fit because the before vectors all lie on one line, and "
            "every turn about it maps them alike: add a vector that is not parallel to them."
        )
    again = (
        "print the numbers of a second pose without symmetry, such as second_pose (30° about "
        "the fixed x, then 20° about y, then 10° about z), and identify again with it as known"
        if known
        else "rotate the vectors by a second pose without symmetry, such as second_pose (30° "
        "about the fixed x, then 20° about y, then 10° about z), and identify again with the "
        "numbers it prints for that pose"
    )
    return (
        f"{count} interpretations fit these numbers, which are symmetric for them (the "
        "identity, a half turn or a turn about one axis fit many conventions): have the tool "
        f"{again}."
    )


def identify_conventions(request: cs.IdentifyRequest, batches: Batches) -> dict[str, Any]:
    numbers = _numbers(request.numbers)
    require_finite(numbers, ("numbers",), "must be finite numbers")
    if (request.known is None) == (request.vectors is None):
        both = request.known is not None
        raise invalid(
            ("vectors",) if both else ("known",),
            "give exactly one of known and vectors" + (", not both" if both else ""),
        )
    known = None
    vectors = None
    # Known's axes, its numbers kept in them (the working system is the given one): the
    # numbers are read in every system of that family, and changed into it.
    axes = None if request.known is None else system_of(request.known)
    if request.known is not None:
        q = rotation_quaternion(request.known, ("known",), False, batches)
        if not isinstance(q, tuple):
            raise invalid(("known",), "expected one rotation, got a batch")
        known = np.array(q)
    else:
        vectors = _vectors(request, batches)
    try:
        found = identify(
            numbers,
            request.kind,
            known=known,
            vectors=vectors,
            tolerance=request.tolerance,
            axes=axes,
        )
    except InvalidValueError as error:
        where: tuple[str | int, ...] = ("numbers",)
        if vectors is not None and error.path:  # (before or after, index): no index for one
            single = not isinstance(getattr(request.vectors, str(error.path[0])), np.ndarray)
            where = ("vectors", *(error.path[:1] if single else error.path))
        raise problem_from_core(InvalidValueError(error.reason, where)) from None
    tied = len(found.matches) > 1
    answer: dict[str, Any] = {"matches": [_match(c, numbers) for c in found.matches], "tied": tied}
    if found.margin is not None:  # beside tied: how sure, or how tied
        answer["margin"] = found.margin
    answer |= {
        "nearest": [_match(c, numbers) for c in found.nearest],
        "hints": found.hints,
        "tried": found.tried,
    }
    if tied:
        answer["advice"] = _tie_advice(found, known is not None)
        if "second_pose" in answer["advice"]:
            answer["second_pose"] = SECOND_POSE
    return answer


OPERATIONS = (
    Operation(
        path=f"{PREFIX}/identify",
        summary="Identify the conventions of another tool's numbers",
        description="Every interpretation of the numbers (quaternion order and algebra, active or "
        "passive, matrix by rows or columns, 24 Euler conventions, units, axis-angle, rotation "
        "vectors, MRPs, Gibbs vectors; with known.axes, in every named coordinate system of its "
        "family too) that reproduces the known pose or the rotated vectors, best first, ties "
        "said as ties, with the rotation object to send this service.",
        request=cs.IdentifyRequest,
        response=cs.IdentifyResponse,
        run=identify_conventions,
    ),
)
