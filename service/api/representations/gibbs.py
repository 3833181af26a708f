"""Gibbs vectors (classical Rodrigues parameters): ``{"type": "gibbs", "gibbs": [g1, g2, g3]}``,
g = u tan(θ/2)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field

from ... import core
from ..schemas.base import StrictModel
from .axis_angle import VECTOR
from .base import TYPE_DESCRIPTION, OutputOptions, Representation, RotationAxes, Run


class GibbsRotation(StrictModel):
    """A Gibbs vector (classical Rodrigues parameters): axis × tan(angle/2)."""

    type: Literal["gibbs"] = Field(description=TYPE_DESCRIPTION, examples=["gibbs"])
    axes: RotationAxes = None
    gibbs: Annotated[Any, VECTOR] = Field(
        description="[g1, g2, g3] = axis × tan(angle/2), or N of them.", examples=[[0, 0, 1]]
    )


def _to_quaternion(rotation: GibbsRotation, run: Run, passive: bool) -> Any:
    return run(core.precise_from_gibbs, rotation.gibbs)


def _from_quaternion(q: Any, run: Run, options: OutputOptions) -> Any:
    return run(core.gibbs_from_precise, q)


REPRESENTATION = Representation(
    tag="gibbs",
    model=GibbsRotation,
    to_quaternion=_to_quaternion,
    from_quaternion=_from_quaternion,
    output_model=Annotated[Any, VECTOR],
    output_description="Gibbs vector, axis × tan(angle/2); a half turn has none (422).",
    output_example=[0, 0, 1],
    default_output=False,
    refuses=core.check_gibbs_exists,
)
