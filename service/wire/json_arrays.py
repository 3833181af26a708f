"""Large numeric batches in a JSON body, parsed straight into numpy instead of by pydantic.

Validating ``"vectors": [[x, y, z], ...]`` with a million items through the
request model builds a million Python tuples (and, for the batch-or-single
fields, a second copy of the whole array to find out which it is): about
1.3 µs and 400 bytes per vector, six times the body in memory. Here instead:

1. :func:`split` walks the body's structure (a regular-expression tokenizer,
   run only over what lies *outside* the large arrays) to the members named
   by :class:`ArrayField` paths, e.g. ``vectors`` or ``rotation.wxyz``. A
   member whose value opens a batch (one more ``[`` than an item has) is cut
   out: its end is the first run of as many ``]``.
2. The cut-out text is parsed by orjson and numpy: accepted only if it is a
   single JSON value, holds no ``true``, ``false`` or string (numpy would read
   them as numbers) and no number longer than the contract allows, and makes
   a float64 array of the batch shape ``(N, *item)``, N >= 1, all finite. That
   is exactly what the request model accepts for the field (JSON numbers; ints
   read as floats; a number beyond float64 is invalid), and both parsers
   round correctly, so the values are the same bits.
3. The rest of the body, with a one-item placeholder of the same shape where
   each array was, is screened for the contract's JSON rules (its nesting is
   the whole body's, the placeholders nesting as deep as the arrays) and
   validated by the request model as usual; every other field, unknown or
   missing fields included, is checked by the model alone. The arrays then
   take the placeholders' places in the validated model.

Anything unusual gives None, and the caller validates the original body with
the model: a duplicate key at one of the paths, a cut-out that is not a clean
batch (wrong item length, ragged, strings, nesting), a failed validation of
the rest (its errors are then reported against the original body), a body
that is not an object, or more than ``MAX_TOKENS`` tokens outside the arrays.
So this changes speed and memory, never what is accepted or what an error says.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import chain
from typing import Any, TypeVar

import numpy as np
import orjson
from pydantic import BaseModel, ValidationError

from ..core.arrays import FloatArray
from .json_rules import has_long_number, may_break_rules

Model = TypeVar("Model", bound=BaseModel)

#: A batch is parsed in pieces of about this many bytes of JSON.
PIECE_BYTES = 1 << 20
#: Structural tokens walked outside the arrays before giving up.
MAX_TOKENS = 10_000

# One token after blanks: a string, a punctuation mark, or a scalar. Possessive, and a
# string's characters matched run by run (the "unrolled loop"), so that a 16 MB string
# costs one linear scan and no memory, where (?:[^"\\]|\\.)* kept state per character
# (seconds and gigabytes).
_TOKEN = re.compile(
    rb'[ \t\n\r]*+(?:("[^"\\]*+(?:\\.[^"\\]*+)*+")|([\[\]{},:])|([^ \t\n\r\[\]{},:"]++))'
)
_BLANKS = b" \t\n\r"
_NUMPY = orjson.OPT_SERIALIZE_NUMPY


@dataclass(frozen=True)
class ArrayField:
    """A batchable numeric member: its key path, and how deep lists nest in one item
    (0 for a number, 1 for a vector, 2 for a matrix). Item lengths are the model's to
    check: the placeholder that stands for the batch has the parsed item shape."""

    path: tuple[str, ...]
    depth: int

    def end_pattern(self) -> re.Pattern[bytes]:
        """Where a clean batch ends: the first run of one ``]`` more than an item closes."""
        return re.compile(rb"\]" + rb"[ \t\n\r]*\]" * self.depth)

    def separator_pattern(self) -> re.Pattern[bytes]:
        """A comma between two items: after as many ``]`` as an item closes."""
        closing = rb"\][ \t\n\r]*" * self.depth
        return re.compile(closing + b",")


def _opens_batch(body: bytes | bytearray, start: int, depth: int) -> bool:
    """Whether ``depth`` opening brackets (blanks between them) start at ``start``."""
    position = start
    for _ in range(depth):
        while position < len(body) and body[position] in _BLANKS:
            position += 1
        if position >= len(body) or body[position] != 0x5B:  # "["
            return False
        position += 1
    return True


def _batch_array(
    body: bytes | bytearray, start: int, end: int, field: ArrayField
) -> FloatArray | None:
    """The batch written at ``body[start:end]`` as float64 ``(N, *item)``, or None if it is
    not a clean one (then the model decides).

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
    chunks: list[FloatArray] = []
    while True:
        target = position + PIECE_BYTES
        found = separator.search(body, target, inner_end) if target < inner_end else None
        cut = inner_end if found is None else found.end() - 1  # the comma, or the end
        chunk = _piece_array(body, position, cut, field)
        if chunk is None:
            return None
        chunks.append(chunk)
        if found is None:
            break
        position = cut + 1
    try:
        return chunks[0] if len(chunks) == 1 else np.concatenate(chunks)
    except ValueError:
        return None  # rows of different lengths in different pieces (Euler angles)


