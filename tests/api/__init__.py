"""HTTP-layer tests: the wire contract (/work/shared/API-CONTRACT.md) through the real app.

Helpers shared by the modules of this package live here. They are written
independently of ``service`` (scipy is the oracle for rotations, hand math for
quaternion algebra), so a wrong convention in the service cannot hide behind them.
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Iterable
from typing import Any

import httpx
import numpy as np
from fastapi.testclient import TestClient
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

JSON = "application/json"
PROBLEM = "application/problem+json"

ROTATION_ENDPOINTS = ["convert", "compose", "inverse", "power", "apply"]
QUATERNION_ENDPOINTS = ["multiply", "add", "conjugate", "inverse", "exp", "log", "norm", "power"]


# --- responses ------------------------------------------------------------------------


def _no_constant(name: str) -> Any:
    raise AssertionError(f"response body holds the non-JSON constant {name}")


def strict_json(text: str | bytes) -> Any:
    """``json.loads`` that fails on NaN, Infinity and -Infinity."""
    return json.loads(text, parse_constant=_no_constant)


def check_response(response: httpx.Response) -> None:
    """What holds for every answer to client input: no 5xx, JSON, never NaN or Infinity."""
    request = response.request
    where = f"{request.method} {request.url.path}"
    assert response.status_code < 500, f"{where} -> {response.status_code}: {response.text}"
    media = response.headers.get("content-type", "")
    assert media.split(";")[0].strip() in (JSON, PROBLEM), f"{where}: content-type {media!r}"
    strict_json(response.content)
    for token in (b"NaN", b"Infinity"):
        # Problem details may name the literals in prose, results never.
        if media.startswith(JSON):
            assert token not in response.content, f"{where}: {token!r} in {response.text}"


class CheckedClient(TestClient):
    """A TestClient that checks :func:`check_response` on every response."""

    def request(self, *args: Any, **kwargs: Any) -> httpx.Response:  # type: ignore[override]
        response = super().request(*args, **kwargs)
        check_response(response)
        return response


def ok(response: httpx.Response) -> Any:
    """The JSON body of a 200 answer."""
    assert response.status_code == 200, f"{response.status_code}: {response.text}"
    assert response.headers["content-type"].split(";")[0] == JSON
    return strict_json(response.content)


# --- problems --------------------------------------------------------------------------


def _unescape(token: str) -> str:
    assert "~" not in token.replace("~0", "").replace("~1", ""), f"bad escape in {token!r}"
    return token.replace("~1", "/").replace("~0", "~")


def resolves(pointer: str, document: Any) -> bool:
    """Whether an RFC 6901 pointer names a place in ``document``.

    The last token may name a member missing from an object (that is how a
    missing required field is pointed at) or, likewise, a missing item of a
    too-short array (an index at or past its end).
    """
    if pointer == "":
        return True
    if not pointer.startswith("/"):
        return False
    tokens = [_unescape(t) for t in pointer[1:].split("/")]
    node = document
    for position, token in enumerate(tokens):
        last = position == len(tokens) - 1
        if isinstance(node, dict):
            if token in node:
                node = node[token]
                continue
            return last
        if isinstance(node, list):
            if token.isdigit() and (token == "0" or not token.startswith("0")):
                index = int(token)
                if index < len(node):
                    node = node[index]
                    continue
                return last
            return False
        return False
    return True


def problem(response: httpx.Response, status: int, request: Any = None) -> dict[str, Any]:
    """The RFC 9457 body of an error answer, checked against the contract.

    ``request`` (the JSON document sent, when there is one) is used to check
    that every pointer of a 422 points into it.
    """
    assert response.status_code == status, (
        f"expected {status}, got {response.status_code}: {response.text}"
    )
    assert response.headers["content-type"].split(";")[0].strip() == PROBLEM
    body = strict_json(response.content)
    assert isinstance(body, dict)
    assert body["status"] == status
    for key in ("type", "title", "detail"):
        assert isinstance(body.get(key), str), f"{key} missing in {body}"
        assert body[key], f"{key} empty in {body}"
    if status == 422:
        errors = body.get("errors")
        assert isinstance(errors, list), body
        assert errors, body
        for item in errors:
            assert isinstance(item["pointer"], str)
            assert isinstance(item["detail"], str)
            assert item["detail"]
            if request is not None:
                assert resolves(item["pointer"], request), (
                    f"pointer {item['pointer']!r} is not in the request {request}"
                )
    return body


def pointers(body: dict[str, Any]) -> list[str]:
    return [item["pointer"] for item in body.get("errors", [])]


# --- rotations ---------------------------------------------------------------------------


def scipy_rotation(wxyz: ArrayLike) -> Rotation:
    return Rotation.from_quat(np.asarray(wxyz, dtype=np.float64), scalar_first=True)


def quaternion_out(result: dict[str, Any]) -> np.ndarray:
    """The ``[w, x, y, z]`` of a rotation result, whichever order it was written in."""
    q = result["quaternion"]
    assert len(q) == 1, q
    if "wxyz" in q:
        return np.asarray(q["wxyz"], dtype=np.float64)
    xyzw = np.asarray(q["xyzw"], dtype=np.float64)
    return np.roll(xyzw, 1, axis=-1)


def geodesic(a: Rotation, b: Rotation) -> float:
    """Largest angle of the rotations taking a to b (0 for the same rotation)."""
    return float(np.max((a.inv() * b).magnitude()))


def assert_same_rotation(wxyz: ArrayLike, expected: Rotation, tol: float = 1e-12) -> None:
    q = np.asarray(wxyz, dtype=np.float64)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, rtol=0, atol=1e-14)
    angle = geodesic(scipy_rotation(q), expected)
    assert angle <= tol, f"rotation off by {angle:.3g} rad: got {q}, expected {expected.as_quat()}"


def assert_canonical(wxyz: ArrayLike) -> None:
    q = np.asarray(wxyz, dtype=np.float64).reshape(-1, 4)
    for w, x, y, z in q:
        leading = next((c for c in (x, y, z) if c != 0), 0.0)
        assert w > 0 or (w == 0 and leading > 0), f"not canonical: {[w, x, y, z]}"


def scipy_euler(sequence: str, intrinsic: bool) -> str:
    return sequence.upper() if intrinsic else sequence.lower()


def random_quaternions(seed: int, n: int) -> np.ndarray:
    """``n`` unnormalised ``[w, x, y, z]`` quaternions, uniformly oriented."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    return q * rng.uniform(0.5, 3.0, size=(n, 1))


