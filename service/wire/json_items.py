"""The items of a list or batch cut out of a large JSON body, read a group at a time.

A group is a run of whole items between two first-level commas
(:class:`~.json_structure.Extent`), about a MiB of text: parsed alone, it
costs one group's Python objects, never the whole list's.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import orjson

from ..core.arrays import FloatArray
from ..core.deadline import Deadline, check
from .json_rules import MalformedJSONError, has_long_number, strict_load
from .json_structure import Extent
from .problems import Path, ProblemError


def load_group(body: bytes | bytearray, start: int, stop: int) -> list[Any]:
    """The items written at ``body[start:stop]`` (a run of whole items and their commas),
    or :class:`MalformedJSONError` saying which JSON rule they break."""
    if not body[start:stop].strip(b" \t\n\r"):
        # Between two commas (or a comma and a bracket): "[1,,2]", "[1,]".
        raise MalformedJSONError("the body is not valid JSON: an item is missing", start)
    text = b"".join((b"[", memoryview(body)[start:stop], b"]"))
    if not has_long_number(text):
        try:
            values: list[Any] = orjson.loads(text)  # refuses NaN and Infinity too
            return values
        except orjson.JSONDecodeError:
            pass
    # The strict parser says which rule breaks, or reads what orjson cannot (huge integers).
    try:
        loaded: list[Any] = strict_load(text)
    except MalformedJSONError as malformed:
        if malformed.position is None:
            raise MalformedJSONError(f"{malformed}, in the items from byte {start} on") from None
        # Its byte counts in the group as read, "[" first: said as a byte of the body.
        position = min(max(malformed.position + start - 1, start), stop)
        raise MalformedJSONError(malformed.reason, position) from None
    return loaded


@dataclass(frozen=True)
class RawItems:
    """A cut-out list or batch: where it is, for its items to be read a group at a time."""

    body: bytes | bytearray
    place: Extent
    path: Path  # its place in the request, for errors
    #: A batch's clean first items, already parsed, and where the rest starts.
    clean: FloatArray | None = None
    resume: int | None = None
    #: The request's deadline, checked as its groups are read (none: unbounded).
    deadline: Deadline | None = None

    def groups(self) -> Iterator[tuple[int, int]]:
        """Spans of whole items, in order (after the clean ones), ``deadline`` checked
        before each: a group is the natural step of reading a list (a few ms of work)."""
        resume = self.resume or 0
        for start, stop in self.place.groups():
            # A group ending where the rest starts is an empty last item ("[1, 2,]"): kept,
            # so that reading it says so.
            if stop >= resume:
                check(self.deadline)
                yield max(start, resume), stop

    def group_values(self) -> Iterator[list[Any]]:
        """Each group's items, parsed (orjson, or the strict parser for what orjson
        refuses: integers beyond 64 bits); 400 for a group that breaks a JSON rule."""
        for start, stop in self.groups():
            try:
                yield load_group(self.body, start, stop)
            except MalformedJSONError as malformed:
                raise ProblemError(400, str(malformed)) from None
