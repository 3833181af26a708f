"""413: list lengths over max_batch and bodies over max_body_bytes; the limit itself is allowed."""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterator
from typing import Any

import pytest

from service.app import create_app
from service.runtime.settings import Settings
from tests.api import CheckedClient, ok, problem
from tests.api.conftest import (
    DEFAULT_MAX_BATCH,
    DEFAULT_MAX_BODY_BYTES,
    SMALL_MAX_BATCH,
    SMALL_MAX_BODY_BYTES,
    MakeClient,
)

Q1 = [1.0, 0.0, 0.0, 0.0]
I3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
ROT = {"type": "quaternion", "wxyz": Q1}
QV = {"wxyz": [1.0, 2.0, 3.0, 4.0]}

Builder = Callable[[int], tuple[str, dict[str, Any]]]


def _unary_batch(operation: str) -> Builder:
    def build(n: int) -> tuple[str, dict[str, Any]]:
        body: dict[str, Any] = {"quaternion": {"wxyz": [[1, 2, 3, 4]] * n}}
        if operation == "power":
            body["exponent"] = 2
        return f"/v1/quaternions/{operation}", body

    return build


#: For each kind of list in a request: a body holding a list of length n.
LISTS: dict[str, Builder] = {
    "wxyz N": lambda n: ("/v1/rotations/convert",
                         {"rotation": {"type": "quaternion", "wxyz": [Q1] * n}}),
    "xyzw N": lambda n: ("/v1/rotations/inverse",
                         {"rotation": {"type": "quaternion", "xyzw": [[0, 0, 0, 1]] * n}}),
    "matrix N": lambda n: ("/v1/rotations/convert",
                           {"rotation": {"type": "matrix", "matrix": [I3] * n}}),
    "euler angles N": lambda n: ("/v1/rotations/convert",
                                 {"rotation": {"type": "euler", "sequence": "zyx",
                                               "angles": [[0.1, 0.2, 0.3]] * n,
                                               "intrinsic": True}}),
    "euler 1-letter N": lambda n: ("/v1/rotations/power",
                                   {"rotation": {"type": "euler", "sequence": "x",
                                                 "angles": [[0.1]] * n, "intrinsic": False},
                                    "exponent": 2}),
    "axis N": lambda n: ("/v1/rotations/convert",
                         {"rotation": {"type": "axis_angle", "axis": [[0, 0, 1]] * n,
                                       "angle": 0.5}}),
    "angle N": lambda n: ("/v1/rotations/convert",
                          {"rotation": {"type": "axis_angle", "axis": [0, 0, 1],
                                        "angle": [0.5] * n}}),
    "vector N": lambda n: ("/v1/rotations/convert",
                           {"rotation": {"type": "rotation_vector", "vector": [[0, 0, 1]] * n}}),
    "rotations": lambda n: ("/v1/rotations/compose", {"rotations": [ROT] * n}),
    "rotations, mixed kinds": lambda n: ("/v1/rotations/compose", {"rotations": [
        ROT if i % 2 else {"type": "rotation_vector", "vector": [0, 0, 0.1]} for i in range(n)]}),
    "batch inside rotations": lambda n: ("/v1/rotations/compose",
                                         {"rotations": [ROT, {"type": "quaternion",
                                                              "wxyz": [Q1] * n}]}),
    "apply vectors N": lambda n: ("/v1/rotations/apply",
                                  {"rotation": ROT, "vectors": [[1, 2, 3]] * n}),
    "apply rotation N": lambda n: ("/v1/rotations/apply",
                                   {"rotation": {"type": "quaternion", "wxyz": [Q1] * n},
                                    "vectors": [1, 2, 3]}),
    "factors": lambda n: ("/v1/quaternions/multiply", {"factors": [QV] * n}),
    "batch inside factors": lambda n: ("/v1/quaternions/multiply",
                                       {"factors": [QV, {"wxyz": [[1, 2, 3, 4]] * n}]}),
    "terms": lambda n: ("/v1/quaternions/add", {"terms": [{"xyzw": [1, 2, 3, 4]}] * n}),
    "batch inside terms": lambda n: ("/v1/quaternions/add",
                                     {"terms": [{"wxyz": [QV["wxyz"]] * n}]}),
    **{f"quaternion N ({op})": _unary_batch(op)
       for op in ("conjugate", "inverse", "exp", "log", "norm", "power")},
}  # fmt: skip


