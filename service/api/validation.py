"""Validating a request body against its model, and pydantic's errors as problems.

A JSON body is validated by pydantic from the raw bytes in one pass
(``model_validate_json``, its Rust parser), with the contract's extra JSON
rules screened by :mod:`service.wire.json_rules`; large numeric batches are
parsed apart by :mod:`service.wire.json_arrays`, the model validating the
rest. (A ``.npy`` body is :mod:`.binary`'s.)

Errors: 400 when the body breaks a JSON rule; 422 listing each invalid value
with an RFC 6901 pointer into the request (at most ``MAX_LISTED_ERRORS``).
"""

from __future__ import annotations

from functools import cache
from typing import Any

from pydantic import BaseModel, ValidationError

from ..wire.json_arrays import ArrayField, validate_with_arrays
from ..wire.json_rules import MalformedJSONError, may_break_rules, strict_load
from ..wire.problems import ProblemError, cut, pointer
from .schemas.arrays import item_of

#: Bodies larger than this may hold large batches worth parsing apart.
LARGE_BODY_BYTES = 64 * 1024
#: At most this many entries in errors[]; the detail says how many there were.
MAX_LISTED_ERRORS = 100


@cache
def batch_fields(model: type[BaseModel]) -> tuple[ArrayField, ...]:
    """The batchable array members of ``model``'s JSON: its own (``vectors``) and those of
    the objects it holds (``rotation.wxyz``, ``quaternion.xyzw``, ...), found from their
    annotations. A member that two objects of a union declare with different nestings
    (none today) is left to the model."""
    found: dict[tuple[str, ...], ArrayField | None] = {}

    def add(path: tuple[str, ...], depth: int) -> None:
        field = ArrayField(path, depth)
        if path in found and found[path] != field:
            found[path] = None
        else:
            found.setdefault(path, field)

    for name, info in model.model_fields.items():
        item = item_of(info)
        if item is not None:
            add((name,), item.depth)
            continue
        for nested in models_in(info.annotation):
            for inner, inner_info in nested.model_fields.items():
                inner_item = item_of(inner_info)
                if inner_item is not None:
                    add((name, inner), inner_item.depth)
    return tuple(field for field in found.values() if field is not None)


def models_in(annotation: Any) -> list[type[BaseModel]]:
    """The models an annotation holds directly (through unions, aliases and Annotated,
    not lists: the items of a list are not members of the request object)."""
    from typing import get_args, get_origin

    annotation = getattr(annotation, "__value__", annotation)  # a named type alias
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    if get_origin(annotation) in (list, tuple, set, frozenset, dict):
        return []
    return [model for argument in get_args(annotation) for model in models_in(argument)]


def parse(model: type[BaseModel], body: bytes | bytearray) -> Any:
    """Validate ``body`` against ``model``; 400 or 422 as a ProblemError."""
    fields = batch_fields(model)
    if fields and len(body) > LARGE_BODY_BYTES:
        # Checks the JSON rules itself, on what it parses; declines whatever is unusual.
        parsed = validate_with_arrays(model, body, fields)
        if parsed is not None:
            return parsed
    if may_break_rules(body):
        try:
            strict_load(body)
        except MalformedJSONError as malformed:
            raise ProblemError(400, str(malformed)) from None
    try:
        return model.model_validate_json(body)
    except ValidationError as error:
        raise problem_from_validation(error, bytes(body)) from None


# --- pydantic's errors as problems ------------------------------------------------------


def _located(loc: tuple[str | int, ...], document: Any) -> list[str | int]:
    """The part of a pydantic error location that names places in ``document``.

    Pydantic's locations also hold union tags (the rotation ``type`` value)
    that are not in the request; they are dropped by walking the document
    alongside the location.
    """
    path: list[str | int] = []
    node = document
    tag_used = False
    for position, part in enumerate(loc):
        last = position == len(loc) - 1
        if isinstance(node, dict) and isinstance(part, str):
            if not tag_used and node.get("type") == part:
                tag_used = True  # the discriminator's tag, not a key
                continue
            if part in node or last:
                path.append(part)
                node = node.get(part)
                tag_used = False
            continue
        if isinstance(node, list) and isinstance(part, int):
            if 0 <= part < len(node):
                path.append(part)
                node = node[part]
                tag_used = False
            elif last:
                path.append(part)  # the missing item of a short array
            continue
        # A union tag at a list or scalar, or an index past the end of a short list.
    return path


def _describe(error: Any) -> str:
    kind = error["type"]
    ctx = error.get("ctx") or {}
    if error.get("input", ...) is None and kind != "missing":
        return "null is not a valid value; omit the field for its default"
    if kind == "missing" and error["msg"] != "Field required":
        return str(error["msg"])  # ours: it says which member is wanted
    if kind == "extra_forbidden" and error["msg"] != "Extra inputs are not permitted":
        return str(error["msg"])
    if kind == "missing":
        if isinstance(error["loc"][-1], int):
            return "required item is missing: the array is too short"
        return "required field is missing"
    if kind == "extra_forbidden":
        return f"unknown field {error['loc'][-1]!r}"
    if kind == "too_short" and ctx.get("min_length") == 1:
        return "must not be empty"
    if kind in ("too_short", "too_long"):
        # Every other length limit in the schema is a fixed size (4, 3, 3×3).
        expected = ctx.get("min_length", ctx.get("max_length"))
        actual = ctx.get("actual_length")
        got = f", got {actual}" if actual is not None else ""
        return f"must have exactly {expected} items{got}"
    if kind == "finite_number":
        return "number is outside the float64 range"
    if kind in ("float_type", "float_parsing"):
        return "must be a number"
    if kind == "bool_type":
        return "must be true or false"
    if kind == "string_type":
        return "must be a string"
    if kind == "union_tag_not_found":
        return "required field 'type' is missing"
    if kind == "union_tag_invalid":
        return f"type must be one of {ctx.get('expected_tags')}, got {ctx.get('tag')!r}"
    message: str = error["msg"]
    return message.removeprefix("Value error, ")


def problem_from_validation(error: ValidationError, body: bytes) -> ProblemError:
    """400 if the body breaks a JSON rule, else 422 listing the invalid values."""
    errors = error.errors(include_url=False)
    syntax = next((e for e in errors if e["type"] == "json_invalid"), None)
    if syntax is not None:
        return ProblemError(400, f"the body is not valid JSON: {syntax['ctx']['error']}")
    try:
        document = strict_load(body)
    except MalformedJSONError as malformed:
        return ProblemError(400, str(malformed))
    items = []
    for item in errors[:MAX_LISTED_ERRORS]:
        path = _located(item["loc"], document)
        if item["type"] in ("union_tag_not_found", "union_tag_invalid"):
            path.append("type")
        # Errors of a value inside an array field say where in it (service.api.schemas.arrays).
        path.extend((item.get("ctx") or {}).get("where", ()))
        items.append({"pointer": pointer(path), "detail": cut(_describe(item))})
    first = items[0]
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    where = first["pointer"] or "the body"
    return ProblemError(422, f"{where}: {first['detail']}{more}", items)
