"""Axis and angle: ``{"type": "axis_angle", "axis": [x, y, z], "angle": a}``."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field

from ... import core
from ..schemas.arrays import ItemArray
from ..schemas.base import ResponseModel, StrictModel
from .base import (
    DEGREES_DESCRIPTION,
    TYPE_DESCRIPTION,
    OutputOptions,
    Representation,
    RotationAxes,
    Run,
    shared,
)

VECTOR = ItemArray("Vector3", (3,), "3 numbers [x, y, z]", "[x, y, z].")
NUMBER = ItemArray("Number", (), "a number", "A number.")
QUARTER = 1.5707963267948966


class AxisAngleRotation(StrictModel):
    """A turn by an angle about an axis (right-hand rule)."""

    type: Literal["axis_angle"] = Field(description=TYPE_DESCRIPTION, examples=["axis_angle"])
    axes: RotationAxes = None
    axis: Annotated[Any, VECTOR] = Field(
        description="The axis, normalised on input (norm >= 1e-12), or N of them.",
        examples=[[0, 0, 1]],
    )
    angle: Annotated[Any, NUMBER] = Field(description="The angle, or N of them.", examples=[90])
    degrees: bool = Field(False, description=DEGREES_DESCRIPTION, examples=[True])


def _to_quaternion(rotation: AxisAngleRotation, run: Run, passive: bool) -> Any:
    return run(
        core.precise_from_axis_angle, rotation.axis, rotation.angle, degrees=rotation.degrees
    )


class AxisAngleOut(ResponseModel):
    """Axis and angle of the rotation."""

    axis: Annotated[Any, VECTOR] = Field(
        description="Unit axis; [1, 0, 0] for the identity.", examples=[[0, 0, 1]]
    )
    angle: Annotated[Any, NUMBER] = Field(
        description="In [0, π] (or [0, 180] in degrees).", examples=[QUARTER]
    )


def axis_angle_and_vector(q: Any, run: Run, options: OutputOptions) -> Any:
    """(axis, angle, rotation vector) of ``q``, computed once for both answers."""
    return shared(
        options,
        "axis_angle",
        q,
        lambda: run(core.axis_angle_and_vector_from_precise, q, degrees=options.degrees),
    )


def _from_quaternion(q: Any, run: Run, options: OutputOptions) -> Any:
    axis, angle, _ = axis_angle_and_vector(q, run, options)
    return {"axis": axis, "angle": angle}


REPRESENTATION = Representation(
    tag="axis_angle",
    model=AxisAngleRotation,
    to_quaternion=_to_quaternion,
    from_quaternion=_from_quaternion,
    output_model=AxisAngleOut,
    output_description="Axis and angle.",
    output_example={"axis": [0, 0, 1], "angle": QUARTER},
)
