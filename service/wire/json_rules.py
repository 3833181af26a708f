"""The contract's JSON rules that a fast parser does not enforce by itself.

A body is malformed (400) when it is not JSON, holds a NaN or Infinity
literal, nests arrays and objects more than ``MAX_DEPTH`` deep (the top level
counts), or writes a number with more than ``MAX_NUMBER_LENGTH`` characters.
The strict check here is slow (Python's json module) and runs only when the
fast path has found something wrong, or when :func:`may_break_rules` finds
something that might break a rule.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

MAX_DEPTH = 64
MAX_NUMBER_LENGTH = 1000

# Maps every byte that can occur in a JSON number to "1", every other byte to " ".
_NUMBER_CHARACTERS = b"0123456789+-.eE"
_NUMBER_TABLE = bytes(0x31 if b in _NUMBER_CHARACTERS else 0x20 for b in range(256))
_LONG_RUN = b"1" * (MAX_NUMBER_LENGTH + 1)


class MalformedJSONError(Exception):
    """The body breaks a JSON rule; ``str(self)`` says which."""


_DEPTH_STEP = np.zeros(256, dtype=np.int8)
_DEPTH_STEP[[ord("["), ord("{")]] = 1
_DEPTH_STEP[[ord("]"), ord("}")]] = -1
#: Bytes that cannot be part of a NaN, an Infinity or a bracket: deleted before those checks.
_PLAIN = _NUMBER_CHARACTERS + b",: \t\n\r"
#: The bracket depth is summed in pieces of this size (bounded memory).
_SCAN_CHUNK = 1 << 20


def _bracket_depth(text: bytes | bytearray) -> int:
    """The deepest nesting of brackets, counting those inside strings too (an upper bound)."""
    openings = text.count(b"[") + text.count(b"{")
    if openings <= MAX_DEPTH:
        return openings  # deeper than the number of openings is impossible
    steps = _DEPTH_STEP[np.frombuffer(text, dtype=np.uint8)]
    deepest = level = 0
    for start in range(0, len(steps), _SCAN_CHUNK):
        running = np.cumsum(steps[start : start + _SCAN_CHUNK], dtype=np.int64) + level
        deepest = max(deepest, int(running.max()))
        level = int(running[-1])
    return deepest


def has_long_number(body: bytes | bytearray, start: int = 0, stop: int | None = None) -> bool:
    """Whether ``body[start:stop]`` has a run of more than MAX_NUMBER_LENGTH number
    characters.

    Window by window: the last byte of a window of MAX_NUMBER_LENGTH + 1 that
    cannot be in a number (a comma, in numeric arrays, found by ``rfind``)
    ends any run there, so the next window starts after it; a window without
    one is a run too long. About one C call per thousand bytes.
    """
    size = len(body) if stop is None else stop
    position = start
    while size - position > MAX_NUMBER_LENGTH:
        end = position + MAX_NUMBER_LENGTH + 1
        cut = body.rfind(b",", position, end)
        if cut < 0:
            cut = body[position:end].translate(_NUMBER_TABLE).rfind(b" ")
            if cut < 0:
                return True
            cut += position
        position = cut + 1
    return False


def may_break_rules(body: bytes | bytearray) -> bool:
    """False when the body surely keeps the rules a fast parser does not check.

    Pydantic's parser takes NaN and Infinity, any nesting that fits its own
    limit and numbers of any length; validation rejects all of them where the
    schema has them, but not inside a duplicate key that a later one shadows.
    This screens the raw bytes in a few C passes, each linear and in bounded
    memory: the body without its number, separator and blank bytes (small for
    the numeric bodies that are large) is searched for NaN and Infinity and
    its brackets counted; the body itself, window by window, for a run of more
    than MAX_NUMBER_LENGTH number characters. A hit, possibly inside a string,
    is then confirmed or cleared by :func:`strict_load`.
    """
    rest = body.translate(None, _PLAIN)  # letters, quotes and brackets, in their order
    if b"NaN" in rest or b"Infinity" in rest:
        return True
    return has_long_number(body) or _bracket_depth(rest) > MAX_DEPTH


def _reject_constant(name: str) -> Any:
    raise MalformedJSONError(f"{name} is not a JSON number (JSON has no NaN or Infinity)")


def _checked_number(kind: type) -> Any:
    def parse(token: str) -> Any:
        if len(token) > MAX_NUMBER_LENGTH:
            raise MalformedJSONError(
                f"a number is written with {len(token)} characters, more than {MAX_NUMBER_LENGTH}"
            )
        return kind(token)

    return parse


class _JSONObject(dict[str, Any]):
    """A parsed object that also keeps the values of keys a duplicate shadowed."""

    every_value: list[Any]


def _object(pairs: list[tuple[str, Any]]) -> _JSONObject:
    result = _JSONObject(pairs)
    result.every_value = [value for _, value in pairs]
    return result


def _depth(document: Any) -> int:
    deepest = 0
    stack: list[tuple[Any, int]] = [(document, 1)]
    while stack:
        node, level = stack.pop()
        if isinstance(node, _JSONObject):
            children: Any = node.every_value  # a shadowed duplicate counts too
        elif isinstance(node, dict):
            children = node.values()
        elif isinstance(node, list):
            children = node
        else:
            continue
        deepest = max(deepest, level)
        if deepest > MAX_DEPTH:
            break
        stack.extend((child, level + 1) for child in children if isinstance(child, dict | list))
    return deepest


def strict_load(body: bytes | bytearray) -> Any:
    """The parsed document, or :class:`MalformedJSONError` saying which rule it breaks."""
    try:
        # Strict UTF-8: json.loads(bytes) would also take UTF-16, UTF-32 and a BOM.
        document = json.loads(
            body.decode("utf-8"),
            object_pairs_hook=_object,
            parse_constant=_reject_constant,
            parse_float=_checked_number(float),
            parse_int=_checked_number(int),
        )
    except MalformedJSONError:
        raise
    except RecursionError as exc:
        raise MalformedJSONError(f"nesting is deeper than {MAX_DEPTH} levels") from exc
    except (ValueError, UnicodeDecodeError) as exc:
        raise MalformedJSONError(f"the body is not valid JSON: {exc}") from exc
    if _depth(document) > MAX_DEPTH:
        raise MalformedJSONError(f"nesting is deeper than {MAX_DEPTH} levels")
    return document
