"""Rotation vectors: ``{"type": "rotation_vector", "vector": [x, y, z]}``, length = angle."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field

from ... import core
from ..schemas.base import StrictModel
from .axis_angle import QUARTER, VECTOR, axis_angle_and_vector
from .base import (
    DEGREES_DESCRIPTION,
    TYPE_DESCRIPTION,
    OutputOptions,
    Representation,
    RotationAxes,
    Run,
)


class RotationVectorRotation(StrictModel):
    """A rotation vector: direction = axis, length = angle."""

    type: Literal["rotation_vector"] = Field(
        description=TYPE_DESCRIPTION, examples=["rotation_vector"]
    )
    axes: RotationAxes = None
    vector: Annotated[Any, VECTOR] = Field(
        description="[x, y, z], or N of them.", examples=[[0, 0, QUARTER]]
    )
    degrees: bool = Field(False, description=DEGREES_DESCRIPTION, examples=[False])


def _to_quaternion(rotation: RotationVectorRotation, run: Run, passive: bool) -> Any:
    return run(core.precise_from_rotation_vector, rotation.vector, degrees=rotation.degrees)


def _from_quaternion(q: Any, run: Run, options: OutputOptions) -> Any:
    return axis_angle_and_vector(q, run, options)[2]


REPRESENTATION = Representation(
    tag="rotation_vector",
    model=RotationVectorRotation,
    to_quaternion=_to_quaternion,
    from_quaternion=_from_quaternion,
    output_model=Annotated[Any, VECTOR],
    output_description="axis × angle (the angle in [0, π], or degrees with output.degrees).",
    output_example=[0, 0, QUARTER],
)