@pytest.mark.parametrize("kind", sorted(LISTS))
def test_list_at_max_batch_allowed_one_more_is_413(small_client: Any, kind: str) -> None:
    path, body = LISTS[kind](SMALL_MAX_BATCH)
    ok(small_client.post(path, json=body))
    path, body = LISTS[kind](SMALL_MAX_BATCH + 1)
    problem(small_client.post(path, json=body), 413)


@pytest.mark.parametrize("kind", sorted(LISTS))
def test_far_over_max_batch_is_413(small_client: Any, kind: str) -> None:
    path, body = LISTS[kind](50)
    problem(small_client.post(path, json=body), 413)


def test_each_list_is_bounded_separately(small_client: Any) -> None:
    n = SMALL_MAX_BATCH
    batch = {"type": "quaternion", "wxyz": [Q1] * n}
    ok(small_client.post("/v1/rotations/compose", json={"rotations": [batch] * n}))
    ok(small_client.post("/v1/quaternions/multiply", json={"factors": [{"wxyz": [Q1] * n}] * n}))
    ok(small_client.post("/v1/quaternions/add", json={"terms": [{"wxyz": [Q1] * n}] * n}))
    body = {"rotation": {"type": "axis_angle", "axis": [[0, 0, 1]] * n, "angle": [0.1] * n},
            "output": {"include": ["quaternion", "matrix", "axis_angle"]}}  # fmt: skip
    ok(small_client.post("/v1/rotations/convert", json=body))
    body = {"rotation": batch, "vectors": [[1, 2, 3]] * n}
    ok(small_client.post("/v1/rotations/apply", json=body))


@pytest.mark.parametrize(
    ("path", "body"),
    [
        ("/v1/rotations/convert", {"rotation": ROT}),
        ("/v1/rotations/convert", {"rotation": {"type": "matrix", "matrix": I3}}),
        ("/v1/rotations/convert", {"rotation": {"type": "euler", "sequence": "zyx",
                                                "angles": [0.1, 0.2, 0.3], "intrinsic": True}}),
        ("/v1/rotations/convert", {"rotation": ROT, "output": {"euler": {"sequence": "zxz"}}}),
        ("/v1/rotations/apply", {"rotation": {"type": "axis_angle", "axis": [0, 0, 1],
                                              "angle": 1}, "vectors": [1, 2, 3]}),
        ("/v1/rotations/compose", {"rotations": [ROT]}),
        ("/v1/quaternions/multiply", {"factors": [QV]}),
        ("/v1/quaternions/norm", {"quaternion": {"wxyz": [[1, 2, 3, 4]]}}),
    ],
)  # fmt: skip
def test_fixed_size_arrays_are_not_batches(
    make_client: MakeClient, path: str, body: dict[str, Any]
) -> None:
    """With max_batch = 1, 4-, 3- and 3×3-item arrays and single items are still fine."""
    ok(make_client(max_batch=1).post(path, json=body))


