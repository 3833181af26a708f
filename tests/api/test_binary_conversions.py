"""Conversions (convert, inverse, power) take a batch of rotations as a .npy body and
answer one representation as .npy: the same numbers as the JSON exchange."""

from __future__ import annotations

import io
import json
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from service.api.rotations import LAZY_ROWS
from service.app import create_app
from service.runtime.settings import Settings

NPY = "application/x-npy"


@pytest.fixture(scope="module")
def app_client() -> TestClient:
    return TestClient(create_app(Settings()))


def npy_bytes(array: np.ndarray) -> bytes:
    stream = io.BytesIO()
    np.save(stream, array)
    return stream.getvalue()


def post(
    client: TestClient,
    path: str,
    array: np.ndarray,
    fields: dict[str, Any],
    *,
    body: str | None = None,
    accept: str | None = NPY,
) -> Any:
    headers = {"content-type": NPY, "rotation-request": json.dumps(fields)}
    if body is not None:
        headers["rotation-body"] = body
    if accept is not None:
        headers["accept"] = accept
    return client.post(path, content=npy_bytes(array), headers=headers)


def answer(response: Any) -> np.ndarray:
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == NPY
    array: np.ndarray = np.load(io.BytesIO(response.content), allow_pickle=False)
    return array


def as_json(client: TestClient, path: str, body: dict[str, Any]) -> Any:
    response = client.post(path, json=body)
    assert response.status_code == 200, response.text
    return response.json()["rotation"]


RNG = np.random.default_rng(2)
QUATERNIONS = RNG.normal(size=(50, 4))


@pytest.mark.parametrize(
    ("kind", "key"), [("quaternion", None), ("matrix", None), ("rotation_vector", None)]
)
def test_quaternions_in_each_array_representation_out(
    app_client: TestClient, kind: str, key: str | None
) -> None:
    output = {"include": [kind], "quaternion_order": "xyzw", "degrees": True}
    header = {"rotation": {"type": "quaternion"}, "output": output}
    got = answer(post(app_client, "/v1/rotations/convert", QUATERNIONS, header))
    rotation = {"type": "quaternion", "wxyz": QUATERNIONS.tolist()}
    expected = as_json(app_client, "/v1/rotations/convert", {**header, "rotation": rotation})
    reference = expected[kind]["xyzw"] if kind == "quaternion" else expected[kind]
    assert got.tobytes() == np.asarray(reference, dtype=np.float64).tobytes()


def test_the_body_may_stand_for_another_member(app_client: TestClient) -> None:
    xyzw = np.roll(QUATERNIONS, -1, axis=1)
    fields = {"rotation": {"type": "quaternion"}, "output": {"include": ["quaternion"]}}
    got = answer(post(app_client, "/v1/rotations/convert", xyzw, fields, body="/rotation/xyzw"))
    default = answer(post(app_client, "/v1/rotations/convert", QUATERNIONS, fields))
    assert got.tobytes() == default.tobytes()


def test_matrices_and_euler_angles_in(app_client: TestClient) -> None:
    to_matrix = {"rotation": {"type": "quaternion"}, "output": {"include": ["matrix"]}}
    matrices = answer(post(app_client, "/v1/rotations/convert", QUATERNIONS, to_matrix))
    to_quaternion = {"rotation": {"type": "matrix"}, "output": {"include": ["quaternion"]}}
    back = answer(post(app_client, "/v1/rotations/convert", matrices, to_quaternion))
    unit = QUATERNIONS / np.linalg.norm(QUATERNIONS, axis=1, keepdims=True)
    unit *= np.where(unit[:, :1] < 0, -1, 1)
    np.testing.assert_allclose(back, unit, rtol=0, atol=4e-16)
    angles = RNG.uniform(-3, 3, size=(20, 3))
    rotation = {"type": "euler", "sequence": "zyx", "intrinsic": True}
    output = {"include": ["matrix"]}
    got = answer(
        post(app_client, "/v1/rotations/convert", angles, {"rotation": rotation, "output": output})
    )
    with_angles = {"rotation": {**rotation, "angles": angles.tolist()}, "output": output}
    expected = as_json(app_client, "/v1/rotations/convert", with_angles)
    assert got.tobytes() == np.asarray(expected["matrix"]).tobytes()


