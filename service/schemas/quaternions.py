"""Request and response models of /v1/quaternions/*: general quaternion algebra.

These quaternions are never normalised: [w, x, y, z] is w + xi + yj + zk.
"""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field, model_validator

from .base import Omittable, ResponseModel, StrictModel
from .rotations import Quat4OrBatch, Quat4Out

Order = Literal["wxyz", "xyzw"]
ORDER_DESCRIPTION = "Component order of the output quaternion (the key of the result)."


class QuaternionValue(StrictModel):
    """A quaternion (or N of them): exactly one of the keys."""

    wxyz: Omittable[Quat4OrBatch] = Field(
        None, description="[w, x, y, z] (scalar first), or N of them."
    )
    xyzw: Omittable[Quat4OrBatch] = Field(
        None, description="[x, y, z, w] (scalar last), or N of them."
    )

    @model_validator(mode="after")
    def _exactly_one_order(self) -> QuaternionValue:
        if (self.wxyz is None) == (self.xyzw is None):
            raise ValueError("give exactly one of wxyz or xyzw")
        return self

    model_config = ConfigDict(json_schema_extra={"examples": [{"wxyz": [1, 2, 3, 4]}]})


class MultiplyRequest(StrictModel):
    factors: list[QuaternionValue] = Field(
        min_length=1, description="p, q, …: the product p q ⋯ in written order."
    )
    order: Order = Field("wxyz", description=ORDER_DESCRIPTION)


class AddRequest(StrictModel):
    terms: list[QuaternionValue] = Field(min_length=1, description="p, q, …: the sum p + q + ⋯.")
    order: Order = Field("wxyz", description=ORDER_DESCRIPTION)


class UnaryRequest(StrictModel):
    quaternion: QuaternionValue
    order: Order = Field("wxyz", description=ORDER_DESCRIPTION)


class NormRequest(StrictModel):
    quaternion: QuaternionValue


class QuaternionPowerRequest(StrictModel):
    quaternion: QuaternionValue
    exponent: float = Field(
        description="ρ in |q|^ρ (cos ρθ + u sin ρθ), θ = arccos(q0/|q|) in [0, π].",
        examples=[0.5],
    )
    order: Order = Field("wxyz", description=ORDER_DESCRIPTION)


class QuaternionValueOut(ResponseModel):
    """Exactly one of the keys, as the request's order asks."""

    wxyz: Omittable[Quat4Out | list[Quat4Out]] = Field(None, description="[w, x, y, z], or N.")
    xyzw: Omittable[Quat4Out | list[Quat4Out]] = Field(None, description="[x, y, z, w], or N.")


class QuaternionResponse(ResponseModel):
    quaternion: QuaternionValueOut


class NormResponse(ResponseModel):
    norm: float | list[float] = Field(description="|q|, or N of them.")
