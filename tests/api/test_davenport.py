"""Davenport angles through the real app: in every rotation input, out on request about
the axes of output.davenport; errors named where they are."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tests.geometry import geodesic_angle

CONVERT = "/v1/rotations/convert"
ZYX = [[0, 0, 1], [0, 1, 0], [1, 0, 0]]


def _ok(client: Any, body: dict[str, Any], path: str = CONVERT) -> Any:
    answer = client.post(path, json=body)
    assert answer.status_code == 200, answer.text
    return answer.json()["rotation"]


def _error(client: Any, body: dict[str, Any], path: str = CONVERT) -> dict[str, Any]:
    answer = client.post(path, json=body)
    assert answer.status_code == 422, answer.text
    assert answer.headers["content-type"] == "application/problem+json"
    (error,) = answer.json()["errors"]
    return dict(error)


def _axes(seed: int, n: int) -> np.ndarray:
    """n random axis sets, consecutive axes orthogonal, λ random."""
    rng = np.random.default_rng(seed)
    n1 = rng.normal(size=(n, 3))
    n2 = np.cross(n1, rng.normal(size=(n, 3)))
    n3 = np.cross(n2, rng.normal(size=(n, 3)))
    return np.stack([n1, n2, n3], axis=1)


def test_batched_axes_in_and_out_agree_with_scipy(client: Any) -> None:
    axes = _axes(1, 30)
    angles = np.random.default_rng(2).uniform(-3, 3, size=(30, 3))
    units = axes / np.linalg.norm(axes, axis=2, keepdims=True)
    for intrinsic in (True, False):
        rotation = {
            "type": "davenport",
            "axes": axes.tolist(),
            "angles": angles.tolist(),
            "intrinsic": intrinsic,
        }
        q = np.array(_ok(client, {"rotation": rotation})["quaternion"]["wxyz"])
        order = "intrinsic" if intrinsic else "extrinsic"
        for got, a, b in zip(q, units, angles, strict=True):
            expected = Rotation.from_davenport(a, order, b).as_quat(scalar_first=True)
            assert geodesic_angle(got, expected) <= 4e-15
        # Out about one set of axes, for the whole batch.
        spec = {"axes": axes[0].tolist(), "intrinsic": intrinsic}
        out = _ok(client, {"rotation": rotation, "output": {"davenport": spec}})["davenport"]
        assert np.abs(np.array(out["axes"]) - units[0]).max() <= 2.3e-16
        assert out["intrinsic"] is intrinsic and len(out["gimbal_lock"]) == 30
        scipy_angles = Rotation.from_quat(q, scalar_first=True).as_davenport(units[0], order)
        assert np.abs(np.array(out["angles"]) - scipy_angles).max() <= 1e-12


def test_about_coordinate_axes_the_answer_is_the_euler_answer(client: Any) -> None:
    q = Rotation.random(50, random_state=4).as_quat(scalar_first=True).tolist()
    for intrinsic in (True, False):
        output = {
            "euler": {"sequence": "zyx", "intrinsic": intrinsic},
            "davenport": {"axes": ZYX, "intrinsic": intrinsic},
            "degrees": True,
        }
        out = _ok(client, {"rotation": {"type": "quaternion", "wxyz": q}, "output": output})
        assert out["davenport"]["angles"] == out["euler"]["angles"]
        assert out["davenport"]["gimbal_lock"] == out["euler"]["gimbal_lock"]
        euler = {"type": "euler", "sequence": "zyx", "angles": [10, 20, 30], "intrinsic": intrinsic}
        davenport = {"type": "davenport", "axes": ZYX, "angles": [10, 20, 30]}
        davenport["intrinsic"] = intrinsic
        for rotation in (euler, davenport):
            rotation["degrees"] = True
        assert _ok(client, {"rotation": euler}) == _ok(client, {"rotation": davenport})


def test_degrees_are_exact_and_passive_is_the_same_rotation(client: Any) -> None:
    rotation = {
        "type": "davenport",
        "axes": [[0, 3, 4]],
        "angles": [180],
        "intrinsic": True,
        "degrees": True,
    }
    out = _ok(client, {"rotation": rotation, "output": {"include": ["quaternion"]}})
    assert out["quaternion"]["wxyz"] == [0.0, 0.0, 0.6, 0.8]
    body = {"rotation": rotation, "convention": "passive", "output": {"include": ["quaternion"]}}
    assert _ok(client, body) == out
    spec = {"axes": [[0, 0, 2], [0, 5, 0], [3, 0, 0]]}
    turn = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": True}
    out = _ok(client, {"rotation": turn, "output": {"davenport": spec, "degrees": True}})
    assert out["davenport"]["angles"] == [90.0, 0.0, 0.0]
    assert out["davenport"]["axes"] == ZYX


def test_one_and_two_axes_and_lists_of_mixed_sets_compose(client: Any) -> None:
    one = {"type": "davenport", "axes": [[0, 0, 1]], "angles": [math.pi / 2], "intrinsic": True}
    two = {
        "type": "davenport",
        "axes": [[0, 0, 1], [1, 0, 0]],
        "angles": [math.pi / 2, math.pi / 2],
        "intrinsic": True,
    }
    out = _ok(
        client,
        {"rotations": [one, two, one], "output": {"include": ["quaternion"]}},
        "/v1/rotations/compose",
    )
    expected = Rotation.from_rotvec([0, 0, math.pi / 2])
    expected = expected * Rotation.from_euler("ZX", [math.pi / 2, math.pi / 2]) * expected
    assert geodesic_angle(out["quaternion"]["wxyz"], expected.as_quat(scalar_first=True)) < 1e-15


def test_without_output_davenport_it_is_about_z_y_x_intrinsic(client: Any) -> None:
    turn = {"type": "euler", "sequence": "zyx", "angles": [10, 20, 30], "intrinsic": True}
    turn["degrees"] = True
    body = {"rotation": turn, "output": {"include": ["davenport", "euler"], "degrees": True}}
    out = _ok(client, body)
    assert out["davenport"]["axes"] == ZYX and out["davenport"]["intrinsic"] is True
    assert out["davenport"]["angles"] == out["euler"]["angles"]


def test_empty_batches_answer_empty_arrays(client: Any) -> None:
    rotation = {"type": "davenport", "axes": [], "angles": [], "intrinsic": True}
    out = _ok(client, {"rotation": rotation, "output": {"davenport": {"axes": ZYX}}})
    assert out["davenport"] == {"axes": ZYX, "intrinsic": True, "angles": [], "gimbal_lock": []}
    rotation["axes"] = ZYX
    assert _ok(client, {"rotation": rotation})["quaternion"] == {"wxyz": []}


@pytest.mark.parametrize(
    ("rotation", "pointer", "words"),
    [
        ({"axes": [[1, 0, 0], [1, 1, 0]], "angles": [1, 2]}, "/rotation/axes", "axes 0 and 1"),
        ({"axes": [[1, 0, 0], [0, 0, 0]], "angles": [1, 2]}, "/rotation/axes/1", "axis 1"),
        (
            {"axes": [[[1, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]], "angles": [1, 2]},
            "/rotation/axes/1",
            "axes 0 and 1",
        ),
        ({"axes": [[1, 0, 0]] * 4, "angles": [1, 2, 3, 4]}, "/rotation/axes", "1 to 3 axes"),
        ({"axes": [[1, 0, 0], [0, 1, 0]], "angles": [1, 2, 3]}, "/rotation/angles", "2 angles"),
        ({"axes": [[1, 0]], "angles": [1]}, "/rotation/axes", "1 to 3 axes [[x, y, z], ...]"),
    ],
)
def test_bad_rotations_are_named(
    client: Any, rotation: dict[str, Any], pointer: str, words: str
) -> None:
    error = _error(client, {"rotation": {"type": "davenport", "intrinsic": True, **rotation}})
    assert error["pointer"] == pointer and words in error["detail"], error


@pytest.mark.parametrize(
    ("output", "pointer", "words"),
    [
        ({"davenport": {"axes": [[1, 0, 0], [0, 1, 0]]}}, "/output/davenport/axes", ""),
        ({"davenport": {"axes": [[1, 0, 0], [0, 1, 0], [0.5, 1, 0]]}}, "/output/davenport/axes",
         "axes 1 and 2"),
        ({"davenport": {"axes": [[1, 0, 0], [0, 0, 0], [0, 0, 1]]}}, "/output/davenport/axes/1",
         "axis 1"),
    ],
)  # fmt: skip
def test_bad_output_axes_are_named(
    client: Any, output: dict[str, Any], pointer: str, words: str
) -> None:
    body = {"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}, "output": output}
    error = _error(client, body)
    assert error["pointer"].startswith(pointer) and words in error["detail"], error
