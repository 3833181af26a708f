"""A large body's reading (its outline, batches parsed apart, lists a group at a time)
changes cost, never outcomes.

Every body here is validated twice: as a small body (the model reads it
whole) and as a large one (``LARGE_BODY_BYTES`` set to 0, so that the
outline, the clean batch parse and the group-at-a-time validators run on it).
With the group sizes at their defaults the two must agree exactly: the
same values, bit for bit, or the same status, pointer and detail. With
tiny groups and pieces (a cut after nearly every item), the large reading
stops at the first group with a fault, so it must give the same status and
point into the same member (or answer 422 for an invalid value it reads before
the text that makes the small reading a 400).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import numpy as np
import orjson
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import BaseModel

from service.api import validation
from service.api.list_columns import ListColumns
from service.api.schemas import arrays
from service.api.schemas import quaternions as qs
from service.api.schemas import rotations as rs
from service.api.validation import batch_fields, list_fields, parse
from service.wire import json_arrays, json_structure
from service.wire.problems import ProblemError

LIMIT = 1_000_000


#: The group sizes of the test running (see :func:`_groups`).
GROUPS = ["default"]


@pytest.fixture(autouse=True, params=["default", "tiny"])
def _groups(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> None:
    """Group and piece sizes: the defaults, or a few bytes (groups of one or two items, and
    every batch read a group at a time, however small)."""
    GROUPS[0] = request.param
    if request.param == "tiny":
        monkeypatch.setattr(json_arrays, "PIECE_BYTES", 7)
        monkeypatch.setattr(json_structure, "GROUP_BYTES", 5)
        monkeypatch.setattr(json_structure, "WINDOW_BYTES", 3)
        monkeypatch.setattr(arrays, "WHOLE_BYTES", 0)


def plain(value: Any) -> Any:
    """A model's field values as plain Python (arrays and tuples as lists)."""
    if isinstance(value, BaseModel):
        return {name: plain(getattr(value, name)) for name in type(value).model_fields}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Sequence) and not isinstance(value, str):
        return [plain(item) for item in value]  # a list, a tuple, ListColumns
    return value


def _float_bits(value: Any) -> Any:
    if isinstance(value, dict):
        return [(key, _float_bits(item)) for key, item in value.items()]
    if isinstance(value, list):
        return [_float_bits(item) for item in value]
    if isinstance(value, float):
        return np.float64(value).tobytes()
    return value


def outcome(model: type[BaseModel], body: bytes, large: bool) -> Any:
    threshold = 0 if large else 1 << 40
    saved = validation.LARGE_BODY_BYTES
    validation.LARGE_BODY_BYTES = threshold
    try:
        parsed = plain(parse(model, bytearray(body), LIMIT))
        return ("ok", parsed, _float_bits(parsed))
    except ProblemError as problem:
        first = problem.errors[0]["pointer"] if problem.errors else None
        return (problem.status, first, problem.detail)
    finally:
        validation.LARGE_BODY_BYTES = saved


def same_outcome(model: type[BaseModel], body: bytes) -> None:
    groups = GROUPS[0]
    small, large = outcome(model, body, False), outcome(model, body, True)
    if small[0] == 400:  # a parser's words and byte positions: only the status must agree
        # Read a group at a time, a batch's first fault ends the reading: it may be an
        # invalid value before the text that breaks a JSON rule.
        assert large[0] == 400 or (groups == "tiny" and large[0] == 422), (large, small)
        return
    if groups == "default" or small[0] == "ok":
        assert large == small
        return
    assert large[0] == small[0], (large, small)
    if small[0] == 422:
        member = "/".join(small[1].split("/")[:3])
        assert large[1].startswith(member), (large, small)


ROTATION = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 0.5}

# Bodies around a batch: valid ones, and every way to be not quite one.
numbers = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.integers(-(2**70), 2**70).map(str),
    st.sampled_from(["-0", "0", "-0.0", "1e400", "-1e400", "1e-400", "1E+2", "0.1e1", "01", "1.",
                     ".5", "+1", "true", "false", "null", '"1"', '"]]"', "[]", "{}", "NaN"]),
)  # fmt: skip
blank = st.sampled_from(["", " ", "\n", "\t ", "\r\n"])


@st.composite
def array_text(draw: st.DrawFn, item: int) -> str:
    """An array of rows of about ``item`` numbers, written with random blanks."""
    rows = []
    for _ in range(draw(st.integers(0, 6))):
        length = draw(st.sampled_from([item, item, item, item - 1, item + 1, 0]))
        values = [draw(numbers) for _ in range(max(length, 0))]
        row = draw(blank) + "[" + ",".join(draw(blank) + v + draw(blank) for v in values) + "]"
        rows.append(row)
    return "[" + ",".join(rows) + draw(blank) + "]"


