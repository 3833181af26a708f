"""Request and response models of /v1/quaternions/*: general quaternion algebra.

These quaternions are never normalised: [w, x, y, z] is w + xi + yj + zk.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field
from pydantic.config import JsonDict

from ..representations.quaternion import (
    ALGEBRA_DESCRIPTION,
    QUATERNION,
    OneOrder,
    QuaternionAlgebra,
)
from .arrays import ItemArray
from .base import OUTLINED_LIST, Omittable, ResponseModel, StrictModel
from .rotations import QuaternionOrder

NORMS = ItemArray("Number", (), "a number", "A number.")
OrderField = Annotated[
    QuaternionOrder,
    Field(
        description="Component order of the output quaternion (the key of the result).",
        examples=["wxyz"],
    ),
]


class QuaternionValue(OneOrder):
    """A quaternion (or N of them): exactly one of the keys."""

    wxyz: Omittable[Annotated[Any, QUATERNION]] = Field(
        None,
        description="[w, x, y, z] (scalar first), or N of them. Exactly one of wxyz, xyzw.",
        examples=[[1, 2, 3, 4]],
    )
    xyzw: Omittable[Annotated[Any, QUATERNION]] = Field(
        None,
        description="[x, y, z, w] (scalar last), or N of them. Exactly one of wxyz, xyzw.",
        examples=[[2, 3, 4, 1]],
    )
    algebra: QuaternionAlgebra = Field(
        "hamilton", description=ALGEBRA_DESCRIPTION + " All of a request's quaternions share one."
    )

    # "Exactly one of the keys" in the schema's terms, and the algebra.
    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"wxyz": [1, 2, 3, 4]}],
            "minProperties": 1,
            "maxProperties": 2,
        }
    )


QuaternionField = Annotated[
    QuaternionValue,
    # Through json_schema_extra: pydantic drops ``examples`` beside a $ref.
    Field(
        description="The quaternion, or N of them.",
        json_schema_extra={"examples": [{"wxyz": [1, 2, 3, 4]}]},
    ),
]
UNIT_I: JsonDict = {"wxyz": [0, 1, 0, 0]}
UNIT_J: JsonDict = {"wxyz": [0, 0, 1, 0]}


class MultiplyRequest(StrictModel):
    """The product of the factors, in written order, in their algebra (Hamilton's or JPL's)."""

    factors: Annotated[list[QuaternionValue], OUTLINED_LIST] = Field(
        min_length=1,
        description="p, q, …: the product p q ⋯ in written order (n >= 1); for jpl factors "
        "p ⊗ q ⊗ ⋯, which is the Hamilton product ⋯ q p of the same components.",
        examples=[[UNIT_I, UNIT_J]],
    )
    order: OrderField = "wxyz"

    model_config = ConfigDict(json_schema_extra={"examples": [{"factors": [UNIT_I, UNIT_J]}]})


class AddRequest(StrictModel):
    """The sum of the terms."""

    terms: Annotated[list[QuaternionValue], OUTLINED_LIST] = Field(
        min_length=1,
        description="p, q, …: the sum p + q + ⋯ (n >= 1).",
        examples=[[UNIT_I, UNIT_J]],
    )
    order: OrderField = "wxyz"

    model_config = ConfigDict(json_schema_extra={"examples": [{"terms": [UNIT_I, UNIT_J]}]})


class UnaryRequest(StrictModel):
    """One quaternion (or a batch) in, one out."""

    quaternion: QuaternionField
    order: OrderField = "wxyz"

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"quaternion": {"wxyz": [1, 2, 3, 4]}}]}
    )


class NormRequest(StrictModel):
    """The norm of a quaternion (or a batch)."""

    quaternion: QuaternionField

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"quaternion": {"wxyz": [1, 2, 2, 4]}}]}
    )


class QuaternionPowerRequest(StrictModel):
    """A quaternion (or a batch) to a real power."""

    quaternion: QuaternionField
    exponent: float = Field(
        description="ρ in |q|^ρ (cos ρθ + u sin ρθ), θ = arccos(q0/|q|) in [0, π].",
        examples=[0.5],
    )
    order: OrderField = "wxyz"

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"quaternion": {"wxyz": [0, 0, 0, 4]}, "exponent": 0.5}]}
    )


class QuaternionValueOut(ResponseModel):
    """One of wxyz and xyzw, as the request's order asks; ``algebra`` when it is jpl."""

    model_config = ConfigDict(json_schema_extra={"minProperties": 1, "maxProperties": 2})

    wxyz: Omittable[Annotated[Any, QUATERNION]] = Field(
        None, description="[w, x, y, z], or N.", examples=[[0, 0, 0, 1]]
    )
    xyzw: Omittable[Annotated[Any, QUATERNION]] = Field(
        None, description="[x, y, z, w], or N.", examples=[[0, 0, 1, 0]]
    )
    algebra: Omittable[Literal["jpl"]] = Field(
        None, description="jpl when the request's quaternions are.", examples=["jpl"]
    )


class QuaternionResponse(ResponseModel):
    """The resulting quaternion (batched iff any input was)."""

    quaternion: QuaternionValueOut = Field(
        description="The result, never normalised.", examples=[{"wxyz": [0, 0, 0, 1]}]
    )


class NormResponse(ResponseModel):
    """The norm (batched iff the input was)."""

    norm: Annotated[Any, NORMS] = Field(description="|q|, or N of them.", examples=[5.0])
