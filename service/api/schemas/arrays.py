"""Numeric array fields that may carry one leading batch dimension.

A field annotated ``Annotated[Any, ItemArray(...)]`` takes one item (``[x, y, z]``) or a
batch of N of them (``[[x, y, z], ...]``, N >= 0: ``[]`` is an empty batch).
Validation is one pass in Python over what the JSON parser made, and reports
ONE error per wrong array, at the array's own pointer, saying what was
expected and what came ("expected 4 numbers [w, x, y, z] or a batch of
N × 4, got 3 numbers"); a value that is not a number is reported at its own
position. A single item comes out as a tuple of floats (nested for a matrix),
for the core's one-item path; a batch as a float64 array ``(N, *item)``.

The JSON schema of each field is a named component, ``<Name>OrBatch``, a
``oneOf`` of the item (``<Name>``) and the batch (``<Name>Batch``), every
number ``format: double``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import chain
from typing import Any

import numpy as np
from pydantic import GetCoreSchemaHandler
from pydantic.fields import FieldInfo
from pydantic_core import PydanticCustomError, core_schema

from ...core import InvalidValueError
from .base import NUMBER

#: An item length that varies (Euler angles: one per letter): any length >= 1.
ANY_LENGTH = None


@dataclass(frozen=True)
class ItemArray:
    """What one item of a batchable array field is.

    ``shape`` is the item's shape (``(4,)``, ``(3, 3)``, ``()`` for a number;
    ``ANY_LENGTH`` for a length that varies); ``name`` names its spec
    components; ``expected`` says in words what an item is, for errors
    ("4 numbers [w, x, y, z]").
    """

    name: str
    shape: tuple[int | None, ...]
    expected: str
    description: str
    #: Fields whose items are written otherwise (a quaternion's wxyz and xyzw: one type
    #: in SDKs, two orders in words), as (field name, expected) pairs.
    expected_in: tuple[tuple[str, str], ...] = ()

    def expected_for(self, field: str | None) -> str:
        return dict(self.expected_in).get(field or "", self.expected)

    @property
    def depth(self) -> int:
        """How deep lists nest in one item: 0 for a number, 1 for a vector, 2 for a matrix."""
        return len(self.shape)

    def batch_text(self) -> str:
        """The shape of a batch in words: "N × 4", "N × 3 × 3", "N numbers"."""
        if not self.shape:
            return "N numbers"
        sizes = ["k" if n is None else str(n) for n in self.shape]
        return " × ".join(["N", *sizes])

    def error(self, got: str, field: str | None = None) -> PydanticCustomError:
        """The one error of a wrong array, at the array's own pointer."""
        return PydanticCustomError(
            "array_shape",
            "expected {expected} or a batch of {batch}, got {got}",
            {"expected": self.expected_for(field), "batch": self.batch_text(), "got": got},
        )

    def checked(self, array: np.ndarray, field: str) -> np.ndarray:
        """``array`` (from a .npy body) if it is an item or a batch of items; else
        :class:`~service.core.InvalidValueError`, as for a JSON array. Its values are
        the core's to check (finite, in range), as they are for any array it takes."""
        item_shape = array.shape[array.ndim - self.depth :] if array.ndim >= self.depth else ()
        fits = array.ndim in (self.depth, self.depth + 1) and all(
            size >= 1 if expected is None else size == expected
            for size, expected in zip(item_shape, self.shape, strict=True)
        )
        if not fits:
            shape = " × ".join(map(str, array.shape)) if array.shape else "a number"
            got = (
                f"{array.shape[0]} numbers"
                if array.ndim == 1
                else (shape if array.ndim == 0 else f"a {shape} array")
            )
            raise InvalidValueError(
                f"expected {self.expected_for(field)} or a batch of {self.batch_text()}, got {got}"
            )
        return array

    def item_schema(self) -> dict[str, Any]:
        schema: dict[str, Any] = dict(NUMBER)
        for size in reversed(self.shape):
            schema = {"type": "array", "items": schema}
            if size is None:
                schema["minItems"] = 1
            else:
                schema["minItems"] = schema["maxItems"] = size
        return schema

    def __get_pydantic_core_schema__(self, source: Any, handler: GetCoreSchemaHandler) -> Any:
        """A field annotated ``Annotated[Any, item]`` validates as :func:`validator` says,
        and is documented by the named component ``<name>OrBatch``."""
        return core_schema.with_info_plain_validator_function(
            validator(self),
            ref=f"{self.name}OrBatch",
            metadata={"pydantic_js_functions": [lambda _schema, _handler: self.schema()]},
        )

    def schema(self) -> dict[str, Any]:
        item = {**self.item_schema(), "title": self.name, "description": self.description}
        batch = {
            "type": "array",
            "items": self.item_schema(),
            "title": f"{self.name}Batch",
            "description": f"A batch of N (N >= 0): {self.batch_text()}.",
        }
        return {
            "oneOf": [item, batch],
            "description": f"{self.description} One item, or a batch of N ({self.batch_text()}).",
        }