@given(array_text(3), st.sampled_from(["active", "passive", "sideways"]), st.data())
def test_apply_bodies(vectors: str, convention: str, data: st.DataObject) -> None:
    layout = data.draw(st.sampled_from(["first", "last", "dup", "escaped", "nested", "string"]))
    rotation = json.dumps(ROTATION)
    if layout == "first":
        body = f'{{"vectors": {vectors}, "rotation": {rotation}, "convention": "{convention}"}}'
    elif layout == "last":
        body = f'{{"rotation": {rotation}, "convention": "{convention}", "vectors": {vectors}}}'
    elif layout == "dup":  # the last one counts
        body = f'{{"rotation": {rotation}, "vectors": [[1, 2, 3]], "vectors": {vectors}}}'
    elif layout == "escaped":
        body = f'{{"rotation": {rotation}, "vect\\u006frs" : {vectors}}}'
    elif layout == "nested":
        body = f'{{"rotation": {{"type": "axis_angle", "axis": [0,0,1], "angle": 1, "vectors": {vectors}}}, "vectors": [1,2,3]}}'  # noqa: E501
    else:
        body = f'{{"rotation": {rotation}, "convention": "{json.dumps(vectors)[1:-1]}", "vectors": {vectors}}}'  # noqa: E501
    same_outcome(rs.ApplyRequest, body.encode())


@given(st.sampled_from(["wxyz", "xyzw"]), array_text(4))
def test_quaternion_bodies(order: str, values: str) -> None:
    body = f'{{"rotation": {{"type": "quaternion", "{order}": {values}}}}}'
    same_outcome(rs.ConvertRequest, body.encode())
    body = f'{{"quaternion": {{"{order}": {values}}}, "order": "xyzw"}}'
    same_outcome(qs.UnaryRequest, body.encode())


@given(array_text(3))
def test_matrix_and_euler_bodies(rows: str) -> None:
    matrices = "[" + ",".join([rows] * 2) + "]"
    body = f'{{"rotation": {{"type": "matrix", "matrix": {matrices}}}}}'
    same_outcome(rs.ConvertRequest, body.encode())
    euler = f'{{"type": "euler", "sequence": "zyx", "intrinsic": true, "angles": {rows}}}'
    same_outcome(rs.ConvertRequest, f'{{"rotation": {euler}}}'.encode())


@given(array_text(3), st.sampled_from(["[1, 2, 3]", "[[1, 2], [3, 4]]", "[]", "[[]]", "[1]"]))
def test_davenport_bodies(rows: str, angles: str) -> None:
    sets = "[" + ",".join([rows] * 2) + "]"
    for axes in (rows, sets):
        davenport = f'{{"type": "davenport", "axes": {axes}, "angles": {angles}, '
        davenport += '"intrinsic": true}'
        same_outcome(rs.ConvertRequest, f'{{"rotation": {davenport}}}'.encode())


@given(array_text(1))
def test_angle_batches(rows: str) -> None:
    flat = rows.replace("[", "").replace("]", "")
    body = f'{{"rotation": {{"type": "axis_angle", "axis": [0, 0, 1], "angle": [{flat}]}}}}'
    same_outcome(rs.ConvertRequest, body.encode())


quaternion_objects = st.one_of(
    st.builds(lambda v: {"wxyz": v}, st.lists(st.integers(-3, 3), min_size=3, max_size=5)),
    st.builds(lambda v: {"xyzw": v}, st.lists(st.integers(-3, 3), min_size=4, max_size=4)),
    st.sampled_from([{"wxyz": [1, 0, 0, 0], "xyzw": [0, 0, 0, 1]}, {}, [], "q", None, 1]),
)


@given(st.lists(quaternion_objects, max_size=6), st.sampled_from(["wxyz", "xyzw", "zyx"]))
def test_list_bodies(factors: list[Any], order: str) -> None:
    body = orjson.dumps({"factors": factors, "order": order})
    same_outcome(qs.MultiplyRequest, body)
    body = orjson.dumps({"terms": factors})
    same_outcome(qs.AddRequest, body)


