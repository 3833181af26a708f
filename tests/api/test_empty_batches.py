"""Contract v1.1: an empty batch (N = 0, ``[]`` where an item array is expected) is valid
and answers N = 0 arrays, through every endpoint and every representation; the lists
``rotations``, ``factors`` and ``terms`` still need an item (tests/api/test_errors.py)."""

from __future__ import annotations

from typing import Any

import pytest

from tests.api import ok

EMPTY_ROTATIONS = {
    "wxyz": {"type": "quaternion", "wxyz": []},
    "xyzw": {"type": "quaternion", "xyzw": []},
    "matrix": {"type": "matrix", "matrix": []},
    "euler": {"type": "euler", "sequence": "zyx", "angles": [], "intrinsic": True},
    "euler, degrees": {
        "type": "euler", "sequence": "XZ", "angles": [], "intrinsic": False, "degrees": True
    },
    "axis-angle, both": {"type": "axis_angle", "axis": [], "angle": []},
    "axis-angle, angles": {"type": "axis_angle", "axis": [0, 0, 1], "angle": []},
    "axis-angle, axes": {"type": "axis_angle", "axis": [], "angle": 1.0},
    "rotation vector": {"type": "rotation_vector", "vector": []},
}  # fmt: skip
EVERY_OUTPUT = {
    "include": ["quaternion", "matrix", "axis_angle", "rotation_vector", "euler"],
    "quaternion_order": "xyzw",
}
EMPTY_RESULT = {
    "quaternion": {"xyzw": []},
    "matrix": [],
    "axis_angle": {"axis": [], "angle": []},
    "rotation_vector": [],
    "euler": {"sequence": "zyx", "intrinsic": True, "angles": [], "gimbal_lock": []},
    "degrees": False,
}


@pytest.mark.parametrize("rotation", EMPTY_ROTATIONS.values(), ids=EMPTY_ROTATIONS.keys())
@pytest.mark.parametrize("operation", ["convert", "inverse", "power"])
def test_every_representation_and_operation(
    client: Any, rotation: dict[str, Any], operation: str
) -> None:
    body: dict[str, Any] = {"rotation": rotation, "output": EVERY_OUTPUT}
    if operation == "power":
        body["exponent"] = 0.5
    answer = ok(client.post(f"/v1/rotations/{operation}", json=body))
    assert answer == {"rotation": EMPTY_RESULT}


@pytest.mark.parametrize("rotation", EMPTY_ROTATIONS.values(), ids=EMPTY_ROTATIONS.keys())
def test_apply(client: Any, rotation: dict[str, Any]) -> None:
    body = {"rotation": rotation, "vectors": [1, 2, 3]}
    assert ok(client.post("/v1/rotations/apply", json=body)) == {"vectors": []}


def test_apply_no_vectors(client: Any) -> None:
    body = {"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 1}, "vectors": []}
    assert ok(client.post("/v1/rotations/apply", json=body)) == {"vectors": []}


def test_an_empty_batch_does_not_broadcast_against_another_size(client: Any) -> None:
    body = {"rotation": {"type": "quaternion", "wxyz": []}, "vectors": [[1, 0, 0], [0, 1, 0]]}
    response = client.post("/v1/rotations/apply", json=body)
    assert response.status_code == 422
    assert response.json()["errors"][0]["pointer"] == "/vectors"


def test_compose_with_an_empty_batched_factor(client: Any) -> None:
    body = {
        "rotations": [
            {"type": "axis_angle", "axis": [0, 0, 1], "angle": 1},
            {"type": "rotation_vector", "vector": []},
            {"type": "matrix", "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
        ],
        "output": {"include": ["quaternion", "euler"], "euler": {"sequence": "zxz"}},
    }
    answer = ok(client.post("/v1/rotations/compose", json=body))["rotation"]
    assert answer == {
        "quaternion": {"wxyz": []},
        "euler": {"sequence": "zxz", "intrinsic": True, "angles": [], "gimbal_lock": []},
        "degrees": False,
    }


@pytest.mark.parametrize("order", ["wxyz", "xyzw"])
@pytest.mark.parametrize("operation", ["conjugate", "inverse", "exp", "log"])
def test_quaternion_algebra(client: Any, operation: str, order: str) -> None:
    body = {"quaternion": {order: []}, "order": order}
    answer = ok(client.post(f"/v1/quaternions/{operation}", json=body))
    assert answer == {"quaternion": {order: []}}


def test_norm_power_and_lists(client: Any) -> None:
    empty = {"wxyz": []}
    assert ok(client.post("/v1/quaternions/norm", json={"quaternion": empty})) == {"norm": []}
    answer = ok(client.post("/v1/quaternions/power", json={"quaternion": empty, "exponent": -1}))
    assert answer == {"quaternion": {"wxyz": []}}
    one = {"wxyz": [1, 2, 3, 4]}
    for operation, key in (("multiply", "factors"), ("add", "terms")):
        answer = ok(client.post(f"/v1/quaternions/{operation}", json={key: [one, empty, one]}))
        assert answer == {"quaternion": {"wxyz": []}}
