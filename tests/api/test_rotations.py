"""/v1/rotations/* and GET /health through the real app, scipy as the oracle.

Rotations are compared by geodesic angle (or as matrices), never by the
absolute values of quaternion components.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tests.api import (
    angle_range_ok,
    as_list,
    assert_canonical,
    assert_same_rotation,
    geodesic,
    ok,
    problem,
    quaternion_out,
    random_quaternions,
    scipy_euler,
    scipy_rotation,
)

ALL_KINDS = ["quaternion", "matrix", "axis_angle", "rotation_vector", "euler"]
DEFAULT_KINDS = {"quaternion", "matrix", "axis_angle", "rotation_vector"}
TAIT_BRYAN = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"]
PROPER = ["xyx", "xzx", "yxy", "yzy", "zxz", "zyz"]
SEQUENCES_3 = TAIT_BRYAN + PROPER
DEG = 180.0 / math.pi


def post(client: Any, endpoint: str, body: dict[str, Any]) -> Any:
    return client.post(f"/v1/rotations/{endpoint}", json=body)


def result_of(client: Any, endpoint: str, body: dict[str, Any]) -> dict[str, Any]:
    """The ``rotation`` result of a 200 answer, its quaternion checked canonical."""
    answer = ok(post(client, endpoint, body))
    assert set(answer) == {"rotation"}
    result = answer["rotation"]
    assert isinstance(result["degrees"], bool)
    if "quaternion" in result:
        assert_canonical(quaternion_out(result))
    return result


def convert(client: Any, rotation: dict[str, Any], **extra: Any) -> dict[str, Any]:
    return result_of(client, "convert", {"rotation": rotation, **extra})


def quat(wxyz: Any) -> dict[str, Any]:
    return {"type": "quaternion", "wxyz": as_list(wxyz)}


def everything(**euler: Any) -> dict[str, Any]:
    return {"include": ALL_KINDS, **({"euler": euler} if euler else {})}


def assert_result_matches(result: dict[str, Any], expected: Rotation, tol: float = 1e-12) -> None:
    """Every representation present in ``result`` (radians, active) stands for ``expected``."""
    assert result["degrees"] is False
    if "quaternion" in result:
        assert_same_rotation(quaternion_out(result), expected, tol)
    if "matrix" in result:
        np.testing.assert_allclose(result["matrix"], expected.as_matrix(), rtol=0, atol=tol)
    if "axis_angle" in result:
        axis = np.asarray(result["axis_angle"]["axis"])
        angle = np.asarray(result["axis_angle"]["angle"])
        np.testing.assert_allclose(np.linalg.norm(axis, axis=-1), 1.0, rtol=0, atol=1e-14)
        assert np.all((angle >= 0) & (angle <= math.pi))
        np.testing.assert_allclose(angle, expected.magnitude(), rtol=0, atol=tol)
        rebuilt = Rotation.from_rotvec(axis * angle[..., None])
        assert geodesic(rebuilt, expected) <= tol
    if "rotation_vector" in result:
        np.testing.assert_allclose(
            result["rotation_vector"], expected.as_rotvec(), rtol=0, atol=tol
        )
    if "euler" in result:
        euler = result["euler"]
        seq = scipy_euler(euler["sequence"], euler["intrinsic"])
        rebuilt = Rotation.from_euler(seq, euler["angles"])
        assert geodesic(rebuilt, expected) <= tol


# --- health --------------------------------------------------------------------------------------


def test_health(client: Any) -> None:
    response = client.get("/health")
    assert response.status_code == 200
    assert response.headers["content-type"] == "application/json"
    assert response.json() == {"status": "ok"}


# --- representations in --------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("order", ["wxyz", "xyzw"])
def test_quaternion_in_both_orders_default_output(client: Any, seed: int, order: str) -> None:
    q = random_quaternions(seed, 1)[0]
    value = q if order == "wxyz" else np.roll(q, -1)
    result = convert(client, {"type": "quaternion", order: as_list(value)})
    assert set(result) == DEFAULT_KINDS | {"degrees"}
    assert set(result["quaternion"]) == {"wxyz"}
    assert_result_matches(result, scipy_rotation(q))


@pytest.mark.parametrize(
    ("rotation", "expected"),
    [
        ({"type": "quaternion", "wxyz": [2, 0, 0, 0]}, [1, 0, 0, 0]),
        ({"type": "quaternion", "wxyz": [0, 0, 0, 5]}, [0, 0, 0, 1]),
        ({"type": "quaternion", "xyzw": [0, 0, 5, 0]}, [0, 0, 0, 1]),  # z = 5, w = 0
        ({"type": "quaternion", "xyzw": [3, 0, 0, 4]}, [0.8, 0.6, 0, 0]),
        ({"type": "quaternion", "wxyz": [1e200, 0, 1e200, 0]}, [0.5**0.5, 0, 0.5**0.5, 0]),
        ({"type": "quaternion", "wxyz": [3e-11, 0, 4e-11, 0]}, [0.6, 0, 0.8, 0]),
    ],
)
def test_quaternion_in_is_normalised(
    client: Any, rotation: dict[str, Any], expected: list[float]
) -> None:
    result = convert(client, rotation, output={"include": ["quaternion"]})
    np.testing.assert_allclose(result["quaternion"]["wxyz"], expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("seed", range(3))
def test_matrix_in(client: Any, seed: int) -> None:
    r = scipy_rotation(random_quaternions(seed, 1)[0])
    result = convert(
        client, {"type": "matrix", "matrix": as_list(r.as_matrix())}, output=everything()
    )
    assert_result_matches(result, r)


def test_matrix_in_nearest_rotation_within_tolerance(client: Any) -> None:
    """Accepted without orthonormalize (max|MᵀM−I| = 2δ+δ² = 9.8e-7), still its polar factor."""
    r = scipy_rotation(random_quaternions(10, 1)[0])
    m = r.as_matrix() @ np.diag([1 + 4.9e-7, 1.0, 1.0])
    assert np.max(np.abs(m.T @ m - np.eye(3))) < 1e-6
    result = convert(client, {"type": "matrix", "matrix": as_list(m)})
    # The polar factor of R·P (P symmetric positive definite) is R, 4.9e-7 away from M.
    assert_result_matches(result, r)


def test_matrix_in_just_over_tolerance(client: Any) -> None:
    r = scipy_rotation(random_quaternions(11, 1)[0])
    m = r.as_matrix() @ np.diag([1 + 5.1e-7, 1.0, 1.0])
    assert np.max(np.abs(m.T @ m - np.eye(3))) > 1e-6
    body = {"rotation": {"type": "matrix", "matrix": as_list(m)}}
    assert "/rotation/matrix" in problem_pointers(post(client, "convert", body), body)
    body["rotation"]["orthonormalize"] = True
    assert_result_matches(result_of(client, "convert", body), r)


def problem_pointers(response: Any, body: dict[str, Any]) -> list[str]:
    return [item["pointer"] for item in problem(response, 422, body)["errors"]]


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1e-150, 3.0, 1e150, 1e200, 1e300])
def test_matrix_in_orthonormalize_any_scale(client: Any, scale: float) -> None:
    """s·R (s > 0) has the polar factor R: no overflow or underflow of det or SVD."""
    r = Rotation.from_rotvec([0.3, -0.5, 0.9])
    rotation = {"type": "matrix", "matrix": as_list(r.as_matrix() * scale), "orthonormalize": True}
    assert_result_matches(convert(client, rotation), r)


@pytest.mark.parametrize("seed", range(3))
def test_matrix_in_orthonormalize_takes_polar_factor(client: Any, seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    r = scipy_rotation(random_quaternions(20 + seed, 1)[0])
    a = rng.normal(size=(3, 3))
    spd = a @ a.T + np.eye(3)  # symmetric positive definite: polar factor of R·spd is R
    m = r.as_matrix() @ spd
    rotation = {"type": "matrix", "matrix": as_list(m), "orthonormalize": True}
    assert_result_matches(convert(client, rotation), r, tol=1e-11)
    rotation["orthonormalize"] = False
    body = {"rotation": rotation}
    assert "/rotation/matrix" in problem_pointers(post(client, "convert", body), body)


EULER_IN = ["x", "y", "z", "xy", "yx", "zx", "xz", "yz", "zy", *SEQUENCES_3, "ZYX", "zXz", "Y"]


@pytest.mark.parametrize("sequence", EULER_IN)
@pytest.mark.parametrize("intrinsic", [True, False])
@pytest.mark.parametrize("degrees", [False, True])
def test_euler_in(client: Any, sequence: str, intrinsic: bool, degrees: bool) -> None:
    rng = np.random.default_rng(len(sequence) * 7 + intrinsic * 3 + degrees)
    angles = rng.uniform(-3.0, 3.0, size=len(sequence)) * (DEG if degrees else 1.0)
    rotation: dict[str, Any] = {
        "type": "euler",
        "sequence": sequence,
        "angles": as_list(angles),
        "intrinsic": intrinsic,
    }
    if degrees:
        rotation["degrees"] = True
    expected = Rotation.from_euler(scipy_euler(sequence, intrinsic), angles, degrees=degrees)
    assert_result_matches(convert(client, rotation), expected)


def test_euler_in_degrees_default_is_radians(client: Any) -> None:
    rotation = {"type": "euler", "sequence": "z", "angles": [90], "intrinsic": True}
    expected = Rotation.from_rotvec([0, 0, 90.0])  # 90 rad, not 90°
    assert_result_matches(convert(client, rotation), expected)


def test_euler_in_intrinsic_differs_from_extrinsic(client: Any) -> None:
    """Intrinsic xyz (q = qx qy qz) is extrinsic zyx with the angles reversed."""
    angles = [0.3, -1.1, 2.0]
    intrinsic = convert(
        client, {"type": "euler", "sequence": "xyz", "angles": angles, "intrinsic": True}
    )
    extrinsic = convert(
        client, {"type": "euler", "sequence": "zyx", "angles": angles[::-1], "intrinsic": False}
    )
    np.testing.assert_allclose(intrinsic["matrix"], extrinsic["matrix"], rtol=0, atol=1e-14)
    other = convert(
        client, {"type": "euler", "sequence": "xyz", "angles": angles, "intrinsic": False}
    )
    assert np.max(np.abs(np.subtract(other["matrix"], intrinsic["matrix"]))) > 0.1
    # By hand: intrinsic xyz is Rx(a) Ry(b) Rz(c), the fixed-axes reading its reverse.
    a, b, c = angles
    rx = Rotation.from_rotvec([a, 0, 0]).as_matrix()
    ry = Rotation.from_rotvec([0, b, 0]).as_matrix()
    rz = Rotation.from_rotvec([0, 0, c]).as_matrix()
    np.testing.assert_allclose(intrinsic["matrix"], rx @ ry @ rz, rtol=0, atol=1e-14)
    np.testing.assert_allclose(other["matrix"], rz @ ry @ rx, rtol=0, atol=1e-14)


@pytest.mark.parametrize(
    ("axis", "angle", "degrees"),
    [
        ([0, 0, 1], 1.5, False),
        ([1, 2, -2], 0.7, False),
        ([3, 0, 4], -2.5, False),
        ([0, 1, 0], 4.0, False),  # > π: the same rotation as 4 − 2π
        ([1, 1, 1], 12.0, False),
        ([0, 0, 1], 90, True),
        ([1, -1, 0], -135.0, True),
        ([2, 3, 6], 400.0, True),
        ([1e200, 2e200, -2e200], 1.0, False),  # no overflow when normalising
        ([1e-11, 0, 1e-11], 0.5, False),  # small but above 1e-12
    ],
)
def test_axis_angle_in(client: Any, axis: list[float], angle: float, degrees: bool) -> None:
    rotation: dict[str, Any] = {"type": "axis_angle", "axis": axis, "angle": angle}
    if degrees:
        rotation["degrees"] = True
    unit = np.asarray(axis, dtype=np.float64) / np.max(np.abs(axis))
    unit /= np.linalg.norm(unit)
    radians = angle * (math.pi / 180) if degrees else angle
    assert_result_matches(convert(client, rotation), Rotation.from_rotvec(unit * radians))


@pytest.mark.parametrize(
    ("vector", "degrees"),
    [
        ([0.1, -0.2, 0.3], False),
        ([2.0, 1.0, -1.5], False),
        ([0, 0, 3.0], False),
        ([0, 0, -3.0], False),
        ([0, 90, 0], True),
        ([100, -100, 50], True),
    ],
)
def test_rotation_vector_in(client: Any, vector: list[float], degrees: bool) -> None:
    rotation: dict[str, Any] = {"type": "rotation_vector", "vector": vector}
    if degrees:
        rotation["degrees"] = True
    expected = Rotation.from_rotvec(vector, degrees=degrees)
    assert_result_matches(convert(client, rotation, output=everything()), expected)


def test_rotation_vector_in_tiny_scale(client: Any) -> None:
    """A 1e-200 rad turn: no underflow, the output rotation vector is the input to rounding."""
    vector = [3e-200, -4e-200, 12e-200]  # length 13e-200
    result = convert(client, {"type": "rotation_vector", "vector": vector})
    q = quaternion_out(result)
    assert q[0] == 1.0
    np.testing.assert_allclose(q[1:], np.divide(vector, 2), rtol=1e-14, atol=0)
    np.testing.assert_allclose(result["rotation_vector"], vector, rtol=1e-14, atol=0)
    np.testing.assert_allclose(result["axis_angle"]["axis"], [3 / 13, -4 / 13, 12 / 13], rtol=1e-14)
    np.testing.assert_allclose(result["axis_angle"]["angle"], 13e-200, rtol=1e-14)


def test_zero_rotation_vector_is_identity(client: Any) -> None:
    result = convert(client, {"type": "rotation_vector", "vector": [0, 0, 0]})
    assert result["quaternion"]["wxyz"] == [1, 0, 0, 0]


# --- representations out -------------------------------------------------------------------------


def test_quaternion_out_xyzw(client: Any) -> None:
    q = random_quaternions(30, 1)[0]
    wxyz = convert(client, quat(q), output={"include": ["quaternion"]})
    xyzw = convert(client, quat(q), output={"include": ["quaternion"], "quaternion_order": "xyzw"})
    assert set(xyzw["quaternion"]) == {"xyzw"}
    w, x, y, z = wxyz["quaternion"]["wxyz"]
    assert xyzw["quaternion"]["xyzw"] == [x, y, z, w]
    assert_same_rotation(quaternion_out(xyzw), scipy_rotation(q))


@pytest.mark.parametrize(
    "include",
    [[], ["quaternion"], ["matrix"], ["axis_angle"], ["rotation_vector"], ["euler"],
     ["matrix", "euler"], ALL_KINDS],
)  # fmt: skip
def test_only_included_keys_appear(client: Any, include: list[str]) -> None:
    q = random_quaternions(31, 1)[0]
    result = convert(client, quat(q), output={"include": include})
    assert set(result) == {*include, "degrees"}
    assert result["degrees"] is False
    assert_result_matches(result, scipy_rotation(q))


def test_euler_output_given_is_included(client: Any) -> None:
    q = random_quaternions(32, 1)[0]
    result = convert(
        client, quat(q), output={"include": ["quaternion"], "euler": {"sequence": "xyz"}}
    )
    assert set(result) == {"quaternion", "euler", "degrees"}
    assert result["euler"]["intrinsic"] is True  # the default in output.euler
    assert result["euler"]["sequence"] == "xyz"
    expected = scipy_rotation(q).as_euler("XYZ")
    np.testing.assert_allclose(result["euler"]["angles"], expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_euler_output_default_is_intrinsic_zyx(client: Any, seed: int) -> None:
    q = random_quaternions(40 + seed, 1)[0]
    result = convert(client, quat(q), output={"include": ["euler"]})
    euler = result["euler"]
    assert set(euler) == {"sequence", "intrinsic", "angles", "gimbal_lock"}
    assert euler["sequence"] == "zyx"
    assert euler["intrinsic"] is True
    assert euler["gimbal_lock"] is False
    # Yaw, pitch, roll: R = Rz(yaw) Ry(pitch) Rx(roll).
    expected = scipy_rotation(q).as_euler("ZYX")
    np.testing.assert_allclose(euler["angles"], expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("sequence", [*SEQUENCES_3, "ZYX", "Xzx"])
@pytest.mark.parametrize("intrinsic", [True, False])
def test_euler_out_sequences(client: Any, sequence: str, intrinsic: bool) -> None:
    q = random_quaternions(50 + len(sequence) + intrinsic, 1)[0]
    result = convert(
        client,
        quat(q),
        output={"include": [], "euler": {"sequence": sequence, "intrinsic": intrinsic}},
    )
    euler = result["euler"]
    assert euler["sequence"] == sequence.lower()  # echoed lower case
    assert euler["intrinsic"] is intrinsic
    assert euler["gimbal_lock"] is False
    assert angle_range_ok(euler["angles"], sequence.lower())
    seq = scipy_euler(sequence.lower(), intrinsic)
    np.testing.assert_allclose(euler["angles"], scipy_rotation(q).as_euler(seq), rtol=0, atol=1e-11)
    assert geodesic(Rotation.from_euler(seq, euler["angles"]), scipy_rotation(q)) <= 1e-12


def test_degrees_output_scales_every_angle(client: Any) -> None:
    q = random_quaternions(60, 1)[0]
    spec = {"include": ALL_KINDS, "euler": {"sequence": "zxz", "intrinsic": False}}
    radians = convert(client, quat(q), output=spec)
    degrees = convert(client, quat(q), output={**spec, "degrees": True})
    assert radians["degrees"] is False
    assert degrees["degrees"] is True
    assert degrees["quaternion"] == radians["quaternion"]
    assert degrees["matrix"] == radians["matrix"]
    np.testing.assert_allclose(
        degrees["euler"]["angles"], np.multiply(radians["euler"]["angles"], DEG), rtol=1e-14
    )
    expected = scipy_rotation(q)
    np.testing.assert_allclose(
        degrees["euler"]["angles"], expected.as_euler("zxz", degrees=True), rtol=0, atol=1e-10
    )
    np.testing.assert_allclose(degrees["axis_angle"]["axis"], radians["axis_angle"]["axis"])
    np.testing.assert_allclose(
        degrees["axis_angle"]["angle"], expected.magnitude() * DEG, rtol=1e-13
    )
    np.testing.assert_allclose(
        degrees["rotation_vector"], expected.as_rotvec(degrees=True), rtol=1e-13, atol=1e-12
    )
    np.testing.assert_allclose(
        np.linalg.norm(degrees["rotation_vector"]), degrees["axis_angle"]["angle"], rtol=1e-14
    )


# --- canonical forms -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("wxyz", "canonical"),
    [
        ([-1, -2, 3, 4], [1, 2, -3, -4]),
        ([1, -2, 3, 4], [1, -2, 3, 4]),
        ([0, -1, 0, 0], [0, 1, 0, 0]),
        ([0, 0, -3, 4], [0, 0, 3, -4]),
        ([0, 0, 3, -4], [0, 0, 3, -4]),
        ([0, 0, 0, -2], [0, 0, 0, 1]),
        ([-0.0, 0, -1, 0], [0, 0, 1, 0]),
        ([0, 2, -1, 0], [0, 2, -1, 0]),
        ([-1, 0, 0, 0], [1, 0, 0, 0]),
    ],
)
def test_output_quaternion_is_canonical(
    client: Any, wxyz: list[float], canonical: list[float]
) -> None:
    result = convert(client, quat(wxyz), output={"include": ["quaternion"]})
    expected = np.divide(canonical, np.linalg.norm(canonical))
    np.testing.assert_allclose(result["quaternion"]["wxyz"], expected, rtol=0, atol=1e-15)
    xyzw = convert(
        client, quat(wxyz), output={"include": ["quaternion"], "quaternion_order": "xyzw"}
    )["quaternion"]["xyzw"]
    np.testing.assert_allclose(xyzw, np.roll(expected, -1), rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    "rotation",
    [
        {"type": "quaternion", "wxyz": [1, 0, 0, 0]},
        {"type": "quaternion", "xyzw": [0, 0, 0, -3]},
        {"type": "axis_angle", "axis": [0, 0, 1], "angle": 0},
        {"type": "axis_angle", "axis": [0, -1, 1], "angle": 0, "degrees": True},
        {"type": "rotation_vector", "vector": [0, 0, 0]},
        {"type": "euler", "sequence": "zyx", "angles": [0, 0, 0], "intrinsic": False},
        {"type": "matrix", "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
    ],
)
def test_identity_out(client: Any, rotation: dict[str, Any]) -> None:
    result = convert(client, rotation, output=everything())
    assert result["quaternion"]["wxyz"] == [1, 0, 0, 0]
    assert result["matrix"] == [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    assert result["axis_angle"] == {"axis": [1, 0, 0], "angle": 0}
    assert result["rotation_vector"] == [0, 0, 0]
    assert result["euler"]["angles"] == [0, 0, 0]
    assert result["euler"]["gimbal_lock"] is False


@pytest.mark.parametrize(
    ("axis", "angle", "axis_out", "angle_out"),
    [
        ([0, 0, 1], 1.5 * math.pi, [0, 0, -1], 0.5 * math.pi),
        ([1, 0, 0], -0.5, [-1, 0, 0], 0.5),
        ([0, 1, 0], 2 * math.pi + 0.25, [0, 1, 0], 0.25),
    ],
)
def test_axis_angle_out_in_zero_to_pi(
    client: Any, axis: list[float], angle: float, axis_out: list[float], angle_out: float
) -> None:
    result = convert(client, {"type": "axis_angle", "axis": axis, "angle": angle})
    np.testing.assert_allclose(result["axis_angle"]["axis"], axis_out, rtol=0, atol=1e-14)
    np.testing.assert_allclose(result["axis_angle"]["angle"], angle_out, rtol=0, atol=1e-14)


def test_180_degrees_is_exactly_a_half_turn(client: Any) -> None:
    """Contract v1.1: degrees are reduced exactly, so 180° is w = 0 and the axis follows
    the canonical rule (first non-zero of x, y, z positive): −z becomes +z."""
    rotation = {"type": "axis_angle", "axis": [0, 0, -1], "angle": 180, "degrees": True}
    result = convert(client, rotation)
    assert result["quaternion"]["wxyz"] == [0, 0, 0, 1]
    assert result["axis_angle"] == {"axis": [0, 0, 1], "angle": math.pi}
    assert result["rotation_vector"] == [0, 0, math.pi]
    assert result["matrix"] == [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]


def test_exactly_pi_takes_the_canonical_axis(client: Any) -> None:
    result = convert(client, quat([0, 0, 0, -1]))
    assert result["quaternion"]["wxyz"] == [0, 0, 0, 1]
    assert result["axis_angle"]["axis"] == [0, 0, 1]
    assert result["axis_angle"]["angle"] == pytest.approx(math.pi, abs=5e-16)


# --- Euler output: ranges, gimbal lock -----------------------------------------------------------

SPECIAL_QUATERNIONS = [
    [1, 0, 0, 0],
    [0, 1, 0, 0],
    [0, 0, 1, 0],
    [0, 0, 0, 1],
    [0.5, 0.5, 0.5, 0.5],
    [0.5, -0.5, 0.5, 0.5],
    [0.5, 0.5, -0.5, 0.5],
    [0.5, 0.5, 0.5, -0.5],
    [1, 0, 1, 0],
    [1, 1, 0, 0],
    [1, 0, 0, 1],
    [0, 1, 1, 0],
    [0, 1, 0, 1],
    [0, 0, 1, 1],
    [1, 1e-9, 0, 0],
    *random_quaternions(70, 4).tolist(),
]


def _singular_middle(sequence: str) -> list[float]:
    return [0.0, math.pi] if sequence[0] == sequence[2] else [-math.pi / 2, math.pi / 2]


@pytest.mark.parametrize("sequence", SEQUENCES_3)
@pytest.mark.parametrize("intrinsic", [True, False])
def test_euler_out_ranges_reproduction_and_gimbal_flag(
    client: Any, sequence: str, intrinsic: bool
) -> None:
    """For special (axis-aligned, singular) and random rotations, in one batch."""
    qs = np.asarray(SPECIAL_QUATERNIONS, dtype=np.float64)
    result = convert(
        client,
        quat(qs),
        output={"include": [], "euler": {"sequence": sequence, "intrinsic": intrinsic}},
    )
    euler = result["euler"]
    seq = scipy_euler(sequence, intrinsic)
    for q, angles, lock in zip(qs, euler["angles"], euler["gimbal_lock"], strict=True):
        assert angle_range_ok(angles, sequence), (q.tolist(), angles)
        rebuilt = Rotation.from_euler(seq, angles)
        assert geodesic(rebuilt, scipy_rotation(q)) <= 1e-12, (q.tolist(), angles)
        distance = min(abs(angles[1] - s) for s in _singular_middle(sequence))
        assert lock is (distance <= 1e-7), (q.tolist(), angles, lock)
        if distance <= 0.5e-15:
            assert angles[2] == 0, (q.tolist(), angles)


def test_gimbal_lock_exactly_singular(client: Any) -> None:
    """[0.5, −0.5, 0.5, 0.5] = Rz(π/2) Ry(π/2): zyx pitch exactly π/2 (2(wy − xz) = 1)."""
    result = convert(client, quat([0.5, -0.5, 0.5, 0.5]), output={"include": ["euler"]})
    yaw, pitch, roll = result["euler"]["angles"]
    assert result["euler"]["gimbal_lock"] is True
    assert pitch == pytest.approx(math.pi / 2, abs=1e-15)
    assert roll == 0
    assert yaw == pytest.approx(math.pi / 2, abs=1e-12)


def test_gimbal_lock_proper_euler_middle_zero(client: Any) -> None:
    rotation = {"type": "euler", "sequence": "zxz", "angles": [0.4, 0, 0.3], "intrinsic": True}
    result = convert(client, rotation, output={"include": [], "euler": {"sequence": "zxz"}})
    first, middle, third = result["euler"]["angles"]
    assert result["euler"]["gimbal_lock"] is True
    assert middle == 0
    assert third == 0
    assert first == pytest.approx(0.7, abs=1e-14)


@pytest.mark.parametrize(
    ("offset", "locked"), [(0.0, True), (1e-9, True), (3e-8, True), (3e-7, False), (1e-6, False)]
)
def test_gimbal_lock_window(client: Any, offset: float, locked: bool) -> None:
    """Middle angle π/2 − offset: flagged within 1e-7; the angles always reproduce the rotation."""
    angles = [0.3, math.pi / 2 - offset, 0.2]
    rotation = {"type": "euler", "sequence": "zyx", "angles": angles, "intrinsic": True}
    result = convert(client, rotation, output={"include": ["euler"]})
    euler = result["euler"]
    assert euler["gimbal_lock"] is locked
    expected = Rotation.from_euler("ZYX", angles)
    assert geodesic(Rotation.from_euler("ZYX", euler["angles"]), expected) <= 1e-12
    if offset >= 3e-7:
        np.testing.assert_allclose(euler["angles"], angles, rtol=0, atol=1e-8)


# --- conventions ---------------------------------------------------------------------------------


def test_passive_matrix_in_is_the_transpose(client: Any) -> None:
    r = scipy_rotation(random_quaternions(80, 1)[0])
    m = r.as_matrix()
    passive = convert(client, {"type": "matrix", "matrix": as_list(m)}, convention="passive")
    # The frame-transformation matrix M stands for the active rotation Mᵀ ...
    assert_same_rotation(quaternion_out(passive), Rotation.from_matrix(m.T))
    # ... and is written back as given.
    np.testing.assert_allclose(passive["matrix"], m, rtol=0, atol=1e-14)
    active = convert(client, {"type": "matrix", "matrix": as_list(m)})
    assert_same_rotation(quaternion_out(active), r)


@pytest.mark.parametrize(
    "rotation",
    [
        quat([0.9, 0.1, -0.3, 0.2]),
        {"type": "euler", "sequence": "zyx", "angles": [0.3, 0.2, -0.1], "intrinsic": True},
        {"type": "axis_angle", "axis": [1, 2, 3], "angle": 0.8},
        {"type": "rotation_vector", "vector": [0.1, -0.5, 0.2]},
    ],
)
def test_passive_same_rotation_transposed_matrix_out(client: Any, rotation: dict[str, Any]) -> None:
    active = convert(client, rotation, output=everything())
    passive = convert(client, rotation, output=everything(), convention="passive")
    assert passive["quaternion"] == active["quaternion"]
    assert passive["axis_angle"] == active["axis_angle"]
    assert passive["rotation_vector"] == active["rotation_vector"]
    assert passive["euler"] == active["euler"]
    r = scipy_rotation(quaternion_out(active))
    np.testing.assert_allclose(active["matrix"], r.as_matrix(), rtol=0, atol=1e-14)
    np.testing.assert_allclose(passive["matrix"], r.as_matrix().T, rtol=0, atol=1e-14)
    explicit = convert(client, rotation, output=everything(), convention="active")
    assert explicit == active


# --- compose -------------------------------------------------------------------------------------

COMPOSE_PARTS = [
    {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": True},
    {"type": "euler", "sequence": "x", "angles": [math.pi / 2], "intrinsic": False},
    quat([0.9, 0.1, -0.3, 0.2]),
    {"type": "rotation_vector", "vector": [0.3, 0.4, -0.5]},
    {"type": "matrix", "matrix": as_list(Rotation.from_rotvec([0.2, -1.0, 0.1]).as_matrix())},
]
COMPOSE_ORACLE = [
    Rotation.from_rotvec([0, 0, math.pi / 2]),
    Rotation.from_rotvec([math.pi / 2, 0, 0]),
    scipy_rotation([0.9, 0.1, -0.3, 0.2]),
    Rotation.from_rotvec([0.3, 0.4, -0.5]),
    Rotation.from_rotvec([0.2, -1.0, 0.1]),
]


@pytest.mark.parametrize("count", [1, 2, 3, 5])
@pytest.mark.parametrize("intrinsic", [None, False, True])
def test_compose(client: Any, count: int, intrinsic: bool | None) -> None:
    body: dict[str, Any] = {"rotations": COMPOSE_PARTS[:count], "output": everything()}
    if intrinsic is not None:
        body["intrinsic"] = intrinsic
    parts = COMPOSE_ORACLE[:count]
    expected = parts[0]
    for r in parts[1:]:
        # Fixed axes: R1 first, then R2 ...: q = qn⋯q1. Intrinsic: q = q1⋯qn.
        expected = expected * r if intrinsic else r * expected
    assert_result_matches(result_of(client, "compose", body), expected)


def test_compose_fixed_vs_intrinsic_by_hand(client: Any) -> None:
    """Rz(90°) then Rx(90°): about fixed axes x̂ ↦ ẑ; intrinsic x̂ ↦ ŷ."""
    rz = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": True}
    rx = {"type": "axis_angle", "axis": [1, 0, 0], "angle": 90, "degrees": True}
    fixed = result_of(client, "compose", {"rotations": [rz, rx]})
    moving = result_of(client, "compose", {"rotations": [rz, rx], "intrinsic": True})
    # Fixed: Rx Rz; Rz x̂ = ŷ, Rx ŷ = ẑ.
    np.testing.assert_allclose(np.asarray(fixed["matrix"])[:, 0], [0, 0, 1], atol=1e-15)
    # Intrinsic: Rz Rx; Rx x̂ = x̂, Rz x̂ = ŷ.
    np.testing.assert_allclose(np.asarray(moving["matrix"])[:, 0], [0, 1, 0], atol=1e-15)


def test_compose_of_elementary_turns_is_extrinsic_euler(client: Any) -> None:
    angles = [0.4, -0.9, 1.3]
    turns = [
        {"type": "euler", "sequence": letter, "angles": [a], "intrinsic": True}
        for letter, a in zip("xyz", angles, strict=True)
    ]
    fixed = result_of(client, "compose", {"rotations": turns})
    euler = convert(
        client, {"type": "euler", "sequence": "xyz", "angles": angles, "intrinsic": False}
    )
    np.testing.assert_allclose(fixed["matrix"], euler["matrix"], rtol=0, atol=1e-14)
    moving = result_of(client, "compose", {"rotations": turns, "intrinsic": True})
    euler = convert(
        client, {"type": "euler", "sequence": "xyz", "angles": angles, "intrinsic": True}
    )
    np.testing.assert_allclose(moving["matrix"], euler["matrix"], rtol=0, atol=1e-14)


def test_compose_passive_matrices(client: Any) -> None:
    m1 = Rotation.from_rotvec([0.3, 0.1, -0.2]).as_matrix()
    m2 = Rotation.from_rotvec([-0.5, 0.7, 0.4]).as_matrix()
    rotations = [{"type": "matrix", "matrix": as_list(m)} for m in (m1, m2)]
    result = result_of(client, "compose", {"rotations": rotations, "convention": "passive"})
    # Passive matrices stand for the active rotations Mᵀ: q = q2 q1 with R_i = M_iᵀ.
    expected = Rotation.from_matrix(m2.T) * Rotation.from_matrix(m1.T)
    assert_same_rotation(quaternion_out(result), expected)
    np.testing.assert_allclose(result["matrix"], expected.as_matrix().T, rtol=0, atol=1e-14)
    np.testing.assert_allclose(result["matrix"], m1 @ m2, rtol=0, atol=1e-14)


# --- inverse, power ------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(3))
def test_inverse(client: Any, seed: int) -> None:
    q = random_quaternions(90 + seed, 1)[0]
    result = result_of(client, "inverse", {"rotation": quat(q), "output": everything()})
    assert_result_matches(result, scipy_rotation(q).inv())


def test_inverse_passive_matrix(client: Any) -> None:
    m = Rotation.from_rotvec([0.3, -1.2, 0.5]).as_matrix()
    body = {"rotation": {"type": "matrix", "matrix": as_list(m)}, "convention": "passive"}
    result = result_of(client, "inverse", body)
    np.testing.assert_allclose(result["matrix"], m.T, rtol=0, atol=1e-14)
    assert_same_rotation(quaternion_out(result), Rotation.from_matrix(m))


@pytest.mark.parametrize("exponent", [0.5, 2.0, -1.0, 0.0, 3.7, -0.25])
@pytest.mark.parametrize("seed", range(2))
def test_power(client: Any, exponent: float, seed: int) -> None:
    q = random_quaternions(100 + seed, 1)[0]
    body = {"rotation": quat(q), "exponent": exponent, "output": everything()}
    r = scipy_rotation(q)  # as_rotvec: the angle in [0, π]
    assert_result_matches(
        result_of(client, "power", body), Rotation.from_rotvec(r.as_rotvec() * exponent)
    )


@pytest.mark.parametrize(
    ("rotation", "exponent", "rotvec"),
    [
        ({"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": True}, 0.5,
         [0, 0, math.pi / 4]),
        # 270° about z is 90° about −z: half of it is 45° about −z, not 135° about z.
        ({"type": "axis_angle", "axis": [0, 0, 1], "angle": 270, "degrees": True}, 0.5,
         [0, 0, -math.pi / 4]),
        # −q is the same rotation: 60° about x whatever the sign.
        (quat([-math.cos(math.pi / 6), -math.sin(math.pi / 6), 0, 0]), 0.5, [math.pi / 6, 0, 0]),
        ({"type": "rotation_vector", "vector": [0, 1, 0]}, 3, [0, 3, 0]),
        ({"type": "rotation_vector", "vector": [0, 1, 0]}, -2, [0, -2, 0]),
    ],
)  # fmt: skip
def test_power_shortest_path(
    client: Any, rotation: dict[str, Any], exponent: float, rotvec: list[float]
) -> None:
    result = result_of(client, "power", {"rotation": rotation, "exponent": exponent})
    assert_result_matches(result, Rotation.from_rotvec(rotvec))


@pytest.mark.parametrize(
    ("wxyz", "axis"),
    [([0, 0, 0, -1], [0, 0, 1]), ([0, -1, 0, 0], [1, 0, 0]), ([0, 0, -3, 4], [0, 0.6, -0.8])],
)
def test_power_at_exactly_pi_keeps_canonical_axis(
    client: Any, wxyz: list[float], axis: list[float]
) -> None:
    result = result_of(client, "power", {"rotation": quat(wxyz), "exponent": 0.5})
    assert_result_matches(result, Rotation.from_rotvec(np.multiply(axis, math.pi / 2)))


def test_power_at_180_degrees_takes_the_canonical_axis(client: Any) -> None:
    # 180° about −z is exactly the half turn about +z (w = 0): half of it is +90° about z.
    rotation = {"type": "axis_angle", "axis": [0, 0, -1], "angle": 180, "degrees": True}
    result = result_of(client, "power", {"rotation": rotation, "exponent": 0.5})
    assert_result_matches(result, Rotation.from_rotvec([0, 0, math.pi / 2]))


def test_power_passive(client: Any) -> None:
    m = Rotation.from_rotvec([0.0, 0.8, 0.0]).as_matrix()
    body = {
        "rotation": {"type": "matrix", "matrix": as_list(m)},
        "exponent": 0.5,
        "convention": "passive",
    }
    result = result_of(client, "power", body)
    # The frame matrix of Ry(0.8) is the active Ry(−0.8); half of it is Ry(−0.4), whose
    # frame matrix (the transpose) is the active matrix of Ry(0.4).
    assert_same_rotation(quaternion_out(result), Rotation.from_rotvec([0, -0.4, 0]))
    np.testing.assert_allclose(
        result["matrix"], Rotation.from_rotvec([0, 0.4, 0]).as_matrix(), rtol=0, atol=1e-14
    )


# --- apply ---------------------------------------------------------------------------------------


def apply(client: Any, body: dict[str, Any]) -> Any:
    answer = ok(post(client, "apply", body))
    assert set(answer) == {"vectors"}
    return answer["vectors"]


def test_apply_by_hand(client: Any) -> None:
    rz = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": True}
    active = apply(client, {"rotation": rz, "vectors": [1, 0, 0]})
    np.testing.assert_allclose(active, [0, 1, 0], rtol=0, atol=1e-15)
    # Passive: the coordinates of the fixed x̂ in the frame turned by 90° about z.
    passive = apply(client, {"rotation": rz, "vectors": [1, 0, 0], "convention": "passive"})
    np.testing.assert_allclose(passive, [0, -1, 0], rtol=0, atol=1e-15)


@pytest.mark.parametrize("convention", ["active", "passive"])
def test_apply_against_scipy(client: Any, convention: str) -> None:
    q = random_quaternions(110, 1)[0]
    vectors = np.random.default_rng(111).normal(size=(6, 3)) * 10
    out = apply(
        client, {"rotation": quat(q), "vectors": as_list(vectors), "convention": convention}
    )
    r = scipy_rotation(q)
    # Active q v q* = R v; passive q* v q = Rᵀ v.
    expected = r.apply(vectors) if convention == "active" else r.inv().apply(vectors)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)


def test_apply_passive_matrix(client: Any) -> None:
    m = Rotation.from_rotvec([0.5, -0.2, 0.9]).as_matrix()
    v = [1.0, 2.0, 3.0]
    body = {"rotation": {"type": "matrix", "matrix": as_list(m)}, "vectors": v}
    np.testing.assert_allclose(apply(client, body), m @ v, rtol=0, atol=1e-14)
    body["convention"] = "passive"
    # The frame matrix M stands for the active Mᵀ; apply passive is (Mᵀ)ᵀ v = M v.
    np.testing.assert_allclose(apply(client, body), m @ v, rtol=0, atol=1e-14)


@pytest.mark.parametrize("scale", [1e-200, 1e200])
def test_apply_extreme_scales(client: Any, scale: float) -> None:
    rz = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": True}
    out = apply(client, {"rotation": rz, "vectors": [3 * scale, 4 * scale, scale]})
    np.testing.assert_allclose(out, [-4 * scale, 3 * scale, scale], rtol=1e-15, atol=0)


# --- batches -------------------------------------------------------------------------------------


def _leaf(result: Any, index: int) -> Any:
    """Item ``index`` of a batched result: numeric leaves and gimbal_lock lose their N."""
    out = {}
    for key, value in result.items():
        if key == "quaternion":
            out[key] = {k: v[index] for k, v in value.items()}
        elif key in ("matrix", "rotation_vector"):
            out[key] = value[index]
        elif key == "axis_angle":
            out[key] = {"axis": value["axis"][index], "angle": value["angle"][index]}
        elif key == "euler":
            out[key] = {
                **value,
                "angles": value["angles"][index],
                "gimbal_lock": value["gimbal_lock"][index],
            }
        else:
            out[key] = value
    return out


def assert_results_close(got: Any, expected: Any) -> None:
    """The same JSON structure; numbers equal to 1e-15, everything else exactly."""
    if isinstance(expected, dict):
        assert isinstance(got, dict)
        assert set(got) == set(expected)
        for key in expected:
            assert_results_close(got[key], expected[key])
    elif isinstance(expected, list):
        assert isinstance(got, list)
        assert len(got) == len(expected)
        for a, b in zip(got, expected, strict=True):
            assert_results_close(a, b)
    elif isinstance(expected, bool | str):
        assert got == expected
    else:
        assert not isinstance(got, bool)
        assert got == pytest.approx(expected, rel=0, abs=1e-15)


@pytest.mark.parametrize("order", ["wxyz", "xyzw"])
def test_batched_convert_shapes_and_singles(client: Any, order: str) -> None:
    qs = random_quaternions(120, 5)
    qs[0] = [0.5, -0.5, 0.5, 0.5]  # a gimbal-locked item among them
    values = qs if order == "wxyz" else np.roll(qs, -1, axis=1)
    output = {**everything(sequence="ZYX"), "quaternion_order": order}
    batch = convert(client, {"type": "quaternion", order: as_list(values)}, output=output)
    assert np.shape(batch["quaternion"][order]) == (5, 4)
    assert np.shape(batch["matrix"]) == (5, 3, 3)
    assert np.shape(batch["axis_angle"]["axis"]) == (5, 3)
    assert np.shape(batch["axis_angle"]["angle"]) == (5,)
    assert np.shape(batch["rotation_vector"]) == (5, 3)
    assert np.shape(batch["euler"]["angles"]) == (5, 3)
    assert batch["euler"]["gimbal_lock"] == [True, False, False, False, False]
    # sequence, intrinsic and degrees stay single values.
    assert batch["euler"]["sequence"] == "zyx"
    assert batch["euler"]["intrinsic"] is True
    assert batch["degrees"] is False
    for i, value in enumerate(values):
        single = convert(client, {"type": "quaternion", order: as_list(value)}, output=output)
        assert_results_close(_leaf(batch, i), single)
        assert_result_matches(_leaf(batch, i), scipy_rotation(qs[i]))


BATCHED_ROTATIONS = {
    "matrix": {
        "type": "matrix",
        "matrix": as_list(scipy_rotation(random_quaternions(130, 3)).as_matrix()),
    },
    "euler": {
        "type": "euler",
        "sequence": "zxz",
        "angles": [[10, 20, 30], [-40, 50, 60], [170, 5, -80]],
        "intrinsic": False,
        "degrees": True,
    },
    "euler_1": {"type": "euler", "sequence": "y", "angles": [[0.1], [0.2], [-3]],
                "intrinsic": True},
    "axis_batch": {"type": "axis_angle", "axis": [[1, 0, 0], [0, 2, 0], [1, 1, 1]], "angle": 0.5},
    "angle_batch": {"type": "axis_angle", "axis": [0, 3, 4], "angle": [0.1, -1, 2]},
    "both_batch": {"type": "axis_angle", "axis": [[1, 0, 0], [0, 2, 0], [1, 1, 1]],
                   "angle": [0.1, -1, 2]},
    "vector": {"type": "rotation_vector", "vector": [[0, 0, 1], [0.3, 0.4, 0], [1, -1, 2]]},
    "quaternion": quat(random_quaternions(131, 3)),
}  # fmt: skip


def _single(rotation: dict[str, Any], i: int) -> dict[str, Any]:
    """Item ``i`` of a batched rotation object, batched fields indexed, singles kept."""
    item = dict(rotation)
    depth = {"wxyz": 1, "xyzw": 1, "matrix": 2, "angles": 1, "axis": 1, "vector": 1, "angle": 0}
    for field, d in depth.items():
        if field in item:
            node = item[field]
            for _ in range(d):
                node = node[0]
            if isinstance(node, list):
                item[field] = item[field][i]
    return item


def _oracle(rotation: dict[str, Any]) -> Rotation:
    kind = rotation["type"]
    if kind == "quaternion":
        return scipy_rotation(rotation["wxyz"])
    if kind == "matrix":
        return Rotation.from_matrix(rotation["matrix"])
    if kind == "euler":
        return Rotation.from_euler(
            scipy_euler(rotation["sequence"], rotation["intrinsic"]),
            rotation["angles"],
            degrees=rotation.get("degrees", False),
        )
    if kind == "axis_angle":
        axis = np.asarray(rotation["axis"], dtype=np.float64)
        axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
        return Rotation.from_rotvec(axis * np.asarray(rotation["angle"])[..., None])
    return Rotation.from_rotvec(rotation["vector"])


@pytest.mark.parametrize("name", sorted(BATCHED_ROTATIONS))
@pytest.mark.parametrize("endpoint", ["convert", "inverse", "power"])
def test_batched_inputs_equal_singles(client: Any, name: str, endpoint: str) -> None:
    rotation = BATCHED_ROTATIONS[name]
    extra: dict[str, Any] = {"exponent": 0.7} if endpoint == "power" else {}
    output = everything(sequence="xyx")
    batch = result_of(client, endpoint, {"rotation": rotation, "output": output, **extra})
    assert np.shape(batch["quaternion"]["wxyz"]) == (3, 4)
    assert np.shape(batch["euler"]["angles"]) == (3, 3)
    assert isinstance(batch["euler"]["sequence"], str)
    expected = _oracle(rotation)
    if endpoint == "inverse":
        expected = expected.inv()
    if endpoint == "power":
        expected = Rotation.from_rotvec(expected.as_rotvec() * 0.7)
    for i in range(3):
        single = result_of(
            client, endpoint, {"rotation": _single(rotation, i), "output": output, **extra}
        )
        assert_results_close(_leaf(batch, i), single)
        assert_result_matches(single, expected[i])


def test_batch_of_one_stays_batched(client: Any) -> None:
    result = convert(client, quat([[0.9, 0.1, 0.2, 0.3]]), output=everything())
    assert np.shape(result["quaternion"]["wxyz"]) == (1, 4)
    assert np.shape(result["matrix"]) == (1, 3, 3)
    assert np.shape(result["axis_angle"]["angle"]) == (1,)
    assert np.shape(result["rotation_vector"]) == (1, 3)
    assert np.shape(result["euler"]["angles"]) == (1, 3)
    assert isinstance(result["euler"]["gimbal_lock"], list)
    # A single axis with a batch of one angle: batched output.
    aa = convert(client, {"type": "axis_angle", "axis": [0, 0, 1], "angle": [0.5]})
    assert np.shape(aa["quaternion"]["wxyz"]) == (1, 4)
    # All singles: flat output.
    flat = convert(client, {"type": "axis_angle", "axis": [0, 0, 1], "angle": 0.5})
    assert np.shape(flat["quaternion"]["wxyz"]) == (4,)
    assert np.shape(flat["matrix"]) == (3, 3)
    assert isinstance(flat["axis_angle"]["angle"], float)


@pytest.mark.parametrize(
    ("axis", "angle"),
    [
        ([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [0.1, 0.2]),  # N = 3 vs N = 2
        ([[1, 0, 0]], [0.1, 0.2, 0.3]),  # a batch of one does not broadcast
        ([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [0.1]),
    ],
)
def test_batch_size_mismatch_in_one_rotation(client: Any, axis: Any, angle: Any) -> None:
    body = {"rotation": {"type": "axis_angle", "axis": axis, "angle": angle}}
    for endpoint in ("convert", "inverse"):
        problem(post(client, endpoint, body), 422, body)


def test_compose_batches_and_broadcast(client: Any) -> None:
    batch = BATCHED_ROTATIONS["euler"]
    single = COMPOSE_PARTS[0]
    other = BATCHED_ROTATIONS["vector"]
    for intrinsic in (False, True):
        body = {"rotations": [batch, single, other], "intrinsic": intrinsic, "output": everything()}
        result = result_of(client, "compose", body)
        assert np.shape(result["quaternion"]["wxyz"]) == (3, 4)
        parts = [_oracle(batch), COMPOSE_ORACLE[0], _oracle(other)]
        expected = parts[0] * parts[1] * parts[2] if intrinsic else parts[2] * parts[1] * parts[0]
        assert_result_matches(result, expected)
        for i in range(3):
            one = {**body, "rotations": [_single(batch, i), single, _single(other, i)]}
            assert_results_close(_leaf(result, i), result_of(client, "compose", one))


def test_compose_of_singles_is_single(client: Any) -> None:
    result = result_of(client, "compose", {"rotations": COMPOSE_PARTS})
    assert np.shape(result["quaternion"]["wxyz"]) == (4,)


@pytest.mark.parametrize(
    "rotations",
    [
        [quat(random_quaternions(1, 2)), quat(random_quaternions(2, 3))],
        [quat(random_quaternions(1, 1)), quat(random_quaternions(2, 3))],
        [quat(random_quaternions(1, 3)), COMPOSE_PARTS[0], quat(random_quaternions(2, 1))],
    ],
)
def test_compose_batch_size_mismatch(client: Any, rotations: list[Any]) -> None:
    body = {"rotations": rotations}
    problem(post(client, "compose", body), 422, body)


def test_apply_batches(client: Any) -> None:
    qs = random_quaternions(140, 4)
    vectors = np.random.default_rng(141).normal(size=(4, 3))
    r = scipy_rotation(qs)
    both = apply(client, {"rotation": quat(qs), "vectors": as_list(vectors)})
    np.testing.assert_allclose(both, r.apply(vectors), rtol=0, atol=1e-13)
    rotations_only = apply(client, {"rotation": quat(qs), "vectors": as_list(vectors[0])})
    np.testing.assert_allclose(rotations_only, r.apply(vectors[0]), rtol=0, atol=1e-13)
    vectors_only = apply(client, {"rotation": quat(qs[0]), "vectors": as_list(vectors)})
    np.testing.assert_allclose(vectors_only, r[0].apply(vectors), rtol=0, atol=1e-13)
    for i in range(4):
        single = apply(client, {"rotation": quat(qs[i]), "vectors": as_list(vectors[i])})
        assert np.shape(single) == (3,)
        np.testing.assert_allclose(both[i], single, rtol=0, atol=1e-15)
    one = apply(client, {"rotation": quat(qs[0]), "vectors": [as_list(vectors[0])]})
    assert np.shape(one) == (1, 3)
    one = apply(client, {"rotation": quat(qs[:1]), "vectors": as_list(vectors[0])})
    assert np.shape(one) == (1, 3)
    np.testing.assert_allclose(one[0], both[0], rtol=0, atol=1e-15)


@pytest.mark.parametrize(("rotation_n", "vector_n"), [(2, 3), (1, 3), (3, 1), (4, 2)])
def test_apply_batch_size_mismatch(client: Any, rotation_n: int, vector_n: int) -> None:
    body = {
        "rotation": quat(random_quaternions(150, rotation_n)),
        "vectors": [[1.0, 2.0, 3.0]] * vector_n,
    }
    problem(post(client, "apply", body), 422, body)


@pytest.mark.parametrize(
    "rotation",
    [
        {"type": "quaternion", "wxyz": [1, -0.0, -0.0, -0.0]},
        {"type": "quaternion", "wxyz": [[1, -0.0, 0, 0], [-0.0, 0, -1, 0]]},
        {"type": "axis_angle", "axis": [0, 0, -1], "angle": -90, "degrees": True},
        {"type": "euler", "sequence": "zyx", "angles": [[-180, -0.0, 90], [0, 0, -0.0]],
         "intrinsic": True, "degrees": True},
        {"type": "matrix", "matrix": [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]},
    ],
)  # fmt: skip
@pytest.mark.parametrize("convention", ["active", "passive"])
def test_no_answer_writes_negative_zero(client: Any, rotation: Any, convention: str) -> None:
    output = {"include": ["quaternion", "matrix", "axis_angle", "rotation_vector", "euler"]}
    for path, body in (
        ("convert", {"rotation": rotation, "output": output}),
        ("inverse", {"rotation": rotation, "output": output}),
        ("apply", {"rotation": rotation, "vectors": [[-0.0, 0, 1], [0, -0.0, -0.0]]}),
        ("apply", {"rotation": rotation, "vectors": [-0.0, 0, -0.0]}),
    ):
        response = client.post(f"/v1/rotations/{path}", json={**body, "convention": convention})
        assert response.status_code == 200, response.text
        assert b"-0.0" not in response.content, (path, response.text)


def test_a_large_batch_is_answered_a_block_at_a_time_the_same(client: Any) -> None:
    """Past LAZY_ROWS the answer is computed while written, block by block: the same
    answer as for the same rotations in smaller requests, to the bit."""
    from service.api.rotations import BLOCK_ROWS, LAZY_ROWS

    rng = np.random.default_rng(5)
    n = LAZY_ROWS + BLOCK_ROWS // 2 + 3
    wxyz = rng.normal(size=(n, 4)).tolist()
    output = {
        "include": ["quaternion", "matrix", "axis_angle", "rotation_vector"],
        "euler": {"sequence": "zxz", "intrinsic": False},
        "quaternion_order": "xyzw",
        "degrees": True,
    }
    whole = client.post(
        "/v1/rotations/convert",
        json={"rotation": {"type": "quaternion", "wxyz": wxyz}, "output": output},
    )
    assert whole.status_code == 200 and "content-length" not in whole.headers  # streamed
    answer = whole.json()["rotation"]
    cut = LAZY_ROWS - 1
    parts = [
        client.post(
            "/v1/rotations/convert",
            json={"rotation": {"type": "quaternion", "wxyz": rows}, "output": output},
        ).json()["rotation"]
        for rows in (wxyz[:cut], wxyz[cut : 2 * cut], wxyz[2 * cut :])
    ]

    def joined(path: tuple[str, ...]) -> list[Any]:
        out: list[Any] = []
        for part in parts:
            node = part
            for key in path:
                node = node[key]
            out += node
        return out

    for path in (("quaternion", "xyzw"), ("matrix",), ("axis_angle", "axis"),
                 ("axis_angle", "angle"), ("rotation_vector",), ("euler", "angles"),
                 ("euler", "gimbal_lock")):  # fmt: skip
        node = answer
        for key in path:
            node = node[key]
        assert node == joined(path), path
    assert answer["euler"]["sequence"] == "zxz" and answer["degrees"] is True