@given(
    st.lists(
        st.one_of(st.just(ROTATION), st.sampled_from([{"type": "quaternion", "wxyz": [1, 2]}])),
        max_size=5,
    ),
    st.lists(st.sampled_from(["quaternion", "matrix", "euler", "bogus", 3]), max_size=4),
)
def test_compose_bodies(rotations: list[Any], include: list[Any]) -> None:
    body = orjson.dumps({"rotations": rotations, "output": {"include": include}})
    same_outcome(rs.ComposeRequest, body)


uniform_factors = st.lists(
    st.floats(-1e300, 1e300) | st.integers(-(2**60), 2**60) | st.sampled_from([-0.0, 5e-324]),
    min_size=4,
    max_size=4,
)


@given(
    st.lists(uniform_factors, min_size=1, max_size=40),
    st.sampled_from(["wxyz", "xyzw"]),
    st.sampled_from([None, True, 1, "x", [1, 2, 3, 4, 5], [[1, 2, 3, 4]], 1e400]),
)
def test_uniform_lists_read_as_columns_are_the_models_items(
    values: list[list[float]], order: str, odd: Any
) -> None:
    factors = [{order: value} for value in values]
    same_outcome(qs.MultiplyRequest, orjson.dumps({"factors": factors}))
    # One item not like the others: the list is the model's again, whatever it is.
    factors[len(factors) // 2] = {order: [odd, 0, 0, 0]} if odd != [[1, 2, 3, 4]] else {order: odd}
    same_outcome(
        qs.MultiplyRequest, orjson.dumps({"factors": factors}).replace(b"Infinity", b"1e400")
    )


@given(st.lists(st.tuples(st.floats(-720, 720), st.floats(-720, 720)), min_size=1, max_size=30))
def test_uniform_rotation_lists_compose_as_the_models_items(
    angles: list[tuple[float, float]],
) -> None:
    rotations = [
        {
            "type": "euler",
            "sequence": "zy",
            "intrinsic": False,
            "angles": list(pair),
            "degrees": True,
        }
        for pair in angles
    ]
    same_outcome(rs.ComposeRequest, orjson.dumps({"rotations": rotations, "intrinsic": True}))
    for rotation in rotations:
        del rotation["intrinsic"]  # now every one is invalid
    same_outcome(rs.ComposeRequest, orjson.dumps({"rotations": rotations}))


@given(
    st.lists(
        st.tuples(st.sampled_from(["ros", "unity", "RDF", None]), st.booleans(), st.booleans()),
        min_size=1,
        max_size=30,
    )
)
def test_rotations_in_systems_are_kinds_of_their_own(items: list[tuple[Any, bool, bool]]) -> None:
    """``axes`` is a rotation's option and Davenport's array: a list mixing them (in either
    key order) is read item by item as the model reads it."""
    rotations = []
    for system, davenport, system_first in items:
        rotation: dict[str, Any] = (
            {"type": "davenport", "axes": [[0, 0, 1]], "angles": [0.5], "intrinsic": True}
            if davenport
            else {"type": "quaternion", "wxyz": [1, 0, 0, 0]}
        )
        if system is not None:
            named = {"system" if davenport else "axes": system}
            rotation = {**named, **rotation} if system_first else {**rotation, **named}
        rotations.append(rotation)
    same_outcome(rs.ComposeRequest, orjson.dumps({"rotations": rotations}))


@pytest.mark.parametrize(
    "body",
    [
        b'[{"rotation": 1}]',
        b'{"rotation": {"type": "axis_angle", "axis": [0,0,1], "angle": 1}, "vectors": [[1,2,3]]}x',
        b'{"rotation": {"type": "axis_angle", "axis": [0,0,1], "angle": 1}, "vectors": [[1,2,3]',
        b'{"rotation" {"type": "axis_angle"}, "vectors": [[1,2,3]]}',
        b'{"rotation": {"type": "axis_angle", "axis": [0,0,1], "angle": 1},'
        b' "vectors": [[1,NaN,3]]}',
        b'{"rotation": {"type": "axis_angle", "axis": [0,0,1], "angle": 1}, "vectors": [[1,2,3]],'
        b' "junk": [' + b"[" * 70 + b"]" * 70 + b"]}",
    ],
)
def test_bodies_that_are_not_json_are_400_both_ways(body: bytes) -> None:
    small, large = outcome(rs.ApplyRequest, body, False), outcome(rs.ApplyRequest, body, True)
    assert large[0] == small[0] == (400 if body[0:1] == b"{" else 422)


def test_a_large_clean_batch_is_parsed_into_one_array() -> None:
    vectors = np.random.default_rng(2).normal(size=(2000, 3))
    body = orjson.dumps(
        {"rotation": ROTATION, "vectors": vectors}, option=orjson.OPT_SERIALIZE_NUMPY
    )
    parsed = parse(rs.ApplyRequest, body, LIMIT)
    assert isinstance(parsed.vectors, np.ndarray)
    assert parsed.vectors.tobytes() == vectors.tobytes()
    same_outcome(rs.ApplyRequest, body)


def test_the_fields_read_apart_follow_the_models() -> None:
    paths = {field.path for field in batch_fields(rs.ApplyRequest)}
    assert {("vectors",), ("rotation", "wxyz"), ("rotation", "angles")} <= paths
    assert {field.path for field in batch_fields(qs.UnaryRequest)} == {
        ("quaternion", "wxyz"),
        ("quaternion", "xyzw"),
    }
    assert batch_fields(rs.ComposeRequest) == ()  # items of a list are not members
    assert set(list_fields(rs.ComposeRequest)) == {("rotations",), ("output", "include")}
    assert set(list_fields(qs.MultiplyRequest)) == {("factors",)}


# --- what a large body's reading answers at once ---------------------------------------

BIG = 1 << 17  # over LARGE_BODY_BYTES: the real threshold, no patching


def padded(prefix: bytes, unit: bytes, suffix: bytes, size: int = BIG) -> bytes:
    return prefix + unit * ((size - len(prefix) - len(suffix)) // len(unit) + 1) + suffix


def problem(model: type[BaseModel], body: bytes, limit: int = LIMIT) -> ProblemError:
    assert len(body) > validation.LARGE_BODY_BYTES
    with pytest.raises(ProblemError) as raised:
        parse(model, body, limit)
    return raised.value


Q = b'"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}'


def test_a_list_over_the_limit_is_413_before_it_is_parsed() -> None:
    body = padded(b'{"rotations": [', b'{"type": "quaternion", "wxyz": [1, 0, 0, 0]},', b"1]}")
    found = problem(rs.ComposeRequest, body, limit=100)
    assert found.status == 413 and found.detail.startswith("/rotations has ")
    body = padded(b"{" + Q + b', "vectors": [', b"[1, 2, 3],", b"[1, 2, 3]]}")
    found = problem(rs.ApplyRequest, body, limit=100)
    assert found.status == 413 and found.detail.startswith("/vectors has ")


def test_a_long_string_is_answered_with_a_stand_in() -> None:
    body = b'{"rotation": {"type": "quaternion", "wxyz": "' + b"x" * BIG + b'"}}'
    found = problem(rs.ConvertRequest, body)
    assert found.status == 422
    assert found.errors == [
        {
            "pointer": "/rotation/wxyz",
            "detail": "expected 4 numbers [w, x, y, z] or a batch of N × 4, got a string",
        }
    ]
    body = b'{"rotation": {"type": "' + b"x" * BIG + b'"}}'
    assert f"a string of {BIG} bytes" in problem(rs.ConvertRequest, body).detail
    bad = b'{"rotation": {"type": "quaternion", "wxyz": "' + b"\\q" * BIG + b'"}}'
    assert problem(rs.ConvertRequest, bad).status == 400


def test_a_string_in_a_batch_is_answered_where_it_is() -> None:
    body = padded(b"{" + Q + b', "vectors": [', b"[1, 2, 3],", b'[1, 2, "x"]]}')
    found = problem(rs.ApplyRequest, body)
    rows = (len(body) - len(Q) - 20) // 10
    assert found.status == 422
    assert found.errors is not None
    pointer = found.errors[0]["pointer"]
    assert pointer.endswith("/2") and abs(int(pointer.split("/")[2]) - rows) < 5
    assert found.errors[0]["detail"] == "must be a number, got a string"


def test_an_object_with_too_many_members_is_422_at_it() -> None:
    body = padded(b"{" + Q + b", ", b'"k": 1, ', b'"z": 1}')
    found = problem(rs.ConvertRequest, body)
    assert found.status == 422 and found.detail.startswith("the body: has more than")


def test_an_array_where_no_list_belongs_is_cut_and_reported_at_its_key() -> None:
    body = padded(b"{" + Q + b', "junk": [', b"[[]], ", b"1]}")
    found = problem(rs.ConvertRequest, body)
    assert found.errors == [{"pointer": "/junk", "detail": "unknown field 'junk'"}]


def test_an_invalid_list_item_is_reported_with_its_index() -> None:
    body = padded(b'{"factors": [', b'{"wxyz": [1, 0, 0, 0]}, ', b'{"wxyz": [1, 0]}]}')
    found = problem(qs.MultiplyRequest, body)
    assert found.errors is not None
    count = (len(body) - 30) // 24
    index = int(found.errors[0]["pointer"].split("/")[2])
    assert abs(index - count) < 5 and found.errors[0]["pointer"].endswith("/wxyz")


def test_a_large_uniform_list_is_read_as_columns() -> None:
    factors = [{"xyzw": [0.0, 0.0, 0.6, 0.8]}, {"xyzw": [1, 2, 3, 4e-300]}] * 5000
    parsed = parse(qs.MultiplyRequest, orjson.dumps({"factors": factors}), LIMIT)
    assert isinstance(parsed.factors, ListColumns)
    (kind,) = parsed.factors.kinds
    assert kind.arrays["xyzw"].shape == (10_000, 4)
    assert plain(parsed.factors[1]) == {
        "wxyz": None,
        "xyzw": [1.0, 2.0, 3.0, 4e-300],
        "algebra": "hamilton",
    }
    # An algebra is part of an item's kind: JPL items are read as columns with theirs,
    # items of two algebras as two kinds (the operation refuses them).
    jpl = [{**factor, "algebra": "jpl"} for factor in factors]
    parsed = parse(qs.MultiplyRequest, orjson.dumps({"factors": jpl}), LIMIT)
    assert isinstance(parsed.factors, ListColumns) and parsed.factors[7].algebra == "jpl"
    mixed = jpl[:-1] + factors[-1:]
    parsed = parse(qs.MultiplyRequest, orjson.dumps({"factors": mixed}), LIMIT)
    assert isinstance(parsed.factors, ListColumns)
    assert [len(kind.rows) for kind in parsed.factors.kinds] == [9999, 1]
    assert parsed.factors[9999].algebra == "hamilton"
    rotations = [
        {"type": "quaternion", "wxyz": [1, 0, 0, 0]},
        {"type": "matrix", "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
    ] * 3000
    parsed = parse(rs.ComposeRequest, orjson.dumps({"rotations": rotations}), LIMIT)
    assert isinstance(parsed.rotations, ListColumns)  # two kinds, each its columns
    assert [kind.rows[:2].tolist() for kind in parsed.rotations.kinds] == [[0, 2], [1, 3]]
    assert plain(parsed.rotations[5])["matrix"] == [[1, 0, 0], [0, 1, 0], [0, 0, 1]]


R = b'{"type": "quaternion", "wxyz": [1, 0, 0, 0]}'


ROW = b"[0.123456789,0.5,-0.25]"
FOUND_IN_REVIEW = {
    # Items of a like list whose lengths only add up (4 + 5 + 3 = 3 × 4).
    "lengths add up": (
        qs.MultiplyRequest,
        b'{"factors": [{"wxyz": [1,2,3,4]}, {"wxyz": [1,2,3,4,5]}, {"wxyz": [6,7,8]}]}',
    ),
    "matrix rows add up": (
        rs.ComposeRequest,
        b'{"rotations": [{"type": "matrix", "matrix": [[1,0,0,0],[1,0],[0,0,1]]},'
        b' {"type": "matrix", "matrix": [[1,0,0],[0,1,0],[0,0,1]]}]}',
    ),
    # What a later duplicate key shadows still keeps the JSON rules...
    "shadowed NaN": (
        rs.ApplyRequest,
        b'{"rotation": ' + R + b', "vectors": [[1,2,3],[1,2,NaN],[tru]], "vectors": [1,2,3]}',
    ),
    "shadowed tail": (
        rs.ApplyRequest,
        b'{"rotation": '
        + R
        + b', "vectors": [1,2,3], "convention": ['
        + b"0," * 70
        + b'01, @@], "convention": "active"}',
    ),
    # ...and is not validated: the later value counts.
    "shadowed list": (
        rs.ComposeRequest,
        b'{"rotations": [{"type": "nope"}], "rotations": [' + R + b"]}",
    ),
    # A trailing comma just past the first piece of a batch that is otherwise clean.
    "trailing comma": (
        rs.ApplyRequest,
        b'{"vectors": [' + b",".join([ROW] * 43691) + b",],"
        b' "rotation": {"type": "quaternion", "wxyz": [[1,0,0,0]]}}',
    ),
}


@pytest.mark.parametrize("case", sorted(FOUND_IN_REVIEW))
def test_what_a_review_found(case: str) -> None:
    model, body = FOUND_IN_REVIEW[case]
    same_outcome(model, body)
