"""A large list of objects read as float64 columns, kind by kind.

A compose of a million rotations, or a product of a million factors, is a
list of small objects, most often of a few kinds that differ only in their
numbers: ``{"type": "quaternion", "wxyz": [...]}`` again and again, or two
orders of quaternions taking turns. Validated one by one and kept, each costs
a model instance and its Python floats (about 1.1 KB and 8 µs an item, 60
times the body). Here instead a group of items (about 256 KiB of text,
:class:`~service.wire.json_items.RawItems`) is parsed and its items sorted by
their keys and by the values of their other fields (a type, an order, a
flag): the first item of each sort is validated by the model, and stands for
every item of it, whose numbers become float64 columns, one array
``(n, *item)`` per array field, the same bits as the field validator reads
(orjson and pydantic both round correctly). The sorts that validate alike
(the same model, options and item shapes: a *kind*, :func:`kind_of`, the
one the conversion of a list groups its items by) share their columns.

A group whose items the columns do not take (an item that is no object, a
value that is not a finite number, a sort whose first item the model
refuses, a batched item) is validated whole by the model: a fault there ends
the reading, with its pointer (so a list of a million like items and a bad
last one costs the columns, not a million models); of a valid one, the
single items join the kinds' columns and the batched ones (each its own N
rows) are kept as models, read again once the whole list has been read
without a fault. Memory holds the columns and one group's objects at a time.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from itertools import chain
from typing import Any, overload

import numpy as np
import orjson
from pydantic import BaseModel, TypeAdapter, ValidationError

from ..core.arrays import FloatArray
from ..wire.json_items import RawItems, load_group
from .collection_pause import cycles_uncollected
from .schemas.arrays import item_of

Kind = tuple[Any, ...]
#: What a group's validation by the model found wrong: pydantic's errors and the items.
Faults = tuple[ValidationError, list[Any], int, int]


def array_names(model: type[BaseModel]) -> frozenset[str]:
    """The batchable array fields of ``model``."""
    return frozenset(name for name, info in model.model_fields.items() if item_of(info))


def _item_shape(item: Any) -> tuple[int, ...] | None:
    """The shape of a single item (nested tuples of floats), or None if it is not given."""
    if item is None:
        return None
    shape = []
    while isinstance(item, tuple):
        shape.append(len(item))
        item = item[0] if item else None
    return tuple(shape)


def kind_of(item: BaseModel) -> Kind:
    """Single items of one kind convert together: the same model, options, and arrays given
    and of one shape (Davenport angles about 2 axes do not stack with 3). Hashable as long
    as the options are (they are strings, flags and numbers)."""
    names = array_names(type(item))
    return (
        type(item),
        tuple(
            (name, _item_shape(getattr(item, name)) if name in names else getattr(item, name))
            for name in type(item).model_fields
        ),
    )


def is_batched(item: BaseModel) -> bool:
    """Whether an item holds a batch (its own N rows) in an array field."""
    return any(isinstance(getattr(item, name), np.ndarray) for name in array_names(type(item)))


@dataclass
class Columns:
    """The single items of one kind: ``template`` but for the values of its array fields,
    which ``arrays`` holds as columns ``(n, *item)``, for the list's items ``rows`` (a
    range where they follow each other, as in a list of one kind)."""

    template: BaseModel
    arrays: dict[str, FloatArray]
    rows: np.ndarray | range

    @property
    def index(self) -> np.ndarray | slice:
        """``rows`` as an index of the list's arrays."""
        if isinstance(self.rows, range):
            return slice(self.rows.start, self.rows.stop)
        return self.rows

    def stacked(self) -> BaseModel:
        """The template with every array field a batch of its items' values."""
        return type(self.template).model_construct(**{**dict(self.template), **self.arrays})

    def item(self, row: int) -> BaseModel:
        values = {name: _single(column[row]) for name, column in self.arrays.items()}
        return type(self.template).model_construct(**{**dict(self.template), **values})


class ListColumns(Sequence[BaseModel]):
    """The items of a large body's list: its single items as :class:`Columns`, a kind
    each (in the order of each kind's first item), and its batched items as models."""

    def __init__(self, size: int, kinds: list[Columns], batched: dict[int, BaseModel]) -> None:
        self.size = size
        self.kinds = kinds
        self.batched = batched  # by index, in order
        self._where: tuple[np.ndarray, np.ndarray] | None = None

    def __len__(self) -> int:
        return self.size

    def entries(self) -> list[tuple[int, Columns | BaseModel]]:
        """Each kind's columns and each batched item, by the index of its first item."""
        found: list[tuple[int, Columns | BaseModel]] = [
            (int(kind.rows[0]), kind) for kind in self.kinds
        ]
        found += self.batched.items()
        return sorted(found, key=lambda entry: entry[0])

    @overload
    def __getitem__(self, index: int) -> BaseModel: ...
    @overload
    def __getitem__(self, index: slice) -> Sequence[BaseModel]: ...
    def __getitem__(self, index: int | slice) -> BaseModel | Sequence[BaseModel]:
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(self.size))]
        index = range(self.size)[index]
        if index in self.batched:
            return self.batched[index]
        kind, row = (int(part[index]) for part in self._places())
        return self.kinds[kind].item(row)

    def __iter__(self) -> Iterator[BaseModel]:
        return (self[i] for i in range(self.size))

    def _places(self) -> tuple[np.ndarray, np.ndarray]:
        """For each index, its kind and its row there (made when first asked)."""
        if self._where is None:
            kind_at = np.full(self.size, -1, dtype=np.int32)
            row_at = np.zeros(self.size, dtype=np.int64)
            for number, kind in enumerate(self.kinds):
                kind_at[kind.index] = number
                row_at[kind.index] = np.arange(len(kind.rows))
            self._where = (kind_at, row_at)
        return self._where


