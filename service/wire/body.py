"""Reading a request: its media type, what its ``Accept`` asks for, and its body.

The body is read as it streams in and refused (413) as soon as it passes the
limit, so an oversized request cannot make the process balloon; a body that
stops arriving is refused (408) after the idle timeout, so a client that
declares more than it sends cannot hold its connection forever.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable

from starlette.requests import ClientDisconnect
from starlette.types import Receive, Scope

from . import npy
from .problems import ProblemError

JSON_MEDIA_TYPE = "application/json"
#: On answers given before the whole body has arrived: the server would otherwise keep
#: reading (and discarding) what the client still sends, for as long as it sends it.
CLOSE = {"Connection": "close"}


def headers_of(scope: Scope) -> dict[bytes, bytes]:
    """The request headers, names lower case (ASGI), the first of each name."""
    found: dict[bytes, bytes] = {}
    for name, value in scope["headers"]:
        found.setdefault(name, value)
    return found


def media_type_of(value: bytes | None) -> str:
    if value is None:
        return ""
    return value.decode("latin-1").split(";", 1)[0].strip().lower()


def require_media_type(media_type: str, accepted: list[str]) -> None:
    """415 (closing the connection) unless ``media_type`` is one of ``accepted``."""
    if media_type not in accepted:
        shown = media_type or "none"
        raise ProblemError(
            415, f"Content-Type must be {' or '.join(accepted)}, got {shown}", headers=CLOSE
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


def _too_large(limit: int) -> ProblemError:
    return ProblemError(
        413, f"the request body is larger than the limit of {limit} bytes", headers=CLOSE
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
            headers=CLOSE,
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
