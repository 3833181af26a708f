"""Large numeric batches in a JSON body, parsed straight into numpy instead of by pydantic.

Validating ``"vectors": [[x, y, z], ...]`` with a million items through the
request model builds a million Python tuples (and, for the batch-or-single
fields, a second copy of the whole array to find out which it is): about
1.3 µs and 400 bytes per vector, six times the body in memory. Here instead
(:mod:`.json_outline` finds the batches in the body):

1. A batch at an :class:`ArrayField` path opens with one more ``[`` than an
   item has; if it is clean, its end is the first run of as many ``]``.
2. The text there is parsed by orjson and numpy, a piece of about
   ``PIECE_BYTES`` at a time: accepted only if it is a single JSON value,
   holds no ``true``, ``false`` or string (numpy would read them as numbers)
   and no number longer than the contract allows, and makes a float64 array
   of the batch shape ``(N, *item)``, N >= 1, all finite. That is exactly
   what the request model accepts for the field (JSON numbers; ints read as
   floats; a number beyond float64 is invalid), and both parsers round
   correctly, so the values are the same bits.

Anything else (None here) is left to the model's array validator, which
reads such a batch a group of items at a time.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from itertools import chain
from typing import Any

import numpy as np
import orjson

from ..core.arrays import FloatArray
from .json_rules import has_long_number

#: A batch is parsed in pieces of about this many bytes of JSON.
PIECE_BYTES = 1 << 20
_BLANKS = b" \t\n\r"


@dataclass(frozen=True)
class ArrayField:
    """A batchable numeric member: its key path, and how deep lists nest in one item
    (0 for a number, 1 for a vector, 2 for a matrix). Item lengths are the model's to
    check, on the parsed array."""

    path: tuple[str, ...]
    #: The item's shape: (3,) for a vector, (3, 3) for a matrix, () for a number; None
    #: for a length that varies (Euler angles), alike in every item of one batch.
    shape: tuple[int | None, ...]

    @property
    def depth(self) -> int:
        return len(self.shape)

    @property
    def closes(self) -> int:
        """How many ``]`` close one item: 1 for a vector, 4 for a 3 × 3 matrix."""
        lists, count = 0, 1
        for size in self.shape:
            lists += count
            count *= size or 1
        return lists

    def opens_batch(self, body: bytes | bytearray, start: int) -> bool:
        """Whether ``depth + 1`` opening brackets (blanks between them) start at ``start``."""
        position = start
        for _ in range(self.depth + 1):
            while position < len(body) and body[position] in _BLANKS:
                position += 1
            if position >= len(body) or body[position] != 0x5B:  # "["
                return False
            position += 1
        return True

    def items_at_most(self, body: bytes | bytearray, start: int, end: int) -> int:
        """An upper bound of the items of the batch at ``body[start:end]``, exact for a clean
        one: found by counting bytes (in C), before anything is parsed."""
        if self.depth == 0:
            return body.count(b",", start, end) + 1
        return (body.count(b"]", start, end) - 1) // max(self.closes, 1)

    def end_pattern(self) -> re.Pattern[bytes]:
        """Where a clean batch ends: the first run of one ``]`` more than an item closes."""
        return re.compile(rb"\]" + rb"[ \t\n\r]*\]" * self.depth)

    def separator_pattern(self) -> re.Pattern[bytes]:
        """A comma between two items: after as many ``]`` as an item closes."""
        closing = rb"\][ \t\n\r]*" * self.depth
        return re.compile(closing + b",")


def clean_batch_end(body: bytes | bytearray, start: int, field: ArrayField) -> int | None:
    """Where the batch at ``start`` ends if it is clean: after the first run of one ``]``
    more than an item closes (None if there is none)."""
    # A clean batch holds no string: its end comes before the next quote (the next key),
    # so a value that only opens like a batch costs a short search, not one to the end.
    quote = body.find(b'"', start)
    found = field.end_pattern().search(body, start, len(body) if quote < 0 else quote)
    return None if found is None else found.end()


@dataclass(frozen=True)
class BatchParse:
    """What the clean reading of a batch found: the array of its clean items, and where
    the first piece that is not clean starts (None when the whole batch is clean)."""

    clean: FloatArray
    resume: int | None


def batch_array(body: bytes | bytearray, start: int, end: int, field: ArrayField) -> BatchParse:
    """The batch written at ``body[start:end]`` as float64 ``(N, *item)``, as far as it is
    clean (the model's validator reads the rest, see :class:`BatchParse`).

    Parsed in pieces of about PIECE_BYTES, cut after an item (at a comma that
    follows as many ``]`` as an item closes): one piece's Python lists at a
    time, not a million, so the parse needs little memory beyond the array.
    A JSON array is its items separated by commas, so the pieces' items,
    concatenated, are the whole array's, and the whole is valid only if
    every piece is.
    """
    separator = field.separator_pattern()
    inner_end = end - 1  # the batch's closing bracket
    position = start + 1  # after its opening bracket
    # One array of the batch's size, filled piece by piece: no list of pieces joined at
    # the end (that would hold the numbers twice).
    out: FloatArray | None = None
    filled = 0
    resume: int | None = None
    while True:
        target = position + PIECE_BYTES
        found = separator.search(body, target, inner_end) if target < inner_end else None
        cut = inner_end if found is None else found.end() - 1  # the comma, or the end
        rows = None if out is None else out.shape[1:]
        chunk = _piece_array(body, position, cut, field, rows)
        if chunk is None or (out is not None and filled + len(chunk) > len(out)):
            resume = position
            break
        if out is None:
            out = np.empty(
                (max(field.items_at_most(body, start, end), len(chunk)), *chunk.shape[1:])
            )
        out[filled : filled + len(chunk)] = chunk
        filled += len(chunk)
        del chunk
        if found is None:
            break
        position = cut + 1
    if out is None:
        return BatchParse(np.empty((0, *(size or 1 for size in field.shape))), resume)
    return BatchParse(out[:filled] if filled < len(out) else out, resume)


def _piece_array(
    body: bytes | bytearray,
    start: int,
    stop: int,
    field: ArrayField,
    rows: tuple[int, ...] | None,
) -> FloatArray | None:
    """The items of one piece, ``body[start:stop]`` (the text between the batch's
    brackets, or part of it), if they are clean items of the field's shape (and of
    ``rows``, the item shape of the pieces before): read where it lies, copied once."""
    for letter in (b"t", b"f", b'"'):
        if body.find(letter, start, stop) >= 0:
            return None  # true, false or a string: numpy would read them as numbers
    if has_long_number(body, start, stop):
        return None  # the contract's rule, on the part the rest's screening does not see
    try:
        text = b"".join((b"[", memoryview(body)[start:stop], b"]"))
        values = orjson.loads(text)  # NaN and Infinity are not JSON to orjson
    except orjson.JSONDecodeError:
        return None
    del text
    try:
        array = _to_array(values, field.depth)
    except (ValueError, TypeError, OverflowError):
        return None  # ragged, or not numbers
    if array is None or not np.isfinite(array).all():
        return None  # a number beyond float64: the model says so, with its pointer
    item = array.shape[1:]
    if rows is not None and item != rows:
        return None  # rows of another length than the pieces' before (Euler angles)
    if any(size is not None and size != got for size, got in zip(field.shape, item, strict=True)):
        return None
    return array


def _to_array(values: Any, depth: int) -> FloatArray | None:
    """float64 ``(N, *item)`` of parsed JSON holding numbers (and lists) only, or None."""
    if not isinstance(values, list) or not values:
        return None
    if depth == 1:
        # Rows of one length: lengths checked, then one pass over the numbers, twice as
        # fast as np.array's shape and type discovery.
        try:
            lengths = set(map(len, values))
        except TypeError:
            return None  # a number where a row belongs
        if len(lengths) != 1 or 0 in lengths:
            return None
        (length,) = lengths
        try:
            flat = np.fromiter(
                chain.from_iterable(values), dtype=np.float64, count=len(values) * length
            )
        except (TypeError, ValueError, OverflowError):
            return None  # a list, null or an integer beyond float64 among the numbers
        return flat.reshape(len(values), length)
    array = np.array(values)
    if array.dtype not in (np.float64, np.int64) or array.ndim != 1 + depth:
        return None  # null, objects, integers beyond 64 bits, deeper nesting
    if 0 in array.shape:
        return None
    return array.astype(np.float64, copy=False)
