"""The ``axes`` of the wire: which coordinate system a request's numbers, or an answer's,
are written in (docs/conventions.md, "Coordinate systems of other tools")."""

from __future__ import annotations

from itertools import permutations
from typing import Annotated

from pydantic import AfterValidator, Field
from typing_extensions import TypeAliasType

from ... import core
from ...core import InvalidValueError

NAMES = ", ".join(sorted(core.axes.NAMED))
AXES_DESCRIPTION = (
    f"A coordinate system: a name ({NAMES}) or three letters saying where +x, +y, +z "
    "point, one of each pair F/B, L/R, U/D for a body (RDF: x right, y down, z forward) or "
    "E/W, N/S, U/D for the world (NED); case-insensitive, the handedness follows. Or two "
    "systems of one handedness, target/source, for a rotation that takes coordinates in "
    "the second to coordinates in the first (a body's attitude in the world: ned/frd, "
    "enu/flu). Answered as names, or letters in capitals."
)


def _either_case(letters: str) -> str:
    return "".join(f"[{c.upper()}{c.lower()}]" for c in letters)


def _spelling_pattern() -> str:
    """A regular expression of every spelling of one system: a name in any case, or
    one letter of each pair of a family in any order. Two of them, target/source, also
    match; that they share a hand is the service's check (422), not the pattern's."""
    names = [_either_case(name) for name in sorted(core.axes.NAMED)]
    letters = [
        "".join(f"[{pair.upper()}{pair.lower()}]" for pair in order)
        for pairs in core.axes.LETTER_PAIRS.values()
        for order in permutations(pairs)
    ]
    one = "(?:" + "|".join(names + letters) + ")"
    return f"^{one}(?:/{one})?$"


#: The spec's pattern of ``Axes``.
SPELLING_PATTERN = _spelling_pattern()


def _system_name(spelling: str) -> str:
    try:
        return core.axes.rotation_axes(spelling).name
    except InvalidValueError as error:
        raise ValueError(error.reason) from None


#: One named component in the spec (one type in SDKs).
Axes = TypeAliasType(
    "Axes",
    Annotated[
        str,
        AfterValidator(_system_name),
        Field(
            description=AXES_DESCRIPTION,
            examples=["opencv"],
            json_schema_extra={"pattern": SPELLING_PATTERN},
        ),
    ],
)
