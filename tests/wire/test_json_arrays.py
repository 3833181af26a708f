"""Large JSON batches parsed apart (service.wire.json_arrays) change speed, never outcomes.

For any body, the fast path either declines (None) or gives exactly the
model's own result: the same values, bit for bit, in every field. Wherever
the model rejects a body the fast path declines, so errors stay the model's.
Batches are parsed in pieces; the piece size is made tiny here (a few bytes,
so a cut falls after nearly every item) as well as left at its default.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import orjson
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import BaseModel, ValidationError

from service.api.schemas import quaternions as qs
from service.api.schemas import rotations as rs
from service.api.validation import batch_fields
from service.wire import json_arrays
from service.wire.json_arrays import validate_with_arrays


@pytest.fixture(autouse=True, params=[1, 13, json_arrays.PIECE_BYTES], ids=["1", "13", "default"])
def _piece_size(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(json_arrays, "PIECE_BYTES", request.param)


def plain(value: Any) -> Any:
    """A model's field values as plain Python (arrays and tuples as lists)."""
    if isinstance(value, BaseModel):
        return {name: plain(getattr(value, name)) for name in type(value).model_fields}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, list | tuple):
        return [plain(item) for item in value]
    return value


def same_outcome(model: type[BaseModel], body: bytes) -> None:
    fast = validate_with_arrays(model, body, batch_fields(model))
    try:
        expected = model.model_validate_json(body)
    except ValidationError:
        assert fast is None, "the fast path accepted a body the model rejects"
        return
    if fast is None:
        return
    got, want = plain(fast), plain(expected)
    assert got == want
    # == cannot see the sign of zero: compare the floats' bits too.
    assert _float_bits(got) == _float_bits(want)


def _float_bits(value: Any) -> list[Any]:
    if isinstance(value, dict):
        return [(key, _float_bits(item)) for key, item in value.items()]
    if isinstance(value, list):
        return [_float_bits(item) for item in value]
    if isinstance(value, float):
        return [np.float64(value).tobytes()]
    return [value]


ROTATION = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 0.5}


def test_a_large_batch_takes_the_fast_path() -> None:
    vectors = np.random.default_rng(2).normal(size=(2000, 3))
    body = orjson.dumps(
        {"rotation": ROTATION, "vectors": vectors}, option=orjson.OPT_SERIALIZE_NUMPY
    )
    fast = validate_with_arrays(rs.ApplyRequest, body, batch_fields(rs.ApplyRequest))
    assert fast is not None
    assert isinstance(fast.vectors, np.ndarray)
    assert fast.vectors.tobytes() == vectors.tobytes()
    same_outcome(rs.ApplyRequest, body)


def test_batch_fields_follow_the_models() -> None:
    paths = {field.path for field in batch_fields(rs.ApplyRequest)}
    assert (
        ("vectors",) in paths and ("rotation", "wxyz") in paths and ("rotation", "angles") in paths
    )
    assert {field.path for field in batch_fields(qs.UnaryRequest)} == {
        ("quaternion", "wxyz"),
        ("quaternion", "xyzw"),
    }
    assert batch_fields(rs.ComposeRequest) == ()  # items of a list are not members


# Bodies around a batch: valid ones, and every way to be not quite one.
numbers = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.integers(-(2**70), 2**70).map(str),
    st.sampled_from(["-0", "0", "-0.0", "1e400", "-1e400", "1e-400", "1E+2", "0.1e1", "01", "1.",
                     ".5", "+1", "true", "false", "null", '"1"', "[]", "{}", "NaN"]),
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
    elif layout == "dup":
        body = f'{{"rotation": {rotation}, "vectors": {vectors}, "vectors": [[1, 2, 3]]}}'
    elif layout == "escaped":
        body = f'{{"rotation": {rotation}, "vect\\u006frs" : {vectors}}}'
    elif layout == "nested":
        body = f'{{"rotation": {{"type": "axis_angle", "axis": [0,0,1], "angle": 1, "vectors": {vectors}}}, "vectors": [1,2,3]}}'  # noqa: E501
    else:
        body = f'{{"rotation": {rotation}, "convention": "{json.dumps(vectors)[1:-1]}", "vectors": {vectors}}}'  # noqa: E501
    same_outcome(rs.ApplyRequest, body.encode())


@given(st.sampled_from(["wxyz", "xyzw"]), array_text(4))
def test_quaternion_bodies(order: str, values: str) -> None:
    same_outcome(
        rs.ConvertRequest, f'{{"rotation": {{"type": "quaternion", "{order}": {values}}}}}'.encode()
    )
    same_outcome(
        qs.UnaryRequest, f'{{"quaternion": {{"{order}": {values}}}, "order": "xyzw"}}'.encode()
    )


@given(array_text(3))
def test_matrix_and_euler_bodies(rows: str) -> None:
    matrices = "[" + ",".join([rows] * 2) + "]"
    same_outcome(
        rs.ConvertRequest, f'{{"rotation": {{"type": "matrix", "matrix": {matrices}}}}}'.encode()
    )
    euler = f'{{"type": "euler", "sequence": "zyx", "intrinsic": true, "angles": {rows}}}'
    euler = f'{{"rotation": {euler}}}'
    same_outcome(rs.ConvertRequest, euler.encode())


@given(array_text(1))
def test_angle_batches(rows: str) -> None:
    flat = rows.replace("[", "").replace("]", "")
    body = f'{{"rotation": {{"type": "axis_angle", "axis": [0, 0, 1], "angle": [{flat}]}}}}'
    same_outcome(rs.ConvertRequest, body.encode())


@pytest.mark.parametrize(
    "vectors",
    [
        "[[1,2,3]]",
        "[ [ 1 , 2 , 3 ] ,\n[-0, 1e-400, -1e-400] ]",
        "[[1E+2, 0.1e1, 9007199254740993], [-0.0, 5e-324, 1.7976931348623157e308]]",
        "[[123456789012345678901234567890, 1, 2]]",
    ],
)
@pytest.mark.parametrize("first", [True, False])
def test_clean_batches_take_the_fast_path(vectors: str, first: bool) -> None:
    rotation = json.dumps(ROTATION)
    members = [f'"vectors": {vectors}', f'"rotation": {rotation}']
    body = ("{" + ", ".join(members if first else members[::-1]) + "}").encode()
    assert validate_with_arrays(rs.ApplyRequest, body, batch_fields(rs.ApplyRequest)) is not None
    same_outcome(rs.ApplyRequest, body)


@pytest.mark.parametrize(
    "body",
    [
        b'[{"rotation": 1}]',
        b'{"rotation": {"type": "axis_angle", "axis": [0,0,1], "angle": 1}, "vectors": [[1,2,3]]}x',
        b'{"rotation": {"type": "axis_angle", "axis": [0,0,1], "angle": 1}, "vectors": [[1,2,3]',
        b'{"rotation" {"type": "axis_angle"}, "vectors": [[1,2,3]]}',
        b'{"vectors": [[1,2,3]], "vectors": [[1,2,3]]}',
    ],
)
def test_unusual_bodies_are_left_to_the_model(body: bytes) -> None:
    assert validate_with_arrays(rs.ApplyRequest, body, batch_fields(rs.ApplyRequest)) is None
