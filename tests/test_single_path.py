"""The scalar path (service.core.single) gives the array path's results, bit for bit.

Each scalar function is compared with its array counterpart on the same
single input, on generated values (the project's strategies, and arbitrary
finite floats of every scale, where the scalar path must either agree or
decline). Bit for bit means equal as float64 bit patterns, so -0.0 and 0.0
differ. The adapters' answers are compared too: a single rotation served by
the scalar path serialises to the same bytes as by the array path.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import orjson
import pytest
from hypothesis import given
from hypothesis import strategies as st

import service.core as core
from service import adapters
from service.core import single
from service.http_io import json_response
from service.schemas import rotations as rs
from tests.strategies import (
    SEQUENCES,
    SHORT_SEQUENCES,
    all_angles,
    euler_angles,
    general_quaternions,
    noisy_rotation_matrices,
    unit_axes,
    unit_quaternions,
    vectors,
)

finite = st.floats(allow_nan=False, allow_infinity=False)
moderate = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
any_triple = st.tuples(finite, finite, finite)
any_quadruple = st.tuples(finite, finite, finite, finite)
exponents = st.one_of(moderate, finite, st.sampled_from([0.0, -0.0, 0.5, 2.0, -1.0]))


def bits(values: Any) -> bytes:
    return np.asarray(values, dtype=np.float64).tobytes()


def same(scalar: Any, array: Any) -> None:
    assert bits(scalar) == bits(array), f"scalar {scalar!r} != array {np.asarray(array)!r}"


def array_or_error(function: Any, *args: Any, **kwargs: Any) -> Any:
    with np.errstate(all="ignore"):
        try:
            return function(*args, **kwargs)
        except core.InvalidValueError:
            return None


def check_input(scalar: Sequence[float] | None, array: Any, values: Sequence[float]) -> None:
    """The scalar path agrees; it declines where the array path rejects, and may decline
    only there or at an extreme scale."""
    if array is None:
        assert scalar is None
    elif scalar is not None:
        same(scalar, array)
    else:
        assert not single._in_range(values), "declined an ordinary input"


def tuple_of(values: Any) -> tuple[float, ...]:
    return tuple(float(v) for v in np.asarray(values).ravel())


# --- into quaternions -----------------------------------------------------------------


@given(st.one_of(general_quaternions(1e-13, 1e13).map(tuple_of), any_quadruple))
def test_quaternion_inputs(q: tuple[float, ...]) -> None:
    check_input(single.quaternion_from_wxyz(q), array_or_error(core.quaternion_from_wxyz, q), q)
    check_input(single.quaternion_from_xyzw(q), array_or_error(core.quaternion_from_xyzw, q), q)


@given(
    st.one_of(unit_axes.map(lambda a: tuple_of(3.0 * a)), any_triple),
    st.one_of(all_angles, finite),
    st.booleans(),
)
def test_axis_angle_input(axis: tuple[float, ...], angle: float, degrees: bool) -> None:
    check_input(
        single.quaternion_from_axis_angle(axis, float(angle), degrees=degrees),
        array_or_error(core.quaternion_from_axis_angle, axis, angle, degrees=degrees),
        axis,
    )


@given(
    st.one_of(vectors(1e-9, 1e9).map(tuple_of), vectors(0.5, 4.0).map(tuple_of), any_triple),
    st.booleans(),
)
def test_rotation_vector_input(vector: tuple[float, ...], degrees: bool) -> None:
    check_input(
        single.quaternion_from_rotation_vector(vector, degrees=degrees),
        array_or_error(core.quaternion_from_rotation_vector, vector, degrees=degrees),
        vector,
    )


@given(euler_angles(), st.booleans())
def test_euler_input(case: tuple[str, bool, np.ndarray], degrees: bool) -> None:
    sequence, intrinsic, angles = case
    values = tuple_of(angles)
    check_input(
        single.quaternion_from_euler(sequence, values, intrinsic=intrinsic, degrees=degrees),
        array_or_error(
            core.quaternion_from_euler, sequence, values, intrinsic=intrinsic, degrees=degrees
        ),
        values,
    )


@given(
    st.sampled_from((*SHORT_SEQUENCES, "xx", "q", "XyZ", "")),
    st.lists(finite, min_size=1, max_size=4),
    st.booleans(),
)
def test_short_and_bad_euler_input(sequence: str, angles: list[float], intrinsic: bool) -> None:
    check_input(
        single.quaternion_from_euler(sequence, angles, intrinsic=intrinsic),
        array_or_error(core.quaternion_from_euler, sequence, angles, intrinsic=intrinsic),
        angles,
    )


any_matrix = st.tuples(any_triple, any_triple, any_triple)
scaled_rotations = st.tuples(
    noisy_rotation_matrices(), st.sampled_from([1.0, 3.0, 1e-3, 1e5, -1.0])
).map(lambda case: tuple(tuple(float(v) * case[1] for v in row) for row in case[0][1]))


@given(st.one_of(scaled_rotations, any_matrix), st.booleans(), st.booleans())
def test_matrix_input(
    m: tuple[tuple[float, ...], ...], orthonormalize: bool, passive: bool
) -> None:
    check_input(
        single.quaternion_from_matrix(m, orthonormalize=orthonormalize, passive=passive),
        array_or_error(
            core.quaternion_from_matrix, m, orthonormalize=orthonormalize, passive=passive
        ),
        [v for row in m for v in row],
    )


# --- out of quaternions ---------------------------------------------------------------

rotations = st.one_of(
    unit_quaternions().map(tuple_of), any_quadruple.map(single.quaternion_from_wxyz)
)


@given(rotations)
def test_outputs(q: single.Quaternion | None) -> None:
    if q is None:
        return
    array = np.array(q)
    same(single.canonical(q), core.canonical(array))
    matrix = single.matrix_from_quaternion(q)
    same(matrix, core.matrix_from_quaternion(array))
    same(single.transpose(matrix), core.matrix_from_quaternion(array, passive=True))
    axis, angle = single.axis_angle_from_quaternion(q)
    array_axis, array_angle = core.axis_angle_from_quaternion(array)
    same(axis, array_axis)
    same(angle, array_angle)
    same(single.inverse(q), core.inverse(array))


@given(rotations, st.sampled_from(SEQUENCES), st.booleans())
def test_euler_output(q: single.Quaternion | None, sequence: str, intrinsic: bool) -> None:
    if q is None:
        return
    angles, lock = single.euler_from_quaternion(q, sequence, intrinsic=intrinsic)
    array_angles, array_lock = core.euler_from_quaternion(
        np.array(q), sequence, intrinsic=intrinsic
    )
    same(angles, array_angles)
    assert lock == bool(array_lock)


@given(rotations, exponents)
def test_power(q: single.Quaternion | None, exponent: float) -> None:
    if q is None:
        return
    scalar = single.power(q, exponent)
    with np.errstate(all="ignore"):
        array = core.power(np.array(q), exponent)
    if scalar is None:
        assert not np.isfinite(array).all()
    else:
        same(scalar, array)


@given(rotations, st.one_of(vectors().map(tuple_of), any_triple), st.booleans())
def test_apply(q: single.Quaternion | None, vector: tuple[float, ...], passive: bool) -> None:
    if q is None:
        return
    scalar = single.apply(q, vector, passive=passive)
    largest = max(abs(v) for v in vector)
    if scalar is not None:
        same(scalar, core.apply(np.array(q), np.array(vector), passive=passive))
    else:  # declined only where the array path rescales by a power of two
        assert largest > 2.0**1000 or 0 < largest < 2.0**-900


# --- through the adapters -------------------------------------------------------------

ROTATIONS = [
    {"type": "matrix", "matrix": [[0, -1, 0], [1, 0, 0], [0, 0, 1]]},
    {"type": "matrix", "matrix": [[2, 0.1, 0], [0, 1, 0], [0, 0.3, 1]], "orthonormalize": True},
    {"type": "axis_angle", "axis": [0, 0, 1], "angle": 0.5},
    {"type": "axis_angle", "axis": [1, -2, 3], "angle": 180, "degrees": True},
    {"type": "quaternion", "wxyz": [0, 1, 0, 0]},
    {"type": "quaternion", "xyzw": [0.1, -0.2, 0.3, -0.9]},
    {"type": "rotation_vector", "vector": [0.1, 0.2, -0.3]},
    {"type": "rotation_vector", "vector": [10, -20, 30]},
    {
        "type": "euler",
        "sequence": "zyx",
        "angles": [0.3, 1.5707963267948966, 0.1],
        "intrinsic": True,
    },
    {"type": "euler", "sequence": "XZ", "angles": [20, 30], "intrinsic": False, "degrees": True},
]
OUTPUTS = [
    {},
    {"include": ["quaternion", "euler"], "quaternion_order": "xyzw", "degrees": True},
    {"euler": {"sequence": "zxz", "intrinsic": False}, "include": ["rotation_vector"]},
]


def served(function: Any, request: Any) -> bytes:
    with np.errstate(all="ignore"):
        return bytes(json_response(function(request, 10)).body)


def array_path(request: Any, *, operation: str) -> bytes:
    passive = request.convention == "passive"
    with np.errstate(all="ignore"):
        if operation == "apply":
            content = {
                "vectors": core.arrays.non_negative_zero(
                    core.apply(
                        adapters.rotation_quaternion(
                            request.rotation, ("rotation",), passive, adapters.Batches(10)
                        ),
                        np.array(request.vectors),
                        passive=passive,
                    )
                )
            }
        else:
            q = adapters.rotation_quaternion(
                request.rotation, ("rotation",), passive, adapters.Batches(10)
            )
            if operation == "inverse":
                q = core.inverse(q)
            elif operation == "power":
                q = core.power(q, request.exponent)
            content = adapters.rotation_result(q, request.output, passive)
    return bytes(json_response(content).body)


@pytest.mark.parametrize("rotation", ROTATIONS)
@pytest.mark.parametrize("output", OUTPUTS)
@pytest.mark.parametrize("convention", ["active", "passive"])
def test_served_answers_are_the_array_paths(
    rotation: dict[str, Any], output: dict[str, Any], convention: str
) -> None:
    body = {"rotation": rotation, "output": output, "convention": convention}
    parsed = rs.ConvertRequest.model_validate_json(orjson.dumps(body))
    served_by_scalar = adapters._single_quaternion(parsed.rotation, convention == "passive")
    assert served_by_scalar is not None
    for operation, model, function in (
        ("convert", rs.ConvertRequest, adapters.convert),
        ("inverse", rs.InverseRequest, adapters.inverse),
        ("power", rs.PowerRequest, adapters.power),
    ):
        extra = {"exponent": 0.3} if operation == "power" else {}
        request = model.model_validate_json(orjson.dumps({**body, **extra}))
        assert served(function, request) == array_path(request, operation=operation)
    request = rs.ApplyRequest.model_validate_json(
        orjson.dumps({"rotation": rotation, "vectors": [1, -2, 3.5], "convention": convention})
    )
    assert served(adapters.apply, request) == array_path(request, operation="apply")
