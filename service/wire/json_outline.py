"""A large JSON body reduced to its outline, in bounded time and memory, before any model
sees it.

The request models validate small bodies whole. A large body (tens of MiB)
is mostly numbers in a few arrays, and whatever else is in it is either
small or a fault; validating it whole would cost seconds and many times its
size in Python objects (a 64 MiB body of short lists: over 100×). So
:func:`outline` walks the body's tokens with a regular expression, outside
the parts that can be large, and builds an *outline*: the body with

- each batch at an :class:`~.json_arrays.ArrayField` path (``vectors``,
  ``rotation.wxyz``) replaced by a marker string: a clean batch is parsed
  into a float64 array right there (:func:`.json_arrays.batch_array`);
  anything else is kept as its :class:`Extent`, for the model's array
  validator to judge a group of items at a time;
- each list at a :class:`ListField` path (``rotations``, ``factors``) replaced
  by a marker, its items kept as groups for the model to validate a group at
  a time;
- each string longer than ``LONG_STRING`` bytes checked (it must be valid
  JSON) and replaced by a short stand-in saying how long it was (no request
  field takes a long string);
- each other array cut after ``KEPT_ITEMS`` items (enough for the model to
  say what is wrong there: no field outside those paths takes a long list);
  the rest is not read, unless a later duplicate key shadows the array (then
  it is read for the JSON rules alone, as any shadowed value cut out).

What the walk finds on its way is answered at once: a list longer than the
batch limit (413, counted without parsing it), an object with more than
``MAX_MEMBERS`` members (422: no request object has nearly as many), a
body that is not JSON or breaks a JSON rule inside a part it cut out (400),
more than ``MAX_TOKENS`` tokens outside the cut parts (413). The outline
itself is small; the caller screens it for the JSON rules and validates it
with the model (markers resolved through the validation context).
"""

from __future__ import annotations

import re
import secrets
from collections.abc import Sequence
from dataclasses import dataclass, field

import orjson

from ..core.arrays import FloatArray
from ..core.deadline import Deadline
from .json_arrays import ArrayField, batch_array, clean_batch_end
from .json_items import RawItems, load_group
from .json_rules import MAX_DEPTH, MalformedJSONError
from .json_strings import LONG_STRING, key_value, plain_string_is_valid, stand_in, string_value
from .json_structure import Extent, extent
from .problems import Path, ProblemError, invalid, too_many_items

#: The validation context's key for what the outline's markers stand for.
CONTEXT_KEY = "outline"
#: Items of an array outside the batch and list paths kept in the outline.
KEPT_ITEMS = 64
#: Members of one object, past which the body is answered 422.
MAX_MEMBERS = 1000
#: Tokens walked outside the cut-out parts, past which the body is answered 413.
MAX_TOKENS = 20_000

# One token after blanks: a string, a punctuation mark, or a scalar. Possessive, and a
# string's characters matched run by run (the "unrolled loop"): a long string costs one
# linear scan in C and no memory.
_TOKEN = re.compile(
    rb'[ \t\n\r]*+(?:("[^"\\]*+(?:\\.[^"\\]*+)*+")|([\[\]{},:])|([^ \t\n\r\[\]{},:"]++))'
)


@dataclass(frozen=True)
class ListField:
    """A list member whose items the model validates (``rotations``, ``output.include``)."""

    path: tuple[str, ...]


@dataclass
class Outline:
    """The body with its large parts replaced by markers, and what the markers stand for."""

    text: bytes
    #: marker -> a clean batch's array, or the raw items of one that is not clean.
    batches: dict[str, FloatArray | RawItems] = field(default_factory=dict)
    #: marker -> the raw items of a list at a :class:`ListField` path.
    lists: dict[str, RawItems] = field(default_factory=dict)
    #: What was replaced: ``(start, end, size)``, ``body[start:end]`` by ``size`` bytes.
    replaced: list[tuple[int, int, int]] = field(default_factory=list)

    def body_position(self, position: int) -> int:
        """The byte of the body at byte ``position`` of the outline's text (the start of
        what a marker or stand-in replaced, for a byte of one)."""
        removed = 0  # bytes of the body before the cut, less their replacements
        for start, end, size in self.replaced:
            if position < start - removed:
                break
            if position < start - removed + size:
                return start
            removed += end - start - size
        return position + removed


class _Frame:
    """An open object or array while walking the body."""

    __slots__ = ("count", "is_object", "key", "keys", "path", "seen", "start")

    def __init__(self, is_object: bool, keys: tuple[str, ...] | None, path: Path, start: int):
        self.is_object = is_object
        self.keys = keys  # its key path when only objects lead to it (None inside arrays)
        self.path = path  # its place in the request, indices included
        self.start = start  # where its bracket is
        self.key: str | None = None  # the member being read (objects)
        self.count = 0  # members or items begun
        self.seen: dict[str, int] = {}  # key -> where it was written (objects)

    def member_keys(self) -> tuple[str, ...] | None:
        if not self.is_object or self.keys is None or self.key is None:
            return None
        return (*self.keys, self.key)

    def member_path(self) -> Path:
        if self.is_object:
            return (*self.path, self.key if self.key is not None else "")
        return (*self.path, self.count - 1)


