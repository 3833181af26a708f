"""Quaternions: ``{"type": "quaternion", "wxyz": [w, x, y, z]}`` or ``"xyzw"``, normalised."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, ValidationError, model_validator
from pydantic_core import PydanticCustomError
from typing_extensions import TypeAliasType

from ... import core
from ..schemas.arrays import ItemArray
from ..schemas.base import Omittable, ResponseModel, StrictModel
from .base import TYPE_DESCRIPTION, OutputOptions, Representation, RotationAxes, Run

QUATERNION = ItemArray(
    "Quaternion",
    (4,),
    "4 numbers",
    "A quaternion: [w, x, y, z] under wxyz (scalar first), [x, y, z, w] under xyzw.",
    expected_in=(("wxyz", "4 numbers [w, x, y, z]"), ("xyzw", "4 numbers [x, y, z, w]")),
)
HALF = 0.7071067811865476
#: Hamilton's algebra (ij = k) or JPL's (ij = −k): see docs/conventions.md.
QuaternionAlgebra = TypeAliasType(
    "QuaternionAlgebra",
    Annotated[
        Literal["hamilton", "jpl"],
        Field(
            description="hamilton (ij = k) or jpl (ij = −k, Breckenridge; Trawny and "
            "Roumeliotis). A JPL quaternion stands for the rotation of the Hamilton one with "
            "the same components: its matrix C(q) is that rotation's passive matrix, and its "
            "product p ⊗ q is the Hamilton q p.",
            examples=["hamilton"],
        ),
    ],
)
ALGEBRA_DESCRIPTION = "The algebra its components are read in (hamilton unless it says jpl)."
_ORDERS = "wxyz: [w, x, y, z] or xyzw: [x, y, z, w]"


def one_order(data: Any, validated: Any, error: ValidationError | None, title: str) -> Any:
    """Exactly one of ``wxyz`` and ``xyzw``, each error at a member's pointer.

    Shared by rotation quaternions and the algebra's quaternions: a quaternion
    sent as ``{"w": 1, "x": 0, ...}`` hears that wxyz or xyzw is expected, at
    ``/wxyz``, beside the unknown fields it sent.
    """
    errors: list[Any] = []
    if error is not None:
        for item in error.errors():
            if item["type"] == "extra_forbidden" and item["loc"][-1] in ("w", "x", "y", "z"):
                kind: Any = PydanticCustomError(
                    "extra_forbidden",
                    "unknown field {field}: a quaternion is given as " + _ORDERS,
                    {"field": repr(item["loc"][-1])},
                )
            elif item["type"] in ("extra_forbidden", "missing", "bool_type", "string_type"):
                kind = item["type"]
            else:
                kind = PydanticCustomError(item["type"], item["msg"], item.get("ctx"))
            errors.append({"type": kind, "loc": item["loc"], "input": item["input"]})
    if isinstance(data, dict):
        given = [key for key in ("wxyz", "xyzw") if key in data]
        if not given:
            errors.append(
                {
                    "type": PydanticCustomError("missing", "required: " + _ORDERS),
                    "loc": ("wxyz",),
                    "input": data,
                }
            )
        elif len(given) == 2:
            errors.append(
                {
                    "type": PydanticCustomError(
                        "one_of", "give exactly one of wxyz and xyzw, not both"
                    ),
                    "loc": ("xyzw",),
                    "input": data,
                }
            )
    if errors:
        raise ValidationError.from_exception_data(title, errors)
    return validated


class OneOrder(StrictModel):
    """A model holding a quaternion under exactly one of ``wxyz`` and ``xyzw``."""

    @model_validator(mode="wrap")
    @classmethod
    def _exactly_one_order(cls, data: Any, handler: Any) -> Any:
        try:
            validated = handler(data)
        except ValidationError as error:
            return one_order(data, None, error, cls.__name__)
        return one_order(data, validated, None, cls.__name__)


class QuaternionRotation(OneOrder):
    """A rotation as a quaternion, normalised on input (norm >= 1e-12)."""

    type: Literal["quaternion"] = Field(description=TYPE_DESCRIPTION, examples=["quaternion"])
    axes: RotationAxes = None
    wxyz: Omittable[Annotated[Any, QUATERNION]] = Field(
        None,
        description="[w, x, y, z] (scalar first), or N of them. Exactly one of wxyz, xyzw.",
        examples=[[HALF, 0, 0, HALF]],
    )
    xyzw: Omittable[Annotated[Any, QUATERNION]] = Field(
        None,
        description="[x, y, z, w] (scalar last), or N of them. Exactly one of wxyz, xyzw.",
        examples=[[0, 0, HALF, HALF]],
    )
    algebra: QuaternionAlgebra = Field("hamilton", description=ALGEBRA_DESCRIPTION)

    # "Exactly one of wxyz, xyzw" in the schema's terms: `type`, one key and the algebra.
    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"type": "quaternion", "wxyz": [1, 0, 0, 0]}],
            "minProperties": 2,
            "maxProperties": 4,
        }
    )


def _to_quaternion(rotation: QuaternionRotation, run: Run, passive: bool) -> Any:
    # A JPL quaternion is the rotation of the Hamilton one with the same components.
    if rotation.wxyz is not None:
        return run(core.precise_from_wxyz, rotation.wxyz)
    return run(core.precise_from_xyzw, rotation.xyzw)


class QuaternionOut(ResponseModel):
    """One of wxyz and xyzw, as output.quaternion_order asks; canonical (w >= 0); and
    ``algebra`` when output.quaternion_algebra is jpl."""

    model_config = ConfigDict(json_schema_extra={"minProperties": 1, "maxProperties": 2})

    wxyz: Omittable[Annotated[Any, QUATERNION]] = Field(
        None, description="[w, x, y, z], or N.", examples=[[HALF, 0, 0, HALF]]
    )
    xyzw: Omittable[Annotated[Any, QUATERNION]] = Field(
        None, description="[x, y, z, w], or N.", examples=[[0, 0, HALF, HALF]]
    )
    algebra: Omittable[Literal["jpl"]] = Field(
        None, description="jpl when output.quaternion_algebra asks for it.", examples=["jpl"]
    )


def labelled(answer: dict[str, Any], algebra: str) -> dict[str, Any]:
    """A quaternion answer with its algebra named, unless it is Hamilton's (the default)."""
    return answer if algebra == "hamilton" else {**answer, "algebra": algebra}


def _from_quaternion(q: Any, run: Run, options: OutputOptions) -> Any:
    # The same components in both algebras (see _to_quaternion); q is precise and signed
    # as the answer shows it (canonical, or continuous): its hi parts, rounded once.
    wxyz = run(core.rounded, q)
    if options.quaternion_order == "wxyz":
        return labelled({"wxyz": wxyz}, options.quaternion_algebra)
    return labelled({"xyzw": run(core.wxyz_to_xyzw, wxyz)}, options.quaternion_algebra)


REPRESENTATION = Representation(
    tag="quaternion",
    model=QuaternionRotation,
    to_quaternion=_to_quaternion,
    from_quaternion=_from_quaternion,
    output_model=QuaternionOut,
    output_description="Canonical unit quaternion (w > 0, or w = 0 and the first non-zero "
    "of x, y, z positive), in the order output.quaternion_order asks, in the algebra "
    "output.quaternion_algebra asks (the same components).",
    output_example={"wxyz": [HALF, 0, 0, HALF]},
    shows_sign=True,
)
