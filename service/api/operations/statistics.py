"""/v1/rotations: many rotations at once (mean, align, random, distance)."""

from __future__ import annotations

import secrets
from typing import Any

import numpy as np

from ... import core
from ...core import InvalidValueError
from ...core.alignment import align as solve_wahba
from ...core.arrays import checked_weights
from ...core.geodesic import precise_distance
from ...core.mean import mean as mean_of
from ...core.quaternion import conjugate
from ...core.sampling import SEED_LIMIT, random_points
from ...wire.problems import Path, ProblemError, invalid, problem_from_core
from ..binary import Binary
from ..endpoint import Operation
from ..rotations import Batches, precise, rotation_precise, rotation_quaternion, rotation_result
from ..schemas import statistics as ss
from .rotations import PREFIX, require_finite, rotation_body

#: The seed drawn when none is given stays below 2**53, so that every JSON client
#: (JavaScript's numbers included) holds the seed it is answered exactly.
FRESH_SEED_BITS = 53


def _weights(value: Any, n: int) -> tuple[Any, int]:
    try:
        return checked_weights(value, n)
    except InvalidValueError as error:
        raise problem_from_core(error.within("weights")) from None


def _angle_out(radians: Any, degrees: bool) -> Any:
    return core.degrees_from_radians(radians) + 0.0 if degrees else radians + 0.0


def mean(request: ss.MeanRequest, batches: Batches) -> dict[str, Any]:
    passive = request.convention == "passive"
    q = np.atleast_2d(rotation_quaternion(request.rotation, ("rotation",), passive, batches))
    if len(q) == 0:
        raise invalid(("rotation",), "the mean of no rotations is not defined: give at least one")
    try:
        weights = _weights(request.weights, len(q))[0]
        found = mean_of(q, weights, method=request.method, deadline=batches.deadline)
    except InvalidValueError as error:
        raise problem_from_core(error.within("rotation")) from None
    degrees = request.output.degrees
    answer: dict[str, Any] = {
        "rotation": rotation_result(
            precise(tuple(float(x) for x in found.quaternion)),
            request.output,
            request.convention,
            batches.axes,
        ),
        "dispersion": {
            "rms": float(_angle_out(found.rms, degrees)),
            "max": float(_angle_out(found.max, degrees)),
        },
        "unique": found.unique,
    }
    if request.method == "geodesic":
        answer["iterations"] = found.iterations
    return answer


def _pairs(request: ss.AlignRequest, batches: Batches) -> tuple[Any, Any, bool]:
    """(target, source) as ``(N, 3)``, and whether they were given as batches."""
    for name in ("target", "source"):
        batches.check_length((name,), len(getattr(request, name)))
    batched = np.ndim(request.target) == 2
    target = np.atleast_2d(np.asarray(request.target, dtype=np.float64))
    source = np.atleast_2d(np.asarray(request.source, dtype=np.float64))
    if batched != (np.ndim(request.source) == 2) or len(target) != len(source):
        wanted = f"a batch of {len(target)} vectors" if batched else "one vector"
        got = f"a batch of {len(source)}" if np.ndim(request.source) == 2 else "one vector"
        raise invalid(("source",), f"expected {wanted}, as target is, got {got}")
    if len(target) == 0:
        raise invalid(("target",), "needs at least one pair of vectors")
    for name, values in (("target", target), ("source", source)):
        require_finite(values, (name,), "must be finite numbers")
    # With two systems (an attitude, target/source), the target vectors are written in
    # the first, the source vectors in the second.
    axes = batches.axes
    return (
        axes.vectors(target, request.axes, side="target"),
        axes.vectors(source, request.axes, side="source"),
        batched,
    )


