"""Request and response models of the endpoints on many rotations at once: mean, align,
random, distance (methods and conventions in docs/conventions.md, "Many rotations at once")."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field
from pydantic.config import JsonDict

from ..representations import RotationResult
from ..representations.axis_angle import NUMBER, VECTOR
from .axes import Axes
from .base import Omittable, ResponseModel, StrictModel, fixed_size
from .rotations import ConventionField, OutputField, RotationField

ROTATIONS_EXAMPLE: JsonDict = {
    "type": "axis_angle",
    "axis": [0, 0, 1],
    "angle": [10, 20, 30],
    "degrees": True,
}
RESULT_EXAMPLE: JsonDict = {
    "quaternion": {"wxyz": [0.9848077530122081, 0, 0, 0.17364817766693033]},
    "degrees": False,
}
WeightsField = Annotated[
    Any,
    NUMBER,
    Field(
        description="Weights >= 0, not all 0: one per item, or one number for all "
        "(default: all equal).",
        examples=[[1, 2, 1]],
    ),
]
#: 2**64 − 1, the largest seed (not a JSON Schema bound: some SDK generators cannot
#: hold it in their integer types; the service checks it).
LARGEST_SEED = (1 << 64) - 1


class MeanRequest(StrictModel):
    """The mean of a batch of rotations."""

    rotation: RotationField
    weights: Omittable[WeightsField] = Field(None)
    method: Literal["chordal", "geodesic"] = Field(
        "chordal",
        description="chordal: the eigenvector of Σ wᵢ qᵢ qᵢᵀ (Markley et al. 2007, as scipy). "
        "geodesic: the Karcher mean on SO(3), iterated to convergence from the chordal one.",
        examples=["geodesic"],
    )
    output: OutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(json_schema_extra={"examples": [{"rotation": ROTATIONS_EXAMPLE}]})


class Dispersion(ResponseModel):
    """The weighted geodesic distances from the mean to the rotations."""

    rms: float = Field(
        description="√(Σ wᵢ dᵢ² / Σ wᵢ), rad (degrees with output.degrees).",
        examples=[0.14],
    )
    max: float = Field(
        description="The largest dᵢ of a positive weight, rad (degrees with output.degrees).",
        examples=[0.17],
    )


class MeanResponse(ResponseModel):
    """The mean rotation, how far the rotations lie from it, and whether it is determined."""

    rotation: RotationResult = Field(description="The mean.", examples=[RESULT_EXAMPLE])
    dispersion: Dispersion = Field(
        description="How far the rotations lie from the mean.",
        examples=[{"rms": 0.14, "max": 0.17}],
    )
    unique: bool = Field(
        description="chordal: false when the largest eigenvalue is tied (the mean is not "
        "determined). geodesic: true when every rotation lies within π/2 of the mean, "
        "which guarantees it unique; false means not guaranteed.",
        examples=[True],
    )
    iterations: Omittable[int] = Field(
        None, description="geodesic: the steps the iteration took.", examples=[3]
    )


class AlignRequest(StrictModel):
    """Wahba's problem: the rotation R with target ≈ R source."""

    target: Annotated[Any, VECTOR] = Field(
        description="N vectors (N × 3; one vector is one pair), each non-zero.",
        examples=[[[0, 1, 0], [-1, 0, 0]]],
    )
    source: Annotated[Any, VECTOR] = Field(
        description="N vectors, paired with target's.", examples=[[[1, 0, 0], [0, 1, 0]]]
    )
    weights: Omittable[WeightsField] = Field(None)
    axes: Omittable[Axes] = Field(
        None,
        description="The coordinate system target and source are written in (see Axes).",
        examples=["opencv"],
    )
    primary: Omittable[Annotated[int, Field(ge=0)]] = Field(
        None,
        description="The index of a pair matched exactly in direction; the others are fitted "
        "by a turn about it (scipy's one infinite weight).",
        examples=[0],
    )
    sensitivity: bool = Field(
        False,
        description="Also answer the sensitivity matrix (Markley 1993); not with a primary "
        "pair or a single pair.",
        examples=[True],
    )
    output: OutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"target": [[0, 1, 0], [-1, 0, 0]], "source": [[1, 0, 0], [0, 1, 0]]}]
        }
    )


class AlignResponse(ResponseModel):
    """The best rotation, its residual, whether the vectors fix it, and its sensitivity."""

    rotation: RotationResult = Field(
        description="R with target ≈ R source (passive convention: the frame rotation, so "
        "that apply in that convention takes source to target).",
        examples=[RESULT_EXAMPLE],
    )
    rssd: float = Field(
        description="√(Σ wᵢ |targetᵢ − R sourceᵢ|²), from the residuals (a primary pair's "
        "left out).",
        examples=[0],
    )
    unique: bool = Field(
        description="false when the vectors do not fix the rotation (all parallel, a single "
        "pair, or a degenerate geometry).",
        examples=[True],
    )
    sensitivity: Omittable[Annotated[Any, fixed_size((3, 3), "The sensitivity matrix.")]] = Field(
        None,
        description="3 × 3, when asked: the covariance of the rotation vector of R's error "
        "for unit-variance vector errors per weight (Markley 1993, as scipy).",
        examples=[[[0.5, 0, 0], [0, 0.5, 0], [0, 0, 0.25]]],
    )


class RandomRequest(StrictModel):
    """Haar-uniform random rotations, reproducible from a seed."""

    n: Omittable[Annotated[int, Field(ge=0)]] = Field(
        None, description="How many: absent, a single rotation; 0, an empty batch.", examples=[3]
    )
    seed: Omittable[Annotated[int, Field(ge=0)]] = Field(
        None,
        description="An integer in [0, 2⁶⁴): the same seed gives the same rotations on every "
        "machine and in every later version. Absent: a fresh one, below 2⁵³, answered.",
        examples=[42],
    )
    output: OutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(json_schema_extra={"examples": [{"n": 2, "seed": 42}]})


class RandomResponse(ResponseModel):
    """The rotations, and the seed that reproduces them."""

    rotation: RotationResult = Field(
        description="A single rotation without n, else n of them.", examples=[RESULT_EXAMPLE]
    )
    seed: int = Field(description="The seed used (the one given, or the fresh one).", examples=[42])


class AngleOutput(StrictModel):
    """How the distance is written."""

    degrees: bool = Field(False, description="Answer degrees.", examples=[True])


class DistanceRequest(StrictModel):
    """The geodesic distance between rotations (broadcasting)."""

    rotation: RotationField
    other: RotationField
    output: AngleOutput = Field(
        default_factory=AngleOutput, description="degrees; optional.", examples=[{"degrees": True}]
    )
    convention: ConventionField = "active"

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]},
                    "other": {
                        "type": "axis_angle",
                        "axis": [0, 0, 1],
                        "angle": 90,
                        "degrees": True,
                    },
                }
            ]
        }
    )


class DistanceResponse(ResponseModel):
    """The angle(s) of other · rotation⁻¹."""

    angle: Annotated[Any, NUMBER] = Field(
        description="In [0, π] rad ([0, 180] with output.degrees): one, or N.",
        examples=[1.5707963267948966],
    )
