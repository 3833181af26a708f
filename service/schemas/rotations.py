"""Request and response models of /v1/rotations/*.

The rotation object is a tagged union on ``type``. Units, conventions and
output ranges are those of the README's "Conventions" section.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, Tag, model_validator
from pydantic.config import JsonDict
from typing_extensions import TypeAliasType

from .base import Omittable, ResponseModel, StrictModel, batch_discriminator, fixed_size

# Fixed-size arrays are tuples: pydantic validates them from JSON about twice as
# fast as length-checked lists. They are documented as plain arrays with a fixed
# length (not prefixItems), which every SDK generator reads.
Quat4 = Annotated[tuple[float, float, float, float], fixed_size(4, "Four numbers.")]
Vec3 = Annotated[tuple[float, float, float], fixed_size(3, "x, y, z.")]
Matrix3 = Annotated[tuple[Vec3, Vec3, Vec3], fixed_size(3, "Three rows of three numbers.", Vec3)]
Angles = Annotated[list[float], Field(min_length=1, description="One angle per letter.")]

# Each batchable field: one item, or a non-empty list of them (the batch).
Quat4OrBatch = Annotated[
    Annotated[Quat4, Tag("single")]
    | Annotated[list[Quat4], Field(min_length=1, description="N×4"), Tag("batch")],
    batch_discriminator(1),
]
Vec3OrBatch = Annotated[
    Annotated[Vec3, Tag("single")]
    | Annotated[list[Vec3], Field(min_length=1, description="N×3"), Tag("batch")],
    batch_discriminator(1),
]
Matrix3OrBatch = Annotated[
    Annotated[Matrix3, Tag("single")]
    | Annotated[list[Matrix3], Field(min_length=1, description="N×3×3"), Tag("batch")],
    batch_discriminator(2),
]
AnglesOrBatch = Annotated[
    Annotated[Angles, Tag("single")]
    | Annotated[list[Angles], Field(min_length=1, description="N×k"), Tag("batch")],
    batch_discriminator(1),
]
NumberOrBatch = Annotated[
    Annotated[float, Tag("single")]
    | Annotated[list[float], Field(min_length=1, description="N"), Tag("batch")],
    batch_discriminator(0),
]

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
TYPE_DESCRIPTION = "The representation: this object's tag."
CONVENTION_DESCRIPTION = (
    "active (default): a matrix maps a vector to its rotated image, v' = M v, and apply "
    "returns q v q*. passive: a matrix is the frame transformation (the transpose), and "
    "apply returns q* v q. Quaternions, Euler angles, axis-angle and rotation vectors "
    "describe the same rotation in both."
)


class QuaternionRotation(StrictModel):
    """A rotation as a quaternion, normalised on input (norm >= 1e-12)."""

    type: Literal["quaternion"] = Field(description=TYPE_DESCRIPTION, examples=["quaternion"])
    wxyz: Omittable[Quat4OrBatch] = Field(
        None,
        description="[w, x, y, z] (scalar first), or N of them. Exactly one of wxyz, xyzw.",
        examples=[[0.7071067811865476, 0, 0, 0.7071067811865476]],
    )
    xyzw: Omittable[Quat4OrBatch] = Field(
        None,
        description="[x, y, z, w] (scalar last), or N of them. Exactly one of wxyz, xyzw.",
        examples=[[0, 0, 0.7071067811865476, 0.7071067811865476]],
    )

    @model_validator(mode="after")
    def _exactly_one_order(self) -> QuaternionRotation:
        if (self.wxyz is None) == (self.xyzw is None):
            raise ValueError("give exactly one of wxyz or xyzw")
        return self

    # "Exactly one of wxyz, xyzw" in the schema's terms: `type` and one key, no others.
    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"type": "quaternion", "wxyz": [1, 0, 0, 0]}],
            "minProperties": 2,
            "maxProperties": 2,
        }
    )


class MatrixRotation(StrictModel):
    """A rotation matrix, given by rows."""

    type: Literal["matrix"] = Field(description=TYPE_DESCRIPTION, examples=["matrix"])
    matrix: Matrix3OrBatch = Field(
        description="[[r11, r12, r13], [r21, r22, r23], [r31, r32, r33]] (rows), or N of them.",
        examples=[[[0, -1, 0], [1, 0, 0], [0, 0, 1]]],
    )
    orthonormalize: bool = Field(
        False,
        description="Accept any matrix with det > 0 and use its nearest rotation (SVD polar "
        "factor). Without it, max |MᵀM − I| must be <= 1e-6.",
        examples=[False],
    )


class EulerRotation(StrictModel):
    """A sequence of 1 to 3 turns about coordinate axes."""

    type: Literal["euler"] = Field(description=TYPE_DESCRIPTION, examples=["euler"])
    sequence: str = Field(
        description="1 to 3 letters of x, y, z (case-insensitive), no two neighbours equal.",
        examples=["zyx"],
        json_schema_extra={"pattern": SEQUENCE_PATTERN},
    )
    angles: AnglesOrBatch = Field(
        description="One angle per letter, or N such lists.", examples=[[0.1, 0.2, 0.3]]
    )
    intrinsic: bool = Field(
        description="Required. true: each turn about the axes moved by the turns before "
        "(q = q1 q2 q3); false: about the fixed axes (q = q3 q2 q1).",
        examples=[True],
    )
    degrees: bool = Field(
        False, description="Angles in degrees instead of radians.", examples=[False]
    )


class AxisAngleRotation(StrictModel):
    """A turn by an angle about an axis (right-hand rule)."""

    type: Literal["axis_angle"] = Field(description=TYPE_DESCRIPTION, examples=["axis_angle"])
    axis: Vec3OrBatch = Field(
        description="The axis, normalised on input (norm >= 1e-12), or N of them.",
        examples=[[0, 0, 1]],
    )
    angle: NumberOrBatch = Field(description="The angle, or N of them.", examples=[1.5])
    degrees: bool = Field(
        False, description="Angle in degrees instead of radians.", examples=[False]
    )


class RotationVectorRotation(StrictModel):
    """A rotation vector: direction = axis, length = angle."""

    type: Literal["rotation_vector"] = Field(
        description=TYPE_DESCRIPTION, examples=["rotation_vector"]
    )
    vector: Vec3OrBatch = Field(description="[x, y, z], or N of them.", examples=[[0, 0, 1.5]])
    degrees: bool = Field(
        False, description="Length in degrees instead of radians.", examples=[False]
    )


Rotation = Annotated[
    QuaternionRotation
    | MatrixRotation
    | EulerRotation
    | AxisAngleRotation
    | RotationVectorRotation,
    Field(discriminator="type"),
]
ROTATION_EXAMPLE: JsonDict = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": True}
RotationField = Annotated[
    Rotation,
    Field(
        description="The rotation: exactly one representation, tagged by type.",
        examples=[ROTATION_EXAMPLE],
    ),
]

OutputKind = TypeAliasType(
    "OutputKind",
    Annotated[
        Literal["quaternion", "matrix", "axis_angle", "rotation_vector", "euler"],
        Field(description="A representation of a rotation result.", examples=["quaternion"]),
    ],
)
DEFAULT_INCLUDE: list[OutputKind] = ["quaternion", "matrix", "axis_angle", "rotation_vector"]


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


class OutputSpec(StrictModel):
    """Which representations the result carries, and how."""

    include: list[OutputKind] = Field(
        default_factory=lambda: list(DEFAULT_INCLUDE),
        description="Representations to return. 'euler' defaults to intrinsic zyx.",
        examples=[["quaternion", "euler"]],
    )
    quaternion_order: QuaternionOrder = Field(
        "wxyz", description="Component order of the output quaternion.", examples=["xyzw"]
    )
    euler: Omittable[EulerOutputSpec] = Field(
        None,
        description="Euler output sequence; giving it includes euler.",
        examples=[{"sequence": "zxz", "intrinsic": False}],
    )
    degrees: bool = Field(
        False,
        description="Output angles in degrees: Euler angles, axis_angle.angle and the length "
        "of rotation_vector.",
        examples=[True],
    )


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

    rotations: list[Rotation] = Field(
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
    vectors: Vec3OrBatch = Field(
        description="[x, y, z], or N of them.", examples=[[[1, 0, 0], [0, 1, 0]]]
    )
    convention: ConventionField = "active"

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"rotation": ROTATION_EXAMPLE, "vectors": [1, 0, 0]}]}
    )


# --- responses -----------------------------------------------------------------

Quat4Out = Quat4
Vec3Out = Vec3
Matrix3Out = Matrix3
HALF = 0.7071067811865476


class QuaternionOut(ResponseModel):
    """Exactly one of the keys, as output.quaternion_order asks; canonical (w >= 0)."""

    model_config = ConfigDict(json_schema_extra={"minProperties": 1, "maxProperties": 1})

    wxyz: Omittable[Quat4Out | list[Quat4Out]] = Field(
        None, description="[w, x, y, z], or N.", examples=[[HALF, 0, 0, HALF]]
    )
    xyzw: Omittable[Quat4Out | list[Quat4Out]] = Field(
        None, description="[x, y, z, w], or N.", examples=[[0, 0, HALF, HALF]]
    )


class AxisAngleOut(ResponseModel):
    """Axis and angle of the rotation."""

    axis: Vec3Out | list[Vec3Out] = Field(
        description="Unit axis; [1, 0, 0] for the identity.", examples=[[0, 0, 1]]
    )
    angle: float | list[float] = Field(
        description="In [0, π] (or [0, 180] in degrees).", examples=[1.5707963267948966]
    )


class EulerOut(ResponseModel):
    """Euler angles of the rotation."""

    sequence: str = Field(description="The sequence, lower case.", examples=["zyx"])
    intrinsic: bool = Field(description="About the moving axes (true) or fixed.", examples=[True])
    angles: Vec3Out | list[Vec3Out] = Field(
        description="First and third in (−π, π]; middle in [−π/2, π/2] (Tait–Bryan) or [0, π].",
        examples=[[1.5707963267948966, 0, 0]],
    )
    gimbal_lock: bool | list[bool] = Field(
        description="Middle angle within 1e-7 rad of its singular value; the third angle is 0 "
        "where it is singular to float64.",
        examples=[False],
    )


class RotationResult(ResponseModel):
    """The rotation in each included representation."""

    quaternion: Omittable[QuaternionOut] = Field(
        None, description="Canonical unit quaternion.", examples=[{"wxyz": [HALF, 0, 0, HALF]}]
    )
    matrix: Omittable[Matrix3Out | list[Matrix3Out]] = Field(
        None,
        description="Rotation matrix by rows (active, or passive per convention).",
        examples=[[[0, -1, 0], [1, 0, 0], [0, 0, 1]]],
    )
    axis_angle: Omittable[AxisAngleOut] = Field(
        None,
        description="Axis and angle.",
        examples=[{"axis": [0, 0, 1], "angle": 1.5707963267948966}],
    )
    rotation_vector: Omittable[Vec3Out | list[Vec3Out]] = Field(
        None, description="axis × angle.", examples=[[0, 0, 1.5707963267948966]]
    )
    euler: Omittable[EulerOut] = Field(
        None,
        description="Euler angles.",
        examples=[
            {
                "sequence": "zyx",
                "intrinsic": True,
                "angles": [1.5707963267948966, 0, 0],
                "gimbal_lock": False,
            }
        ],
    )
    degrees: bool = Field(description="Whether output angles are in degrees.", examples=[False])


class RotationResponse(ResponseModel):
    """The resulting rotation (batched iff any input was)."""

    rotation: RotationResult = Field(
        description="The result in the representations asked for.",
        examples=[{"quaternion": {"wxyz": [HALF, 0, 0, HALF]}, "degrees": False}],
    )


class ApplyResponse(ResponseModel):
    """The rotated vectors (batched iff any input was)."""

    vectors: Vec3Out | list[Vec3Out] = Field(
        description="The rotated vectors.", examples=[[[0, 1, 0], [-1, 0, 0]]]
    )
