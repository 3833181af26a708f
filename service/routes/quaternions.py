"""/v1/quaternions: the general quaternion algebra of the seed paper (no normalisation)."""

from __future__ import annotations

from fastapi import APIRouter

from .. import adapters
from ..schemas import quaternions as qs
from .common import ERROR_RESPONSES, add_endpoint

router = APIRouter(prefix="/v1/quaternions", tags=["quaternions"], responses=ERROR_RESPONSES)

add_endpoint(
    router,
    "/multiply",
    qs.MultiplyRequest,
    qs.QuaternionResponse,
    adapters.multiply,
    summary="Hamilton product",
    description="p q ⋯ of the factors in written order.",
)
add_endpoint(
    router,
    "/add",
    qs.AddRequest,
    qs.QuaternionResponse,
    adapters.add,
    summary="Sum",
    description="p + q + ⋯, component-wise.",
)
add_endpoint(
    router,
    "/conjugate",
    qs.UnaryRequest,
    qs.QuaternionResponse,
    adapters.unary("conjugate"),
    summary="Conjugate",
    description="q* = q0 − q.",
)
add_endpoint(
    router,
    "/inverse",
    qs.UnaryRequest,
    qs.QuaternionResponse,
    adapters.unary("inverse"),
    summary="Inverse",
    description="q⁻¹ = q*/|q|². The zero quaternion has none (422).",
)
add_endpoint(
    router,
    "/exp",
    qs.UnaryRequest,
    qs.QuaternionResponse,
    adapters.unary("exp"),
    summary="Exponential",
    description="e^q = e^q0 (cos |v| + u sin |v|), v the vector part and u = v/|v|.",
)
add_endpoint(
    router,
    "/log",
    qs.UnaryRequest,
    qs.QuaternionResponse,
    adapters.unary("log"),
    summary="Logarithm",
    description="ln q = ln |q| + u arccos(q0/|q|); u = (1, 0, 0) where the vector part is 0. "
    "The zero quaternion has none (422).",
)
add_endpoint(
    router,
    "/norm",
    qs.NormRequest,
    qs.NormResponse,
    adapters.norm,
    summary="Norm",
    description="|q| = sqrt(q q*), computed without overflow or underflow.",
)
add_endpoint(
    router,
    "/power",
    qs.QuaternionPowerRequest,
    qs.QuaternionResponse,
    adapters.quaternion_power,
    summary="Power",
    description="|q|^ρ (cos ρθ + u sin ρθ), θ = arccos(q0/|q|) in [0, π]; q^0 = 1 (0^0 = 1); "
    "the zero quaternion to a negative power is 422.",
)