@pytest.mark.parametrize("path", ["/v1/rotations/inverse", "/v1/rotations/power"])
def test_inverse_and_power(app_client: TestClient, path: str) -> None:
    fields: dict[str, Any] = {
        "rotation": {"type": "quaternion"},
        "output": {"include": ["rotation_vector"]},
    }
    if path.endswith("power"):
        fields["exponent"] = 0.25
    got = answer(post(app_client, path, QUATERNIONS, fields))
    rotation = {"type": "quaternion", "wxyz": QUATERNIONS.tolist()}
    expected = as_json(app_client, path, {**fields, "rotation": rotation})
    assert got.tobytes() == np.asarray(expected["rotation_vector"]).tobytes()


def test_a_npy_body_may_get_a_json_answer(app_client: TestClient) -> None:
    fields = {"rotation": {"type": "quaternion"}, "output": {"include": ["axis_angle", "euler"]}}
    response = post(app_client, "/v1/rotations/convert", QUATERNIONS, fields, accept=None)
    assert response.status_code == 200 and response.headers["vary"] == "Accept"
    rotation = {"type": "quaternion", "wxyz": QUATERNIONS.tolist()}
    assert response.json()["rotation"] == as_json(
        app_client, "/v1/rotations/convert", {**fields, "rotation": rotation}
    )


def test_a_large_batch_as_npy_both_ways(app_client: TestClient) -> None:
    quaternions = RNG.normal(size=(LAZY_ROWS + 7, 4))
    fields = {"rotation": {"type": "quaternion"}, "output": {"include": ["matrix"]}}
    got = answer(post(app_client, "/v1/rotations/convert", quaternions, fields))
    assert got.shape == (LAZY_ROWS + 7, 3, 3)
    first = answer(post(app_client, "/v1/rotations/convert", quaternions[:5], fields))
    np.testing.assert_array_equal(got[:5], first)


@pytest.mark.parametrize(
    "output",
    [
        {},
        {"include": ["axis_angle"]},
        {"include": ["euler"]},
        {"include": ["quaternion", "matrix"]},
    ],
)
def test_an_answer_that_is_not_one_array_is_406(app_client: TestClient, output: Any) -> None:
    response = post(app_client, "/v1/rotations/convert", QUATERNIONS,
                    {"rotation": {"type": "quaternion"}, "output": output})  # fmt: skip
    assert response.status_code == 406, response.text
    assert response.headers["content-type"] == "application/problem+json"
    assert "one array" in response.json()["detail"]


@pytest.mark.parametrize(
    ("array", "fields", "body", "pointer"),
    [
        (QUATERNIONS, {"rotation": {}}, None, "/rotation/type"),
        (QUATERNIONS, {}, None, "/rotation/type"),
        (QUATERNIONS, {"rotation": {"type": "quaternion"}}, "/rotation/nothing", ""),
        (QUATERNIONS, {"rotation": {"type": "quaternion"}}, "vectors", ""),
        (RNG.normal(size=(5, 5)), {"rotation": {"type": "quaternion"}}, None, "/rotation/wxyz"),
        (np.zeros((3, 4)), {"rotation": {"type": "quaternion"}}, None, "/rotation/wxyz/0"),
        (RNG.normal(size=(5, 3, 3)), {"rotation": {"type": "quaternion"}}, None, "/rotation/wxyz"),
        (QUATERNIONS, {"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}}, None,
         "/rotation/wxyz"),
        (QUATERNIONS, {"rotation": {"type": "matrix"}}, None, "/rotation/matrix"),
    ],
    ids=["no type", "no rotation", "no such member", "not a pointer", "N×5", "zero norm",
         "matrices as quaternions", "member also in the header", "quaternions as matrices"],
)  # fmt: skip
def test_errors_point_into_the_request(
    app_client: TestClient, array: np.ndarray, fields: Any, body: str | None, pointer: str
) -> None:
    response = post(app_client, "/v1/rotations/convert", array, fields, body=body)
    assert response.status_code == 422, response.text
    assert response.headers["content-type"] == "application/problem+json"
    assert [error["pointer"] for error in response.json()["errors"]][:1] == [pointer]


def test_a_nan_is_422_at_its_place(app_client: TestClient) -> None:
    bad = QUATERNIONS.copy()
    bad[3, 2] = np.nan
    response = post(app_client, "/v1/rotations/convert", bad, {"rotation": {"type": "quaternion"}})
    assert response.status_code == 422
    assert response.json()["errors"][0]["pointer"] == "/rotation/wxyz/3/2"
    angles = np.zeros((4, 3))
    angles[1, 0] = np.inf
    rotation = {"type": "euler", "sequence": "zyx", "intrinsic": True}
    response = post(app_client, "/v1/rotations/convert", angles, {"rotation": rotation})
    assert response.status_code == 422
    assert response.json()["errors"][0]["pointer"] == "/rotation/angles/1/0"
