"""Reading requests and writing responses, outside FastAPI's own body handling.

FastAPI would read the body whole, parse it with ``json.loads`` (which takes
NaN) and validate Python objects element by element. Here instead:

1. the media type must be JSON, or ``.npy`` where an endpoint takes it (415
   otherwise);
2. the body is read as it streams in (into one buffer of the declared size)
   and refused (413) as soon as it passes the limit, so an oversized request
   cannot make the process balloon;
3. pydantic validates the raw bytes in one pass (``model_validate_json``,
   its Rust JSON parser), with the contract's extra JSON rules checked by
   :mod:`.json_checks`; large numeric batches are parsed by orjson and numpy
   instead (:mod:`.json_arrays`), the model validating all the rest;
4. a ``.npy`` body (:mod:`.npy`) stands for one array field, the request's
   other fields coming as JSON in the ``Rotation-Request`` header, validated
   by the same request model;
5. results are serialised by orjson straight from numpy arrays (or written as
   ``.npy`` where the client asks for it), and large answers are sent in
   pieces so that no second copy of them builds up in the server.

Small bodies are handled on the event loop; large ones in a worker thread.
"""

from __future__ import annotations

import asyncio
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import orjson
from pydantic import BaseModel, ValidationError
from starlette.concurrency import run_in_threadpool
from starlette.requests import ClientDisconnect, Request
from starlette.responses import Response
from starlette.types import Receive, Scope, Send

from . import npy
from .core import InvalidValueError
from .errors import ProblemError, problem_from_core, problem_from_validation
from .json_arrays import ArrayField, validate_with_arrays
from .json_checks import MalformedJSONError, may_break_rules, strict_load

JSON_MEDIA_TYPE = "application/json"
#: The header that carries a binary request's other fields, as a JSON object.
FIELDS_HEADER = "Rotation-Request"
_FIELDS_HEADER_KEY = FIELDS_HEADER.lower().encode()

#: Bodies larger than this are parsed and computed in a worker thread, so a
#: big batch does not stall the event loop; smaller ones are cheaper inline.
INLINE_BODY_BYTES = 64 * 1024
#: Answers are sent in pieces of this size.
SEND_CHUNK_BYTES = 1 << 20


@dataclass(frozen=True)
class Endpoint:
    """How one endpoint reads its request and writes its answer.

    ``compute`` maps the validated request model to the response content.
    ``batch_fields`` are the numeric batch fields a JSON body may carry in
    bulk (parsed apart, see :mod:`.json_arrays`). ``binary_field``, if set,
    is the field a ``.npy`` body stands for, and ``binary_answer`` the key of
    the content a ``.npy`` answer holds.
    """

    model: type[BaseModel]
    compute: Callable[[Any], Any]
    batch_fields: Sequence[ArrayField] = ()
    binary_field: ArrayField | None = None
    binary_answer: str | None = None
    headers: dict[str, str] = field(default_factory=dict)


# --- headers --------------------------------------------------------------------------


def _headers(scope: Scope) -> dict[bytes, bytes]:
    """The request headers, names lower case (ASGI), the first of each name."""
    found: dict[bytes, bytes] = {}
    for name, value in scope["headers"]:
        found.setdefault(name, value)
    return found


def _media_type(value: bytes | None) -> str:
    if value is None:
        return ""
    return value.decode("latin-1").split(";", 1)[0].strip().lower()


def _require_media_type(media_type: str, endpoint: Endpoint) -> None:
    accepted = [JSON_MEDIA_TYPE]
    if endpoint.binary_field is not None:
        accepted += npy.BINARY_MEDIA_TYPES
    if media_type not in accepted:
        shown = media_type or "none"
        raise ProblemError(
            415, f"Content-Type must be {' or '.join(accepted)}, got {shown}", headers=_CLOSE
        )


