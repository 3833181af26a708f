"""Davenport angles: ``{"type": "davenport", "axes": [[..], ..], "angles": [..], "intrinsic": b}``.

Turns about 1 to 3 given axes (consecutive ones orthogonal), one set for all
rotations or N × k × 3, one set per rotation. Out: about the 3 axes of
``output.davenport`` (one set for the whole answer; z, y, x intrinsic without it).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, PrivateAttr, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from ...core import InvalidValueError, output_axes
from ...core.davenport import FROM_DAVENPORT, TO_DAVENPORT
from ..schemas.arrays import ANY_LENGTH, ItemArray
from ..schemas.base import ResponseModel, StrictModel, fixed_size
from .axis_angle import VECTOR
from .base import (
    DEGREES_DESCRIPTION,
    TYPE_DESCRIPTION,
    OutputOptions,
    Representation,
    RotationAxes,
    Run,
)
from .euler import ANGLES, FLAGS_DESCRIPTION, BooleanOrBatch, lock_flags, one_angle_each

AXES = ItemArray(
    "Axes",
    (ANY_LENGTH, 3),
    "1 to 3 axes [[x, y, z], ...]",
    "1 to 3 axes [[x, y, z], ...], each next one orthogonal to the one before it.",
)
MAX_AXES = 3
#: Three axes as one 3 × 3 array (rows), for output.
AxisSet = Annotated[
    tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]],
    fixed_size((3, 3), "Three axes [[x, y, z], ...] (rows), each next one orthogonal."),
]
EXAMPLE_AXES = [[0, 0, 1], [0, 1, 0], [1, 0, 0]]
#: Without output.davenport: about z, y, x, intrinsic, as Euler output's default.
DEFAULT_DAVENPORT_AXES = output_axes.one(((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)))


def rounded_axes(axes: Any) -> Any:
    """Precise unit axes (3 × 3 × 2), as the floats an answer shows (3 × 3)."""
    return tuple(tuple(part[0] for part in axis) for axis in axes)


def _axis_count(model: StrictModel, axes: Any, angles: Any) -> int:
    """How many axes ``axes`` holds (an empty batch takes the angles' count), else 422."""
    count = axes.shape[1] if isinstance(axes, np.ndarray) else len(axes)
    if isinstance(axes, np.ndarray) and axes.shape[0] == 0:
        count = angles.shape[1] if isinstance(angles, np.ndarray) else len(angles)
        count = count or 1
    if count <= MAX_AXES:
        return int(count)
    error = PydanticCustomError(
        "array_shape", "expected 1 to 3 axes, got {got}", {"got": count, "where": ()}
    )
    raise ValidationError.from_exception_data(
        type(model).__name__, [{"type": error, "loc": ("axes",), "input": axes}]
    )


class DavenportRotation(StrictModel):
    """Turns about 1 to 3 given axes, each next one orthogonal to the one before it."""

    type: Literal["davenport"] = Field(description=TYPE_DESCRIPTION, examples=["davenport"])
    # ``axes`` are the axes of the turns here, so the coordinate system is ``system``.
    system: RotationAxes = None
    axes: Annotated[Any, AXES] = Field(
        description="The axes (normalised on input; consecutive ones orthogonal to 1e-7), "
        "or N sets of them (N × k × 3), one per rotation.",
        examples=[EXAMPLE_AXES],
    )
    angles: Annotated[Any, ANGLES] = Field(
        description="One angle per axis, or N such lists.", examples=[[0.1, 0.2, 0.3]]
    )
    intrinsic: bool = Field(
        description="Required. true: each turn about the axes moved by the turns before "
        "(q = q1 q2 q3); false: about the fixed axes (q = q3 q2 q1).",
        examples=[True],
    )
    degrees: bool = Field(False, description=DEGREES_DESCRIPTION, examples=[False])

    @model_validator(mode="after")
    def _one_angle_per_axis(self) -> DavenportRotation:
        count = _axis_count(self, self.axes, self.angles)
        if isinstance(self.axes, np.ndarray) and self.axes.shape[0] == 0:
            self.axes = self.axes.reshape(0, count, 3)
        self.angles = one_angle_each(self, self.angles, count, f"{count} angles (one per axis)")
        return self


def _to_quaternion(rotation: DavenportRotation, run: Run, passive: bool) -> Any:
    count = rotation.angles.shape[1] if isinstance(rotation.angles, np.ndarray) else None
    return run(
        FROM_DAVENPORT[count or len(rotation.angles)],
        rotation.axes,
        rotation.angles,
        intrinsic=rotation.intrinsic,
        degrees=rotation.degrees,
    )


class DavenportOutputSpec(StrictModel):
    """The axes to report the rotation's Davenport angles about."""

    axes: AxisSet = Field(
        description="3 axes (normalised here), each next one orthogonal to the one before it.",
        examples=[EXAMPLE_AXES],
    )
    intrinsic: bool = Field(
        True, description="About the moving axes (true) or the fixed axes.", examples=[True]
    )
    _precise_axes: Any = PrivateAttr(None)

    @model_validator(mode="after")
    def _orthogonal_axes(self) -> DavenportOutputSpec:
        try:
            self._precise_axes = output_axes.one(self.axes)
        except InvalidValueError as error:
            fault = PydanticCustomError("value_error", "{reason}", {"reason": error.reason})
            raise ValidationError.from_exception_data(
                type(self).__name__,
                [{"type": fault, "loc": ("axes", *error.path), "input": self.axes}],
            ) from None
        self.axes = rounded_axes(self._precise_axes)
        return self

    @property
    def precise_axes(self) -> Any:
        """The axes as precise unit vectors (double-double), as the output reads them."""
        return self._precise_axes


class DavenportOut(ResponseModel):
    """Davenport angles of the rotation about the axes asked for."""

    axes: AxisSet = Field(description="The axes, normalised.", examples=[EXAMPLE_AXES])
    intrinsic: bool = Field(description="About the moving axes (true) or fixed.", examples=[True])
    angles: Annotated[Any, VECTOR] = Field(
        description="First and third in (−π, π]; middle in [−λ, π − λ] (λ >= 0) or "
        "[−π − λ, −λ] (λ < 0), λ the angle from the first axis to the third about "
        "first × second (as scipy's).",
        examples=[[1.5707963267948966, 0, 0]],
    )
    gimbal_lock: BooleanOrBatch = Field(description=FLAGS_DESCRIPTION, examples=[False])


def _from_quaternion(q: Any, run: Run, options: OutputOptions) -> Any:
    axes, intrinsic = options.davenport_axes, options.davenport_intrinsic
    angles, lock = run(TO_DAVENPORT, q, axes, intrinsic=intrinsic, degrees=options.degrees)
    return {
        "axes": rounded_axes(axes),
        "intrinsic": options.davenport_intrinsic,
        "angles": angles,
        "gimbal_lock": lock_flags(lock),
    }


REPRESENTATION = Representation(
    tag="davenport",
    model=DavenportRotation,
    system_field="system",
    to_quaternion=_to_quaternion,
    from_quaternion=_from_quaternion,
    output_model=DavenportOut,
    output_description="Davenport angles about the axes of output.davenport (z, y, x, "
    "intrinsic, unless it says otherwise).",
    output_example={
        "axes": EXAMPLE_AXES,
        "intrinsic": True,
        "angles": [1.5707963267948966, 0, 0],
        "gimbal_lock": False,
    },
    default_output=False,
)
