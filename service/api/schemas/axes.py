"""The ``axes`` of the wire: which coordinate system a request's numbers, or an answer's,
are written in (docs/conventions.md, "Coordinate systems of other tools")."""

from __future__ import annotations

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
            json_schema_extra={"pattern": "^[A-Za-z]{3,7}(/[A-Za-z]{3,7})?$"},
        ),
    ],
)