def _number(value: Any) -> float | None:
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
    shape = _shape(value)
    for index, part in enumerate(value):
        if _shape(part) != shape[1:]:
            return f"a list of {len(value)} whose item {index} is {describe(part)}"
    if len(shape) == 1:
        return f"{shape[0]} {'number' if shape[0] == 1 else 'numbers'}"
    return f"a {' × '.join(map(str, shape))} array"


def _shape(value: Any) -> tuple[int, ...]:
    """The nesting of ``value`` along its first items: (3, 3) for a matrix, () for a number."""
    shape = []
    node = value
    while isinstance(node, list):
        shape.append(len(node))
        if not node:
            break
        node = node[0]
    return tuple(shape)


def _matches(value: Any, shape: tuple[int | None, ...]) -> bool:
    """Whether ``value`` nests as ``shape`` (the numbers themselves not checked)."""
    if not shape:
        return not isinstance(value, list)
    if not isinstance(value, list):
        return False
    size = shape[0]
    if (size is None and not value) or (size is not None and len(value) != size):
        return False
    return all(_matches(part, shape[1:]) for part in value)


def _leaves(rows: list[Any], shape: tuple[int | None, ...]) -> list[Any] | None:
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


def _bad(leaf: Any) -> bool:
    number = _number(leaf)
    return number is None or not math.isfinite(number)


def _first_bad_number(value: Any, shape: tuple[int | None, ...]) -> tuple[tuple[int, ...], Any]:
    """(position, value) of the first leaf that is not a finite float64 number."""
    if not shape:
        return (), value
    for index, part in enumerate(value):
        where, leaf = _first_bad_number(part, shape[1:])
        if _bad(leaf):
            return (index, *where), leaf
    return (), 0.0


def _number_error(value: Any, shape: tuple[int | None, ...]) -> PydanticCustomError:
    where, leaf = _first_bad_number(value, shape)
    if _number(leaf) is not None:
        return PydanticCustomError(
            "number_range", "number is outside the float64 range", {"where": where}
        )
    return PydanticCustomError(
        "number_type", "must be a number, got {got}", {"got": describe(leaf), "where": where}
    )


def _rows_error(item: ItemArray, rows: list[Any], field: str | None) -> PydanticCustomError:
    """The error of a batch some item of which does not nest as an item."""
    for index, row in enumerate(rows):
        if not _matches(row, item.shape):
            if index == 0:
                return item.error(describe(rows), field)
            return item.error(f"a batch whose item {index} is {describe(row)}", field)
    return item.error("a batch of items of different lengths", field)


def _single(value: Any, shape: tuple[int | None, ...]) -> Any:
    """One item as (nested) tuples of finite floats, or None if it is not a clean one.

    The common case of a small request, in plain Python: no numpy call for 4 numbers.
    """
    if not shape:
        kind = type(value)
        if kind is float:
            return value if math.isfinite(value) else None
        if kind is int:
            try:
                return float(value)
            except OverflowError:
                return None
        return None
    size = shape[0]
    if type(value) is not list or (len(value) != size if size is not None else not value):
        return None
    parts = tuple(_single(part, shape[1:]) for part in value)
    return None if None in parts else parts


def validator(item: ItemArray) -> Any:
    """The validation of one batchable field of items ``item`` (see the module docstring)."""

    def validate(value: Any, info: core_schema.ValidationInfo) -> Any:
        field = info.field_name
        if isinstance(value, np.ndarray):
            return value  # parsed apart from the model (service.wire.json_arrays, .npy)
        node = value
        for _ in range(item.depth):
            node = node[0] if isinstance(node, list) and node else None
        batched = isinstance(node, list) or (isinstance(value, list) and not value)
        if not batched:
            single = _single(value, item.shape)
            if single is not None:
                return single
        rows = value if batched else [value]
        leaves = _leaves(rows, item.shape)
        if leaves is None:
            raise _rows_error(item, rows, field) if batched else item.error(describe(value), field)
        shape = (ANY_LENGTH, *item.shape) if batched else item.shape
        kinds = set(map(type, leaves))
        if list in kinds:  # nested deeper than an item
            raise item.error(describe(value), field)
        if kinds - {float, int}:
            raise _number_error(value, shape)
        try:
            array = np.array(leaves, dtype=np.float64)
        except OverflowError:  # an integer beyond float64
            raise _number_error(value, shape) from None
        if not batched or not np.isfinite(array).all():  # a number beyond float64
            raise _number_error(value, shape)
        sizes = [len(rows)]
        node = rows[0] if rows else None
        for size in item.shape:
            sizes.append(len(node) if isinstance(node, list) else (size or 0))
            node = node[0] if isinstance(node, list) and node else None
        return array.reshape(sizes)

    return validate


def item_of(field: FieldInfo) -> ItemArray | None:
    """The :class:`ItemArray` a model field declares, if it is a batchable array field."""
    return next((meta for meta in field.metadata if isinstance(meta, ItemArray)), None)
