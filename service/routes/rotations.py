"""/v1/rotations: conversions and operations on rotations."""

from __future__ import annotations

from fastapi import APIRouter

from .. import adapters
from ..schemas import rotations as rs
from .common import ERROR_RESPONSES, add_endpoint

router = APIRouter(prefix="/v1/rotations", tags=["rotations"], responses=ERROR_RESPONSES)

add_endpoint(
    router,
    "/convert",
    rs.ConvertRequest,
    rs.RotationResponse,
    adapters.convert,
    summary="Convert a rotation",
    description="Any representation in; the representations named in `output.include` out.",
)
add_endpoint(
    router,
    "/compose",
    rs.ComposeRequest,
    rs.RotationResponse,
    adapters.compose,
    summary="Compose rotations",
    description="R1 first, then R2, …: q = qn⋯q1 about the fixed axes, or q = q1⋯qn with "
    "`intrinsic: true` (each next rotation about the axes moved by the ones before).",
)
add_endpoint(
    router,
    "/inverse",
    rs.InverseRequest,
    rs.RotationResponse,
    adapters.inverse,
    summary="Invert a rotation",
    description="The rotation that undoes it: same axis, opposite angle.",
)
add_endpoint(
    router,
    "/power",
    rs.PowerRequest,
    rs.RotationResponse,
    adapters.power,
    summary="Raise a rotation to a power",
    description="Same axis, `exponent` × the angle taken in [0, π] (the shortest path). "
    "At exactly π the axis is the canonical quaternion's.",
)
add_endpoint(
    router,
    "/apply",
    rs.ApplyRequest,
    rs.ApplyResponse,
    adapters.apply,
    summary="Rotate vectors",
    description="Active: q v q* (v' = R v). Passive: q* v q (coordinates in the rotated frame).",
)
