"""/v1/rotations: conversions and operations on rotations."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import core
from ...core import InvalidValueError
from ...wire.problems import Path, invalid, problem_from_core
from ..endpoint import Binary, Operation
from ..representations import run_for
from ..rotations import Batches, rotation_quaternion, rotation_quaternions, rotation_result
from ..schemas import rotations as rs


def require_finite(values: Any, path: Path, detail: str) -> None:
    """422 at ``path`` unless every number of ``values`` is finite."""
    if not np.isfinite(np.asarray(values)).all():
        raise invalid(path, detail)


def _rotation(request: Any, batches: Batches) -> Any:
    """The unit quaternion(s) of the request's ``rotation``."""
    passive = request.convention == "passive"
    return rotation_quaternion(request.rotation, ("rotation",), passive, batches)


def convert(request: rs.ConvertRequest, batches: Batches) -> dict[str, Any]:
    q = _rotation(request, batches)
    return {"rotation": rotation_result(q, request.output, request.convention)}


def compose(request: rs.ComposeRequest, batches: Batches) -> dict[str, Any]:
    passive = request.convention == "passive"
    stack = rotation_quaternions(request.rotations, ("rotations",), passive, batches)
    q = core.compose(stack, intrinsic=request.intrinsic)
    return {"rotation": rotation_result(q, request.output, request.convention)}


def inverse(request: rs.InverseRequest, batches: Batches) -> dict[str, Any]:
    q = _rotation(request, batches)
    inverted = run_for(q)(core.inverse, q)
    return {"rotation": rotation_result(inverted, request.output, request.convention)}


def power(request: rs.PowerRequest, batches: Batches) -> dict[str, Any]:
    q = _rotation(request, batches)
    raised = run_for(q)(core.power, q, request.exponent)
    require_finite(raised, ("exponent",), "exponent × angle is not finite in float64")
    return {"rotation": rotation_result(raised, request.output, request.convention)}


def apply(request: rs.ApplyRequest, batches: Batches) -> dict[str, Any]:
    passive = request.convention == "passive"
    q = _rotation(request, batches)
    batches.record(("vectors",), request.vectors)
    try:
        if isinstance(q, tuple) and isinstance(request.vectors, tuple):
            rotated: Any = core.apply_one(q, request.vectors, passive=passive)
        else:
            rotated = core.apply(np.asarray(q), request.vectors, passive=passive)
    except InvalidValueError as error:
        raise problem_from_core(error.within("vectors")) from None
    if isinstance(rotated, np.ndarray):
        return {"vectors": rotated}  # -0.0 is written 0.0 by the JSON writer, in place
    return {"vectors": [value + 0.0 for value in rotated]}


PREFIX = "/v1/rotations"
OPERATIONS = (
    Operation(
        path=f"{PREFIX}/convert",
        summary="Convert a rotation",
        description="Any representation in; the representations named in `output.include` out.",
        request=rs.ConvertRequest,
        response=rs.RotationResponse,
        run=convert,
    ),
    Operation(
        path=f"{PREFIX}/compose",
        summary="Compose rotations",
        description="R1 first, then R2, …: q = qn⋯q1 about the fixed axes, or q = q1⋯qn with "
        "`intrinsic: true` (each next rotation about the axes moved by the ones before).",
        request=rs.ComposeRequest,
        response=rs.RotationResponse,
        run=compose,
    ),
    Operation(
        path=f"{PREFIX}/inverse",
        summary="Invert a rotation",
        description="The rotation that undoes it: same axis, opposite angle.",
        request=rs.InverseRequest,
        response=rs.RotationResponse,
        run=inverse,
    ),
    Operation(
        path=f"{PREFIX}/power",
        summary="Raise a rotation to a power",
        description="Same axis, `exponent` × the angle taken in [0, π] (the shortest path). "
        "At exactly π the axis is the canonical quaternion's.",
        request=rs.PowerRequest,
        response=rs.RotationResponse,
        run=power,
    ),
    Operation(
        path=f"{PREFIX}/apply",
        summary="Rotate vectors",
        description="Active: q v q* (v' = R v). Passive: q* v q (coordinates in the rotated "
        "frame).",
        request=rs.ApplyRequest,
        response=rs.ApplyResponse,
        run=apply,
        binary=Binary(request_field="vectors", answer_field="vectors"),
    ),
)