def as_list(value: ArrayLike) -> Any:
    return np.asarray(value, dtype=np.float64).tolist()


def angle_range_ok(angles: Iterable[float], sequence: str) -> bool:
    """The contract's output ranges of 3-letter Euler angles."""
    first, middle, third = angles
    outer = all(-math.pi < a <= math.pi for a in (first, third))
    if sequence[0] == sequence[2]:
        return outer and 0 <= middle <= math.pi
    return outer and -math.pi / 2 <= middle <= math.pi / 2


# --- one operation of /v1/rotations -----------------------------------------------------


def post_operation(client: Any, operation: str, body: dict[str, Any]) -> httpx.Response:
    """POST ``body`` as JSON to /v1/rotations/``operation``."""
    response: httpx.Response = client.post(f"/v1/rotations/{operation}", json=body)
    return response


def operation_answer(client: Any, operation: str, body: dict[str, Any]) -> Any:
    """The JSON answer of /v1/rotations/``operation``, which must be 200."""
    return ok(post_operation(client, operation, body))


def operation_error(client: Any, operation: str, body: dict[str, Any]) -> dict[str, Any]:
    """The first error of a 422 from /v1/rotations/``operation``, checked as a problem."""
    found = problem(post_operation(client, operation, body), 422, body)
    return dict(found["errors"][0])


def npy_bytes(array: np.ndarray) -> bytes:
    """``array`` as the bytes of a .npy file."""
    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()