def answer_type(accept: bytes | None) -> str | None:
    """The binary media type ``Accept`` asks for, if any: application/x-npy (or
    application/octet-stream) named with a q above 0 and at least that of
    application/json. Wildcards count for JSON, the default."""
    if not accept:
        return None
    npy_q = json_q = 0.0
    chosen = npy.MEDIA_TYPE
    for entry in accept.decode("latin-1").split(","):
        media_type, *parameters = (part.strip() for part in entry.split(";"))
        q = 1.0
        for parameter in parameters:
            name, _, value = parameter.partition("=")
            if name.strip().lower() == "q":
                try:
                    q = float(value)
                except ValueError:
                    q = 0.0
        media_type = media_type.lower()
        if media_type in npy.BINARY_MEDIA_TYPES and q > npy_q:
            npy_q, chosen = q, media_type
        elif media_type == JSON_MEDIA_TYPE:
            json_q = max(json_q, q)
    return chosen if npy_q > 0 and npy_q >= json_q else None


# --- the body -------------------------------------------------------------------------


#: On answers given before the whole body has arrived: the server would otherwise keep
#: reading (and discarding) what the client still sends, for as long as it sends it.
_CLOSE = {"Connection": "close"}


def _too_large(limit: int) -> ProblemError:
    return ProblemError(
        413, f"the request body is larger than the limit of {limit} bytes", headers=_CLOSE
    )


async def read_body(
    receive: Receive, limit: int, declared: int | None, idle_timeout: float
) -> bytes | bytearray:
    """The request body, or 413 once more than ``limit`` bytes have arrived,
    or 408 once ``idle_timeout`` seconds pass with no part of it arriving.

    uvicorn has no timeout of its own for a request body: without one, a
    client that declares more than it sends holds its connection forever.
    One timer covers the whole body and is pushed back each time a piece
    arrives, so a slow upload that keeps moving is never cut off.
    """
    if declared is not None and declared > limit:
        raise _too_large(limit)
    loop = asyncio.get_running_loop()
    try:
        async with asyncio.timeout(idle_timeout) as deadline:

            def arrived() -> None:
                deadline.reschedule(loop.time() + idle_timeout)

            return await _collect(receive, limit, declared, arrived)
    except TimeoutError:
        raise ProblemError(
            408,
            f"no part of the request body arrived for {idle_timeout:g} s; the connection is closed",
            headers=_CLOSE,
        ) from None


async def _collect(
    receive: Receive, limit: int, declared: int | None, arrived: Callable[[], None]
) -> bytes | bytearray:
    """The body's pieces, as they come (see :func:`read_body`).

    With a Content-Length the pieces are copied into one buffer of that size
    as they come (no list of pieces joined at the end: one body in memory,
    not two); without one (chunked), they are collected and joined.
    """
    piece, more = await _next_piece(receive)
    if not more:
        if len(piece) > limit:
            raise _too_large(limit)
        return piece
    if declared is not None:
        buffer = bytearray(declared)
        received = 0
        while True:
            end = received + len(piece)
            if end > limit:
                raise _too_large(limit)
            if end > declared:  # more than declared: the server would not pass it on
                buffer.extend(bytes(end - len(buffer)))
            buffer[received:end] = piece
            received = end
            if not more:
                break
            arrived()
            piece, more = await _next_piece(receive)
        if received < len(buffer):
            del buffer[received:]
        return buffer
    pieces: list[bytes] = []
    received = 0
    while True:
        received += len(piece)
        if received > limit:
            raise _too_large(limit)
        pieces.append(piece)
        if not more:
            return b"".join(pieces)
        arrived()
        piece, more = await _next_piece(receive)


async def _next_piece(receive: Receive) -> tuple[bytes, bool]:
    message = await receive()
    if message["type"] == "http.disconnect":
        raise ClientDisconnect()
    return message.get("body", b""), bool(message.get("more_body", False))


# --- validation -----------------------------------------------------------------------


def parse(
    model: type[BaseModel], body: bytes | bytearray, batch_fields: Sequence[ArrayField] = ()
) -> Any:
    """Validate ``body`` against ``model``; 400 or 422 as a ProblemError."""
    if batch_fields and len(body) > INLINE_BODY_BYTES:
        # Checks the JSON rules itself, on what it parses; declines whatever is unusual.
        parsed = validate_with_arrays(model, body, batch_fields)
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


