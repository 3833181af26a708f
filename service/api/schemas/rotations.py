"""Request and response models of /v1/rotations/*.

The rotation object is the registry's ``Rotation`` union
(:mod:`service.api.representations`); conventions and output ranges are
those of docs/conventions.md.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, field_validator
from pydantic.config import JsonDict
from typing_extensions import TypeAliasType

from ... import core
from ..representations import DEFAULT_INCLUDE, OutputKind, Rotation, RotationResult
from ..representations.axis_angle import VECTOR
from ..representations.davenport import DavenportOutputSpec
from ..representations.euler import OUTPUT_SEQUENCE_PATTERN
from ..representations.quaternion import QuaternionAlgebra
from .axes import Axes
from .base import OUTLINED_LIST, Omittable, ResponseModel, StrictModel

# Enumerations used by several models are named type aliases: the spec then holds
# each once, as a component schema, and SDK generators make one enum of it
# (e.g. one Python `Convention`, not a ConvertRequestConvention, an
# InverseRequestConvention, ...). Validation is that of the plain Literal.
Convention = TypeAliasType(
    "Convention",
    Annotated[
        Literal["active", "passive"],
        Field(
            description="Active: matrices map vectors to their rotated images; passive: they "
            "transform coordinates into the rotated frame.",
            examples=["passive"],
        ),
    ],
)
QuaternionOrder = TypeAliasType(
    "QuaternionOrder",
    Annotated[
        Literal["wxyz", "xyzw"],
        Field(
            description="Component order of a quaternion: scalar first (wxyz) or last (xyzw).",
            examples=["wxyz"],
        ),
    ],
)
CONVENTION_DESCRIPTION = (
    "active (default): a matrix maps a vector to its rotated image, v' = M v, and apply "
    "returns q v q*. passive: a matrix is the frame transformation (the transpose), and "
    "apply returns q* v q. Quaternions, Euler angles, axis-angle and rotation vectors "
    "describe the same rotation in both."
)
ROTATION_EXAMPLE: JsonDict = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": True}
RotationField = Annotated[
    Rotation,
    Field(
        description="The rotation: exactly one representation, tagged by type.",
        examples=[ROTATION_EXAMPLE],
    ),
]


class EulerOutputSpec(StrictModel):
    """The Euler sequence to report the rotation in."""

    sequence: str = Field(
        description="3 letters of x, y, z (Tait–Bryan, e.g. zyx, or proper Euler, e.g. zxz).",
        examples=["zyx"],
        json_schema_extra={"pattern": OUTPUT_SEQUENCE_PATTERN},
    )
    intrinsic: bool = Field(
        True, description="About the moving axes (true) or the fixed axes.", examples=[True]
    )

    @field_validator("sequence")
    @classmethod
    def _valid_sequence(cls, sequence: str) -> str:
        return core.parse_sequence(sequence, for_output=True)


OUTPUT_AXES_DESCRIPTION = (
    "The coordinate system the answer is written in (see Axes): the inputs' numbers are "
    "changed into it, exactly (a signed permutation). Default: the system the inputs are "
    "written in (the first a rotation names)."
)


class OutputSpec(StrictModel):
    """Which representations the result carries, and how."""

    include: Annotated[list[OutputKind], OUTLINED_LIST] = Field(
        default_factory=lambda: list(DEFAULT_INCLUDE),
        description="Representations to return. 'euler' defaults to intrinsic zyx.",
        examples=[["quaternion", "euler"]],
        # A factory's default is not written into the schema by pydantic: say it there.
        json_schema_extra={"default": list(DEFAULT_INCLUDE)},
    )
    quaternion_order: QuaternionOrder = Field(
        "wxyz", description="Component order of the output quaternion.", examples=["xyzw"]
    )
    quaternion_algebra: QuaternionAlgebra = Field(
        "hamilton",
        description="The algebra of the output quaternion: jpl labels it so (the same "
        "components: see docs/conventions.md).",
        examples=["jpl"],
    )
    quaternion_sign: Literal["canonical", "continuous"] = Field(
        "canonical",
        description="canonical: each quaternion with w >= 0. continuous (for trajectories): "
        "the first canonical, each next one's sign chosen so that its dot product with the "
        "one before is >= 0.",
        examples=["continuous"],
    )
    euler: Omittable[EulerOutputSpec] = Field(
        None,
        description="Euler output sequence; giving it includes euler.",
        examples=[{"sequence": "zxz", "intrinsic": False}],
    )
    davenport: Omittable[DavenportOutputSpec] = Field(
        None,
        description="The axes of Davenport output; giving it includes davenport. Without it "
        "davenport is about z, y, x, intrinsic (as Euler output's default).",
        examples=[{"axes": [[0, 0, 1], [0, 1, 0], [1, 0, 0]], "intrinsic": True}],
    )
    degrees: bool = Field(
        False,
        description="Output angles in degrees: Euler and Davenport angles, axis_angle.angle "
        "and the length of rotation_vector.",
        examples=[True],
    )
    axes: Omittable[Axes] = Field(None, description=OUTPUT_AXES_DESCRIPTION, examples=["ros"])


class AxesOutput(StrictModel):
    """The coordinate system of an answer of vectors."""

    axes: Omittable[Axes] = Field(None, description=OUTPUT_AXES_DESCRIPTION, examples=["ros"])


AxesOutputField = Annotated[
    AxesOutput,
    Field(
        default_factory=AxesOutput,
        description="The system the answer is written in; optional.",
        examples=[{"axes": "opengl"}],
    ),
]


OutputField = Annotated[
    OutputSpec,
    Field(
        default_factory=OutputSpec,
        description="What to return; optional.",
        examples=[{"include": ["quaternion", "euler"], "degrees": True}],
    ),
]
ConventionField = Annotated[
    Convention, Field(description=CONVENTION_DESCRIPTION, examples=["passive"])
]


class ConvertRequest(StrictModel):
    """Convert one rotation (or a batch) between representations."""

    rotation: RotationField
    output: OutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"rotation": ROTATION_EXAMPLE, "output": {"include": ["quaternion"]}}]
        }
    )


class ComposeRequest(StrictModel):
    """Compose rotations R1, R2, …, Rn, applied in that order."""

    rotations: Annotated[list[Rotation], OUTLINED_LIST] = Field(
        min_length=1,
        description="R1, R2, …, Rn, applied in that order (n >= 1).",
        examples=[[ROTATION_EXAMPLE, {"type": "rotation_vector", "vector": [1.5707963, 0, 0]}]],
    )
    intrinsic: bool = Field(
        False,
        description="false: each next rotation about the fixed axes, q = qn⋯q1; true: about the "
        "axes moved by the ones before, q = q1⋯qn.",
        examples=[False],
    )
    output: OutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "rotations": [
                        ROTATION_EXAMPLE,
                        {"type": "axis_angle", "axis": [1, 0, 0], "angle": 90, "degrees": True},
                    ],
                    "output": {"include": ["axis_angle"], "degrees": True},
                }
            ]
        }
    )


class InverseRequest(StrictModel):
    """Invert a rotation (or a batch)."""

    rotation: RotationField
    output: OutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(json_schema_extra={"examples": [{"rotation": ROTATION_EXAMPLE}]})


class PowerRequest(StrictModel):
    """Raise a rotation (or a batch) to a real power."""

    rotation: RotationField
    exponent: float = Field(
        description="Scales the angle (taken in [0, π], the shortest path); same axis.",
        examples=[0.5],
    )
    output: OutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"rotation": ROTATION_EXAMPLE, "exponent": 0.5}]}
    )


class ApplyRequest(StrictModel):
    """Rotate vectors: one rotation and N vectors, N rotations and one vector, or N of each."""

    rotation: RotationField
    vectors: Annotated[Any, VECTOR] = Field(
        description="[x, y, z], or N of them, written in the rotation's axes.",
        examples=[[[1, 0, 0], [0, 1, 0]]],
    )
    output: AxesOutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"rotation": ROTATION_EXAMPLE, "vectors": [1, 0, 0]}]}
    )


HALF = 0.7071067811865476
#: An answer's ``axes``.
ANSWER_AXES = Field(
    None,
    description="The system the answer is written in (as Axes names it), when the request "
    "names one.",
    examples=["opengl"],
)


class RotationResponse(ResponseModel):
    """The resulting rotation (batched iff any input was)."""

    rotation: RotationResult = Field(
        description="The result in the representations asked for.",
        examples=[{"quaternion": {"wxyz": [HALF, 0, 0, HALF]}, "degrees": False}],
    )


class ApplyResponse(ResponseModel):
    """The rotated vectors (batched iff any input was)."""

    vectors: Annotated[Any, VECTOR] = Field(
        description="The rotated vectors.", examples=[[[0, 1, 0], [-1, 0, 0]]]
    )
    axes: Omittable[str] = ANSWER_AXES