@pytest.mark.parametrize(
    ("path", "body"),
    [
        ("/v1/rotations/convert", {"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0, 0]}}),
        ("/v1/rotations/convert", {"rotation": {"type": "quaternion", "wxyz": [1] * 50}}),
        ("/v1/rotations/convert",
         {"rotation": {"type": "matrix", "matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]}}),
        ("/v1/rotations/convert", {"rotation": {"type": "matrix", "matrix": [[1, 0, 0]] * 4}}),
        ("/v1/rotations/convert", {"rotation": {"type": "euler", "sequence": "zyx",
                                                "angles": [0.1] * 5, "intrinsic": True}}),
        ("/v1/rotations/apply", {"rotation": ROT, "vectors": [1, 2, 3, 4, 5]}),
        ("/v1/quaternions/exp", {"quaternion": {"wxyz": [1] * 10}}),
    ],
)  # fmt: skip
def test_wrong_fixed_size_is_422_whatever_the_limit(
    make_client: MakeClient, path: str, body: dict[str, Any]
) -> None:
    problem(make_client(max_batch=2).post(path, json=body), 422, body)


# --- body size -----------------------------------------------------------------------------------


def _padded(body: dict[str, Any], size: int) -> bytes:
    """``body`` as JSON followed by whitespace, exactly ``size`` bytes."""
    raw = json.dumps(body).encode()
    assert len(raw) <= size
    return raw + b" " * (size - len(raw))


def _chunks(data: bytes, size: int = 512) -> Iterator[bytes]:
    for start in range(0, len(data), size):
        yield data[start : start + size]


BODY_PATHS = {
    "/v1/rotations/convert": {"rotation": ROT},
    "/v1/rotations/apply": {"rotation": ROT, "vectors": [1, 2, 3]},
    "/v1/quaternions/multiply": {"factors": [QV, QV]},
    "/v1/quaternions/norm": {"quaternion": QV},
}
HEADERS = {"content-type": "application/json"}


@pytest.mark.parametrize("path", sorted(BODY_PATHS))
def test_body_at_limit_allowed_one_more_byte_is_413(small_client: Any, path: str) -> None:
    body = BODY_PATHS[path]
    response = small_client.post(path, content=_padded(body, SMALL_MAX_BODY_BYTES), headers=HEADERS)
    assert response.request.headers["content-length"] == str(SMALL_MAX_BODY_BYTES)
    ok(response)
    response = small_client.post(
        path, content=_padded(body, SMALL_MAX_BODY_BYTES + 1), headers=HEADERS
    )
    problem(response, 413)


@pytest.mark.parametrize("path", sorted(BODY_PATHS))
@pytest.mark.parametrize("chunk", [1, 100, 4096, 10_000])
def test_chunked_body_without_content_length(small_client: Any, path: str, chunk: int) -> None:
    body = BODY_PATHS[path]
    at_limit = _padded(body, SMALL_MAX_BODY_BYTES)
    response = small_client.post(path, content=_chunks(at_limit, chunk), headers=HEADERS)
    assert "content-length" not in response.request.headers
    ok(response)
    over = _padded(body, SMALL_MAX_BODY_BYTES + 1)
    response = small_client.post(path, content=_chunks(over, chunk), headers=HEADERS)
    assert "content-length" not in response.request.headers
    problem(response, 413)


def test_far_over_body_limit_is_413(small_client: Any) -> None:
    big = _padded({"rotation": ROT}, 1_000_000)
    path = "/v1/rotations/convert"
    problem(small_client.post(path, content=big, headers=HEADERS), 413)
    problem(small_client.post(path, content=_chunks(big, 65536), headers=HEADERS), 413)
    # A big batch that is valid JSON, too.
    body = {"rotation": {"type": "quaternion", "wxyz": [Q1] * 1000}}
    problem(small_client.post(path, json=body), 413)


def test_body_over_limit_is_413_even_if_not_json(small_client: Any) -> None:
    junk = b"x" * (SMALL_MAX_BODY_BYTES + 1)
    problem(small_client.post("/v1/rotations/convert", content=junk, headers=HEADERS), 413)


def test_default_body_limit_is_64_mib(client: Any) -> None:
    """The limit itself (67,108,864 bytes) is allowed; one more byte is 413."""
    started = time.monotonic()
    body = {"quaternion": QV}
    ok(client.post("/v1/quaternions/norm", content=_padded(body, DEFAULT_MAX_BODY_BYTES),
                   headers=HEADERS))  # fmt: skip
    over = _padded(body, DEFAULT_MAX_BODY_BYTES + 1)
    problem(client.post("/v1/quaternions/norm", content=over, headers=HEADERS), 413)
    problem(client.post("/v1/quaternions/norm", content=_chunks(over, 1 << 20), headers=HEADERS),
            413)  # fmt: skip
    assert time.monotonic() - started < 30


# --- settings from the environment ---------------------------------------------------------------


def test_default_limits(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ROTATION_MAX_BATCH", raising=False)
    monkeypatch.delenv("ROTATION_MAX_BODY_BYTES", raising=False)
    settings = Settings()
    assert settings.max_batch == DEFAULT_MAX_BATCH == 1_000_000
    assert settings.max_body_bytes == DEFAULT_MAX_BODY_BYTES == 67_108_864


def test_limits_from_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROTATION_MAX_BATCH", "2")
    monkeypatch.setenv("ROTATION_MAX_BODY_BYTES", "300")
    client = CheckedClient(create_app(Settings()))
    path, body = LISTS["wxyz N"](2)
    ok(client.post(path, json=body))
    path, body = LISTS["wxyz N"](3)
    problem(client.post(path, json=body), 413)
    convert = {"rotation": ROT}
    ok(client.post("/v1/rotations/convert", content=_padded(convert, 300), headers=HEADERS))
    response = client.post("/v1/rotations/convert", content=_padded(convert, 301), headers=HEADERS)
    problem(response, 413)