def parse_binary(endpoint: Endpoint, body: bytes | bytearray, fields: bytes | None) -> Any:
    """The request of a .npy body: the body is ``endpoint.binary_field``; the other fields
    are the JSON object of the Rotation-Request header, validated by the same model."""
    binary = endpoint.binary_field
    assert binary is not None
    name = binary.path[-1]
    text = fields if fields is not None and fields.strip() else b"{}"
    try:
        document = strict_load(text)  # small: every JSON rule checked directly
    except MalformedJSONError as malformed:
        detail = str(malformed).replace("the body ", "it ", 1)
        raise ProblemError(400, f"the {FIELDS_HEADER} header: {detail}") from None
    try:
        array = npy.read(body)
    except npy.MalformedNpyError as malformed:
        raise ProblemError(400, str(malformed)) from None
    except InvalidValueError as error:
        raise problem_from_core(error.within(name)) from None
    if isinstance(document, dict):
        if name in document:
            raise problem_from_core(
                InvalidValueError(
                    f"{name} is the .npy body; leave it out of the {FIELDS_HEADER} header",
                    (name,),
                )
            )
        # The header's object with a placeholder for the body's field: the model then
        # checks every other field exactly as in a JSON request.
        placeholder = np.zeros(tuple(n or 1 for n in binary.item_shape))
        if array.ndim > len(binary.item_shape):
            placeholder = placeholder[None]
        member = b'"' + name.encode() + b'":' + orjson.dumps(placeholder, option=_NUMPY)
        text = text.rstrip()[:-1] + (b"," if document else b"") + member + b"}"
    try:
        parsed = endpoint.model.model_validate_json(text)
    except ValidationError as error:
        raise problem_from_validation(error, text) from None
    object.__setattr__(parsed, name, array)
    return parsed


# --- answers --------------------------------------------------------------------------

_NUMPY = orjson.OPT_SERIALIZE_NUMPY
#: JSON answers up to this size are screened for NaN by a byte search (orjson writes
#: NaN and infinity as null, which a result never holds otherwise); larger ones by numpy.
_SMALL_ANSWER_BYTES = 64 * 1024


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


def _guard(leaf: tuple[str, ...] | None) -> None:
    """A last guard keeps NaN and infinity off the wire.

    The adapters check each result where they can say which input caused it;
    this guard only catches what they did not foresee.
    """
    if leaf is not None:
        where = "/".join(leaf)
        raise ProblemError(
            422,
            f"the result {where} is not finite in float64",
            [{"pointer": "", "detail": f"the result {where} is not finite in float64"}],
        )


class PiecesResponse(Response):
    """A 200 whose body, known in advance, is sent in pieces of SEND_CHUNK_BYTES.

    One large ``send`` would leave the part the socket did not take at once in
    the transport's buffer, a second copy of the answer; in pieces, the server
    waits (flow control) whenever the client is slower than the loopback.
    """

    def __init__(
        self, parts: Sequence[bytes | memoryview], media_type: str, headers: dict[str, str]
    ) -> None:
        self.parts = [memoryview(part).cast("B") for part in parts]
        self.status_code = 200
        self.media_type = media_type
        self.background = None
        self.body = b""
        length = sum(len(part) for part in self.parts)
        self.init_headers({**headers, "content-length": str(length)})

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        await send({"type": "http.response.start", "status": 200, "headers": self.raw_headers})
        for part in self.parts:
            for start in range(0, len(part), SEND_CHUNK_BYTES):
                piece = bytes(part[start : start + SEND_CHUNK_BYTES])
                await send({"type": "http.response.body", "body": piece, "more_body": True})
        await send({"type": "http.response.body", "body": b"", "more_body": False})


