"""Rotation matrices: ``{"type": "matrix", "matrix": [[r11, r12, r13], ...]}`` by rows."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field

from ... import core
from ..schemas.arrays import ItemArray
from ..schemas.base import StrictModel
from .base import TYPE_DESCRIPTION, OutputOptions, Representation, RotationAxes, Run

MATRIX = ItemArray(
    "Matrix",
    (3, 3),
    "3 rows of 3 numbers",
    "A rotation matrix by rows: [[r11, r12, r13], [r21, r22, r23], [r31, r32, r33]].",
)
QUARTER_TURN_Z = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]


class MatrixRotation(StrictModel):
    """A rotation matrix, given by rows."""

    type: Literal["matrix"] = Field(description=TYPE_DESCRIPTION, examples=["matrix"])
    axes: RotationAxes = None
    matrix: Annotated[Any, MATRIX] = Field(
        description="[[r11, r12, r13], [r21, r22, r23], [r31, r32, r33]] (rows), or N of them. "
        "Active, or the frame transformation with convention passive.",
        examples=[QUARTER_TURN_Z],
    )
    orthonormalize: bool = Field(
        False,
        description="Accept any matrix with det > 0 and use its nearest rotation (its "
        "orthogonal polar factor). Without it, max |MᵀM − I| must be <= 1e-6.",
        examples=[False],
    )


def _to_quaternion(rotation: MatrixRotation, run: Run, passive: bool) -> Any:
    return run(
        core.precise_from_matrix,
        rotation.matrix,
        orthonormalize=rotation.orthonormalize,
        passive=passive,
    )


def _from_quaternion(q: Any, run: Run, options: OutputOptions) -> Any:
    return run(core.matrix_from_precise, q, passive=options.passive)


REPRESENTATION = Representation(
    tag="matrix",
    model=MatrixRotation,
    to_quaternion=_to_quaternion,
    from_quaternion=_from_quaternion,
    output_model=Annotated[Any, MATRIX],
    output_description="Rotation matrix by rows (active, or passive per convention).",
    output_example=QUARTER_TURN_Z,
)