class _Walk:
    """One walk over a body (see :func:`outline`)."""

    def __init__(
        self,
        body: bytes | bytearray,
        batches: Sequence[ArrayField],
        lists: Sequence[ListField],
        max_items: int,
        deadline: Deadline | None = None,
    ) -> None:
        self.body = body
        self.deadline = deadline
        self.batch_at = {batch.path: batch for batch in batches}
        self.list_at = {item.path for item in lists}
        self.max_items = max_items
        self.cuts: list[tuple[int, int, bytes]] = []
        #: Cut-out text not read for the JSON rules, by where its cut starts: what a
        #: shadowed duplicate key held must be read for them (:meth:`_shadow`).
        self.unread: dict[int, list[tuple[int, int]]] = {}
        self.found = Outline(b"")
        self.names: dict[int, str] = {}  # the markers, by where their cuts start
        self._tag = secrets.token_hex(8)  # markers a client cannot write by chance

    def run(self) -> Outline:
        body = self.body
        stack: list[_Frame] = []
        expect = "value"  # or "key", "colon", "comma"
        position = 0
        for _ in range(MAX_TOKENS):
            match = _TOKEN.match(body, position)
            if match is None:
                raise _not_json(position, "a value, a bracket or punctuation expected")
            string, punctuation, scalar = match.groups()
            start = match.start(match.lastindex or 0)
            position = match.end()
            if string is not None and len(string) > LONG_STRING:
                self._shorten(start, position)
            if expect == "colon":
                if punctuation != b":":
                    raise _not_json(start, "':' expected after a key")
                expect = "value"
                continue
            if expect == "key" and string is not None:
                frame = stack[-1]
                frame.key = key_value(string, start)
                if frame.key in frame.seen:
                    # JSON's last value counts (as in the model): the earlier one is only
                    # checked for the JSON rules.
                    self._shadow(frame.seen[frame.key], start)
                frame.seen[frame.key] = start
                expect = "colon"
                continue
            closing = punctuation in (b"}", b"]")
            if expect == "comma" or (closing and expect in ("key", "value")):
                if punctuation == b"," and expect == "comma":
                    expect = "key" if stack[-1].is_object else "value"
                    continue
                if not closing or not stack or stack[-1].is_object != (punctuation == b"}"):
                    raise _not_json(start, "',' or a closing bracket expected")
                stack.pop()
                if not stack:
                    if body[position:].strip(b" \t\n\r"):
                        raise _not_json(position, "more text after the JSON value")
                    return self._finish()
                expect = "comma"
                continue
            if expect != "value":
                raise _not_json(start, "a key (a string) expected")
            if stack:
                parent = stack[-1]
                parent.count += 1
                if parent.is_object and parent.count > MAX_MEMBERS:
                    raise invalid(
                        parent.path,
                        f"has more than {MAX_MEMBERS} members; no object of a request has "
                        "nearly as many",
                    )
                if not parent.is_object and parent.count > KEPT_ITEMS:
                    position = self._cut_rest(parent, start, len(stack))
                    stack.pop()
                    if not stack:
                        return self._finish()
                    expect = "comma"
                    continue
                keys = parent.member_keys()
                path = parent.member_path()
            else:
                keys, path = (), ()
            if punctuation == b"[" and keys is not None:
                end = self._cut_array(keys, path, start, len(stack))
                if end is not None:
                    position = end
                    expect = "comma"
                    continue
            if punctuation in (b"{", b"["):
                if len(stack) >= MAX_DEPTH:
                    raise ProblemError(400, f"nesting is deeper than {MAX_DEPTH} levels")
                stack.append(_Frame(punctuation == b"{", keys, path, start))
                expect = "key" if punctuation == b"{" else "value"
                continue
            if (string is None and scalar is None) or not stack:
                raise _not_json(start, "a value expected")
            expect = "comma"
        raise ProblemError(
            413,
            f"the body holds more than {MAX_TOKENS} JSON tokens outside its number arrays and "
            "lists; no request needs nearly as many",
        )

    def _finish(self) -> Outline:
        pieces: list[bytes] = []
        previous = 0
        view = memoryview(self.body)
        for start, end, replacement in self.cuts:
            pieces += [bytes(view[previous:start]), replacement]
            self.found.replaced.append((start, end, len(replacement)))
            previous = end
        pieces.append(bytes(view[previous:]))
        self.found.text = b"".join(pieces)
        return self.found

    def _shorten(self, start: int, end: int) -> None:
        """A long string: checked, and replaced by one that says how long it was."""
        text = memoryview(self.body)[start:end]
        if self.body.find(b"\\", start, end) < 0 and plain_string_is_valid(text):
            self.cuts.append((start, end, orjson.dumps(stand_in(end - start - 2))))
            return
        string_value(text, start)  # escapes to check: the string is made, once
        self.cuts.append((start, end, orjson.dumps(stand_in(end - start - 2))))

    def _extent(self, start: int, levels: int) -> Extent:
        """The extent of the array at ``start``, ``levels`` deep; 400 if it never closes or
        nests too deep."""
        place = extent(self.body, start, deadline=self.deadline)
        if place is None:
            raise _not_json(start, "this array is never closed")
        if levels + place.depth > MAX_DEPTH:
            raise ProblemError(400, f"nesting is deeper than {MAX_DEPTH} levels")
        return place

    def _count(self, path: Path, items: int) -> None:
        if items > self.max_items:
            raise too_many_items(path, items, self.max_items)

    def _cut_array(self, keys: tuple[str, ...], path: Path, start: int, levels: int) -> int | None:
        """Cut out the array at ``start`` if ``keys`` is a batch or list path; where it ends."""
        batch = self.batch_at.get(keys)
        clean = None
        if batch is not None and batch.opens_batch(self.body, start):
            end = clean_batch_end(self.body, start, batch)
            if end is not None and batch.items_at_most(self.body, start, end) <= self.max_items:
                clean = batch_array(self.body, start, end, batch)
                if clean.resume is None:
                    self._replace(start, end, clean.clean)
                    return end
        if batch is None and keys not in self.list_at:
            return None
        place = self._extent(start, levels)
        items = place.items(self.body)
        if items == 0:
            return None  # an empty list or batch: the model says what it says of one
        if batch is not None and clean is None and items <= KEPT_ITEMS:
            return None  # not a batch, and short: one item, or a fault the model describes
        self._count(path, items)
        raw = RawItems(self.body, place, path, deadline=self.deadline)
        if batch is not None and clean is not None and len(clean.clean):
            raw = RawItems(self.body, place, path, clean.clean, clean.resume, self.deadline)
        self._replace(start, place.end, raw, is_list=batch is None)
        return place.end

    def _replace(
        self, start: int, end: int, value: FloatArray | RawItems, is_list: bool = False
    ) -> None:
        name = f"\x00outline-{self._tag}-{len(self.cuts)}"
        self.cuts.append((start, end, orjson.dumps(name)))
        self.names[start] = name
        if isinstance(value, RawItems):
            self.unread[start] = list(value.groups())
        if is_list:
            assert isinstance(value, RawItems)
            self.found.lists[name] = value
        else:
            self.found.batches[name] = value

    def _cut_rest(self, frame: _Frame, start: int, levels: int) -> int:
        """An array of more than KEPT_ITEMS items at no batch or list path, cut after its
        first KEPT_ITEMS items; where it ends. No request field takes a list there, so the
        model finds the request invalid from what is kept: the rest is not read (unless a
        later duplicate key shadows it, see :meth:`_shadow`)."""
        comma = self.body.rindex(b",", frame.start, start)  # the one before this item
        place = extent(self.body, comma + 1, inside=True, deadline=self.deadline)
        if place is None:
            raise _not_json(frame.start, "this array is never closed")
        if levels - 1 + place.depth > MAX_DEPTH:
            raise ProblemError(400, f"nesting is deeper than {MAX_DEPTH} levels")
        # A long string's stand-in in the item just begun is cut away with the rest.
        self.cuts = [cut for cut in self.cuts if cut[0] < comma]
        self.cuts.append((comma, place.end - 1, b""))
        self.unread[comma] = place.groups()
        return place.end

    def _shadow(self, start: int, end: int) -> None:
        """The value of a key written again, at ``body[start:end]``: what was cut out of
        it is read for the JSON rules alone, and its markers are let go (the model sees
        the later value only)."""
        for cut_start, _, _ in self.cuts:
            if not start <= cut_start < end:
                continue
            for group_start, group_stop in self.unread.pop(cut_start, ()):
                try:
                    load_group(self.body, group_start, group_stop)
                except MalformedJSONError as malformed:
                    raise ProblemError(400, str(malformed)) from None
            name = self.names.pop(cut_start, None)
            if name is not None:
                self.found.batches.pop(name, None)
                self.found.lists.pop(name, None)


def _not_json(position: int, what: str) -> ProblemError:
    return ProblemError(400, f"the body is not valid JSON: {what} at byte {position}")


def outline(
    body: bytes | bytearray,
    batches: Sequence[ArrayField],
    lists: Sequence[ListField],
    max_items: int,
    deadline: Deadline | None = None,
) -> Outline:
    """The outline of ``body`` (see the module docstring), or a ProblemError (400, 413,
    422) for what the walk finds on its way; ``deadline`` is checked as the body is
    scanned and handed to the lists and batches cut out, read later a group at a time."""
    return _Walk(body, batches, lists, max_items, deadline).run()
