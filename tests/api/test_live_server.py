"""A real uvicorn process over real HTTP: a smoke test of the served contract."""

from __future__ import annotations

import json
import math
import socket
import time
from collections.abc import Iterator

import httpx
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tests.api import assert_canonical, assert_same_rotation, check_response, ok, problem
from tests.live_server import STACKS, running_server

#: Limits given to the server through its environment.
MAX_BATCH = 100
MAX_BODY_BYTES = 100_000
BODY_TIMEOUT = 1.0


@pytest.fixture(scope="module", params=sorted(STACKS))
def live(request: pytest.FixtureRequest) -> Iterator[httpx.Client]:
    """A live server on each HTTP stack (httptools + uvloop, h11 + asyncio): every test
    here, the HTTP edge cases among them, runs on both."""
    env = {
        "ROTATION_MAX_BATCH": str(MAX_BATCH),
        "ROTATION_MAX_BODY_BYTES": str(MAX_BODY_BYTES),
        "ROTATION_BODY_TIMEOUT": str(BODY_TIMEOUT),
    }
    with (
        running_server(env, stack=request.param) as base,
        httpx.Client(base_url=base, timeout=10.0) as client,
    ):
        yield client


def _read(response: httpx.Response) -> httpx.Response:
    response.read()
    check_response(response)
    return response


def test_health(live: httpx.Client) -> None:
    response = _read(live.get("/health"))
    assert ok(response) == {"status": "ok"}


def test_convert(live: httpx.Client) -> None:
    body = {
        "rotation": {"type": "euler", "sequence": "ZYX", "angles": [30, 20, 10],
                     "intrinsic": True, "degrees": True},
        "output": {"include": ["quaternion", "axis_angle", "euler"], "degrees": True},
    }  # fmt: skip
    result = ok(_read(live.post("/v1/rotations/convert", json=body)))["rotation"]
    expected = Rotation.from_euler("ZYX", [30, 20, 10], degrees=True)
    assert_canonical(result["quaternion"]["wxyz"])
    assert_same_rotation(result["quaternion"]["wxyz"], expected)
    np.testing.assert_allclose(result["euler"]["angles"], [30, 20, 10], rtol=0, atol=1e-11)
    assert result["euler"]["sequence"] == "zyx"
    assert result["axis_angle"]["angle"] == pytest.approx(math.degrees(expected.magnitude()))
    assert result["degrees"] is True


def test_compose_and_apply(live: httpx.Client) -> None:
    rz = {"type": "axis_angle", "axis": [0, 0, 1], "angle": math.pi / 2}
    rx = {"type": "rotation_vector", "vector": [math.pi / 2, 0, 0]}
    composed = ok(_read(live.post("/v1/rotations/compose", json={"rotations": [rz, rx]})))
    np.testing.assert_allclose(np.asarray(composed["rotation"]["matrix"])[:, 0], [0, 0, 1],
                               atol=1e-15)  # fmt: skip
    body = {"rotation": rz, "vectors": [[1, 0, 0], [0, 1, 0]], "convention": "passive"}
    vectors = ok(_read(live.post("/v1/rotations/apply", json=body)))["vectors"]
    np.testing.assert_allclose(vectors, [[0, -1, 0], [1, 0, 0]], rtol=0, atol=1e-15)


def test_quaternion_algebra(live: httpx.Client) -> None:
    body = {"factors": [{"wxyz": [0, 1, 0, 0]}, {"xyzw": [0, 1, 0, 0]}], "order": "xyzw"}
    assert ok(_read(live.post("/v1/quaternions/multiply", json=body))) == {
        "quaternion": {"xyzw": [0, 0, 1, 0]}
    }
    norm = ok(_read(live.post("/v1/quaternions/norm", json={"quaternion": {"wxyz": [1e200] * 4}})))
    assert norm == {"norm": pytest.approx(2e200, rel=1e-15)}


def test_errors(live: httpx.Client) -> None:
    headers = {"content-type": "application/json"}
    problem(_read(live.post("/v1/rotations/convert", content=b'{"rotation": ', headers=headers)),
            400)  # fmt: skip
    nan = b'{"quaternion": {"wxyz": [NaN, 0, 0, 0]}}'
    problem(_read(live.post("/v1/quaternions/norm", content=nan, headers=headers)), 400)
    problem(_read(live.post("/v1/rotations/convert", content=b"{}")), 415)
    body = {"rotation": {"type": "axis_angle", "axis": [0, 0, 1]}, "convension": "passive"}
    found = problem(_read(live.post("/v1/rotations/convert", json=body)), 422, body)
    assert {"/rotation/angle", "/convension"} <= {e["pointer"] for e in found["errors"]}
    zero = {"quaternion": {"wxyz": [0, 0, 0, 0]}}
    problem(_read(live.post("/v1/quaternions/log", json=zero)), 422, zero)


