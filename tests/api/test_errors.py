"""Every error status (400, 415, 422; 413 is in test_limits) with its RFC 9457 body.

:func:`tests.api.problem` checks each answer: ``application/problem+json``,
``status`` equal to the HTTP status, ``type``/``title``/``detail`` present and,
on 422, a non-empty ``errors[]`` whose pointers are RFC 6901 pointers into the
request that was sent.
"""

from __future__ import annotations

import asyncio
import copy
import json
import warnings
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from service.app import create_app
from service.runtime.settings import Settings
from tests.api import QUATERNION_ENDPOINTS, ROTATION_ENDPOINTS, ok, pointers, problem, resolves

Q = {"type": "quaternion", "wxyz": [1, 0, 0, 0]}
QV = {"wxyz": [1, 2, 3, 4]}

#: A valid body for every endpoint.
BASE: dict[str, dict[str, Any]] = {
    "/v1/rotations/convert": {"rotation": Q},
    "/v1/rotations/compose": {"rotations": [Q, Q]},
    "/v1/rotations/inverse": {"rotation": Q},
    "/v1/rotations/power": {"rotation": Q, "exponent": 0.5},
    "/v1/rotations/apply": {"rotation": Q, "vectors": [1, 2, 3]},
    "/v1/quaternions/multiply": {"factors": [QV, QV]},
    "/v1/quaternions/add": {"terms": [QV, QV]},
    "/v1/quaternions/conjugate": {"quaternion": QV},
    "/v1/quaternions/inverse": {"quaternion": QV},
    "/v1/quaternions/exp": {"quaternion": QV},
    "/v1/quaternions/log": {"quaternion": QV},
    "/v1/quaternions/norm": {"quaternion": QV},
    "/v1/quaternions/power": {"quaternion": QV, "exponent": 0.5},
}
PATHS = sorted(BASE)
ALL_PATHS = [f"/v1/rotations/{e}" for e in ROTATION_ENDPOINTS] + [
    f"/v1/quaternions/{e}" for e in QUATERNION_ENDPOINTS
]
assert sorted(ALL_PATHS) == PATHS
#: Every optional top-level field of each endpoint, with a valid value.
OPTIONAL: dict[str, dict[str, Any]] = {
    "/v1/rotations/convert": {"output": {}, "convention": "active"},
    "/v1/rotations/compose": {"output": {}, "convention": "active", "intrinsic": False},
    "/v1/rotations/inverse": {"output": {}, "convention": "active"},
    "/v1/rotations/power": {"output": {}, "convention": "active"},
    "/v1/rotations/apply": {"convention": "active"},
    **{
        f"/v1/quaternions/{e}": {"order": "wxyz"}
        for e in ("multiply", "add", "conjugate", "inverse", "exp", "log", "power")
    },
    "/v1/quaternions/norm": {},
}


def send(client: Any, path: str, body: bytes, content_type: str | None = "application/json") -> Any:
    headers = {} if content_type is None else {"content-type": content_type}
    return client.post(path, content=body, headers=headers)


def expect_422(client: Any, path: str, body: Any) -> list[str]:
    """Send ``body``; it must be a 422 whose pointers point into it. Returns the pointers."""
    return pointers(problem(send(client, path, json.dumps(body).encode()), 422, body))


def with_field(body: dict[str, Any], pointer: str, value: Any) -> dict[str, Any]:
    """A deep copy of ``body`` with the member at ``pointer`` set (or added)."""
    body = copy.deepcopy(body)
    *parents, last = pointer.strip("/").split("/")
    node: Any = body
    for token in parents:
        node = node[int(token)] if isinstance(node, list) else node[token]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return body


def without(body: dict[str, Any], pointer: str) -> dict[str, Any]:
    body = copy.deepcopy(body)
    *parents, last = pointer.strip("/").split("/")
    node: Any = body
    for token in parents:
        node = node[int(token)] if isinstance(node, list) else node[token]
    del node[last]
    return body


@pytest.mark.parametrize("path", PATHS)
def test_base_bodies_are_valid(client: Any, path: str) -> None:
    ok(client.post(path, json=BASE[path]))
    ok(client.post(path, json={**BASE[path], **OPTIONAL[path]}))


# --- 400 -----------------------------------------------------------------------------------------

MALFORMED = [
    b"",
    b"not json",
    b'{"rotation": ',
    b'{"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]},}',
    b'{"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}} trailing',
    b"{'rotation': 1}",
    b'{"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0,]}}',
    b'{"quaternion": {"wxyz": [01, 0, 0, 0]}}',
    b'{"quaternion": {"wxyz": [1., 0, 0, 0]}}',
    b'{"quaternion": {"wxyz": [+1, 0, 0, 0]}}',
    b'{"quaternion": {"wxyz": [0x1, 0, 0, 0]}}',
    b'\xff\xfe{"quaternion": 1}',
    b'{"quaternion": "\xff"}',
]


@pytest.mark.parametrize("body", MALFORMED)
@pytest.mark.parametrize("path", ["/v1/rotations/convert", "/v1/quaternions/norm"])
def test_malformed_json_is_400(client: Any, path: str, body: bytes) -> None:
    problem(send(client, path, body), 400)


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "nan", "inf"])
@pytest.mark.parametrize(
    ("path", "template"),
    [
        ("/v1/rotations/convert", '{"rotation": {"type": "quaternion", "wxyz": [%s, 0, 0, 0]}}'),
        ("/v1/rotations/power", '{"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}, '
                                '"exponent": %s}'),
        ("/v1/rotations/apply", '{"rotation": {"type": "rotation_vector", "vector": [0, 0, 1]}, '
                                '"vectors": [[1, 2, 3], [1, %s, 3]]}'),
        ("/v1/quaternions/norm", '{"quaternion": {"wxyz": [1, 0, 0, %s]}}'),
        ("/v1/quaternions/power", '{"quaternion": {"wxyz": [1, 0, 0, 0]}, "exponent": %s}'),
    ],
)  # fmt: skip
def test_nan_and_infinity_literals_are_400(
    client: Any, path: str, template: str, literal: str
) -> None:
    problem(send(client, path, (template % literal).encode()), 400)