def _piece_array(
    body: bytes | bytearray, start: int, stop: int, field: ArrayField
) -> FloatArray | None:
    """The items of one piece, ``body[start:stop]`` (the text between the batch's
    brackets, or part of it): read where it lies, copied once (into brackets)."""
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


class _Frame:
    """An open object or array while walking the body."""

    __slots__ = ("is_object", "key", "path")

    def __init__(self, is_object: bool, path: tuple[str, ...] | None) -> None:
        self.is_object = is_object
        self.path = path  # the key path of this container; None inside an array
        self.key: str | None = None  # the member being read (objects)

    def member_path(self) -> tuple[str, ...] | None:
        if not self.is_object or self.path is None or self.key is None:
            return None
        return (*self.path, self.key)


def _find_batches(
    body: bytes | bytearray, by_path: dict[tuple[str, ...], ArrayField]
) -> list[tuple[int, int, ArrayField]] | None:
    """Where the large batches at ``by_path`` are written; None if the walk finds anything
    unusual (not an object, a duplicate key at a path, too many tokens)."""
    stack: list[_Frame] = []
    expect = "value"  # or "key", "colon", "comma"
    seen: set[tuple[str, ...]] = set()
    cuts: list[tuple[int, int, ArrayField]] = []
    position = 0
    for _ in range(MAX_TOKENS):
        match = _TOKEN.match(body, position)
        if match is None:
            return None
        string, punctuation, scalar = match.groups()
        start = match.start(match.lastindex or 0)
        position = match.end()
        if expect == "colon":
            if punctuation != b":":
                return None
            expect = "value"
            continue
        if expect == "key" and string is not None:
            try:
                stack[-1].key = json.loads(string)
            except ValueError:
                return None
            expect = "colon"
            continue
        closing = punctuation in (b"}", b"]")
        if expect == "comma" or (closing and expect in ("key", "value")):
            if punctuation == b"," and expect == "comma":
                expect = "key" if stack[-1].is_object else "value"
                continue
            if not closing or not stack or stack[-1].is_object != (punctuation == b"}"):
                return None
            stack.pop()
            if not stack:
                return cuts if not body[position:].strip(_BLANKS) else None
            expect = "comma"
            continue
        if expect != "value":
            return None
        path = stack[-1].member_path() if stack else ()
        field = by_path.get(path) if path is not None else None
        if path is not None and field is not None:
            if path in seen:
                return None  # a duplicate: which one counts is the model's business
            seen.add(path)
            if punctuation == b"[" and _opens_batch(body, start, field.depth + 1):
                end = field.end_pattern().search(body, start)
                if end is None:
                    return None
                cuts.append((start, end.end(), field))
                position = end.end()
                expect = "comma"
                continue
        if punctuation in (b"{", b"["):
            if not stack and punctuation != b"{":
                return None
            stack.append(_Frame(punctuation == b"{", path))
            expect = "key" if punctuation == b"{" else "value"
            continue
        if (string is None and scalar is None) or not stack:
            return None
        expect = "comma"
    return None


def split(
    body: bytes | bytearray, fields: Sequence[ArrayField]
) -> tuple[bytes, dict[tuple[str, ...], FloatArray]] | None:
    """The body with each large batch at ``fields`` replaced by a one-item placeholder, and
    those batches as arrays; None when there is none, or anything is unusual."""
    cuts = _find_batches(body, {field.path: field for field in fields})
    if not cuts:
        return None
    view = memoryview(body)
    arrays: dict[tuple[str, ...], FloatArray] = {}
    pieces: list[bytes] = []
    previous = 0
    for start, end, field in cuts:
        array = _batch_array(body, start, end, field)
        if array is None:
            return None
        arrays[field.path] = array
        placeholder = np.zeros((1, *array.shape[1:]))
        pieces += [bytes(view[previous:start]), orjson.dumps(placeholder, option=_NUMPY)]
        previous = end
    pieces.append(bytes(view[previous:]))
    return b"".join(pieces), arrays


def validate_with_arrays(
    model: type[Model], body: bytes | bytearray, fields: Sequence[ArrayField]
) -> Model | None:
    """``model`` validated from ``body`` with its large batches parsed apart, or None."""
    found = split(body, fields)
    if found is None:
        return None
    rest, arrays = found
    if may_break_rules(rest):
        return None  # the caller screens the whole body, and says which rule it breaks
    try:
        parsed = model.model_validate_json(rest)
    except ValidationError:
        return None
    for path, array in arrays.items():
        owner: Any = parsed
        for key in path[:-1]:
            owner = getattr(owner, key, None)
            if not isinstance(owner, BaseModel):
                return None
        if path[-1] not in type(owner).model_fields:
            return None
        # No validation on assignment: the array was checked above, as the model would.
        object.__setattr__(owner, path[-1], array)
    return parsed