def _single(value: np.ndarray) -> Any:
    """One item as the field validator gives a single: a float or (nested) tuples."""
    if value.ndim == 0:
        return float(value)
    return tuple(_single(part) for part in value)


@dataclass
class _Kind:
    """A kind's columns as they are read, a group's piece at a time."""

    template: BaseModel
    rows: list[np.ndarray | range] = field(default_factory=list)
    arrays: dict[str, list[FloatArray]] = field(default_factory=dict)

    def add(self, rows: np.ndarray | range, arrays: dict[str, FloatArray]) -> None:
        if isinstance(rows, np.ndarray) and rows[-1] - rows[0] == len(rows) - 1:
            rows = range(int(rows[0]), int(rows[-1]) + 1)  # consecutive: no array of them
        last = self.rows[-1] if self.rows else None
        if isinstance(last, range) and isinstance(rows, range) and last.stop == rows.start:
            self.rows[-1] = range(last.start, rows.stop)
        else:
            self.rows.append(rows)
        for name, array in arrays.items():
            self.arrays.setdefault(name, []).append(array)

    def columns(self) -> Columns:
        rows: np.ndarray | range = self.rows[0]
        if len(self.rows) > 1:
            rows = np.concatenate([np.asarray(part) for part in self.rows])
        arrays = {}
        for name, pieces in self.arrays.items():
            arrays[name] = pieces[0] if len(pieces) == 1 else np.concatenate(pieces)
            pieces.clear()  # each piece let go once joined: not all of them twice
        return Columns(self.template, arrays, rows)


class _Reading:
    """One list's reading (see :func:`list_columns`)."""

    def __init__(self, adapter: TypeAdapter[Any], models: Sequence[type[BaseModel]]) -> None:
        self.adapter = adapter
        self.arrays = frozenset(chain.from_iterable(map(array_names, models)))
        self.kinds: dict[Kind, _Kind] = {}
        #: The first item of a sort (keys, then options) validated: its kind, or None
        #: where the model refuses it or it is batched.
        self.sorts: dict[tuple[Any, ...], Kind | None] = {}
        #: Groups holding batched items: (start, stop, index of the group's first item).
        self.batched_groups: list[tuple[int, int, int]] = []

    def group(
        self, body: bytes | bytearray, start: int, stop: int, offset: int
    ) -> tuple[int, Faults | None]:
        """Read the items at ``body[start:stop]``, the first of them the list's item
        ``offset``: how many there were, and the model's errors if any is invalid."""
        items = load_group(body, start, stop)
        if self._columns(items, offset):
            return len(items), None
        text = b"".join((b"[", memoryview(body)[start:stop], b"]"))
        try:
            models = self.adapter.validate_json(text)
        except ValidationError as error:
            return len(items), (error, items, start, offset)
        batched = False
        singles: dict[Kind, tuple[BaseModel, list[int], dict[str, list[Any]]]] = {}
        for index, model in enumerate(models):
            kind = None if is_batched(model) else _hashable_kind(model)
            if kind is None:
                batched = True
                continue
            given = self._given(model)
            _, rows, values = singles.setdefault(kind, (model, [], {name: [] for name in given}))
            rows.append(offset + index)
            for name in given:
                values[name].append(getattr(model, name))
        for kind, (model, rows, values) in singles.items():
            arrays = {name: np.array(column, dtype=np.float64) for name, column in values.items()}
            self._kind(kind, model).add(np.array(rows), arrays)
        if batched:
            self.batched_groups.append((start, stop, offset))
        return len(items), None

    def _given(self, model: BaseModel) -> list[str]:
        return [name for name in array_names(type(model)) if getattr(model, name) is not None]

    def _kind(self, kind: Kind, template: BaseModel) -> _Kind:
        if kind not in self.kinds:
            self.kinds[kind] = _Kind(template)
        return self.kinds[kind]

    def _columns(self, items: list[Any], offset: int) -> bool:
        """Whether the group's items were all taken as columns (else nothing was)."""
        sorts = _sorted(items, self.arrays)
        if sorts is None:
            return False
        found = []
        for sort, members in sorts:
            kind = self._sort_kind(sort, items[members[0]])
            if kind is None:
                return False
            model = self.kinds[kind].template
            arrays = {}
            for name in self._given(model):
                column = [items[i][name] for i in members]
                array = _numbers(column, _item_shape(getattr(model, name)) or ())
                if array is None:
                    return False
                arrays[name] = array
            found.append((kind, model, np.asarray(members) + offset, arrays))
        for kind, model, rows, arrays in found:
            self._kind(kind, model).add(rows, arrays)
        return True

    def _sort_kind(self, sort: tuple[Any, ...], first: dict[str, Any]) -> Kind | None:
        if sort not in self.sorts:
            model = self._validated(first)
            self.sorts[sort] = None if model is None else _hashable_kind(model)
            if model is not None and self.sorts[sort] is not None:
                self._kind(kind_of(model), model)
        return self.sorts[sort]

    def _validated(self, first: dict[str, Any]) -> BaseModel | None:
        """The first item of a sort validated by the model, if it is valid and single."""
        try:
            text = orjson.dumps([first])
        except TypeError:
            text = json.dumps([first]).encode()  # an integer beyond 64 bits
        try:
            (model,) = self.adapter.validate_json(text)
        except (ValidationError, ValueError):
            return None
        if not isinstance(model, BaseModel) or is_batched(model):
            return None
        return model

    def batched_items(self, body: bytes | bytearray) -> dict[int, BaseModel]:
        """The batched items, read again by the model, group by group."""
        found: dict[int, BaseModel] = {}
        for start, stop, offset in self.batched_groups:
            text = b"".join((b"[", memoryview(body)[start:stop], b"]"))
            for index, model in enumerate(self.adapter.validate_json(text)):
                if is_batched(model) or _hashable_kind(model) is None:
                    found[offset + index] = model
        return found


