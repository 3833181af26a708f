"""/v1/rotations: rotations over time (interpolate, angular-velocity, integrate)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import core
from ...core import InvalidValueError, motion, spline
from ...core.arrays import FloatArray
from ...wire.problems import Path, ProblemError, invalid, problem_from_core
from ..axes import system_of
from ..binary import Binary
from ..endpoint import Operation
from ..rotations import Batches, precise, rotation_quaternion, rotation_result
from ..schemas import motion as ms
from ..schemas.rotations import RotationResponse
from .rotations import CONVERSIONS, ONE_REPRESENTATION, PREFIX, require_finite


def _samples(rotation: Any, path: Path, passive: bool, batches: Batches) -> FloatArray:
    """The unit quaternions ``(N, 4)`` of a rotation batched over N >= 2 samples."""
    q = rotation_quaternion(rotation, path, passive, batches)
    if not isinstance(q, np.ndarray) or len(q) < 2:
        raise invalid(path, "needs a batch of at least 2 rotations (one per time)")
    return np.asarray(q)


def _times(value: Any, count: int, path: Path) -> FloatArray:
    """``times``: one per sample, finite, strictly increasing (else 422 naming the item)."""
    if not isinstance(value, np.ndarray):
        raise invalid(path, f"expected a list of {count} times, one per rotation, got one number")
    if len(value) != count:
        raise invalid(path, f"expected {count} times, one per rotation, got {len(value)}")
    try:
        motion.check_times(value)
    except InvalidValueError as error:
        raise problem_from_core(error.within(*path)) from None
    return value


def _at(request: ms.InterpolateRequest, times: FloatArray, batches: Batches) -> FloatArray:
    """The query times as ``(M,)``, clamped where asked, or 422 at the first outside."""
    at = np.atleast_1d(np.asarray(request.at, dtype=np.float64))
    batches.check_length(("at",), len(at))
    low, high = times[0], times[-1]
    if request.extrapolate == "clamp":
        return np.clip(at, low, high)
    if request.extrapolate == "error":
        outside = (at < low) | (at > high)
        if outside.any():
            index = int(np.argmax(outside))
            path: Path = ("at", index) if isinstance(request.at, np.ndarray) else ("at",)
            raise invalid(
                path,
                f"{float(at[index])!r} is outside the keyframes' times "
                f"[{float(low)!r}, {float(high)!r}]: "
                "extrapolate is error (clamp or extend to answer it)",
            )
    return at


def _rates_out(rates: FloatArray, degrees: bool, single: bool, path: Path) -> Any:
    require_finite(rates, path, "the rates are not finite in float64")
    if degrees:
        rates = core.degrees_from_radians(rates)
    rates = rates + 0.0
    return rates[0] if single else rates


def _interpolated(
    method: str,
    keyframes: FloatArray,
    times: FloatArray,
    at: FloatArray,
    deadline: core.Deadline | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(rotations, body rates, body accelerations) at the query times."""
    if method == "slerp":
        q, segment_rates = motion.slerp(keyframes, times, at)
        body = segment_rates[motion.segments(times, at)]
        return q, body, np.zeros_like(body)
    try:
        fitted = spline.fit(keyframes, times, deadline)
    except InvalidValueError as error:  # its path names keyframes or times
        raise problem_from_core(error) from None
    q, p, dp, ddp = fitted.evaluate(at)
    body, body_acceleration = fitted.body_rates(p, dp, ddp)
    return q, body, body_acceleration


def interpolate(request: ms.InterpolateRequest, batches: Batches) -> dict[str, Any]:
    passive = request.convention == "passive"
    keyframes = _samples(request.keyframes, ("keyframes",), passive, batches)
    times = _times(request.times, len(keyframes), ("times",))
    at = _at(request, times, batches)
    try:
        with np.errstate(all="ignore"):  # a time far beyond the keyframes: refused below
            q, body, body_acceleration = _interpolated(
                request.method, keyframes, times, at, batches.deadline
            )
    except InvalidValueError:
        raise invalid(("at",), "the rotation at a time this far out overflows float64") from None
    if request.extrapolate == "clamp":  # held still outside the keyframes' times
        given = np.atleast_1d(np.asarray(request.at, dtype=np.float64))
        held = ((given < times[0]) | (given > times[-1]))[:, None]
        body = np.where(held, 0.0, body)
        body_acceleration = np.where(held, 0.0, body_acceleration)
    require_finite(q, ("at",), "the rotation at this time is not finite in float64")
    single = not isinstance(request.at, np.ndarray)
    answer: dict[str, Any] = {
        "rotation": rotation_result(
            precise(tuple(float(x) for x in q[0]) if single else q),
            request.output,
            request.convention,
            batches.axes,
        )
    }
    if request.rates:
        for values in (body, body_acceleration):
            require_finite(
                values,
                ("at",),
                "the rates at this time overflow float64 (a time this far out, or keyframes "
                "this close in time)",
            )
        degrees = request.output.degrees
        answer["angular_velocity"] = _rates_out(
            motion.fixed_rates(q, body), degrees, single, ("at",)
        )
        answer["angular_acceleration"] = _rates_out(
            motion.fixed_rates(q, body_acceleration), degrees, single, ("at",)
        )
    return answer


