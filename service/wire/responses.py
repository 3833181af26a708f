"""Writing answers: JSON straight from numpy arrays (orjson), or ``.npy``; never NaN.

Large answers are written and sent in pieces, so that neither a doubling
output buffer nor the socket's send buffer holds a second copy of them.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Iterator
from typing import Any, Protocol

import anyio
import numpy as np
import orjson
from starlette.responses import Response
from starlette.types import Receive, Scope, Send

from ..core.deadline import Deadline, DeadlineExceededError, check
from . import npy
from .body import JSON_MEDIA_TYPE
from .problems import ProblemError

#: Answers are sent in pieces of this size.
SEND_CHUNK_BYTES = 1 << 20


_NUMPY = orjson.OPT_SERIALIZE_NUMPY
#: JSON answers up to this size are screened for NaN by a byte search (orjson writes
#: NaN and infinity as null, which a result never holds otherwise); larger ones by numpy.
_SMALL_ANSWER_BYTES = 64 * 1024


def _contiguous(value: Any) -> Any:
    # orjson serialises only C-contiguous arrays of at least one axis natively (a
    # transposed matrix is not one; a 0-d array, one number, is written as that number).
    if isinstance(value, np.ndarray):
        return value.item() if value.ndim == 0 else np.ascontiguousarray(value)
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


class Blocks(Protocol):
    """An array of an answer written a block of rows at a time, each computed as it is
    written: an answer of a million rotations never holds its text, nor all of its
    arrays, at once. ``blocks()`` yields float (or bool) arrays of consecutive rows."""

    def blocks(self) -> Iterator[np.ndarray]: ...


class PiecesResponse(Response):
    """A 200 whose body is sent in pieces of at most SEND_CHUNK_BYTES, as they come.

    One large ``send`` would leave the part the socket did not take at once in
    the transport's buffer, a second copy of the answer; in pieces, the server
    waits (flow control) whenever the client is slower than the loopback. The
    pieces are views of the answer's own bytes, not copies (uvicorn writes what
    it is given to the transport, which takes any bytes-like object; a piece the
    socket does not take at once keeps the bytes it views alive). ``parts`` may
    be made lazily (a generator): the answer is then sent chunked, its length
    unknown until its end.
    """

    def __init__(
        self,
        parts: Iterable[bytes | memoryview],
        media_type: str,
        headers: dict[str, str],
        length: int | None = None,
        deadline: Deadline | None = None,
    ) -> None:
        self.parts = parts
        self.deadline = deadline
        self.status_code = 200
        self.media_type = media_type
        self.background = None
        self.body = b""
        if length is not None:
            headers = {**headers, "content-length": str(length)}
        self.init_headers(headers)
        if length is None:  # init_headers adds a length of the empty body: not this one's
            self.raw_headers = [h for h in self.raw_headers if h[0] != b"content-length"]

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        await send({"type": "http.response.start", "status": 200, "headers": self.raw_headers})
        if self.deadline is None:
            await self._send_parts(send)
        else:
            # A client that stops reading holds a send (flow control) past any check: the
            # sends are cancelled at the deadline too, not only the pieces' computing.
            with anyio.move_on_after(self.deadline.remaining()) as waiting:
                await self._send_parts(send)
            if waiting.cancelled_caught:
                raise DeadlineExceededError(self.deadline.seconds)
        await send({"type": "http.response.body", "body": b"", "more_body": False})

    async def _send_parts(self, send: Send) -> None:
        for part in self.parts:
            # Each part is computed as it is asked for (a block of a large answer).
            check(self.deadline)
            view = memoryview(part).cast("B")
            for start in range(0, len(view), SEND_CHUNK_BYTES):
                piece = view[start : start + SEND_CHUNK_BYTES]
                await send({"type": "http.response.body", "body": piece, "more_body": True})


def json_response(
    content: Any,
    headers: dict[str, str] | None = None,
    *,
    large: bool = True,
    deadline: Deadline | None = None,
) -> Response:
    """200 with ``content`` as JSON; never NaN or infinity (422 instead), never -0.0.

    Content holding large arrays, or :class:`Blocks`, is written piece by piece
    as it is sent (:func:`_json_pieces`), the same bytes as one ``orjson.dumps``
    of it, without its growing buffer. The answer to a small request
    (``large=False``) is known to be small: written in one piece without
    looking for large arrays. A large answer checks ``deadline`` as it is written:
    past it, the answer (its status sent) is cut short.
    """
    _no_negative_zero(content)
    if large and (_has_blocks(content) or _array_bytes(content) > SEND_CHUNK_BYTES):
        _guard(_non_finite_leaf(content))  # the arrays at hand; Blocks check their own
        return PiecesResponse(
            _json_pieces(content), JSON_MEDIA_TYPE, headers or {}, deadline=deadline
        )
    try:
        payload = orjson.dumps(content, option=_NUMPY, default=_contiguous)
    except orjson.JSONEncodeError:
        if not _has_blocks(content):
            raise
        # A small request can ask for a large answer (random's n): written as one is.
        _guard(_non_finite_leaf(content))
        return PiecesResponse(
            _json_pieces(content), JSON_MEDIA_TYPE, headers or {}, deadline=deadline
        )
    if len(payload) > _SMALL_ANSWER_BYTES or b"null" in payload:
        _guard(_non_finite_leaf(content))
    if _NEGATIVE_ZERO.search(payload):  # a float of the answer's own, not an array's
        payload = orjson.dumps(_without_negative_zero(content), option=_NUMPY, default=_contiguous)
    return JSONBytes(payload, headers)


#: -0.0 as orjson writes it (never with an exponent), and not the start of -0.05.
_NEGATIVE_ZERO = re.compile(rb"-0\.0(?![0-9])")


def _without_negative_zero(content: Any) -> Any:
    """``content`` with every float -0.0 (in dicts, lists, tuples and arrays) made 0.0."""
    if isinstance(content, float):
        return content + 0.0
    if isinstance(content, np.ndarray) and content.dtype.kind == "f":
        return content + 0.0
    if isinstance(content, dict):
        return {key: _without_negative_zero(value) for key, value in content.items()}
    if isinstance(content, list | tuple):
        return [_without_negative_zero(item) for item in content]
    return content


def _has_blocks(content: Any) -> bool:
    if isinstance(content, dict):
        return any(_has_blocks(value) for value in content.values())
    return hasattr(content, "blocks")


class JSONBytes(Response):
    """A 200 JSON answer of bytes already written, its headers made in one step."""

    media_type = JSON_MEDIA_TYPE

    def __init__(self, payload: bytes, headers: dict[str, str] | None = None) -> None:
        self.status_code = 200
        self.background = None
        self.body = payload
        raw = [
            (b"content-length", str(len(payload)).encode("latin-1")),
            (b"content-type", b"application/json"),
        ]
        if headers:
            raw += [(k.lower().encode("latin-1"), v.encode("latin-1")) for k, v in headers.items()]
        self.raw_headers = raw


def _no_negative_zero(content: Any) -> None:
    """Large float arrays of an answer without -0.0 (orjson would write "-0.0"), in place:
    -0.0 + 0.0 is 0.0, and the answer's arrays are its own (a copy of a million vectors
    would be one more array's worth of peak memory)."""
    if isinstance(content, dict):
        for value in content.values():
            _no_negative_zero(value)
    elif isinstance(content, np.ndarray) and content.dtype.kind == "f" and content.flags.writeable:
        np.add(content, 0.0, out=content)