def align(request: ss.AlignRequest, batches: Batches) -> dict[str, Any]:
    target, source, batched = _pairs(request, batches)
    n = len(target)
    if request.primary is not None and request.primary >= n:
        raise invalid(("primary",), f"is the index of a pair: 0 to {n - 1}, got {request.primary}")
    try:
        found = solve_wahba(
            target,
            source,
            _weights(request.weights, n),
            primary=request.primary,
            sensitivity=request.sensitivity,
        )
    except InvalidValueError as error:
        path: Path = error.path if batched or len(error.path) < 2 else error.path[:1]
        raise problem_from_core(InvalidValueError(error.reason, path)) from None
    if not np.isfinite(found.rssd):
        raise invalid(("target",), "the rssd of these vectors overflows float64")
    q = conjugate(found.quaternion) if request.convention == "passive" else found.quaternion
    answer: dict[str, Any] = {
        "rotation": rotation_result(
            precise(tuple(float(x) for x in q)), request.output, request.convention, batches.axes
        ),
        "rssd": found.rssd,
        "unique": found.unique,
    }
    if found.sensitivity is not None:
        require_finite(found.sensitivity, ("sensitivity",), "overflows float64")
        answer["sensitivity"] = found.sensitivity + 0.0
    return answer


def random(request: ss.RandomRequest, batches: Batches) -> dict[str, Any]:
    if request.n is not None:
        batches.check_length(("n",), request.n)
    seed = secrets.randbits(FRESH_SEED_BITS) if request.seed is None else request.seed
    if seed >= SEED_LIMIT:
        raise invalid(("seed",), f"must be below 2**64 = {SEED_LIMIT}, got {seed}")
    points = random_points(seed, 1 if request.n is None else request.n)
    single = tuple(float(x) for x in points[0]) if request.n is None else points
    answer = rotation_result(precise(single), request.output, request.convention, batches.axes)
    return {"rotation": answer, "seed": seed}


def distance(request: ss.DistanceRequest, batches: Batches) -> dict[str, Any]:
    passive = request.convention == "passive"
    p = rotation_precise(request.rotation, ("rotation",), passive, batches)
    q = rotation_precise(request.other, ("other",), passive, batches)
    degrees = request.output.degrees
    if isinstance(p, tuple) and isinstance(q, tuple):
        angle: Any = precise_distance.one(p, q, degrees=degrees)
    else:
        angle = precise_distance(np.asarray(p), np.asarray(q), degrees=degrees)
    return {"angle": angle}


def _not_one_array(content: dict[str, Any]) -> Any:
    raise ProblemError(
        406,
        "the answer is more than one array (a rotation and what is said of it): "
        "accept application/json",
    )


#: The mean takes its batch of rotations as .npy, as a conversion does; it answers JSON.
ROTATIONS_IN = Binary(
    default_body=rotation_body,
    answer=_not_one_array,
    body="the rotation's array (by default its first, as for convert)",
    answers=None,
)

#: align takes `target` as .npy (source in the header), or both as one .npz.
PAIRS_IN = Binary(
    default_body=lambda header: ("target",),
    answer=_not_one_array,
    body="`target` (N × 3; `source` then in the header), or both as one .npz "
    "(numpy.savez with members target.npy and source.npy)",
    answers=None,
)

OPERATIONS = (
    Operation(
        path=f"{PREFIX}/mean",
        summary="Mean of rotations",
        description="The chordal mean (Markley et al. 2007) or the geodesic (Karcher) mean of a "
        "weighted batch, its dispersion, and whether it is determined.",
        request=ss.MeanRequest,
        response=ss.MeanResponse,
        run=mean,
        binary=ROTATIONS_IN,
    ),
    Operation(
        path=f"{PREFIX}/align",
        summary="Align vector sets (Wahba's problem)",
        description="The rotation R minimising Σ wᵢ |targetᵢ − R sourceᵢ|² (SVD with the "
        "determinant correction), its rssd, whether the vectors fix it, and its sensitivity.",
        request=ss.AlignRequest,
        response=ss.AlignResponse,
        run=align,
        binary=PAIRS_IN,
    ),
    Operation(
        path=f"{PREFIX}/random",
        summary="Random rotations",
        description="Haar-uniform rotations from a seed (SplitMix64 and Marsaglia's method): "
        "the same seed gives the same rotations everywhere.",
        request=ss.RandomRequest,
        response=ss.RandomResponse,
        run=random,
    ),
    Operation(
        path=f"{PREFIX}/distance",
        summary="Distance between rotations",
        description="The geodesic distance: the angle in [0, π] of other · rotation⁻¹ "
        "(broadcasting), accurate also for nearly equal rotations.",
        request=ss.DistanceRequest,
        response=ss.DistanceResponse,
        run=distance,
    ),
)
"""The endpoints, one :class:`~service.api.endpoint.Operation` each."""