def _hashable_kind(model: BaseModel) -> Kind | None:
    kind = kind_of(model)
    try:
        hash(kind)
    except TypeError:
        return None
    return kind


def _sorted(items: list[Any], arrays: frozenset[str]) -> list[tuple[Kind, list[int]]] | None:
    """The group's items sorted by their keys and the values of their keys that are no
    array field, in the order of each sort's first item; None where an item is no object
    or such a value is no string, number or flag."""
    if set(map(type, items)) != {dict}:
        return None
    keys = list(map(tuple, items))
    by_keys: dict[tuple[str, ...], list[int]] = {}
    if keys.count(keys[0]) == len(keys):
        by_keys[keys[0]] = list(range(len(items)))
    else:
        for index, names in enumerate(keys):
            by_keys.setdefault(names, []).append(index)
    sorts: list[tuple[Kind, list[int]]] = []
    for names, members in by_keys.items():
        parts: list[tuple[tuple[Any, ...], list[int]]] = [((), members)]
        for name in names:
            split: list[tuple[tuple[Any, ...], list[int]]] = []
            for values, part in parts:
                column = [items[i][name] for i in part]
                kinds = set(map(type, column))
                if name in arrays:
                    # By their lengths: Davenport angles about 2 axes and about 3 are two
                    # kinds (their numbers are checked as the columns are made).
                    if kinds == {list}:
                        column = list(map(len, column))
                    elif kinds <= {int, float}:
                        column = [0] * len(column)  # numbers (the angles of axis-angle)
                    else:  # a string there is another model's option (axes, Davenport's array)
                        column = [len(v) if type(v) is list else _option(v) for v in column]
                    kinds = set(map(type, column))
                elif not kinds <= {str, bool, int, float}:
                    return None  # a list or an object where an option belongs
                # By type and value: true is 1 to Python, and the model tells them apart.
                if len(kinds) == 1 and column.count(column[0]) == len(column):
                    split.append(((*values, (name, type(column[0]), column[0])), part))
                    continue
                by_value: dict[Any, list[int]] = {}
                for index, value in zip(part, column, strict=True):
                    by_value.setdefault((type(value), value), []).append(index)
                split += [((*values, (name, *value)), more) for value, more in by_value.items()]
            parts = split
        sorts += [((names, values), part) for values, part in parts]
    return sorted(sorts, key=lambda sort: sort[1][0])


def _option(value: Any) -> Any:
    return value if type(value) is str else -1  # a string sorts by its value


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


def list_columns(
    adapter: TypeAdapter[Any], models: Sequence[type[BaseModel]], raw: RawItems
) -> tuple[ListColumns | None, Faults | None]:
    """The items of ``raw``, a list of objects of ``models``, as :class:`ListColumns`, or
    the model's errors of the first group with an invalid item (its items, where it
    starts in the body and the index of its first item, for the pointers)."""
    reading = _Reading(adapter, models)
    offset = 0
    for start, stop in raw.groups():
        with cycles_uncollected():
            count, faults = reading.group(raw.body, start, stop, offset)
        if faults is not None:
            return None, faults
        offset += count
    kinds = [kind.columns() for kind in reading.kinds.values() if kind.rows]
    kinds.sort(key=lambda kind: int(kind.rows[0]))
    return ListColumns(offset, kinds, reading.batched_items(raw.body)), None