def _nested_arrays(depth: int) -> bytes:
    """``{"rotation": {"type": ..., "wxyz": [[...[1]...]]}}`` nesting ``depth`` levels in all."""
    arrays = depth - 2
    inner = "[" * arrays + "1" + "]" * arrays
    return f'{{"rotation": {{"type": "quaternion", "wxyz": {inner}}}}}'.encode()


@pytest.mark.parametrize(
    "make",
    [
        _nested_arrays,
        lambda d: ("[" * d + "1" + "]" * d).encode(),
        lambda d: ('{"a": ' * d + "1" + "}" * d).encode(),
        lambda d: _alternating(d),
    ],
)  # fmt: skip
def test_nesting_64_is_allowed_65_is_400(client: Any, make: Any) -> None:
    path = "/v1/rotations/convert"
    assert _depth(json.loads(make(64))) == 64
    assert _depth(json.loads(make(65))) == 65
    # 64 levels parse: the answer is about the schema (422), not the JSON (400).
    response = send(client, path, make(64))
    problem(response, 422, json.loads(make(64)))
    problem(send(client, path, make(65)), 400)


def _alternating(depth: int) -> bytes:
    """``{"rotation": [{"a": [...1...]}]}``: objects and arrays in turn, ``depth`` in all."""
    node = "1"
    for level in range(depth, 1, -1):
        node = f'{{"a": {node}}}' if level % 2 else f"[{node}]"
    return f'{{"rotation": {node}}}'.encode()


def _depth(document: Any) -> int:
    if isinstance(document, dict):
        return 1 + max((_depth(v) for v in document.values()), default=0)
    if isinstance(document, list):
        return 1 + max((_depth(v) for v in document), default=0)
    return 0


@pytest.mark.parametrize("depth", [66, 200, 1000, 100_000])
def test_very_deep_nesting_is_400(client: Any, depth: int) -> None:
    problem(send(client, "/v1/rotations/convert", _nested_arrays(depth)), 400)
    problem(send(client, "/v1/quaternions/norm", b"[" * depth + b"]" * depth), 400)


def _number(length: int, kind: str) -> str:
    """A JSON number token of exactly ``length`` characters, sign and exponent included."""
    if kind == "tiny":  # 0.000…1: reads as 0
        token = "0." + "0" * (length - 3) + "1"
    elif kind == "negative":
        token = "-0." + "0" * (length - 4) + "1"
    elif kind == "trailing zeros":  # 0.1000…0 = 0.1
        token = "0.1" + "0" * (length - 3)
    elif kind == "exponent":  # 1.000…0e-10 = 1e-10
        token = "1." + "0" * (length - 6) + "e-10"
    else:
        raise AssertionError(kind)
    assert len(token) == length
    return token


@pytest.mark.parametrize(
    ("kind", "norm"),
    [("tiny", 0.0), ("negative", 0.0), ("trailing zeros", 0.1), ("exponent", 1e-10)],
)
def test_number_of_1000_characters_is_read_1001_is_400(client: Any, kind: str, norm: float) -> None:
    path = "/v1/quaternions/norm"
    for length, status in ((1000, 200), (1001, 400)):
        body = f'{{"quaternion": {{"wxyz": [0, {_number(length, kind)}, 0, 0]}}}}'.encode()
        response = send(client, path, body)
        if status == 200:
            assert ok(response) == {"norm": pytest.approx(norm, rel=1e-15, abs=0)}
        else:
            problem(response, 400)


def test_long_integer_token(client: Any) -> None:
    """1000 digits: a valid token, out of float64 range (422); 1001 digits: 400."""
    path = "/v1/quaternions/norm"
    body = f'{{"quaternion": {{"wxyz": [1, {"1" + "0" * 999}, 0, 0]}}}}'.encode()
    assert "/quaternion/wxyz/1" in pointers(problem(send(client, path, body), 422))
    body = f'{{"quaternion": {{"wxyz": [1, {"1" + "0" * 1000}, 0, 0]}}}}'.encode()
    problem(send(client, path, body), 400)


def test_long_digit_run_inside_a_string_is_not_a_number(client: Any) -> None:
    body = {"rotation": {"type": "1" * 5000, "wxyz": [1, 0, 0, 0]}}
    assert expect_422(client, "/v1/rotations/convert", body) == ["/rotation/type"]


# --- 415 -----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "content_type",
    [
        None,
        "",
        "text/plain",
        "text/json",
        "application/x-www-form-urlencoded",
        "multipart/form-data; boundary=x",
        "application/xml",
        "application/problem+json",
        "application/jsonx",
        "application/json-patch+json",
        "json",
    ],
)
@pytest.mark.parametrize("path", PATHS)
def test_other_media_type_is_415(client: Any, path: str, content_type: str | None) -> None:
    body = json.dumps(BASE[path]).encode()
    response = send(client, path, body, content_type)
    if content_type is None:
        assert "content-type" not in response.request.headers
    problem(response, 415)


@pytest.mark.parametrize(
    "content_type",
    [
        "application/json",
        "application/JSON; charset=utf-8",
        "Application/Json",
        "APPLICATION/JSON;charset=UTF-8",
        "application/json ; foo=bar",
        "application/json; charset=utf-8; q=1",
    ],
)
@pytest.mark.parametrize("path", ["/v1/rotations/convert", "/v1/quaternions/multiply"])
def test_json_media_type_case_insensitive_parameters_ignored(
    client: Any, path: str, content_type: str
) -> None:
    ok(send(client, path, json.dumps(BASE[path]).encode(), content_type))


# --- other statuses are problems too -------------------------------------------------------------


