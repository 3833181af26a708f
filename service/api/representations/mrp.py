"""Modified Rodrigues parameters: ``{"type": "mrp", "mrp": [p1, p2, p3]}``, p = u tan(θ/4)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field

from ... import core
from ..schemas.base import StrictModel
from .axis_angle import VECTOR
from .base import TYPE_DESCRIPTION, OutputOptions, Representation, RotationAxes, Run

#: A quarter turn about z: tan(π/8) along z.
QUARTER_MRP = 0.41421356237309503


class MrpRotation(StrictModel):
    """Modified Rodrigues parameters: axis × tan(angle/4), either set."""

    type: Literal["mrp"] = Field(description=TYPE_DESCRIPTION, examples=["mrp"])
    axes: RotationAxes = None
    mrp: Annotated[Any, VECTOR] = Field(
        description="[p1, p2, p3] = axis × tan(angle/4) (the short set or its shadow "
        "−p/|p|²: the same rotation), or N of them.",
        examples=[[0, 0, QUARTER_MRP]],
    )


def _to_quaternion(rotation: MrpRotation, run: Run, passive: bool) -> Any:
    return run(core.precise_from_mrp, rotation.mrp)


def _from_quaternion(q: Any, run: Run, options: OutputOptions) -> Any:
    return run(core.mrp_from_precise, q)


REPRESENTATION = Representation(
    tag="mrp",
    model=MrpRotation,
    to_quaternion=_to_quaternion,
    from_quaternion=_from_quaternion,
    output_model=Annotated[Any, VECTOR],
    output_description="Modified Rodrigues parameters, the short set (|p| <= 1; at a half "
    "turn, the canonical quaternion's).",
    output_example=[0, 0, QUARTER_MRP],
    default_output=False,
)
