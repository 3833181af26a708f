"""What a parsed JSON value is, for the errors of array fields: its nesting, its shape
in words, its first value that is not a finite float64 number."""

from __future__ import annotations

import math
from itertools import chain
from typing import Any

from pydantic_core import PydanticCustomError


def number_of(value: Any) -> float | None:
    """The float of a JSON number (ints included, bools not); None if not one."""
    kind = type(value)
    if kind is float:
        return value  # type: ignore[no-any-return]
    if kind is int:
        try:
            return float(value)
        except OverflowError:
            return math.inf  # beyond float64: reported as out of range
    return None


def describe(value: Any) -> str:
    """What a JSON value is, for an error: "3 numbers", "a 1 × 1 × 4 array", "a string",
    "a list of 3 whose item 1 is 2 numbers"."""
    if isinstance(value, bool):
        return "true or false"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, dict):
        return "an object"
    if value is None:
        return "null"
    shape = shape_of(value)
    for index, part in enumerate(value):
        if shape_of(part) != shape[1:]:
            return f"a list of {len(value)} whose item {index} is {describe(part)}"
    if len(shape) == 1:
        return f"{shape[0]} {'number' if shape[0] == 1 else 'numbers'}"
    return f"a {' × '.join(map(str, shape))} array"


def shape_of(value: Any) -> tuple[int, ...]:
    """The nesting of ``value`` along its first items: (3, 3) for a matrix, () for a number."""
    shape = []
    node = value
    while isinstance(node, list):
        shape.append(len(node))
        if not node:
            break
        node = node[0]
    return tuple(shape)


def matches(value: Any, shape: tuple[int | None, ...]) -> bool:
    """Whether ``value`` nests as ``shape`` (the numbers themselves not checked)."""
    if not shape:
        return not isinstance(value, list)
    if not isinstance(value, list):
        return False
    size = shape[0]
    if (size is None and not value) or (size is not None and len(value) != size):
        return False
    return all(matches(part, shape[1:]) for part in value)


def leaves_of(rows: list[Any], shape: tuple[int | None, ...]) -> list[Any] | None:
    """The leaves of ``rows`` (a list of items of ``shape``), level by level in passes
    that run in C; None where an item does not nest as ``shape``, or rows differ in length."""
    level = rows
    for size in shape:
        if set(map(type, level)) - {list}:
            return None
        lengths = set(map(len, level))
        if len(lengths) > 1 or (size is not None and lengths - {size}) or lengths == {0}:
            return None
        level = list(chain.from_iterable(level))
    return level


def not_finite_number(leaf: Any) -> bool:
    number = number_of(leaf)
    return number is None or not math.isfinite(number)


def first_bad_number(value: Any, shape: tuple[int | None, ...]) -> tuple[tuple[int, ...], Any]:
    """(position, value) of the first leaf that is not a finite float64 number."""
    if not shape:
        return (), value
    for index, part in enumerate(value):
        where, leaf = first_bad_number(part, shape[1:])
        if not_finite_number(leaf):
            return (index, *where), leaf
    return (), 0.0


def number_error(value: Any, shape: tuple[int | None, ...]) -> PydanticCustomError:
    where, leaf = first_bad_number(value, shape)
    if number_of(leaf) is not None:
        return PydanticCustomError(
            "number_range", "number is outside the float64 range", {"where": where}
        )
    return PydanticCustomError(
        "number_type", "must be a number, got {got}", {"got": describe(leaf), "where": where}
    )