def test_limits_from_the_environment(live: httpx.Client) -> None:
    body = {"rotation": {"type": "quaternion", "wxyz": [[1, 0, 0, 0]] * MAX_BATCH}}
    ok(_read(live.post("/v1/rotations/convert", json=body)))
    body = {"rotation": {"type": "quaternion", "wxyz": [[1, 0, 0, 0]] * (MAX_BATCH + 1)}}
    problem(_read(live.post("/v1/rotations/convert", json=body)), 413)
    headers = {"content-type": "application/json"}
    raw = b'{"quaternion": {"wxyz": [1, 2, 3, 4]}}'
    at_limit = raw + b" " * (MAX_BODY_BYTES - len(raw))
    ok(_read(live.post("/v1/quaternions/norm", content=at_limit, headers=headers)))
    problem(_read(live.post("/v1/quaternions/norm", content=at_limit + b" ", headers=headers)),
            413)  # fmt: skip

    def chunked(data: bytes) -> Iterator[bytes]:
        for start in range(0, len(data), 8192):
            yield data[start : start + 8192]

    response = _read(live.post("/v1/quaternions/norm", content=chunked(at_limit), headers=headers))
    assert response.request.headers.get("transfer-encoding") == "chunked"
    ok(response)
    response = live.post("/v1/quaternions/norm", content=chunked(at_limit + b" "), headers=headers)
    problem(_read(response), 413)


CONVERT_HEAD = (
    b"POST /v1/rotations/convert HTTP/1.1\r\nHost: test\r\nContent-Type: application/json\r\n"
)
QUARTER_TURN = b'{"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 1.5}}'


def _exchange(port: int, parts: list[bytes], pause: float = 0.0) -> tuple[bytes, float]:
    """Send ``parts`` (``pause`` seconds apart), then read until the server closes."""
    with socket.create_connection(("127.0.0.1", port), timeout=20) as sock:
        start = time.monotonic()
        for index, part in enumerate(parts):
            if index:
                time.sleep(pause)
            sock.sendall(part)
        answer = b""
        while chunk := sock.recv(65536):
            answer += chunk
        return answer, time.monotonic() - start


def _port(live: httpx.Client) -> int:
    port = live.base_url.port
    assert port is not None
    return port


@pytest.mark.parametrize(
    "request_bytes",
    [
        # declares 100 bytes, sends 12
        CONVERT_HEAD + b"Content-Length: 100\r\n\r\n" + QUARTER_TURN[:12],
        # declares a body, sends none of it
        CONVERT_HEAD + b"Content-Length: 100\r\n\r\n",
        # chunked, one chunk, then nothing
        CONVERT_HEAD + b"Transfer-Encoding: chunked\r\n\r\n5\r\n" + QUARTER_TURN[:5] + b"\r\n",
    ],
    ids=["short-content-length", "no-body", "stalled-chunked"],
)
def test_a_body_that_stops_arriving_is_408_and_the_connection_closed(
    live: httpx.Client, request_bytes: bytes
) -> None:
    answer, _ = _exchange(_port(live), [request_bytes])  # returns only once the server closes
    head, _, body = answer.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 408 "), answer
    assert b"connection: close" in head.lower()
    assert b"content-type: application/problem+json" in head.lower()
    assert json.loads(body) == {
        "type": "about:blank",
        "title": "Request timeout",
        "status": 408,
        "detail": f"no part of the request body arrived for {BODY_TIMEOUT:g} s; "
        "the connection is closed",
    }
    assert live.get("/health").status_code == 200  # and the server keeps serving


def test_the_body_timeout_is_between_pieces_not_for_the_whole_body(live: httpx.Client) -> None:
    # Five pieces, each BODY_TIMEOUT / 2.5 after the last: the body takes 1.6 x the
    # timeout in all, yet never pauses for as long as the timeout.
    pieces = [QUARTER_TURN[i : i + 15] for i in range(0, len(QUARTER_TURN), 15)]
    head = CONVERT_HEAD + b"Content-Length: %d\r\nConnection: close\r\n\r\n" % len(QUARTER_TURN)
    answer, took = _exchange(_port(live), [head + pieces[0], *pieces[1:]], BODY_TIMEOUT / 2.5)
    assert answer.startswith(b"HTTP/1.1 200 "), answer
    assert took > BODY_TIMEOUT


@pytest.mark.parametrize(
    ("request_bytes", "status"),
    [
        # declares more than the limit: answered at once
        (CONVERT_HEAD + b"Content-Length: %d\r\n\r\n{" % (MAX_BODY_BYTES + 1), b"413"),
        # chunked, passes the limit while streaming
        (
            CONVERT_HEAD
            + b"Transfer-Encoding: chunked\r\n\r\n%x\r\n" % (MAX_BODY_BYTES + 1)
            + b" " * (MAX_BODY_BYTES + 1)
            + b"\r\n",
            b"413",
        ),
        # not JSON: answered before the body is read
        (
            b"POST /v1/rotations/convert HTTP/1.1\r\nHost: test\r\nContent-Type: text/plain\r\n"
            b"Content-Length: 1000\r\n\r\nx",
            b"415",
        ),
    ],
    ids=["413-declared", "413-streamed", "415"],
)
def test_an_answer_before_the_whole_body_closes_the_connection(
    live: httpx.Client, request_bytes: bytes, status: bytes
) -> None:
    # The rest of the body never comes: without Connection: close the server would
    # wait for it (each byte a trickling client sends would keep it waiting).
    answer, _ = _exchange(_port(live), [request_bytes])
    head = answer.partition(b"\r\n\r\n")[0].lower()
    assert head.startswith(b"http/1.1 " + status), answer[:300]
    assert b"connection: close" in head
