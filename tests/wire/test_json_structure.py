"""Where a JSON value ends, found with numpy (service.wire.json_structure), against
Python's own reading of random JSON texts, with windows and groups of every size."""

from __future__ import annotations

import json
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from service.wire import json_structure
from service.wire.json_structure import extent

# Strings full of what a scanner can trip on: quotes, backslash runs, brackets, commas.
tricky = st.text(alphabet=st.sampled_from(list('ab"\\[]{},: é\u2028')), max_size=8)
scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=False), tricky)
values = st.recursive(
    scalars,
    lambda children: st.lists(children, max_size=4) | st.dictionaries(tricky, children, max_size=4),
    max_leaves=25,
)


def depth_of(value: Any) -> int:
    if isinstance(value, list):
        return 1 + max(map(depth_of, value), default=0)
    if isinstance(value, dict):
        return 1 + max(map(depth_of, value.values()), default=0)
    return 0


@given(
    st.lists(values, max_size=5) | st.dictionaries(tricky, values, max_size=5),
    st.sampled_from([1, 2, 3, 7, 64, 1 << 20]),
    st.integers(1, 40),
    st.booleans(),
    st.booleans(),
)
def test_extent_agrees_with_the_parser(
    value: Any, window: int, group: int, compact: bool, ascii_only: bool
) -> None:
    separators = (",", ":") if compact else (", ", ": ")
    text = json.dumps(value, separators=separators, ensure_ascii=ascii_only).encode()
    body = b'  {"before": "\\\\\\"]", "value": ' + text + b' , "after": [1]}'
    start = body.index(text)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(json_structure, "WINDOW_BYTES", window)
        found = extent(body, start, group)
    assert found is not None
    assert found.end == start + len(text)
    assert found.items(body) == len(value)
    assert found.depth == depth_of(value)
    if isinstance(value, list):
        items = []
        for begin, stop in found.groups():
            items += json.loads(b"[" + body[begin:stop] + b"]")
        assert items == value


@pytest.mark.parametrize("text", [b'[1, "]"', b"[[1, 2]", b'{"a": "}\\"}'])
def test_a_value_that_never_closes_has_no_extent(text: bytes) -> None:
    assert extent(text, 0) is None


@given(st.lists(values, min_size=2, max_size=6), st.sampled_from([1, 5, 1 << 20]))
def test_extent_from_inside_a_container_reads_its_rest(items: list[Any], window: int) -> None:
    text = json.dumps(items).encode()
    after_first = len(json.dumps(items[:1]).encode()) - 1  # the comma after the first item
    assert text[after_first : after_first + 1] == b","
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(json_structure, "WINDOW_BYTES", window)
        found = extent(text, after_first + 1, 7, inside=True)
    assert found is not None and found.end == len(text)
    rest = []
    for begin, stop in found.groups():
        rest += json.loads(b"[" + text[begin:stop] + b"]")
    assert rest == items[1:]