def _array_bytes(content: Any) -> int:
    if isinstance(content, dict):
        return sum(_array_bytes(value) for value in content.values())
    return content.nbytes if isinstance(content, np.ndarray) else 0


#: Rows of a large array serialised per piece: about a megabyte of JSON.
_ROWS_PER_PIECE = 1 << 14


def _json_pieces(value: Any) -> Iterator[bytes | memoryview]:
    """``orjson.dumps(value)`` in pieces: large arrays a block of rows at a time, and
    :class:`Blocks` as their blocks are computed (each checked finite, -0.0 cleared)."""
    if isinstance(value, dict):
        yield b"{"
        for index, (key, item) in enumerate(value.items()):
            yield (b"," if index else b"") + orjson.dumps(key) + b":"
            yield from _json_pieces(item)
        yield b"}"
    elif hasattr(value, "blocks"):
        yield b"["
        first = True
        for block in value.blocks():
            if block.dtype.kind == "f":
                if not np.isfinite(block).all():
                    # The status is sent: all that is left is to end the answer short.
                    raise ValueError("a result block is not finite in float64")
                block = block + 0.0
            if len(block):
                text = orjson.dumps(np.ascontiguousarray(block), option=_NUMPY)
                if not first:
                    yield b","
                yield memoryview(text)[1:-1]  # the rows, without their brackets: no copy
                first = False
        yield b"]"
    elif isinstance(value, np.ndarray) and value.ndim >= 1 and len(value) > _ROWS_PER_PIECE:
        yield b"["
        for start in range(0, len(value), _ROWS_PER_PIECE):
            block = np.ascontiguousarray(value[start : start + _ROWS_PER_PIECE])
            text = orjson.dumps(block, option=_NUMPY)
            if start:
                yield b","
            yield memoryview(text)[1:-1]  # the rows, without their brackets: no copy
        yield b"]"
    else:
        yield orjson.dumps(_without_negative_zero(value), option=_NUMPY, default=_contiguous)


def npy_response(
    values: Any,
    media_type: str = npy.MEDIA_TYPE,
    headers: dict[str, str] | None = None,
    deadline: Deadline | None = None,
) -> Response:
    """200 with ``values`` as a float64 .npy file (little-endian, C order), sent by
    ``deadline`` (else cut short)."""
    array = np.ascontiguousarray(values, dtype="<f8")
    _guard(None if np.isfinite(array).all() else ("the .npy answer",))
    data = array.data if array.size else b""  # a view of no bytes cannot be cast
    header = npy.header(array)
    length = len(header) + array.nbytes
    return PiecesResponse([header, data], media_type, headers or {}, length, deadline)