def _frame_side(frame: str) -> str:
    """The side of a rotation's systems its rates are written in: the fixed frame's is
    its target (the world of an attitude), the body's its source."""
    return "target" if frame == "fixed" else "source"


def angular_velocity(request: ms.AngularVelocityRequest, batches: Batches) -> dict[str, Any]:
    passive = request.convention == "passive"
    q = _samples(request.rotation, ("rotation",), passive, batches)
    times = _times(request.times, len(q), ("times",))
    rates = motion.angular_velocity(q, times, frame=request.frame)
    answer = {"angular_velocity": _rates_out(rates, request.degrees, False, ("times",))}
    return batches.axes.answered(answer, _frame_side(request.frame))


def integrate(request: ms.IntegrateRequest, batches: Batches) -> dict[str, Any]:
    passive = request.convention == "passive"
    initial = rotation_quaternion(request.initial, ("initial",), passive, batches)
    if not isinstance(initial, tuple):
        raise invalid(("initial",), "expected a single rotation, got a batch")
    given = np.atleast_2d(np.asarray(request.angular_velocity, dtype=np.float64))
    batches.check_length(("angular_velocity",), len(given))
    # Rates are axial vectors, written in the initial rotation's axes.
    side = _frame_side(request.frame)
    rates = batches.axes.vectors(given, system_of(request.initial), side=side, axial=True)
    dt = np.asarray(request.dt, dtype=np.float64)
    if isinstance(request.dt, np.ndarray) and len(dt) != len(rates):
        raise invalid(("dt",), f"expected one step or {len(rates)}, one per rate, got {len(dt)}")
    if not (dt > 0).all():
        index = int(np.argmin(np.atleast_1d(dt > 0)))
        where: Path = ("dt", index) if dt.ndim else ("dt",)
        raise invalid(where, "a duration must be > 0")
    try:
        q = motion.integrate(
            initial,
            rates,
            np.broadcast_to(dt, (len(rates),)),
            frame=request.frame,
            degrees=request.degrees,
        )
    except InvalidValueError as error:
        path = error.path
        if len(path) == 2 and isinstance(path[1], int):  # the component the client wrote
            written = batches.axes.given_component(system_of(request.initial), side, path[1])
            path = (path[0], written)
        located = InvalidValueError(error.reason, path).within("angular_velocity")
        raise problem_from_core(located) from None
    require_finite(q, ("angular_velocity",), "a rate × dt is not finite in float64")
    answer = rotation_result(precise(q), request.output, request.convention, batches.axes)
    return {"rotation": answer}


def _trajectory_answer(content: dict[str, Any]) -> Any:
    """The one array of a .npy answer: the rotations; with rates there are three (406)."""
    if "angular_velocity" in content:
        raise ProblemError(
            406,
            "a .npy answer holds one array: with rates there are three; ask without rates, "
            "or accept application/json",
        )
    return CONVERSIONS.answer(content)


#: Query times as .npy (M), the answer's one representation as .npy (M × 4, ...).
QUERY_TIMES = Binary(
    default_body=lambda header: ("at",),
    answer=_trajectory_answer,
    body="`at` (M query times)",
    answers=f"{ONE_REPRESENTATION.replace('N ×', 'M ×')}; not with rates (three arrays)",
    header_leaves_out="at",
)
#: Rates as .npy (M × 3), the trajectory's one representation as .npy.
RATES = Binary(
    default_body=lambda header: ("angular_velocity",),
    answer=CONVERSIONS.answer,
    body="`angular_velocity` (M × 3)",
    answers=ONE_REPRESENTATION.replace("N ×", "(M + 1) ×"),
    header_leaves_out="angular_velocity",
)

OPERATIONS = (
    Operation(
        path=f"{PREFIX}/interpolate",
        summary="Interpolate rotations over time",
        description="Rotations at the `at` times between keyframes at `times`: slerp or a C² "
        "cubic spline, with extrapolation as asked, and the angular velocity and "
        "acceleration (fixed frame) with `rates`.",
        request=ms.InterpolateRequest,
        response=ms.MotionResponse,
        run=interpolate,
        binary=QUERY_TIMES,
    ),
    Operation(
        path=f"{PREFIX}/angular-velocity",
        summary="Angular velocity between samples",
        description="The constant rate that carries each sample to the next over its "
        "interval, in the fixed or the body frame.",
        request=ms.AngularVelocityRequest,
        response=ms.AngularVelocityResponse,
        run=angular_velocity,
    ),
    Operation(
        path=f"{PREFIX}/integrate",
        summary="Integrate angular velocity",
        description="The initial rotation, then one more per piecewise-constant rate: "
        "exp(ω Δt/2) q (fixed frame) or q exp(ω Δt/2) (body frame), exact for such rates.",
        request=ms.IntegrateRequest,
        response=RotationResponse,
        run=integrate,
        binary=RATES,
    ),
)
