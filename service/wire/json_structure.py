"""Where a JSON array or object ends, found with numpy instead of a Python loop.

:func:`extent` reads the text from an opening bracket window by window (each
window a handful of numpy passes over its bytes, so a 64 MiB value costs
a fraction of a second and a few MiB of memory, the interpreter lock
released in the passes) and finds, outside strings:

- the closing bracket that balances the opening one;
- the commas of the first level, i.e. between its items or members: how many
  there are, and some of them as cut points about ``group_bytes`` apart, so
  that the items can be parsed a group at a time;
- the deepest nesting inside (the value itself is level 1).

Strings are found as JSON writes them: a quote starts or ends one unless an
odd number of backslashes precede it. Everything else about the text (is it
valid JSON? are the brackets of the right kinds?) is left to the parser
that reads the groups; what this finds is exact for any valid JSON text.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.deadline import Deadline, check

_QUOTE, _BACKSLASH, _COMMA = 0x22, 0x5C, 0x2C
_STEP = np.zeros(256, dtype=np.int8)
_STEP[[ord("["), ord("{")]] = 1
_STEP[[ord("]"), ord("}")]] = -1
#: Bytes read per numpy pass: a few MiB of temporaries, whatever the value's size.
WINDOW_BYTES = 1 << 20
#: The first window: most values end within it, and cost no more than their size.
FIRST_WINDOW_BYTES = 4096
#: The items of a value are read in groups of about this many bytes: a group's Python
#: objects, alive while it is read, take some 20 times its text.
GROUP_BYTES = 1 << 18


@dataclass(frozen=True)
class Extent:
    """A container's place in the text: ``text[start:end]`` is the whole value."""

    start: int
    end: int
    #: First-level commas: items (or members) - 1, or 0 for an empty or one-item value.
    commas: int
    #: Some first-level commas, in order, about ``group_bytes`` apart (the first one too).
    cuts: tuple[int, ...]
    #: The deepest nesting inside, the value itself counting as 1.
    depth: int

    @property
    def empty(self) -> bool:
        """Whether nothing but blanks lies between the brackets."""
        return self.commas == 0 and self.end - self.start <= 2

    def items(self, text: bytes | bytearray) -> int:
        """How many items (or members) it holds."""
        if self.commas:
            return self.commas + 1
        return 0 if not text[self.start + 1 : self.end - 1].strip(b" \t\n\r") else 1

    def groups(self) -> list[tuple[int, int]]:
        """``(start, stop)`` spans of the text between the brackets, cut at first-level
        commas (excluded): consecutive groups of whole items."""
        bounds = [self.start, *self.cuts, self.end - 1]
        return [(bounds[k] + 1, bounds[k + 1]) for k in range(len(bounds) - 1)]


def extent(
    text: bytes | bytearray,
    start: int,
    group_bytes: int | None = None,
    inside: bool = False,
    deadline: Deadline | None = None,
) -> Extent | None:
    """The extent of the array or object opening at ``text[start]``, its cuts about
    ``group_bytes`` (GROUP_BYTES) apart; None if it never closes (the text is not JSON).

    With ``inside``, ``start`` is a place inside a container, at its first level and
    outside strings (just after one of its commas): the rest of it is scanned, and the
    extent's first group starts there. ``deadline`` is checked before each window (a
    MiB at most, a few ms of numpy).
    """
    group_bytes = group_bytes or GROUP_BYTES
    depth = 1 if inside else 0  # the nesting level before the window
    in_string = False  # whether the window starts inside a string
    backslashes = 0  # backslashes that end the text before the window
    commas = 0
    cuts: list[int] = []
    deepest = 0
    next_cut = start + group_bytes
    view = memoryview(text)
    window, size = start, FIRST_WINDOW_BYTES  # small values are scanned in a small window
    while window < len(text):
        check(deadline)
        stop = min(window + min(size, WINDOW_BYTES), len(text))
        data = np.frombuffer(view[window:stop], dtype=np.uint8)
        outside, in_string_after = _outside_strings(
            text, data, window, stop, in_string, backslashes
        )
        steps = _STEP[data]
        if outside is not None:
            steps = np.where(outside, steps, 0).astype(np.int8)
        levels = np.cumsum(steps, dtype=np.int32)
        levels += depth
        closed = np.flatnonzero(levels <= 0)
        end = int(closed[0]) + 1 if closed.size else data.size
        first_level = (data[:end] == _COMMA) & (levels[:end] == 1)
        if outside is not None:
            first_level &= outside[:end]
        found = np.flatnonzero(first_level) + window
        commas += found.size
        while found.size and int(found[-1]) >= next_cut:
            chosen = int(found[np.searchsorted(found, next_cut)])
            cuts.append(chosen)
            next_cut = chosen + group_bytes
        deepest = max(deepest, int(levels[:end].max(initial=0)))
        if closed.size:
            return Extent(start - inside, window + end, commas, tuple(cuts), deepest)
        depth = int(levels[-1])
        in_string = in_string_after
        backslashes = _trailing_backslashes(data, backslashes)
        window, size = stop, size * 2
    return None


def _outside_strings(
    text: bytes | bytearray,
    data: np.ndarray,
    window: int,
    stop: int,
    in_string: bool,
    backslashes: int,
) -> tuple[np.ndarray | None, bool]:
    """Which bytes of the window lie outside strings (None: all of them, the window
    having no quote and not starting in a string), and whether the text after it
    starts inside one."""
    if not in_string and text.find(b'"', window, stop) < 0:
        return None, False
    quotes = np.flatnonzero(data == _QUOTE)
    if backslashes or text.find(b"\\", window, stop) >= 0:
        quotes = quotes[~_escaped(data, quotes, backslashes)]
    # Inside a string: an odd number of real quotes at or before the byte (the window
    # starting inside one flips it). Quotes themselves are never brackets or commas.
    flips = np.zeros(data.size, dtype=np.int8)
    flips[quotes] = 1
    inside = (np.cumsum(flips, dtype=np.int32) & 1).astype(bool)
    if in_string:
        inside = ~inside
    return ~inside, bool(inside[-1])


def _escaped(data: np.ndarray, quotes: np.ndarray, backslashes: int) -> np.ndarray:
    """Which of the ``quotes`` (positions in the window) follow an odd run of
    backslashes; ``backslashes`` of them end the text before the window."""
    before = quotes - 1
    suspects = np.flatnonzero(data[np.maximum(before, 0)] == _BACKSLASH)
    suspects = suspects[before[suspects] >= 0]
    escaped = np.zeros(quotes.size, dtype=bool)
    if quotes.size and quotes[0] == 0:
        escaped[0] = backslashes % 2 == 1
    if suspects.size:
        # The run before a suspect quote reaches back to the last byte that is not a
        # backslash (or into the run carried over from before the window).
        plain = np.flatnonzero(data != _BACKSLASH)
        last = np.searchsorted(plain, before[suspects], side="right") - 1
        start = np.where(last >= 0, plain[np.maximum(last, 0)], -1 - backslashes)
        escaped[suspects] = (before[suspects] - start) % 2 == 1
    return escaped


def _trailing_backslashes(data: np.ndarray, carried: int) -> int:
    """How many backslashes end the text up to the window's end."""
    plain = np.flatnonzero(data != _BACKSLASH)
    if plain.size == 0:
        return carried + data.size
    return int(data.size - 1 - plain[-1])
