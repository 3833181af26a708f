"""Request and response models of /v1/rotations/*.

The rotation object is a tagged union on ``type``. Units, conventions and
output ranges are those of the README's "Conventions" section.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, Tag, model_validator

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

Convention = Literal["active", "passive"]
CONVENTION_DESCRIPTION = (
    "active (default): a matrix maps a vector to its rotated image, v' = M v, and apply "
    "returns q v q*. passive: a matrix is the frame transformation (the transpose), and "
    "apply returns q* v q. Quaternions, Euler angles, axis-angle and rotation vectors "
    "describe the same rotation in both."
)


class QuaternionRotation(StrictModel):
    """A rotation as a quaternion, normalised on input (norm >= 1e-12)."""

    type: Literal["quaternion"]
    wxyz: Omittable[Quat4OrBatch] = Field(
        None, description="[w, x, y, z] (scalar first), or N of them."
    )
    xyzw: Omittable[Quat4OrBatch] = Field(
        None, description="[x, y, z, w] (scalar last), or N of them."
    )

    @model_validator(mode="after")
    def _exactly_one_order(self) -> QuaternionRotation:
        if (self.wxyz is None) == (self.xyzw is None):
            raise ValueError("give exactly one of wxyz or xyzw")
        return self

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"type": "quaternion", "wxyz": [1, 0, 0, 0]}]}
    )


class MatrixRotation(StrictModel):
    """A rotation matrix, given by rows."""

    type: Literal["matrix"]
    matrix: Matrix3OrBatch = Field(
        description="[[r11, r12, r13], [r21, r22, r23], [r31, r32, r33]] (rows), or N of them.",
        examples=[[[0, -1, 0], [1, 0, 0], [0, 0, 1]]],
    )
    orthonormalize: bool = Field(
        False,
        description="Accept any matrix with det > 0 and use its nearest rotation (SVD polar "
        "factor). Without it, max |MᵀM − I| must be <= 1e-6.",
    )


class EulerRotation(StrictModel):
    """A sequence of 1 to 3 turns about coordinate axes."""

    type: Literal["euler"]
    sequence: str = Field(
        description="1 to 3 letters of x, y, z (case-insensitive), no two neighbours equal.",
        examples=["zyx"],
    )
    angles: AnglesOrBatch = Field(
        description="One angle per letter, or N such lists.", examples=[[0.1, 0.2, 0.3]]
    )
    intrinsic: bool = Field(
        description="true: each turn about the axes moved by the turns before (q = q1 q2 q3); "
        "false: about the fixed axes (q = q3 q2 q1)."
    )
    degrees: bool = Field(False, description="Angles in degrees instead of radians.")


class AxisAngleRotation(StrictModel):
    """A turn by an angle about an axis (right-hand rule)."""

    type: Literal["axis_angle"]
    axis: Vec3OrBatch = Field(
        description="The axis, normalised on input (norm >= 1e-12), or N of them.",
        examples=[[0, 0, 1]],
    )
    angle: NumberOrBatch = Field(description="The angle, or N of them.", examples=[1.5])
    degrees: bool = Field(False, description="Angle in degrees instead of radians.")


class RotationVectorRotation(StrictModel):
    """A rotation vector: direction = axis, length = angle."""

    type: Literal["rotation_vector"]
    vector: Vec3OrBatch = Field(description="[x, y, z], or N of them.", examples=[[0, 0, 1.5]])
    degrees: bool = Field(False, description="Length in degrees instead of radians.")


Rotation = Annotated[
    QuaternionRotation
    | MatrixRotation
    | EulerRotation
    | AxisAngleRotation
    | RotationVectorRotation,
    Field(discriminator="type"),
]

OutputKind = Literal["quaternion", "matrix", "axis_angle", "rotation_vector", "euler"]
DEFAULT_INCLUDE: list[OutputKind] = ["quaternion", "matrix", "axis_angle", "rotation_vector"]


class EulerOutputSpec(StrictModel):
    sequence: str = Field(
        description="3 letters of x, y, z (Tait–Bryan, e.g. zyx, or proper Euler, e.g. zxz).",
        examples=["zyx"],
    )
    intrinsic: bool = Field(True, description="About the moving axes (true) or fixed axes.")


class OutputSpec(StrictModel):
    """Which representations the result carries, and how."""

    include: list[OutputKind] = Field(
        default_factory=lambda: list(DEFAULT_INCLUDE),
        description="Representations to return. 'euler' defaults to intrinsic zyx.",
    )
    quaternion_order: Literal["wxyz", "xyzw"] = Field(
        "wxyz", description="Component order of the output quaternion."
    )
    euler: Omittable[EulerOutputSpec] = Field(
        None, description="Euler output sequence; giving it includes euler."
    )
    degrees: bool = Field(
        False,
        description="Output angles in degrees: Euler angles, axis_angle.angle and the length "
        "of rotation_vector.",
    )


OutputField = Annotated[
    OutputSpec, Field(default_factory=OutputSpec, description="What to return; optional.")
]
ConventionField = Annotated[Convention, Field(description=CONVENTION_DESCRIPTION)]


class ConvertRequest(StrictModel):
    rotation: Rotation
    output: OutputField
    convention: ConventionField = "active"

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "rotation": {
                        "type": "axis_angle",
                        "axis": [0, 0, 1],
                        "angle": 90,
                        "degrees": True,
                    },
                    "output": {"include": ["quaternion", "euler"]},
                }
            ]
        }
    )


class ComposeRequest(StrictModel):
    rotations: list[Rotation] = Field(
        min_length=1, description="R1, R2, …, Rn, applied in that order."
    )
    intrinsic: bool = Field(
        False,
        description="false: each next rotation about the fixed axes, q = qn⋯q1; true: about the "
        "axes moved by the ones before, q = q1⋯qn.",
    )
    output: OutputField
    convention: ConventionField = "active"


class InverseRequest(StrictModel):
    rotation: Rotation
    output: OutputField
    convention: ConventionField = "active"


class PowerRequest(StrictModel):
    rotation: Rotation
    exponent: float = Field(
        description="Scales the angle (taken in [0, π], the shortest path); same axis.",
        examples=[0.5],
    )
    output: OutputField
    convention: ConventionField = "active"


class ApplyRequest(StrictModel):
    rotation: Rotation
    vectors: Vec3OrBatch = Field(description="[x, y, z], or N of them.", examples=[[1, 0, 0]])
    convention: ConventionField = "active"


# --- responses -----------------------------------------------------------------

Quat4Out = Quat4
Vec3Out = Vec3
Matrix3Out = Matrix3


class QuaternionOut(ResponseModel):
    """Exactly one of the keys, as output.quaternion_order asks; canonical (w >= 0)."""

    wxyz: Omittable[Quat4Out | list[Quat4Out]] = Field(None, description="[w, x, y, z], or N.")
    xyzw: Omittable[Quat4Out | list[Quat4Out]] = Field(None, description="[x, y, z, w], or N.")


class AxisAngleOut(ResponseModel):
    axis: Vec3Out | list[Vec3Out] = Field(description="Unit axis; [1, 0, 0] for the identity.")
    angle: float | list[float] = Field(description="In [0, π] (or degrees).")


class EulerOut(ResponseModel):
    sequence: str = Field(description="The sequence, lower case.")
    intrinsic: bool
    angles: Vec3Out | list[Vec3Out] = Field(
        description="First and third in (−π, π]; middle in [−π/2, π/2] (Tait–Bryan) or [0, π]."
    )
    gimbal_lock: bool | list[bool] = Field(
        description="Middle angle within 1e-7 rad of its singular value."
    )


class RotationResult(ResponseModel):
    """The rotation in each included representation."""

    quaternion: Omittable[QuaternionOut] = Field(None, description="Canonical unit quaternion.")
    matrix: Omittable[Matrix3Out | list[Matrix3Out]] = Field(
        None, description="Rotation matrix by rows (active, or passive per convention)."
    )
    axis_angle: Omittable[AxisAngleOut] = Field(None, description="Axis and angle.")
    rotation_vector: Omittable[Vec3Out | list[Vec3Out]] = Field(None, description="axis × angle.")
    euler: Omittable[EulerOut] = Field(None, description="Euler angles.")
    degrees: bool = Field(description="Whether output angles are in degrees.")


class RotationResponse(ResponseModel):
    rotation: RotationResult


class ApplyResponse(ResponseModel):
    vectors: Vec3Out | list[Vec3Out] = Field(description="The rotated vectors.")
