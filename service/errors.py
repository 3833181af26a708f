"""Every error answer is RFC 9457 ``application/problem+json``; this module makes them.

Hierarchy (all raised inside request handling, turned into responses by the
handlers registered in :func:`install_error_handlers`):

    ProblemError                 a problem with a status, title, detail, errors[]
    ├── core InvalidValueError   (from service.core) -> 422 with a pointer
    └── pydantic ValidationError (via problem_from_validation) -> 422 or 400
"""

from __future__ import annotations

import logging
from typing import Any

import orjson
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from pydantic import ValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.responses import Response

from .core import InvalidValueError
from .json_checks import MalformedJSONError, strict_load

PROBLEM_MEDIA_TYPE = "application/problem+json"
logger = logging.getLogger("service.errors")

TITLES = {
    400: "Malformed request body",
    404: "Not found",
    405: "Method not allowed",
    408: "Request timeout",
    413: "Request too large",
    415: "Unsupported media type",
    422: "Invalid request values",
    500: "Internal server error",
}


#: At most this many entries in errors[]; the detail says how many there were.
MAX_LISTED_ERRORS = 100
#: Details echo request text (a sequence, a field name); longer echoes are cut.
MAX_DETAIL_LENGTH = 300


def _cut(text: str) -> str:
    return text if len(text) <= MAX_DETAIL_LENGTH else text[: MAX_DETAIL_LENGTH - 1] + "…"


def pointer(path: tuple[str | int, ...] | list[str | int]) -> str:
    """RFC 6901 JSON pointer of a path of keys and indices."""
    return "".join("/" + str(part).replace("~", "~0").replace("/", "~1") for part in path)


class ProblemError(Exception):
    """An error answer: HTTP ``status`` with a problem+json body."""

    def __init__(
        self,
        status: int,
        detail: str,
        errors: list[dict[str, str]] | None = None,
        title: str | None = None,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(detail)
        self.status = status
        self.detail = detail
        self.errors = errors
        self.title = title or TITLES.get(status, "Error")
        self.headers = headers

    def body(self) -> dict[str, Any]:
        problem: dict[str, Any] = {
            "type": "about:blank",
            "title": self.title,
            "status": self.status,
            "detail": self.detail,
        }
        if self.errors is not None:
            problem["errors"] = self.errors
        return problem


def invalid(path: tuple[str | int, ...], detail: str) -> ProblemError:
    """A 422 naming one place in the request."""
    detail = _cut(detail)
    where = pointer(path) or "the body"
    return ProblemError(422, f"{where}: {detail}", [{"pointer": pointer(path), "detail": detail}])


def problem_from_core(error: InvalidValueError) -> ProblemError:
    return invalid(error.path, error.reason)


def problem_response(problem: ProblemError) -> Response:
    return Response(
        orjson.dumps(problem.body()),
        status_code=problem.status,
        media_type=PROBLEM_MEDIA_TYPE,
        headers=problem.headers,
    )


# --- pydantic validation errors -> problems --------------------------------------


def _located(loc: tuple[str | int, ...], document: Any) -> list[str | int]:
    """The part of a pydantic error location that names places in ``document``.

    Pydantic's locations also hold union tags (the rotation ``type`` value,
    or "single"/"batch" for batchable arrays) that are not in the request;
    they are dropped by walking the document alongside the location.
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
        items.append({"pointer": pointer(path), "detail": _cut(_describe(item))})
    first = items[0]
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    where = first["pointer"] or "the body"
    return ProblemError(422, f"{where}: {first['detail']}{more}", items)


# --- handlers ---------------------------------------------------------------------


async def _on_problem(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, ProblemError)
    return problem_response(exc)


async def _on_http_exception(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, StarletteHTTPException)
    response = problem_response(ProblemError(exc.status_code, str(exc.detail)))
    for name, value in (exc.headers or {}).items():
        response.headers[name] = value
    return response


async def _on_request_validation(request: Request, exc: Exception) -> Response:
    # Only reachable for parameters FastAPI itself validates (none carry a body).
    assert isinstance(exc, RequestValidationError)
    items = [
        {"pointer": pointer([str(p) for p in e["loc"][1:]]), "detail": e["msg"]}
        for e in exc.errors()
    ]
    return problem_response(ProblemError(422, "invalid request parameters", items))


async def _on_unexpected(request: Request, exc: Exception) -> Response:
    logger.exception("unhandled error on %s %s", request.method, request.url.path)
    return problem_response(ProblemError(500, "the server failed to handle this request"))


def install_error_handlers(app: FastAPI) -> None:
    app.add_exception_handler(ProblemError, _on_problem)
    app.add_exception_handler(StarletteHTTPException, _on_http_exception)
    app.add_exception_handler(RequestValidationError, _on_request_validation)
    app.add_exception_handler(Exception, _on_unexpected)