def test_unknown_path_and_method_are_problems(client: Any) -> None:
    problem(client.post("/v1/rotations/nothing", json={}), 404)
    problem(client.get("/v1/nothing"), 404)
    problem(client.get("/v1/rotations/convert"), 405)
    problem(client.post("/health", json={}), 405)


# --- 422: unknown and extra fields ---------------------------------------------------------------


@pytest.mark.parametrize("path", PATHS)
def test_unknown_top_level_field(client: Any, path: str) -> None:
    assert "/bogus" in expect_422(client, path, {**BASE[path], "bogus": 1})


@pytest.mark.parametrize(
    ("path", "body", "pointer"),
    [
        ("/v1/rotations/convert", {"rotation": Q, "convension": "passive"}, "/convension"),
        ("/v1/rotations/convert", {"rotation": {**Q, "degrees": True}}, "/rotation/degrees"),
        ("/v1/rotations/convert", {"rotation": {**Q, "degrees": False}}, "/rotation/degrees"),
        ("/v1/rotations/convert", {"rotation": {**Q, "orthonormalize": True}},
         "/rotation/orthonormalize"),
        ("/v1/rotations/convert", {"rotation": {**Q, "intrinsic": True}}, "/rotation/intrinsic"),
        ("/v1/rotations/convert",
         {"rotation": {"type": "matrix", "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                       "degrees": True}}, "/rotation/degrees"),
        ("/v1/rotations/convert",
         {"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 1,
                       "orthonormalize": False}}, "/rotation/orthonormalize"),
        ("/v1/rotations/convert",
         {"rotation": {"type": "rotation_vector", "vector": [0, 0, 1], "angle": 1}},
         "/rotation/angle"),
        ("/v1/rotations/convert",
         {"rotation": {"type": "euler", "sequence": "z", "angles": [1], "intrinsic": True,
                       "convention": "active"}}, "/rotation/convention"),
        ("/v1/rotations/convert", {"rotation": {**Q, "xyzw": [0, 0, 0, 1]}}, "/rotation/xyzw"),
        ("/v1/rotations/convert", {"rotation": Q, "exponent": 2}, "/exponent"),
        ("/v1/rotations/convert", {"rotation": Q, "intrinsic": True}, "/intrinsic"),
        ("/v1/rotations/convert", {"rotation": Q, "order": "wxyz"}, "/order"),
        ("/v1/rotations/convert", {"rotation": Q, "output": {"includes": ["matrix"]}},
         "/output/includes"),
        ("/v1/rotations/convert",
         {"rotation": Q, "output": {"euler": {"sequence": "zyx", "degrees": True}}},
         "/output/euler/degrees"),
        ("/v1/rotations/compose", {"rotations": [Q, {**Q, "bogus": 1}]}, "/rotations/1/bogus"),
        ("/v1/rotations/apply", {"rotation": Q, "vectors": [1, 2, 3], "output": {"include": []}},
         "/output/include"),
        ("/v1/rotations/apply", {"rotation": Q, "vectors": [1, 2, 3], "intrinsic": True},
         "/intrinsic"),
        ("/v1/quaternions/norm", {"quaternion": QV, "order": "wxyz"}, "/order"),
        ("/v1/quaternions/norm", {"quaternion": {**QV, "w": 1}}, "/quaternion/w"),
        ("/v1/quaternions/multiply", {"factors": [QV, {**QV, "type": "quaternion"}]},
         "/factors/1/type"),
        ("/v1/quaternions/exp", {"quaternion": QV, "output": {}}, "/output"),
        ("/v1/quaternions/exp", {"quaternion": QV, "exponent": 2}, "/exponent"),
    ],
)  # fmt: skip
def test_extra_fields(client: Any, path: str, body: dict[str, Any], pointer: str) -> None:
    assert pointer in expect_422(client, path, body)


@pytest.mark.parametrize("path", [p for p in PATHS if p.startswith("/v1/quaternions/")])
@pytest.mark.parametrize("value", ["active", "passive"])
def test_convention_on_quaternion_algebra(client: Any, path: str, value: str) -> None:
    assert "/convention" in expect_422(client, path, {**BASE[path], "convention": value})


# --- 422: null -----------------------------------------------------------------------------------


@pytest.mark.parametrize("path", PATHS)
def test_null_top_level_fields(client: Any, path: str) -> None:
    full = {**BASE[path], **OPTIONAL[path]}
    for field in full:
        assert f"/{field}" in expect_422(client, path, {**full, field: None}), field


@pytest.mark.parametrize(
    ("path", "body", "pointer"),
    [
        ("/v1/rotations/convert", {"rotation": {**Q, "xyzw": None}}, "/rotation/xyzw"),
        ("/v1/rotations/convert", {"rotation": {"type": "quaternion", "wxyz": None,
                                                "xyzw": [0, 0, 0, 1]}}, "/rotation/wxyz"),
        ("/v1/rotations/convert", {"rotation": {**Q, "wxyz": [1, None, 0, 0]}},
         "/rotation/wxyz/1"),
        ("/v1/rotations/convert", {"rotation": {"type": "axis_angle", "axis": [0, 0, 1],
                                                "angle": 1, "degrees": None}},
         "/rotation/degrees"),
        ("/v1/rotations/convert", {"rotation": {"type": "matrix", "orthonormalize": None,
                                                "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}},
         "/rotation/orthonormalize"),
        ("/v1/rotations/convert", {"rotation": {"type": None, "wxyz": [1, 0, 0, 0]}},
         "/rotation/type"),
        ("/v1/rotations/convert", {"rotation": Q, "output": {"include": None}},
         "/output/include"),
        ("/v1/rotations/convert", {"rotation": Q, "output": {"euler": None}}, "/output/euler"),
        ("/v1/rotations/convert", {"rotation": Q, "output": {"degrees": None}},
         "/output/degrees"),
        ("/v1/rotations/convert", {"rotation": Q, "output": {"quaternion_order": None}},
         "/output/quaternion_order"),
        ("/v1/rotations/convert",
         {"rotation": Q, "output": {"euler": {"sequence": "zyx", "intrinsic": None}}},
         "/output/euler/intrinsic"),
        ("/v1/rotations/compose", {"rotations": [Q, None]}, "/rotations/1"),
        ("/v1/quaternions/add", {"terms": [QV, {"wxyz": None}]}, "/terms/1/wxyz"),
        ("/v1/quaternions/log", {"quaternion": {"wxyz": [1, 2, 3, 4], "xyzw": None}},
         "/quaternion/xyzw"),
    ],
)  # fmt: skip
def test_null_values(client: Any, path: str, body: dict[str, Any], pointer: str) -> None:
    assert pointer in expect_422(client, path, body)


@pytest.mark.parametrize("path", ["/v1/rotations/convert", "/v1/quaternions/norm"])
@pytest.mark.parametrize("document", [None, [], 5, "text", True, [{"rotation": Q}]])
def test_body_not_an_object(client: Any, path: str, document: Any) -> None:
    expect_422(client, path, document)


# --- 422: missing fields -------------------------------------------------------------------------


@pytest.mark.parametrize("path", PATHS)
def test_missing_required_top_level_fields(client: Any, path: str) -> None:
    for field in BASE[path]:
        assert f"/{field}" in expect_422(client, path, without(BASE[path], f"/{field}")), field
    expect_422(client, path, {})


EULER = {"type": "euler", "sequence": "zyx", "angles": [1, 2, 3], "intrinsic": True}
AXIS_ANGLE = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 1}
MATRIX = {"type": "matrix", "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
VECTOR = {"type": "rotation_vector", "vector": [0, 0, 1]}


@pytest.mark.parametrize(
    ("rotation", "field"),
    [
        (AXIS_ANGLE, "angle"),
        (AXIS_ANGLE, "axis"),
        (AXIS_ANGLE, "type"),
        (EULER, "intrinsic"),
        (EULER, "sequence"),
        (EULER, "angles"),
        (MATRIX, "matrix"),
        (VECTOR, "vector"),
    ],
)
def test_missing_rotation_member_is_named(
    client: Any, rotation: dict[str, Any], field: str
) -> None:
    broken = {k: v for k, v in rotation.items() if k != field}
    for path, body, pointer in [
        ("/v1/rotations/convert", {"rotation": broken}, f"/rotation/{field}"),
        ("/v1/rotations/compose", {"rotations": [Q, broken]}, f"/rotations/1/{field}"),
        ("/v1/rotations/apply", {"rotation": broken, "vectors": [1, 0, 0]}, f"/rotation/{field}"),
    ]:
        assert pointer in expect_422(client, path, body)


def test_quaternion_needs_exactly_one_order(client: Any) -> None:
    for found in (
        expect_422(client, "/v1/rotations/convert", {"rotation": {"type": "quaternion"}}),
        expect_422(client, "/v1/quaternions/exp", {"quaternion": {}}),
        expect_422(
            client, "/v1/quaternions/exp", {"quaternion": {"wxyz": [1, 0, 0, 0], "xyzw": [0] * 4}}
        ),
    ):
        assert all(p.startswith(("/rotation", "/quaternion")) for p in found), found


def test_missing_output_euler_sequence(client: Any) -> None:
    body = {"rotation": Q, "output": {"euler": {"intrinsic": False}}}
    assert "/output/euler/sequence" in expect_422(client, "/v1/rotations/convert", body)


# --- 422: shapes and types -----------------------------------------------------------------------


WXYZ = "expected 4 numbers [w, x, y, z] or a batch of N × 4, got "
XYZW = "expected 4 numbers [x, y, z, w] or a batch of N × 4, got "
MATRIX3 = "expected 3 rows of 3 numbers or a batch of N × 3 × 3, got "
VECTOR3 = "expected 3 numbers [x, y, z] or a batch of N × 3, got "
NUMBERS = "expected a number or a batch of N numbers, got "


@pytest.mark.parametrize(
    ("path", "body", "pointer", "detail"),
    [
        ("/v1/rotations/convert", {"rotation": {**Q, "wxyz": [1, 0, 0]}}, "/rotation/wxyz",
         WXYZ + "3 numbers"),
        ("/v1/rotations/convert", {"rotation": {**Q, "wxyz": [1, 0, 0, 0, 0]}}, "/rotation/wxyz",
         WXYZ + "5 numbers"),
        ("/v1/rotations/convert", {"rotation": {"type": "quaternion", "xyzw": [1]}},
         "/rotation/xyzw", XYZW + "1 number"),
        ("/v1/rotations/convert", {"rotation": {**Q, "wxyz": [[1, 0, 0, 0], [1, 0, 0]]}},
         "/rotation/wxyz", WXYZ + "a batch whose item 1 is 3 numbers"),
        ("/v1/rotations/convert", {"rotation": {**Q, "wxyz": [[[1, 0, 0, 0]]]}},
         "/rotation/wxyz", WXYZ + "a 1 × 1 × 4 array"),
        ("/v1/rotations/convert", {"rotation": {**Q, "wxyz": {}}}, "/rotation/wxyz",
         WXYZ + "an object"),
        ("/v1/rotations/convert", {"rotation": {**Q, "wxyz": 1}}, "/rotation/wxyz",
         WXYZ + "a number"),
        ("/v1/rotations/convert", {"rotation": {**MATRIX, "matrix": [[1, 0, 0], [0, 1, 0]]}},
         "/rotation/matrix", MATRIX3 + "a 2 × 3 array"),
        ("/v1/rotations/convert",
         {"rotation": {**MATRIX, "matrix": [[1, 0, 0], [0, 1], [0, 0, 1]]}},
         "/rotation/matrix", MATRIX3 + "a list of 3 whose item 1 is 2 numbers"),
        ("/v1/rotations/convert",
         {"rotation": {**MATRIX, "matrix": [MATRIX["matrix"], [[1, 0, 0], [0, 1, 0]]]}},
         "/rotation/matrix", MATRIX3 + "a batch whose item 1 is a 2 × 3 array"),
        ("/v1/rotations/convert", {"rotation": {**MATRIX, "matrix": [1, 0, 0]}},
         "/rotation/matrix", MATRIX3 + "3 numbers"),
        ("/v1/rotations/convert", {"rotation": {**AXIS_ANGLE, "axis": [0, 1]}},
         "/rotation/axis", VECTOR3 + "2 numbers"),
        ("/v1/rotations/convert", {"rotation": {**AXIS_ANGLE, "angle": [1, [2]]}},
         "/rotation/angle", NUMBERS + "a list of 2 whose item 1 is 1 number"),
        ("/v1/rotations/convert", {"rotation": {**AXIS_ANGLE, "angle": [[1]]}},
         "/rotation/angle", NUMBERS + "a 1 × 1 array"),
        ("/v1/rotations/convert", {"rotation": {**VECTOR, "vector": [0, 0, 1, 0]}},
         "/rotation/vector", VECTOR3 + "4 numbers"),
        ("/v1/rotations/convert", {"rotation": {**EULER, "angles": [1, 2]}}, "/rotation/angles",
         "expected 3 angles (one per letter of 'zyx') or a batch of N × 3, got 2 numbers"),
        ("/v1/rotations/convert", {"rotation": {**EULER, "sequence": "z", "angles": [1, 2, 3]}},
         "/rotation/angles",
         "expected 1 angles (one per letter of 'z') or a batch of N × 1, got 3 numbers"),
        ("/v1/rotations/convert", {"rotation": {**EULER, "angles": [[1, 2, 3], [1, 2]]}},
         "/rotation/angles",
         "expected one angle per letter or a batch of N × k, got a batch of items of different "
         "lengths"),
        ("/v1/rotations/apply", {"rotation": Q, "vectors": [1, 2]}, "/vectors",
         VECTOR3 + "2 numbers"),
        ("/v1/rotations/apply", {"rotation": Q, "vectors": [[1, 2, 3], [1, 2, 3, 4]]},
         "/vectors", VECTOR3 + "a batch whose item 1 is 4 numbers"),
        ("/v1/quaternions/multiply", {"factors": [{"wxyz": [1, 2, 3]}]}, "/factors/0/wxyz",
         WXYZ + "3 numbers"),
        ("/v1/quaternions/norm", {"quaternion": {"xyzw": [1, 2, 3, 4, 5]}}, "/quaternion/xyzw",
         XYZW + "5 numbers"),
    ],
)  # fmt: skip
def test_a_wrong_array_is_one_error_at_its_pointer(
    client: Any, path: str, body: dict[str, Any], pointer: str, detail: str
) -> None:
    """Contract v1.1: an array of the wrong length or depth is ONE error at the array's own
    pointer, saying what was expected and what came."""
    response = client.post(path, json=body)
    assert response.status_code == 422, response.text
    errors = response.json()["errors"]
    assert errors == [{"pointer": pointer, "detail": detail}], errors


@pytest.mark.parametrize(
    ("path", "body", "pointer"),
    [
        ("/v1/rotations/compose", {"rotations": []}, "/rotations"),
        ("/v1/quaternions/multiply", {"factors": []}, "/factors"),
        ("/v1/quaternions/add", {"terms": []}, "/terms"),
    ],
)
def test_lists_of_objects_need_an_item(
    client: Any, path: str, body: dict[str, Any], pointer: str
) -> None:
    found = expect_422(client, path, body)
    assert found == [pointer], found


@pytest.mark.parametrize(
    ("path", "body", "pointer"),
    [
        ("/v1/rotations/convert", {"rotation": {**Q, "wxyz": ["1", 0, 0, 0]}}, "/rotation/wxyz/0"),
        ("/v1/rotations/convert", {"rotation": {**Q, "wxyz": [True, 0, 0, 0]}},
         "/rotation/wxyz/0"),
        ("/v1/rotations/convert", {"rotation": {**Q, "wxyz": "1, 0, 0, 0"}}, "/rotation/wxyz"),
        ("/v1/rotations/convert", {"rotation": {**Q, "type": "quat"}}, "/rotation/type"),
        ("/v1/rotations/convert", {"rotation": {**Q, "type": "Quaternion"}}, "/rotation/type"),
        ("/v1/rotations/convert", {"rotation": {**Q, "type": 5}}, "/rotation/type"),
        ("/v1/rotations/convert", {"rotation": "quaternion"}, "/rotation"),
        ("/v1/rotations/convert", {"rotation": Q, "convention": "Active"}, "/convention"),
        ("/v1/rotations/convert", {"rotation": Q, "convention": "frame"}, "/convention"),
        ("/v1/rotations/convert", {"rotation": Q, "output": {"include": ["euler_angles"]}},
         "/output/include/0"),
        ("/v1/rotations/convert", {"rotation": Q, "output": {"include": "matrix"}},
         "/output/include"),
        ("/v1/rotations/convert", {"rotation": Q, "output": {"quaternion_order": "wxzy"}},
         "/output/quaternion_order"),
        ("/v1/rotations/convert", {"rotation": Q, "output": {"degrees": 1}}, "/output/degrees"),
        ("/v1/rotations/convert", {"rotation": Q, "output": []}, "/output"),
        ("/v1/rotations/convert", {"rotation": {**MATRIX, "orthonormalize": "yes"}},
         "/rotation/orthonormalize"),
        ("/v1/rotations/convert", {"rotation": {**AXIS_ANGLE, "degrees": 1}},
         "/rotation/degrees"),
        ("/v1/rotations/convert", {"rotation": {**EULER, "intrinsic": "true"}},
         "/rotation/intrinsic"),
        ("/v1/rotations/convert", {"rotation": {**EULER, "sequence": ["z", "y", "x"]}},
         "/rotation/sequence"),
        ("/v1/rotations/power", {"rotation": Q, "exponent": "2"}, "/exponent"),
        ("/v1/rotations/power", {"rotation": Q, "exponent": [2]}, "/exponent"),
        ("/v1/rotations/compose", {"rotations": [Q], "intrinsic": 0}, "/intrinsic"),
        ("/v1/rotations/compose", {"rotations": Q}, "/rotations"),
        ("/v1/quaternions/exp", {"quaternion": QV, "order": "zyx"}, "/order"),
        ("/v1/quaternions/exp", {"quaternion": [1, 2, 3, 4]}, "/quaternion"),
    ],
)  # fmt: skip
def test_wrong_types(client: Any, path: str, body: dict[str, Any], pointer: str) -> None:
    assert pointer in expect_422(client, path, body)


# --- 422: out of float64 range -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("path", "template", "pointer"),
    [
        ("/v1/rotations/convert", '{"rotation": {"type": "quaternion", "wxyz": [%s, 0, 0, 0]}}',
         "/rotation/wxyz/0"),
        ("/v1/rotations/convert",
         '{"rotation": {"type": "quaternion", "wxyz": [[1, 0, 0, 0], [1, 0, 0, %s]]}}',
         "/rotation/wxyz/1/3"),
        ("/v1/rotations/convert",
         '{"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": %s}}',
         "/rotation/angle"),
        ("/v1/rotations/power",
         '{"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}, "exponent": %s}',
         "/exponent"),
        ("/v1/rotations/apply",
         '{"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}, "vectors": [0, %s, 0]}',
         "/vectors/1"),
        ("/v1/quaternions/norm", '{"quaternion": {"xyzw": [0, 0, %s, 1]}}', "/quaternion/xyzw/2"),
    ],
)  # fmt: skip
@pytest.mark.parametrize("number", ["1e400", "-1e400", "1.8e308", "2E+308"])
def test_number_out_of_float64_range(
    client: Any, path: str, template: str, pointer: str, number: str
) -> None:
    body = (template % number).encode()
    found = pointers(problem(send(client, path, body), 422, json.loads(template % "0")))
    assert pointer in found


@pytest.mark.parametrize("number", ["1e-400", "-1e-400", "4e-330", "1.7976931348623157e308"])
def test_numbers_in_range_or_underflowing_are_read(client: Any, number: str) -> None:
    body = f'{{"quaternion": {{"wxyz": [0, {number}, 0, 0]}}}}'.encode()
    norm = ok(send(client, "/v1/quaternions/norm", body))["norm"]
    assert norm == abs(float(number))


# --- 422: invalid values -------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("rotation", "pointer"),
    [
        ({**Q, "wxyz": [0, 0, 0, 0]}, "/rotation/wxyz"),
        ({**Q, "wxyz": [1e-13, 0, 0, 0]}, "/rotation/wxyz"),
        ({**Q, "wxyz": [0, 5e-13, 0, -5e-13]}, "/rotation/wxyz"),
        ({**Q, "wxyz": [1e-200, 1e-200, 0, 0]}, "/rotation/wxyz"),
        ({**Q, "wxyz": [[1, 0, 0, 0], [0, 0, 0, 0]]}, "/rotation/wxyz"),
        ({"type": "quaternion", "xyzw": [0, 0, 0, 0]}, "/rotation/xyzw"),
        ({**AXIS_ANGLE, "axis": [0, 0, 0]}, "/rotation/axis"),
        ({**AXIS_ANGLE, "axis": [1e-13, 0, 0]}, "/rotation/axis"),
        ({**AXIS_ANGLE, "axis": [[0, 0, 1], [0, 0, 0]], "angle": 1}, "/rotation/axis"),
        ({**MATRIX, "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}, "/rotation/matrix"),
        ({**MATRIX, "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "orthonormalize": True},
         "/rotation/matrix"),
        ({**MATRIX, "matrix": [[-1, 0, 0], [0, -1, 0], [0, 0, -1]], "orthonormalize": True},
         "/rotation/matrix"),
        ({**MATRIX, "matrix": [[0, 1, 0], [1, 0, 0], [0, 0, 1]]}, "/rotation/matrix"),
        ({**MATRIX, "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 0]], "orthonormalize": True},
         "/rotation/matrix"),
        ({**MATRIX, "matrix": [[0, 0, 0], [0, 0, 0], [0, 0, 0]], "orthonormalize": True},
         "/rotation/matrix"),
        ({**MATRIX, "matrix": [[2, 0, 0], [0, 2, 0], [0, 0, 2]]}, "/rotation/matrix"),
        ({**MATRIX, "matrix": [[1, 0.01, 0], [0, 1, 0], [0, 0, 1]]}, "/rotation/matrix"),
        ({**MATRIX, "matrix": [MATRIX["matrix"], [[1, 0, 0], [0, 1, 0], [0, 0, -1]]],
          "orthonormalize": True}, "/rotation/matrix"),
    ],
)  # fmt: skip
def test_invalid_rotation_values(client: Any, rotation: dict[str, Any], pointer: str) -> None:
    for path, body, where in [
        ("/v1/rotations/convert", {"rotation": rotation}, pointer),
        ("/v1/rotations/inverse", {"rotation": rotation}, pointer),
        ("/v1/rotations/power", {"rotation": rotation, "exponent": 2}, pointer),
        ("/v1/rotations/apply", {"rotation": rotation, "vectors": [1, 0, 0]}, pointer),
        ("/v1/rotations/compose", {"rotations": [Q, rotation]},
         pointer.replace("/rotation", "/rotations/1")),
    ]:  # fmt: skip
        found = expect_422(client, path, body)
        assert any(p.startswith(where) for p in found), (path, found)


def test_orthonormalize_lifts_the_tolerance(client: Any) -> None:
    body = {"rotation": {**MATRIX, "matrix": [[2, 0, 0], [0, 2, 0], [0, 0, 2]]}}
    expect_422(client, "/v1/rotations/convert", body)
    body["rotation"]["orthonormalize"] = True
    result = ok(client.post("/v1/rotations/convert", json=body))["rotation"]
    assert result["quaternion"]["wxyz"] == [1, 0, 0, 0]


@pytest.mark.parametrize(
    "sequence", ["xxy", "xx", "zyyx", "xyzx", "", "abc", "x y", "xyz ", "w", "zyxz", "XxY"]
)
def test_bad_input_sequence(client: Any, sequence: str) -> None:
    rotation = {"type": "euler", "sequence": sequence, "angles": [0.1] * max(1, len(sequence)),
                "intrinsic": True}  # fmt: skip
    found = expect_422(client, "/v1/rotations/convert", {"rotation": rotation})
    assert any(p.startswith("/rotation/") for p in found), found


@pytest.mark.parametrize("sequence", ["x", "xy", "zX", "xxz", "zyy", "xyzx", "", "abc", "zy x"])
@pytest.mark.parametrize("endpoint", ["convert", "compose", "inverse", "power"])
def test_bad_output_sequence(client: Any, endpoint: str, sequence: str) -> None:
    body: dict[str, Any] = {"rotation": Q} if endpoint != "compose" else {"rotations": [Q]}
    if endpoint == "power":
        body["exponent"] = 2
    body["output"] = {"euler": {"sequence": sequence}}
    found = expect_422(client, f"/v1/rotations/{endpoint}", body)
    assert "/output/euler/sequence" in found


NON_FINITE_RESULTS = [
        ("/v1/quaternions/exp", {"quaternion": {"wxyz": [1000, 0, 0, 0]}}, "/quaternion"),
        ("/v1/quaternions/exp", {"quaternion": {"wxyz": [710, 1, 0, 0]}}, "/quaternion"),
        ("/v1/quaternions/exp", {"quaternion": {"wxyz": [[0, 0, 0, 0], [1000, 0, 0, 0]]}},
         "/quaternion"),
        ("/v1/quaternions/multiply", {"factors": [{"wxyz": [1e200, 0, 0, 0]}] * 2}, "/factors"),
        ("/v1/quaternions/multiply", {"factors": [{"wxyz": [1e300, 1e300, 0, 0]},
                                                  {"wxyz": [1e10, 0, 0, 0]}]}, "/factors"),
        ("/v1/quaternions/add", {"terms": [{"wxyz": [1.7e308, 0, 0, 0]}] * 2}, "/terms"),
        ("/v1/quaternions/norm", {"quaternion": {"wxyz": [1.7e308] * 4}}, "/quaternion"),
        ("/v1/quaternions/inverse", {"quaternion": {"wxyz": [5e-324, 0, 0, 0]}}, "/quaternion"),
        ("/v1/quaternions/power", {"quaternion": {"wxyz": [1e200, 0, 0, 0]}, "exponent": 2},
         "/quaternion"),
        ("/v1/quaternions/power", {"quaternion": {"wxyz": [2, 0, 0, 0]}, "exponent": 1e6},
         "/"),
        ("/v1/rotations/apply",
         {"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 45, "degrees": True},
          "vectors": [1.5e308, 1.5e308, 0]}, "/vectors"),
]  # fmt: skip


@pytest.mark.parametrize(("path", "body", "pointer"), NON_FINITE_RESULTS)
def test_non_finite_result(client: Any, path: str, body: dict[str, Any], pointer: str) -> None:
    """The wire answer; numpy's floating-point warnings are checked separately below."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        found = expect_422(client, path, body)
    assert any(p.startswith(pointer) for p in found), found


@pytest.mark.parametrize(("path", "body"), [(path, body) for path, body, _ in NON_FINITE_RESULTS])
def test_non_finite_result_raises_no_runtime_warning(
    client: Any, path: str, body: dict[str, Any]
) -> None:
    """Overflow is expected and answered: no numpy RuntimeWarning may escape the request.

    The project runs its tests with ``filterwarnings = error``; a server run
    with ``-W error`` would turn such a warning into a 500.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        expect_422(client, path, body)


@pytest.mark.parametrize(
    ("operation", "extra"),
    [("inverse", {}), ("log", {}), ("power", {"exponent": -1}), ("power", {"exponent": -0.5}),
     ("power", {"exponent": -1e-300})],
)  # fmt: skip
@pytest.mark.parametrize("value", [{"wxyz": [0, 0, 0, 0]}, {"xyzw": [0, -0.0, 0, 0]},
                                   {"wxyz": [[1, 2, 3, 4], [0, 0, 0, 0]]}])  # fmt: skip
def test_zero_quaternion_has_no_inverse_log_or_negative_power(
    client: Any, operation: str, extra: dict[str, Any], value: dict[str, Any]
) -> None:
    body = {"quaternion": value, **extra}
    found = expect_422(client, f"/v1/quaternions/{operation}", body)
    assert any(p.startswith("/quaternion") for p in found), found


# --- never a 500, never NaN: structured fuzzing --------------------------------------------------

NAMES = sorted(
    {"rotation", "rotations", "type", "wxyz", "xyzw", "matrix", "orthonormalize", "sequence",
     "angles", "intrinsic", "degrees", "axis", "angle", "vector", "vectors", "output", "include",
     "quaternion_order", "euler", "convention", "exponent", "factors", "terms", "quaternion",
     "order"}
)  # fmt: skip
WORDS = [*NAMES, "quaternion", "axis_angle", "rotation_vector", "active", "passive", "zyx", "xy"]
leaves = (
    st.none()
    | st.booleans()
    | st.integers(-5, 5)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.sampled_from([0.0, -0.0, 1e-300, 1e300, 1.7e308, 5e-324])
    | st.sampled_from(WORDS)
)
documents = st.recursive(
    leaves,
    lambda children: (
        st.lists(children, max_size=5)
        | st.dictionaries(st.sampled_from(NAMES), children, max_size=5)
    ),
    max_leaves=30,
)


def _mutations(document: Any) -> list[Any]:
    """The places of ``document``, as (container, key) pairs."""
    places: list[Any] = []
    if isinstance(document, dict):
        for key, value in document.items():
            places.append((document, key))
            places.extend(_mutations(value))
    elif isinstance(document, list):
        for index, value in enumerate(document):
            places.append((document, index))
            places.extend(_mutations(value))
    return places


def _assert_well_answered(client: Any, path: str, document: Any) -> None:
    response = send(client, path, json.dumps(document).encode())
    if response.status_code == 200:
        ok(response)
    else:
        assert response.status_code == 422, response.text
        problem(response, 422, document)


@given(path=st.sampled_from(PATHS), document=documents)
def test_fuzz_random_documents(client: Any, path: str, document: Any) -> None:
    _assert_well_answered(client, path, document)


@given(path=st.sampled_from(PATHS), data=st.data())
def test_fuzz_mutated_valid_bodies(client: Any, path: str, data: st.DataObject) -> None:
    document = copy.deepcopy({**BASE[path], **OPTIONAL[path]})
    for _ in range(data.draw(st.integers(1, 3))):
        places = _mutations(document)
        container, key = data.draw(st.sampled_from(places))
        container[key] = data.draw(documents)
    _assert_well_answered(client, path, document)


@pytest.mark.parametrize(
    ("path", "body", "at"),
    [
        ("/v1/rotations/convert", {"rotation": {"type": "quaternion", "w": 1, "x": 0, "y": 0,
                                                "z": 0}}, "/rotation"),
        ("/v1/quaternions/norm", {"quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}, "/quaternion"),
    ],
)  # fmt: skip
def test_a_quaternion_by_component_names_hears_what_is_expected(
    client: Any, path: str, body: dict[str, Any], at: str
) -> None:
    response = client.post(path, json=body)
    assert response.status_code == 422
    errors = {error["pointer"]: error["detail"] for error in response.json()["errors"]}
    expected = "wxyz: [w, x, y, z] or xyzw: [x, y, z, w]"
    assert errors[f"{at}/wxyz"] == f"required: {expected}"
    for name in "wxyz":
        assert (
            errors[f"{at}/{name}"] == f"unknown field '{name}': a quaternion is given as {expected}"
        )


def test_no_pointer_names_a_union_tag_or_a_place_past_the_end(client: Any) -> None:
    bodies = [
        {"rotation": {"type": "quaternion", "wxyz": {}}},
        {"rotation": {"type": "quaternion", "wxyz": [[[1, 0, 0, 0]]]}},
        {"rotation": {"type": "matrix", "matrix": [[1, 0, 0], [0, 1, 0]]}},
        {"rotation": {"type": "euler", "sequence": "zyx", "angles": [[1, 2, 3], [1]]}},
        {"rotation": {"type": "axis_angle", "axis": [0, 0], "angle": [1, 2]}},
    ]
    for body in bodies:
        response = client.post("/v1/rotations/convert", json=body)
        assert response.status_code == 422
        for error in response.json()["errors"]:
            parts = error["pointer"].split("/")
            assert not {"single", "batch"} & set(parts), error
            assert resolves(error["pointer"], body) or parts[-1] in ("intrinsic", "wxyz"), error


def _asgi_post(
    headers: list[tuple[bytes, bytes]], body: bytes
) -> tuple[int, dict[str, Any], dict[bytes, bytes]]:
    """POST /v1/rotations/convert straight to the app, as an HTTP server that hands it
    ``body`` as the whole body, whatever the headers declare."""
    scope = {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": "POST",
        "scheme": "http",
        "path": "/v1/rotations/convert",
        "raw_path": b"/v1/rotations/convert",
        "root_path": "",
        "query_string": b"",
        "headers": [(b"content-type", b"application/json"), *headers],
        "client": None,
        "server": None,
        "state": {},
    }
    sent: list[dict[str, Any]] = []

    async def receive() -> dict[str, Any]:
        return {"type": "http.request", "body": body, "more_body": False}

    async def send(message: dict[str, Any]) -> None:
        sent.append(message)

    asyncio.run(create_app(Settings())(scope, receive, send))
    start = next(m for m in sent if m["type"] == "http.response.start")
    content = b"".join(m.get("body", b"") for m in sent if m["type"] == "http.response.body")
    return start["status"], json.loads(content), dict(start["headers"])


H2C = [(b"connection", b"Upgrade, HTTP2-Settings"), (b"upgrade", b"h2c")]


def test_a_body_the_server_lost_is_500_saying_so_not_400_invalid_json() -> None:
    # What stock uvicorn on httptools handed the app for an Upgrade: h2c request (uvicorn
    # issue #2722) where the mend (service/runtime/upgrades.py) did not hold.
    status, body, headers = _asgi_post([(b"content-length", b"85"), *H2C], b"")
    assert status == 500
    assert body["title"] == "Request body lost"
    assert "(Upgrade: h2c)" in body["detail"] and "uvicorn --http h11" in body["detail"]
    assert headers[b"connection"] == b"close"


def test_an_empty_chunked_body_offering_an_upgrade_is_400_naming_the_likely_loss() -> None:
    status, body, _ = _asgi_post([(b"transfer-encoding", b"chunked"), *H2C], b"")
    assert status == 400
    assert "if that body was not empty" in body["detail"]


def test_an_empty_chunked_body_is_the_usual_400() -> None:
    status, body, _ = _asgi_post([(b"transfer-encoding", b"chunked")], b"")
    assert status == 400
    assert body["detail"].startswith("the body is not valid JSON")
