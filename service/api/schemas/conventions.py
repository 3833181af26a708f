"""Request and response models of the convention finder, /v1/conventions/identify
(what it enumerates and how it ranks: docs/conventions.md, "Which convention is it?")."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, JsonValue
from pydantic.config import JsonDict
from pydantic_core import PydanticCustomError

from ..representations import Rotation
from ..representations.axis_angle import VECTOR
from ..representations.quaternion import QuaternionAlgebra
from .arrays import ItemArray
from .base import NUMBER, Omittable, ResponseModel, StrictModel
from .rotations import Convention


class PrintedNumbers(ItemArray):
    """Numbers as printed: one list, or rows of them (validated as an item or a batch of
    items, without the batch's words: rows are no batch here)."""

    def error(self, got: str, field: str | None = None) -> PydanticCustomError:
        return PydanticCustomError(
            "array_shape", "expected {expected}, got {got}", {"expected": self.expected, "got": got}
        )

    def schema(self) -> dict[str, Any]:
        # As close as JSON Schema comes: 3 to 9 numbers (5 to 8 are refused), or 3 rows of 3.
        row = {"type": "array", "items": NUMBER, "minItems": 3, "maxItems": 3}
        return {
            "oneOf": [
                {**row, "maxItems": 9, "title": "FlatNumbers", "description": "3, 4 or 9."},
                {"type": "array", "items": row, "minItems": 3, "maxItems": 3, "title": "Rows"},
            ],
            "description": f"{self.description} 3, 4 or 9 numbers, or 3 rows of 3.",
        }


NUMBERS = PrintedNumbers(
    "PrintedNumbers",
    (None,),
    "3, 4 or 9 numbers, flat or as 3 rows of 3",
    "Numbers as another tool printed them.",
)
# Inline, not a named enum: OpenAPI Generator's Go client would declare its values
# as package constants, which OutputKind's (QUATERNION, MATRIX, ...) already are.
ReadingKind = Literal[
    "quaternion", "matrix", "euler", "axis_angle", "rotation_vector", "mrp", "gibbs"
]
EXAMPLE_NUMBERS: list[JsonValue] = [0, 0, 0.382683, 0.92388]
KNOWN_EXAMPLE: JsonDict = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 45, "degrees": True}
INTERPRETATION_EXAMPLE: JsonDict = {
    "kind": "quaternion",
    "convention": "active",
    "order": "xyzw",
    "algebra": "hamilton",
}
MATCH_EXAMPLE: JsonDict = {
    "interpretation": INTERPRETATION_EXAMPLE,
    "equivalent": [{**INTERPRETATION_EXAMPLE, "algebra": "jpl"}],
    "residual": 2.1e-7,
    "tolerance": 1.4e-6,
    "rotation": {"type": "quaternion", "xyzw": EXAMPLE_NUMBERS},
    "description": "A unit quaternion, scalar last (x, y, z, w), in Hamilton's algebra, of the "
    "rotation itself: as scipy's Rotation.as_quat()",
}


class Vectors(StrictModel):
    """Vectors before and after the other tool rotated them by the rotation of the numbers."""

    before: Annotated[Any, VECTOR] = Field(
        description="N vectors (or one; N <= 1000), each non-zero.",
        examples=[[[1, 0, 0], [0, 1, 0]]],
    )
    after: Annotated[Any, VECTOR] = Field(
        description="The same N vectors rotated by the rotation the numbers stand for (a tool "
        "that gives coordinates in the rotated frame instead: swap before and after).",
        examples=[[[0.707107, 0.707107, 0], [-0.707107, 0.707107, 0]]],
    )


class IdentifyRequest(StrictModel):
    """Numbers printed by another tool, and what they are meant to describe."""

    numbers: Annotated[Any, NUMBERS] = Field(
        description="As printed: 3 (Euler angles, a rotation vector, MRPs, a Gibbs vector), 4 "
        "(a quaternion, an axis and an angle) or 9 numbers (a matrix), flat or as 3 rows of 3.",
        examples=[EXAMPLE_NUMBERS],
    )
    kind: Omittable[ReadingKind] = Field(
        None,
        description="What the numbers are, if known; otherwise every kind that takes that many "
        "numbers is tried.",
        examples=["quaternion"],
    )
    known: Omittable[Rotation] = Field(
        None,
        description="The rotation the numbers describe, in this service's conventions (active). "
        "Exactly one of known and vectors. With axes (one system), the numbers are also read "
        "as written in each named system of its family (a body's: ros, frd, opencv, opengl, "
        "unity, unreal, blender, gltf; the world's: enu, ned), with Unity's and Unreal's own "
        "Euler angles in theirs; with two (target/source), in those alone; without, in none.",
        examples=[KNOWN_EXAMPLE],
    )
    vectors: Omittable[Vectors] = Field(
        None,
        description="What the other tool did to some vectors with the numbers' rotation. "
        "Exactly one of known and vectors.",
        examples=[{"before": [[1, 0, 0]], "after": [[0.707107, 0.707107, 0]]}],
    )
    tolerance: Omittable[Annotated[float, Field(gt=0)]] = Field(
        None,
        description="The largest residual of a match, rad. Absent: for each interpretation, the "
        "larger of 1e-6 and how far rounding the numbers to their printed digits can move it "
        "(the print's precision read from the numbers: the most decimals and the most "
        "significant digits any of them shows, at least 2 decimals or 3 significant digits); "
        "an interpretation whose rounding reaches beyond 0.05 rad is too coarse to match.",
        examples=[1e-6],
    )

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"numbers": EXAMPLE_NUMBERS, "known": KNOWN_EXAMPLE}]}
    )