def json_response(content: Any, headers: dict[str, str] | None = None) -> Response:
    """200 with ``content`` as JSON; never NaN or infinity (422 instead).

    Content holding large arrays is written piece by piece (:func:`_json_pieces`),
    the same bytes as one ``orjson.dumps``, without its growing buffer.
    """
    if _array_bytes(content) > SEND_CHUNK_BYTES:
        _guard(_non_finite_leaf(content))
        return PiecesResponse(list(_json_pieces(content)), JSON_MEDIA_TYPE, headers or {})
    payload = orjson.dumps(content, option=_NUMPY, default=_contiguous)
    if len(payload) > _SMALL_ANSWER_BYTES or b"null" in payload:
        _guard(_non_finite_leaf(content))
    return Response(payload, media_type=JSON_MEDIA_TYPE, headers=headers)


def _array_bytes(content: Any) -> int:
    if isinstance(content, dict):
        return sum(_array_bytes(value) for value in content.values())
    return content.nbytes if isinstance(content, np.ndarray) else 0


#: Rows of a large array serialised per piece: about a megabyte of JSON.
_ROWS_PER_PIECE = 1 << 14


def _json_pieces(value: Any) -> Iterator[bytes | memoryview]:
    """``orjson.dumps(value)`` in pieces: large arrays a block of rows at a time."""
    if isinstance(value, dict):
        yield b"{"
        for index, (key, item) in enumerate(value.items()):
            yield (b"," if index else b"") + orjson.dumps(key) + b":"
            yield from _json_pieces(item)
        yield b"}"
    elif isinstance(value, np.ndarray) and value.ndim >= 1 and len(value) > _ROWS_PER_PIECE:
        yield b"["
        for start in range(0, len(value), _ROWS_PER_PIECE):
            block = np.ascontiguousarray(value[start : start + _ROWS_PER_PIECE])
            text = orjson.dumps(block, option=_NUMPY)
            yield (b"," if start else b"") + text[1:-1]
        yield b"]"
    else:
        yield orjson.dumps(value, option=_NUMPY, default=_contiguous)


def npy_response(
    values: Any, media_type: str = npy.MEDIA_TYPE, headers: dict[str, str] | None = None
) -> Response:
    """200 with ``values`` as a float64 .npy file (little-endian, C order)."""
    array = np.ascontiguousarray(values, dtype="<f8")
    _guard(None if np.isfinite(array).all() else ("vectors",))
    return PiecesResponse([npy.header(array), array.data], media_type, headers or {})


# --- the whole exchange ---------------------------------------------------------------


async def handle(request: Request, endpoint: Endpoint, limit: int, body_timeout: float) -> Response:
    """Read, validate, compute and answer; large bodies off the event loop.

    ``limit`` is the largest body in bytes (413 past it), ``body_timeout`` the
    seconds the body may go without a byte arriving (408 past it).
    """
    headers = _headers(request.scope)
    media_type = _media_type(headers.get(b"content-type"))
    _require_media_type(media_type, endpoint)
    declared = headers.get(b"content-length")
    body = await read_body(
        request.receive,
        limit,
        int(declared) if declared and declared.isdigit() else None,
        body_timeout,
    )
    binary_in = media_type in npy.BINARY_MEDIA_TYPES
    binary_out = None if endpoint.binary_answer is None else answer_type(headers.get(b"accept"))
    fields = headers.get(_FIELDS_HEADER_KEY)
    size = len(body)
    held: list[bytes | bytearray] = [body]
    del body  # only ``held`` keeps it: work() lets go of it once parsed

    def work() -> Response:
        # Overflow in a result is caught and reported (422), not warned about.
        with np.errstate(all="ignore"):
            data = held.pop()
            if binary_in:
                parsed = parse_binary(endpoint, data, fields)
            else:
                parsed = parse(endpoint.model, data, endpoint.batch_fields)
            del data
            content = endpoint.compute(parsed)
            del parsed
            if binary_out is not None:
                assert endpoint.binary_answer is not None
                answer = content[endpoint.binary_answer]
                return npy_response(answer, binary_out, endpoint.headers)
            return json_response(content, endpoint.headers)

    if size <= INLINE_BODY_BYTES:
        return work()
    return await run_in_threadpool(work)
