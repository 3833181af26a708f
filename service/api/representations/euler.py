"""Euler angles: ``{"type": "euler", "sequence": "zyx", "angles": [...], "intrinsic": true}``."""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, ValidationError, field_validator, model_validator
from pydantic_core import PydanticCustomError
from typing_extensions import TypeAliasType

from ... import core
from ...core.euler import FROM_EULER, TO_EULER
from ..schemas.arrays import ANY_LENGTH, ItemArray
from ..schemas.base import ResponseModel, StrictModel
from ..schemas.json_values import describe
from .axis_angle import VECTOR
from .base import (
    DEGREES_DESCRIPTION,
    TYPE_DESCRIPTION,
    OutputOptions,
    Representation,
    RotationAxes,
    Run,
)

ANGLES = ItemArray("Angles", (ANY_LENGTH,), "one angle per letter", "One angle per letter.")
#: One flag, or N of them: a named component, as every single-or-batch value is.
BooleanOrBatch = TypeAliasType(
    "BooleanOrBatch",
    Annotated[bool | list[bool], Field(description="One flag, or a batch of N.")],
)
FLAGS_DESCRIPTION = (
    "Middle angle within 1e-7 rad of its singular value; the third angle is 0 where it is "
    "singular to float64."
)

# Sequences as JSON Schema patterns (what the server checks, so that a schema-valid
# sequence is an accepted one): letters x, y, z in either case, no two neighbours equal.
SEQUENCE_PATTERN = (
    "^(?:[xX](?:[yY][xXzZ]?|[zZ][xXyY]?)?|[yY](?:[xX][yYzZ]?|[zZ][xXyY]?)?"
    "|[zZ](?:[xX][yYzZ]?|[yY][xXzZ]?)?)$"
)
OUTPUT_SEQUENCE_PATTERN = (
    "^(?:[xX](?:[yY][xXzZ]|[zZ][xXyY])|[yY](?:[xX][yYzZ]|[zZ][xXyY])"
    "|[zZ](?:[xX][yYzZ]|[yY][xXzZ]))$"
)


class EulerRotation(StrictModel):
    """A sequence of 1 to 3 turns about coordinate axes."""

    type: Literal["euler"] = Field(description=TYPE_DESCRIPTION, examples=["euler"])
    axes: RotationAxes = None
    sequence: str = Field(
        description="1 to 3 letters of x, y, z (case-insensitive), no two neighbours equal.",
        examples=["zyx"],
        json_schema_extra={"pattern": SEQUENCE_PATTERN},
    )
    angles: Annotated[Any, ANGLES] = Field(
        description="One angle per letter, or N such lists.", examples=[[0.1, 0.2, 0.3]]
    )
    intrinsic: bool = Field(
        description="Required. true: each turn about the axes moved by the turns before "
        "(q = q1 q2 q3); false: about the fixed axes (q = q3 q2 q1).",
        examples=[True],
    )
    degrees: bool = Field(False, description=DEGREES_DESCRIPTION, examples=[False])

    @field_validator("sequence")
    @classmethod
    def _valid_sequence(cls, sequence: str) -> str:
        return core.parse_sequence(sequence)  # lower case; InvalidValueError is a ValueError

    @model_validator(mode="after")
    def _one_angle_per_letter(self) -> EulerRotation:
        count = len(self.sequence)
        self.angles = one_angle_each(
            self, self.angles, count, f"{count} angles (one per letter of {self.sequence!r})"
        )
        return self


def one_angle_each(model: StrictModel, angles: Any, count: int, expected: str) -> Any:
    """``angles`` if it holds ``count`` angles (or is a batch of N such lists; an empty
    batch is shaped N × count), else the one error at ``/angles``."""
    got = angles.shape[1:] if isinstance(angles, np.ndarray) else (len(angles),)
    if isinstance(angles, np.ndarray) and angles.size == 0:
        return angles.reshape(0, count)
    if got == (count,):
        return angles
    shown = f"a batch of N × {got[0]}" if isinstance(angles, np.ndarray) else None
    error = PydanticCustomError(
        "array_shape",
        "expected {expected} or a batch of N × {count}, got {got}",
        {
            "expected": expected,
            "count": count,
            "got": shown or describe(list(angles)),
            "where": (),
        },
    )
    raise ValidationError.from_exception_data(
        type(model).__name__, [{"type": error, "loc": ("angles",), "input": angles}]
    )


def _to_quaternion(rotation: EulerRotation, run: Run, passive: bool) -> Any:
    return run(
        FROM_EULER[len(rotation.sequence)],
        rotation.angles,
        sequence=rotation.sequence,
        intrinsic=rotation.intrinsic,
        degrees=rotation.degrees,
    )


class EulerOut(ResponseModel):
    """Euler angles of the rotation."""

    sequence: str = Field(description="The sequence, lower case.", examples=["zyx"])
    intrinsic: bool = Field(description="About the moving axes (true) or fixed.", examples=[True])
    angles: Annotated[Any, VECTOR] = Field(
        description="First and third in (−π, π]; middle in [−π/2, π/2] (Tait–Bryan) or [0, π].",
        examples=[[1.5707963267948966, 0, 0]],
    )
    gimbal_lock: BooleanOrBatch = Field(description=FLAGS_DESCRIPTION, examples=[False])


def lock_flags(lock: Any) -> Any:
    """The gimbal-lock flag(s) of an angles kernel (0.0 or 1.0 each) as booleans."""
    return lock.astype(bool) if isinstance(lock, np.ndarray) else bool(lock)


def _from_quaternion(q: Any, run: Run, options: OutputOptions) -> Any:
    angles, lock = run(
        TO_EULER,
        q,
        sequence=options.euler_sequence,
        intrinsic=options.euler_intrinsic,
        degrees=options.degrees,
    )
    return {
        "sequence": options.euler_sequence,
        "intrinsic": options.euler_intrinsic,
        "angles": angles,
        "gimbal_lock": lock_flags(lock),
    }


REPRESENTATION = Representation(
    tag="euler",
    model=EulerRotation,
    to_quaternion=_to_quaternion,
    from_quaternion=_from_quaternion,
    output_model=EulerOut,
    output_description="Euler angles (output.euler; intrinsic zyx unless it says otherwise).",
    output_example={
        "sequence": "zyx",
        "intrinsic": True,
        "angles": [1.5707963267948966, 0, 0],
        "gimbal_lock": False,
    },
    default_output=False,
)