class Interpretation(ResponseModel):
    """One set of conventions the numbers may follow (fields that do not apply are absent)."""

    kind: ReadingKind = Field(description="What the numbers are.", examples=["quaternion"])
    convention: Convention = Field(
        description="active: the numbers describe the rotation; passive: the frame "
        "transformation, i.e. the inverse rotation.",
        examples=["active"],
    )
    order: Omittable[
        Literal[
            "wxyz",
            "xyzw",
            "axis, angle",
            "angle, axis",
            "rows",
            "columns",
            "x, y, z",
            "pitch, yaw, roll",
        ]
    ] = Field(
        None,
        description="The order of the numbers: a quaternion's (scalar first or last), an "
        "axis-angle's, a matrix's (row by row, or column by column), or an engine's Euler "
        "angles, not in the order of the turns: Unity's x, y, z (turned z, then x, then y: "
        "extrinsic zxy) or Unreal's pitch, yaw, roll (extrinsic xyz by -roll, -pitch, yaw).",
        examples=["xyzw"],
    )
    algebra: Omittable[QuaternionAlgebra] = Field(
        None, description="A quaternion's algebra.", examples=["hamilton"]
    )
    sequence: Omittable[str] = Field(
        None, description="Euler angles: the axes, in the order of the angles.", examples=["zyx"]
    )
    intrinsic: Omittable[bool] = Field(
        None, description="Euler angles: about the moving axes (true) or fixed.", examples=[True]
    )
    degrees: Omittable[bool] = Field(
        None, description="Angles (Euler, axis-angle, rotation vector) in degrees.", examples=[True]
    )
    axes: Omittable[str] = Field(
        None,
        description="The coordinate system the numbers are written in (see Axes), when known "
        "names one.",
        examples=["unity"],
    )


class Match(ResponseModel):
    """An interpretation, how well it fits, and what to send this service for it."""

    interpretation: Interpretation = Field(
        description="The conventions.", examples=[INTERPRETATION_EXAMPLE]
    )
    equivalent: list[Interpretation] = Field(
        description="Interpretations that give the same rotation for any numbers (Hamilton and "
        "JPL components; a passive matrix by rows is an active one by columns).",
        examples=[[{**INTERPRETATION_EXAMPLE, "algebra": "jpl"}]],
    )
    residual: float = Field(
        description="How far the interpretation's rotation misses, rad: its distance to known, "
        "or the largest angle between a rotated before vector and its after vector.",
        examples=[2.1e-7],
    )
    tolerance: float = Field(description="The largest residual it may have, rad.", examples=[1e-6])
    rotation: Rotation = Field(
        description="The rotation object to send this service (default, active convention) "
        "that means what the other tool meant, made of the numbers as given, with the axes "
        "they are written in where the interpretation has them.",
        examples=[{"type": "quaternion", "xyzw": EXAMPLE_NUMBERS}],
    )
    description: str = Field(
        description="The interpretation in plain words, with well-known tools that print so.",
        examples=[MATCH_EXAMPLE["description"]],
    )


class IdentifyResponse(ResponseModel):
    """The interpretations that fit, best first; or, when none does, the nearest ones."""

    matches: list[Match] = Field(
        description="Every interpretation within its tolerance.", examples=[[MATCH_EXAMPLE]]
    )
    tied: bool = Field(
        description="More than one (non-equivalent) interpretation fits: these numbers cannot "
        "tell them apart.",
        examples=[False],
    )
    advice: Omittable[str] = Field(
        None,
        description="When tied: which extra measurement tells them apart.",
        examples=["add a vector that is not parallel to them"],
    )
    second_pose: Omittable[Rotation] = Field(
        None,
        description="When tied by a symmetric pose: a pose without symmetry for the tool to "
        "print (or to rotate the vectors by), to identify again with.",
        examples=[
            {
                "type": "euler",
                "sequence": "xyz",
                "angles": [30, 20, 10],
                "intrinsic": False,
                "degrees": True,
            }
        ],
    )
    margin: Omittable[float] = Field(
        None,
        description="When something matches: how far the best match stands from the other "
        "interpretations, the least residual / tolerance among them (those too coarse to match "
        "left out). Above 1 no other fits: the numbers' rounding would have to be margin times "
        "what their digits allow for the next one to fit; at most 1 exactly when tied.",
        examples=[290.0],
    )
    nearest: list[Match] = Field(
        description="When nothing matches: the nearest interpretations, nearest first "
        "(else empty).",
        examples=[[]],
    )
    hints: list[str] = Field(
        description="When nothing matches: what about the numbers may explain it (else empty).",
        examples=[
            ["the 9 numbers have determinant -1: a reflection (or singular), not a rotation"]
        ],
    )
    tried: int = Field(description="How many interpretations were tested.", examples=[14])
