"""/v1/rotations: conversions and operations on rotations."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import core
from ...core import InvalidValueError
from ...wire.problems import Path, ProblemError, invalid, problem_from_core
from ..axes import system_of
from ..binary import BODY_HEADER, FIELDS_HEADER, Binary, one_array
from ..endpoint import Operation
from ..representations import BY_TAG, REGISTRY, run_for
from ..rotations import (
    Batches,
    array_fields,
    rotation_precise,
    rotation_quaternions,
    rotation_result,
)
from ..schemas import rotations as rs


def require_finite(values: Any, path: Path, detail: str) -> None:
    """422 at ``path`` unless every number of ``values`` is finite."""
    if not np.isfinite(np.asarray(values)).all():
        raise invalid(path, detail)


def _rotation(request: Any, batches: Batches) -> Any:
    """The precise unit quaternion(s) of the request's ``rotation``."""
    passive = request.convention == "passive"
    return rotation_precise(request.rotation, ("rotation",), passive, batches)


def convert(request: rs.ConvertRequest, batches: Batches) -> dict[str, Any]:
    q = _rotation(request, batches)
    return {"rotation": rotation_result(q, request.output, request.convention, batches.axes)}


def compose(request: rs.ComposeRequest, batches: Batches) -> dict[str, Any]:
    passive = request.convention == "passive"
    stack = rotation_quaternions(request.rotations, ("rotations",), passive, batches)
    q = core.precise_compose(stack, intrinsic=request.intrinsic, deadline=batches.deadline)
    return {"rotation": rotation_result(q, request.output, request.convention, batches.axes)}


def inverse(request: rs.InverseRequest, batches: Batches) -> dict[str, Any]:
    q = _rotation(request, batches)
    inverted = run_for(q)(core.precise_inverse, q)
    return {"rotation": rotation_result(inverted, request.output, request.convention, batches.axes)}


def power(request: rs.PowerRequest, batches: Batches) -> dict[str, Any]:
    q = _rotation(request, batches)
    raised = run_for(q)(core.precise_power, q, request.exponent)
    require_finite(raised, ("exponent",), "exponent × angle is not finite in float64")
    return {"rotation": rotation_result(raised, request.output, request.convention, batches.axes)}


def apply(request: rs.ApplyRequest, batches: Batches) -> dict[str, Any]:
    passive = request.convention == "passive"
    q = _rotation(request, batches)
    batches.record(("vectors",), request.vectors)
    # Active: the vectors are written in the rotation's source system, and answered in its
    # target (its only one, most often); passive, the other way round.
    given, answered = ("target", "source") if passive else ("source", "target")
    vectors = batches.axes.vectors(request.vectors, system_of(request.rotation), side=given)
    try:
        if isinstance(q, tuple) and isinstance(vectors, tuple):
            rotated: Any = core.apply_one(q, vectors, passive=passive)
        else:
            matrix = run_for(q)(core.matrix_from_precise, q, passive=passive)
            rotated = core.rotate(np.asarray(matrix), vectors)
    except InvalidValueError as error:
        raise problem_from_core(error.within("vectors")) from None
    if isinstance(rotated, np.ndarray):
        # -0.0 is written 0.0 by the JSON writer, in place
        return batches.axes.answered({"vectors": rotated}, answered)
    return batches.axes.answered({"vectors": [value + 0.0 for value in rotated]}, answered)


def rotation_body(header: Any) -> Path:
    """The member a .npy body of a conversion stands for, by default: the first array
    of the rotation the header names (``wxyz`` of a quaternion, ``matrix``, ``vector``)."""
    rotation = header.get("rotation") if isinstance(header, dict) else None
    tag = rotation.get("type") if isinstance(rotation, dict) else None
    model = BY_TAG.get(tag) if isinstance(tag, str) else None
    if model is None:
        raise ProblemError(
            422,
            "a .npy body stands for one array of the rotation: name the rotation's type in "
            f"the {FIELDS_HEADER} header (or the member, in {BODY_HEADER})",
            [{"pointer": "/rotation/type", "detail": "the rotation's type is needed"}],
        )
    return ("rotation", array_fields(model)[0][0])


#: The representations a .npy answer can hold (their answer is one array).
ONE_ARRAY = ", ".join(rep.tag for rep in REGISTRY if rep.answers_one_array) + " in output.include"


def _rotation_answer(content: dict[str, Any]) -> Any:
    rotation = {
        key: value for key, value in content["rotation"].items() if key not in ("degrees", "axes")
    }
    return one_array(rotation, ONE_ARRAY)


#: What a conversion's .npy answer holds.
ONE_REPRESENTATION = f"the one representation asked for ({ONE_ARRAY}): N × 4, N × 3 × 3 or N × 3"
#: Conversions take a batch of rotations as .npy, and answer one representation as .npy.
CONVERSIONS = Binary(
    default_body=rotation_body,
    answer=_rotation_answer,
    body="the rotation's array (by default its first: `wxyz` of a quaternion, `matrix`, "
    "`angles` of Euler angles, `axes` of Davenport angles, `axis` of axis-angle, `vector`, "
    "`mrp`, `gibbs`; the header's rotation names its type and leaves that member out)",
    answers=ONE_REPRESENTATION,
)
VECTORS = Binary(
    default_body=lambda header: ("vectors",),
    answer=lambda content: one_array(content["vectors"], "vectors"),
    body="`vectors` (3 or N × 3)",
    answers="the rotated vectors (3 or N × 3)",
    header_leaves_out="vectors",
)

PREFIX = "/v1/rotations"
OPERATIONS = (
    Operation(
        path=f"{PREFIX}/convert",
        summary="Convert a rotation",
        description="Any representation in; the representations named in `output.include` out.",
        request=rs.ConvertRequest,
        response=rs.RotationResponse,
        run=convert,
        binary=CONVERSIONS,
    ),
    Operation(
        path=f"{PREFIX}/compose",
        summary="Compose rotations",
        description="R1 first, then R2, …: q = qn⋯q1 about the fixed axes, or q = q1⋯qn with "
        "`intrinsic: true` (each next rotation about the axes moved by the ones before).",
        request=rs.ComposeRequest,
        response=rs.RotationResponse,
        run=compose,
        axes_of_one_system=True,
    ),
    Operation(
        path=f"{PREFIX}/inverse",
        summary="Invert a rotation",
        description="The rotation that undoes it: same axis, opposite angle.",
        request=rs.InverseRequest,
        response=rs.RotationResponse,
        run=inverse,
        axes_swap=True,
        binary=CONVERSIONS,
    ),
    Operation(
        path=f"{PREFIX}/power",
        summary="Raise a rotation to a power",
        description="Same axis, `exponent` × the angle taken in [0, π] (the shortest path). "
        "At exactly π the axis is the canonical quaternion's.",
        request=rs.PowerRequest,
        response=rs.RotationResponse,
        run=power,
        axes_of_one_system=True,
        binary=CONVERSIONS,
    ),
    Operation(
        path=f"{PREFIX}/apply",
        summary="Rotate vectors",
        description="Active: q v q* (v' = R v). Passive: q* v q (coordinates in the rotated "
        "frame).",
        request=rs.ApplyRequest,
        response=rs.ApplyResponse,
        run=apply,
        binary=VECTORS,
    ),
)
