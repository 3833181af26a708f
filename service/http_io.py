"""Reading requests and writing responses, outside FastAPI's own body handling.

FastAPI would read the body whole, parse it with ``json.loads`` (which takes
NaN) and validate Python objects element by element. Here instead:

1. the media type must be JSON (415 otherwise);
2. the body is read as it streams in and refused (413) as soon as it passes
   the limit, so an oversized request cannot make the process balloon;
3. pydantic validates the raw bytes in one pass (``model_validate_json``,
   its Rust JSON parser), with the contract's extra JSON rules checked by
   :mod:`.json_checks` only where they can matter;
4. results are serialised by orjson straight from numpy arrays.
"""

from __future__ import annotations

import math
from typing import Any, TypeVar

import numpy as np
import orjson
from pydantic import BaseModel, ValidationError
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import Response

from .errors import ProblemError, problem_from_validation
from .json_checks import MalformedJSONError, may_break_rules, strict_load

Model = TypeVar("Model", bound=BaseModel)

#: Bodies larger than this are parsed and computed in a worker thread, so a
#: big batch does not stall the event loop; smaller ones are cheaper inline.
INLINE_BODY_BYTES = 64 * 1024


def require_json(request: Request) -> None:
    media_type = request.headers.get("content-type", "").split(";", 1)[0].strip().lower()
    if media_type != "application/json":
        shown = media_type or "none"
        raise ProblemError(415, f"Content-Type must be application/json, got {shown}")


async def read_body(request: Request, limit: int) -> bytes:
    """The request body, or 413 once more than ``limit`` bytes have arrived."""
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > limit:
        raise _too_large(limit)
    chunks: list[bytes] = []
    received = 0
    async for chunk in request.stream():
        received += len(chunk)
        if received > limit:
            raise _too_large(limit)
        chunks.append(chunk)
    return b"".join(chunks)


def _too_large(limit: int) -> ProblemError:
    return ProblemError(413, f"the request body is larger than the limit of {limit} bytes")


def parse(model: type[Model], body: bytes) -> Model:
    """Validate ``body`` against ``model``; 400 or 422 as a ProblemError."""
    if may_break_rules(body):
        try:
            strict_load(body)
        except MalformedJSONError as malformed:
            raise ProblemError(400, str(malformed)) from None
    try:
        return model.model_validate_json(body)
    except ValidationError as error:
        raise problem_from_validation(error, body) from None


def _contiguous(value: Any) -> Any:
    # orjson serialises only C-contiguous arrays natively (a transposed matrix is not).
    if isinstance(value, np.ndarray):
        return np.ascontiguousarray(value)
    raise TypeError(f"cannot serialise {type(value).__name__}")


def _non_finite_leaf(content: Any, path: tuple[str, ...] = ()) -> tuple[str, ...] | None:
    """Where ``content`` holds a NaN or an infinity, if anywhere."""
    if isinstance(content, dict):
        for key, value in content.items():
            found = _non_finite_leaf(value, (*path, key))
            if found is not None:
                return found
        return None
    if isinstance(content, np.ndarray) and content.dtype.kind == "f":
        return None if np.isfinite(content).all() else path
    if isinstance(content, float):
        return None if math.isfinite(content) else path
    if isinstance(content, list | tuple):
        # Small results (the scalar path's) are plain lists of floats, or of such lists.
        for item in content:
            if _non_finite_leaf(item) is not None:
                return path
    return None


def json_response(content: Any) -> Response:
    """200 with ``content`` as JSON; a last guard keeps NaN and infinity off the wire.

    The adapters check each result where they can say which input caused it;
    this guard only catches what they did not foresee.
    """
    leaf = _non_finite_leaf(content)
    if leaf is not None:
        where = "/".join(leaf)
        raise ProblemError(
            422,
            f"the result {where} is not finite in float64",
            [{"pointer": "", "detail": f"the result {where} is not finite in float64"}],
        )
    return Response(
        orjson.dumps(content, option=orjson.OPT_SERIALIZE_NUMPY, default=_contiguous),
        media_type="application/json",
    )


async def handle(request: Request, model: type[Model], limit: int, compute: Any) -> Response:
    """Read, validate, compute and answer; large bodies off the event loop."""
    require_json(request)
    body = await read_body(request, limit)

    def work() -> Response:
        # Overflow in a result is caught and reported (422), not warned about.
        with np.errstate(all="ignore"):
            return json_response(compute(parse(model, body)))

    if len(body) <= INLINE_BODY_BYTES:
        return work()
    return await run_in_threadpool(work)
