"""The contract's JSON rules that a fast parser does not enforce by itself.

A body is malformed (400) when it is not JSON, holds a NaN or Infinity
literal, nests arrays and objects more than ``MAX_DEPTH`` deep (the top level
counts), or writes a number with more than ``MAX_NUMBER_LENGTH`` characters.
The strict check here is slow (Python's json module) and runs only when the
fast path has found something wrong, or when :func:`may_hold_long_number`
says a long number might be present.
"""

from __future__ import annotations

import json
from typing import Any

MAX_DEPTH = 64
MAX_NUMBER_LENGTH = 1000

# Maps every byte that can occur in a JSON number to "1", every other byte to " ".
_NUMBER_CHARACTERS = b"0123456789+-.eE"
_NUMBER_TABLE = bytes(0x31 if b in _NUMBER_CHARACTERS else 0x20 for b in range(256))
_LONG_RUN = b"1" * (MAX_NUMBER_LENGTH + 1)


class MalformedJSONError(Exception):
    """The body breaks a JSON rule; ``str(self)`` says which."""


def may_hold_long_number(body: bytes) -> bool:
    """True if some run of number characters is longer than MAX_NUMBER_LENGTH.

    Two C passes over the bytes (translate, then a substring search); a hit
    may lie inside a string, so a hit is confirmed by :func:`strict_load`.
    """
    return len(body) > MAX_NUMBER_LENGTH and _LONG_RUN in body.translate(_NUMBER_TABLE)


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


def _depth(document: Any) -> int:
    deepest = 0
    stack: list[tuple[Any, int]] = [(document, 1)]
    while stack:
        node, level = stack.pop()
        if isinstance(node, dict):
            children: Any = node.values()
        elif isinstance(node, list):
            children = node
        else:
            continue
        deepest = max(deepest, level)
        if deepest > MAX_DEPTH:
            break
        stack.extend((child, level + 1) for child in children if isinstance(child, dict | list))
    return deepest


def strict_load(body: bytes) -> Any:
    """The parsed document, or :class:`MalformedJSONError` saying which rule it breaks."""
    try:
        document = json.loads(
            body,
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
