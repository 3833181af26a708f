"""A large list of objects that differ only in their numbers, read as columns.

A compose of a million rotations, or a product of a million factors, is a
list of small objects, usually all alike but for their numbers:
``{"type": "quaternion", "wxyz": [...]}`` again and again. Validated one by
one, each costs a model instance and its Python floats (about 1.1 KB and
8 µs an item, 60 times the body). Here instead, a group of items (about a
MiB of text, :class:`~service.wire.json_outline.RawItems`) is parsed by
orjson and is *uniform* when its items are objects with the same keys, and
the same values but for those of array fields, which hold numbers nested as
in the first item. Then the first item alone is validated by the model (its
fields, options and nesting are every item's), and the numbers of all items
become float64 columns, one array ``(n, *item)`` per array field, the same
bits as the field validator reads (orjson and pydantic both round correctly).

Anything else (a batched item, a ``true`` or a string among the numbers, a
number beyond float64, items of different kinds) is left to the model,
which says what is wrong with its pointer.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from itertools import chain
from typing import Any, overload

import numpy as np
import orjson
from pydantic import BaseModel, TypeAdapter, ValidationError

from ..core.arrays import FloatArray
from ..wire.json_items import RawItems
from ..wire.json_rules import has_long_number
from .schemas.arrays import item_of


class UniformItems(Sequence[BaseModel]):
    """``count`` items that are ``template`` but for the values of its array fields,
    which ``arrays`` holds as columns ``(count, *item)``."""

    def __init__(self, template: BaseModel, arrays: dict[str, FloatArray]) -> None:
        self.template = template
        self.arrays = arrays
        self.size = len(next(iter(arrays.values())))

    def __len__(self) -> int:
        return self.size

    @overload
    def __getitem__(self, index: int) -> BaseModel: ...
    @overload
    def __getitem__(self, index: slice) -> Sequence[BaseModel]: ...
    def __getitem__(self, index: int | slice) -> BaseModel | Sequence[BaseModel]:
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(self.size))]
        values = {name: _single(column[index]) for name, column in self.arrays.items()}
        return type(self.template).model_construct(**{**dict(self.template), **values})

    def __iter__(self) -> Iterator[BaseModel]:
        return (self[i] for i in range(self.size))

    def stacked(self) -> BaseModel:
        """The template with every array field a batch of all the items' values."""
        return type(self.template).model_construct(**{**dict(self.template), **self.arrays})


def _single(value: np.ndarray) -> Any:
    """One item as the field validator gives a single: a float or (nested) tuples."""
    if value.ndim == 0:
        return float(value)
    return tuple(_single(part) for part in value)


def uniform_items(adapter: TypeAdapter[Any], raw: RawItems) -> UniformItems | None:
    """The items of ``raw`` as columns, if every group of them is uniform with one
    template (see the module docstring); else None."""
    model: BaseModel | None = None
    template: dict[str, Any] = {}
    total = raw.place.items(raw.body)
    # One array per field for the whole list, filled a group at a time.
    arrays: dict[str, FloatArray] = {}
    filled = 0
    body = memoryview(raw.body)
    for start, stop in raw.groups():
        text = b"".join((b"[", body[start:stop], b"]"))
        if has_long_number(text):
            return None
        try:
            items = orjson.loads(text)
        except orjson.JSONDecodeError:
            return None  # not JSON, or integers beyond 64 bits: the model's to say
        del text
        if model is None:
            first = items[0] if items and isinstance(items[0], dict) else None
            model = _validated_first(adapter, first)
            if model is None or first is None:
                return None
            template = first
        group = _group_columns(items, template, model)
        if group is None or filled + len(items) > total:
            return None
        for name, array in group.items():
            if name not in arrays:
                arrays[name] = np.empty((total, *array.shape[1:]))
            arrays[name][filled : filled + len(items)] = array
        filled += len(items)
    if model is None or not arrays or filled != total:
        return None
    return UniformItems(model, arrays)


def _validated_first(adapter: TypeAdapter[Any], first: dict[str, Any] | None) -> BaseModel | None:
    """The first item validated by the model, if it is one single rotation or quaternion
    (no batch in it: a batch has its own N, not a column)."""
    if first is None:
        return None
    try:
        (model,) = adapter.validate_json(b"[" + orjson.dumps(first) + b"]")
    except (ValidationError, ValueError):
        return None
    if not isinstance(model, BaseModel):
        return None
    if any(isinstance(value, np.ndarray) for value in dict(model).values()):
        return None
    return model


def _group_columns(
    items: list[Any], template: dict[str, Any], model: BaseModel
) -> dict[str, FloatArray] | None:
    """The array fields of a group's items as columns, if the group is uniform with
    ``template`` (the list's first item); else None."""
    if set(map(type, items)) != {dict} or {tuple(item) for item in items} != {tuple(template)}:
        return None
    fields = type(model).model_fields
    columns: dict[str, FloatArray] = {}
    for name, value in template.items():
        column = [item[name] for item in items]
        field = fields.get(name)
        if field is None or item_of(field) is None:
            if len(set(map(type, column))) != 1 or column.count(value) != len(column):
                return None  # the same option in every item (a type, a sequence, a flag)
            continue
        array = _numbers(column, np.shape(value))
        if array is None:
            return None
        columns[name] = array
    return columns


def _numbers(column: list[Any], shape: tuple[int, ...]) -> FloatArray | None:
    """A column of single items of ``shape`` as float64 ``(n, *shape)``, if every leaf is
    a finite JSON number (no true or false: numpy would read them as 1 and 0)."""
    leaves: Any = column
    for size in shape:
        if set(map(type, leaves)) != {list} or set(map(len, leaves)) != {size}:
            return None  # not a list, or one of another length, at this level
        leaves = list(chain.from_iterable(leaves))
    if not set(map(type, leaves)) <= {int, float}:
        return None
    try:
        array = np.array(leaves, dtype=np.float64)
    except OverflowError:
        return None
    if array.size != len(column) * int(np.prod(shape)) or not np.isfinite(array).all():
        return None  # ragged, or beyond float64
    return array.reshape(len(column), *shape)
