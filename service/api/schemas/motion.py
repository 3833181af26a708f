"""Request and response models of the motion endpoints: interpolate, angular-velocity,
integrate (conventions in docs/conventions.md, "Rotations over time")."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field
from pydantic.config import JsonDict
from typing_extensions import TypeAliasType

from ..representations import RotationResult
from ..representations.axis_angle import NUMBER, VECTOR
from .base import Omittable, ResponseModel, StrictModel
from .rotations import ANSWER_AXES, AxesOutputField, ConventionField, OutputField, RotationField

FRAME_DESCRIPTION = (
    "fixed (default): rates about the fixed axes, ω = R ω_body; body: about the body's own."
)
#: Used by two models: one named component, one enum in SDKs.
Frame = TypeAliasType(
    "Frame",
    Annotated[
        Literal["fixed", "body"],
        Field(description="The frame of angular velocities.", examples=["body"]),
    ],
)
FrameField = Annotated[Frame, Field(description=FRAME_DESCRIPTION, examples=["body"])]
KEYFRAMES_EXAMPLE: JsonDict = {
    "type": "axis_angle",
    "axis": [0, 0, 1],
    "angle": [0, 90, 180],
    "degrees": True,
}
TimesField = Annotated[
    Any,
    NUMBER,
    Field(
        description="The keyframes' times, N numbers, strictly increasing.", examples=[[0, 1, 2]]
    ),
]


class InterpolateRequest(StrictModel):
    """Rotations at query times, between keyframes (and beyond them, if asked)."""

    keyframes: RotationField
    times: TimesField
    at: Annotated[Any, NUMBER] = Field(
        description="One query time (a single answer) or a list of M.", examples=[[0.5, 1.5]]
    )
    method: Literal["slerp", "cubic"] = Field(
        "slerp",
        description="slerp: piecewise geodesic, each segment the short way (scipy's Slerp). "
        "cubic: a C² spline, continuous angular velocity and acceleration (scipy's "
        "RotationSpline, converged).",
        examples=["cubic"],
    )
    extrapolate: Literal["error", "clamp", "extend"] = Field(
        "error",
        description="A query time outside [t0, tN−1]: error (422 naming it), clamp (the end "
        "keyframe), or extend (slerp: the end segment's constant rate; cubic: the end "
        "polynomials).",
        examples=["extend"],
    )
    rates: bool = Field(
        False,
        description="Also answer angular_velocity and angular_acceleration (fixed frame).",
        examples=[True],
    )
    output: OutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"keyframes": KEYFRAMES_EXAMPLE, "times": [0, 1, 2], "at": [0.5, 1.5]}]
        }
    )


class MotionResponse(ResponseModel):
    """The rotation(s), and the rates when asked."""

    rotation: RotationResult = Field(
        description="The rotation at each query time (single for one `at`).",
        examples=[
            {
                "quaternion": {"wxyz": [0.9238795325112867, 0, 0, 0.3826834323650898]},
                "degrees": False,
            }
        ],
    )
    angular_velocity: Omittable[Annotated[Any, VECTOR]] = Field(
        None,
        description="rad/s (degrees/s with output.degrees), fixed frame: 3, or M × 3.",
        examples=[[0, 0, 1.5707963267948966]],
    )
    angular_acceleration: Omittable[Annotated[Any, VECTOR]] = Field(
        None,
        description="The time derivative of the fixed-frame angular velocity: rad/s² "
        "(degrees/s² with output.degrees), 3 or M × 3.",
        examples=[[0, 0, 0]],
    )


class AngularVelocityRequest(StrictModel):
    """The constant rate between each pair of consecutive samples."""

    rotation: RotationField
    times: TimesField
    frame: FrameField = "fixed"
    degrees: bool = Field(False, description="Answer degrees per second.", examples=[False])
    output: AxesOutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"rotation": KEYFRAMES_EXAMPLE, "times": [0, 1, 2]}]}
    )


class AngularVelocityResponse(ResponseModel):
    """(N − 1) × 3 rates."""

    angular_velocity: Annotated[Any, VECTOR] = Field(
        description="Rate k carries sample k to sample k + 1 over its interval: the rotation "
        "vector of q_(k+1) q_k* (fixed) or q_k* q_(k+1) (body), over Δt.",
        examples=[[[0, 0, 1.5707963267948966], [0, 0, 1.5707963267948966]]],
    )
    axes: Omittable[str] = ANSWER_AXES


class IntegrateRequest(StrictModel):
    """A rotation carried by piecewise-constant angular velocity."""

    initial: RotationField
    angular_velocity: Annotated[Any, VECTOR] = Field(
        description="M rates (M × 3; one rate is M = 1), rad/s or degrees/s, written in the "
        "initial rotation's axes.",
        examples=[[[0, 0, 90], [90, 0, 0]]],
    )
    dt: Annotated[Any, NUMBER] = Field(
        description="Each rate's duration, > 0: one for all, or M.", examples=[1]
    )
    frame: FrameField = "fixed"
    degrees: bool = Field(False, description="Rates in degrees per second.", examples=[True])
    output: OutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "initial": {"type": "quaternion", "wxyz": [1, 0, 0, 0]},
                    "angular_velocity": [[0, 0, 90], [90, 0, 0]],
                    "dt": 1,
                    "degrees": True,
                }
            ]
        }
    )
