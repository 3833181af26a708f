"""Validating a request body against its model, and pydantic's errors as problems.

A small JSON body is validated by pydantic from the raw bytes in one pass
(``model_validate_json``, its Rust parser), with the contract's extra JSON
rules screened by :mod:`service.wire.json_rules`. A large one is first
reduced to its outline (:mod:`service.wire.json_outline`: its batches and
lists cut out, parsed or kept for reading a group at a time); the model
validates the outline, the lists' items are validated a group at a time,
and the batches by their fields' validator, so that no request costs more
than a few times its size or holds the interpreter for long. (A ``.npy``
body is :mod:`.binary`'s.)

Errors: 400 when the body breaks a JSON rule; 422 listing each invalid value
with an RFC 6901 pointer into the request (at most ``MAX_LISTED_ERRORS``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache
from typing import Any, get_args, get_origin

from pydantic import BaseModel, ConfigDict, TypeAdapter, ValidationError

from ..core import Deadline
from ..wire.json_arrays import ArrayField
from ..wire.json_items import RawItems, load_group
from ..wire.json_outline import CONTEXT_KEY, ListField, outline
from ..wire.json_rules import MalformedJSONError, may_break_rules, strict_load
from ..wire.problems import ProblemError, cut, pointer
from .list_columns import Faults, list_columns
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

    def add(path: tuple[str, ...], shape: tuple[int | None, ...]) -> None:
        field = ArrayField(path, shape)
        if path in found and found[path] != field:
            found[path] = None
        else:
            found.setdefault(path, field)

    for name, info in model.model_fields.items():
        item = item_of(info)
        if item is not None:
            add((name,), item.shape)
            continue
        for nested in models_in(info.annotation):
            for inner, inner_info in nested.model_fields.items():
                inner_item = item_of(inner_info)
                if inner_item is not None:
                    add((name, inner), inner_item.shape)
    return tuple(field for field in found.values() if field is not None)


@dataclass(frozen=True)
class ListOf:
    """A list member: what validates a group of its items, and the models they are (none
    for a list of strings)."""

    adapter: TypeAdapter[Any]
    models: tuple[type[BaseModel], ...]


@cache
def list_fields(model: type[BaseModel]) -> dict[tuple[str, ...], ListOf]:
    """The list members of ``model``'s JSON (``rotations``, ``output.include``), its own and
    those of the objects it holds, each with what validates a group of its items."""
    found: dict[tuple[str, ...], ListOf] = {}
    for name, info in model.model_fields.items():
        if _is_list(info.annotation):
            found[(name,)] = _list_of(info.annotation)
        for nested in models_in(info.annotation):
            for inner, inner_info in nested.model_fields.items():
                if _is_list(inner_info.annotation):
                    found[(name, inner)] = _list_of(inner_info.annotation)
    return found


def _list_of(annotation: Any) -> ListOf:
    # As the request models validate: strict, no NaN (service.api.schemas.base.StrictModel).
    adapter = TypeAdapter(annotation, config=ConfigDict(strict=True, allow_inf_nan=False))
    annotation = getattr(annotation, "__value__", annotation)
    listed = annotation if get_origin(annotation) is list else get_args(annotation)[0]
    return ListOf(adapter, tuple(models_in(get_args(listed)[0])))


def _is_list(annotation: Any) -> bool:
    annotation = getattr(annotation, "__value__", annotation)
    if get_origin(annotation) is list:
        return True
    return any(get_origin(argument) is list for argument in get_args(annotation)[:1])


def models_in(annotation: Any) -> list[type[BaseModel]]:
    """The models an annotation holds directly (through unions, aliases and Annotated,
    not lists: the items of a list are not members of the request object)."""
    annotation = getattr(annotation, "__value__", annotation)  # a named type alias
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    if get_origin(annotation) in (list, tuple, set, frozenset, dict):
        return []
    return [model for argument in get_args(annotation) for model in models_in(argument)]


def parse(
    model: type[BaseModel],
    body: bytes | bytearray,
    max_items: int,
    deadline: Deadline | None = None,
) -> Any:
    """Validate ``body`` against ``model``; 400, 413 or 422 as a ProblemError. A list longer
    than ``max_items`` is 413 when a large body is read; the operations check the rest.
    A large body's lists and batches are read a group at a time, ``deadline`` checked at
    each (:class:`~service.wire.json_items.RawItems`)."""
    if len(body) > LARGE_BODY_BYTES:
        return _parse_large(model, body, max_items, deadline)
    if may_break_rules(body):
        try:
            strict_load(body)
        except MalformedJSONError as malformed:
            raise ProblemError(400, str(malformed)) from None
    try:
        return model.model_validate_json(body)
    except ValidationError as error:
        raise problem_from_validation(error, bytes(body)) from None


def _parse_large(
    model: type[BaseModel], body: bytes | bytearray, max_items: int, deadline: Deadline | None
) -> Any:
    lists = list_fields(model)
    fields = batch_fields(model)
    found = outline(body, fields, [ListField(path) for path in lists], max_items, deadline)
    if may_break_rules(found.text):
        try:
            strict_load(found.text)
        except MalformedJSONError as malformed:
            raise malformed_problem(malformed, found.body_position) from None
    stands_for: dict[str, Any] = dict(found.batches)
    list_errors: list[dict[str, str]] = []
    for name, raw in found.lists.items():
        listed = lists[tuple(part for part in raw.path if isinstance(part, str))]
        stands_for[name], errors = _validated_list(listed, raw)
        list_errors += errors
    context = {CONTEXT_KEY: stands_for}
    try:
        parsed = model.model_validate_json(found.text, context=context)
    except ValidationError as error:
        raise problem_from_validation(
            error, found.text, list_errors, model, found.body_position
        ) from None
    if list_errors:
        raise _problem(list_errors, len(list_errors))
    return parsed


def _validated_list(listed: ListOf, raw: RawItems) -> tuple[Sequence[Any], list[dict[str, str]]]:
    """The items of a large body's list, validated a group at a time (a list of objects
    read as columns), and the problems of the first group with invalid ones (their
    pointers counted from the list's first item)."""
    if listed.models:
        try:
            columns, faults = list_columns(listed.adapter, listed.models, raw)
        except MalformedJSONError as malformed:
            raise ProblemError(400, str(malformed)) from None
        if faults is None:
            assert columns is not None
            return columns, []
        return [], _group_problems(faults, raw)
    values: list[Any] = []
    body = memoryview(raw.body)
    offset = 0  # the index of the group's first item in the whole list
    for start, stop in raw.groups():
        try:
            document = load_group(raw.body, start, stop)
        except MalformedJSONError as malformed:
            raise ProblemError(400, str(malformed)) from None
        try:
            values += listed.adapter.validate_json(b"".join((b"[", body[start:stop], b"]")))
        except ValidationError as error:
            return [], _group_problems((error, document, start, offset), raw)
        offset += len(document)
    return values, []


def _group_problems(faults: Faults, raw: RawItems) -> list[dict[str, str]]:
    """The problems of a group of a list's items, pointed into the request."""
    error, document, start, offset = faults
    problems = []
    for item in _problem_items(error.errors(include_url=False), document):
        if not item["pointer"]:
            # Not about an item (none is expected: the group was read as JSON).
            raise ProblemError(400, f"{item['detail']}, in the items from byte {start} on")
        index, slash, rest = item["pointer"][1:].partition("/")
        place = pointer((*raw.path, int(index) + offset))
        problems.append({**item, "pointer": place + slash + rest})
    return problems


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


def problem_from_validation(
    error: ValidationError,
    body: bytes,
    more: list[dict[str, str]] | None = None,
    model: type[BaseModel] | None = None,
    at_body: Callable[[int], int] | None = None,
) -> ProblemError:
    """400 if the body breaks a JSON rule, else 422 listing the invalid values (and the
    ``more`` problems found apart from the model)."""
    errors = error.errors(include_url=False)
    try:
        # Said by one parser, whichever path found it (and its bytes counted in the body,
        # ``at_body`` mapping them where ``body`` is a large body's outline).
        document = strict_load(body)
    except MalformedJSONError as malformed:
        return malformed_problem(malformed, at_body)
    syntax = next((e for e in errors if e["type"] == "json_invalid"), None)
    if syntax is not None:
        return ProblemError(400, f"the body is not valid JSON: {syntax['ctx']['error']}")
    items = _problem_items(errors, document)
    if more:
        # In the order the model would list them: by the field they are in.
        fields = list(model.model_fields) if model else []
        items = sorted(items + more, key=lambda item: _rank(fields, item["pointer"]))
    return _problem(items, len(errors) + len(more or []))


def malformed_problem(
    malformed: MalformedJSONError, at_body: Callable[[int], int] | None = None
) -> ProblemError:
    """The 400 of a broken JSON rule, its byte moved by ``at_body`` (from a large body's
    outline to the body itself) where it has one."""
    if at_body is not None and malformed.position is not None:
        malformed = MalformedJSONError(malformed.reason, at_body(malformed.position))
    return ProblemError(400, str(malformed))


def _rank(fields: list[str], place: str) -> int:
    member = place.split("/")[1] if place.count("/") else ""
    return fields.index(member) if member in fields else len(fields)


def _problem_items(errors: list[Any], document: Any) -> list[dict[str, str]]:
    items = []
    for item in errors[:MAX_LISTED_ERRORS]:
        path = _located(item["loc"], document)
        if item["type"] in ("union_tag_not_found", "union_tag_invalid"):
            path.append("type")
        # Errors of a value inside an array field say where in it (service.api.schemas.arrays).
        path.extend((item.get("ctx") or {}).get("where", ()))
        items.append({"pointer": pointer(path), "detail": cut(_describe(item))})
    return items


def _problem(items: list[dict[str, str]], count: int) -> ProblemError:
    items = items[:MAX_LISTED_ERRORS]
    first = items[0]
    more = f" (and {count - 1} more)" if count > 1 else ""
    where = first["pointer"] or "the body"
    return ProblemError(422, f"{where}: {first['detail']}{more}", items)
