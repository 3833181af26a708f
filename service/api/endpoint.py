"""One shape for every endpoint: a validated request in, a core call, an answer out.

An endpoint is an :class:`Operation`: its path and documentation, its
request and response models, and ``run(request, batches)``, which maps the
validated request to the answer's content (dicts of numbers, tuples and
numpy arrays). :func:`router` turns operations into routes; the exchange
around ``run`` is the same for all (:func:`handle`):

1. the media type must be JSON, or ``.npy`` where the operation takes one
   (415 otherwise); an operation's binary form (:meth:`Operation.binary_form`)
   takes ``.npy`` alone;
2. the body is read as it streams in, within the limits (413, 408, 503);
3. it is validated by the request model (:mod:`.validation`: 400, 422);
4. ``run`` computes the answer (core errors are 422s pointing into the
   request; lists over the batch limit 413s); the work, from the end of the
   upload to the end of the answer, is bounded by ``request_timeout``
   (:class:`~service.core.deadline.Deadline`, checked at the work's steps: a
   422 "Work limit exceeded" past it, or the answer cut short once its status
   is sent);
5. the answer is written as JSON, or as ``.npy`` where the operation has a
   binary answer and ``Accept`` asks for it.

Small bodies are handled on the event loop; large ones in a worker thread.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

import numpy as np
from fastapi import APIRouter
from fastapi.routing import APIRoute
from pydantic import BaseModel
from starlette.concurrency import run_in_threadpool
from starlette.requests import ClientDisconnect, Request
from starlette.responses import Response

from ..core.deadline import Deadline, DeadlineExceededError, check
from ..wire import npy
from ..wire.body import (
    JSON_MEDIA_TYPE,
    BodyAccount,
    HeldBytes,
    Pace,
    answer_type,
    charset_of,
    headers_of,
    media_type_of,
    read_body,
    require_media_type,
    require_whole_body,
)
from ..wire.problems import CLIENT_CLOSED, ProblemError
from ..wire.responses import json_response, npy_response
from . import openapi_parts
from .axes import request_axes
from .binary import BODY_HEADER, FIELDS_HEADER, Binary, check_fields, parse_binary
from .rotations import Batches
from .validation import LARGE_BODY_BYTES, parse

#: An operation's binary form is served at its path and this: /v1/rotations/convert/npy.
BINARY_FORM_SUFFIX = "/npy"

_FIELDS_HEADER_KEY = FIELDS_HEADER.lower().encode()
_BODY_HEADER_KEY = BODY_HEADER.lower().encode()


@dataclass(frozen=True)
class Limits:
    """The request limits an app enforces (from its settings), and ``held``, the body
    bytes its worker holds now against ``max_inflight_bytes`` (one app per worker)."""

    max_batch: int
    max_body_bytes: int
    body_timeout: float
    min_upload_rate: float = 0.0
    upload_grace: float = 0.0
    max_inflight_bytes: int | None = None  # None: max_body_bytes, one body at a time
    #: Seconds from a body's end to its answer's (ROTATION_REQUEST_TIMEOUT); None: unbounded.
    request_timeout: float | None = None
    held: HeldBytes = field(init=False, compare=False, repr=False)

    def __post_init__(self) -> None:
        bound = self.max_inflight_bytes or self.max_body_bytes
        object.__setattr__(self, "held", HeldBytes(bound))

    @property
    def pace(self) -> Pace:
        return Pace(self.body_timeout, self.min_upload_rate, self.upload_grace)


@dataclass(frozen=True)
class Operation:
    """One endpoint: POST ``path``, ``request`` in, ``run(request, batches)`` out."""

    path: str
    summary: str
    description: str
    request: type[BaseModel]
    response: type[BaseModel]
    run: Callable[[Any, Batches], dict[str, Any]]
    binary: Binary | None = None
    #: True for the binary form of another operation (:meth:`binary_form`).
    binary_only: bool = False
    #: Its answer's coordinate systems are its input's swapped (an inverse).
    axes_swap: bool = False
    #: It takes rotations written in one system each, no target/source pair (compose).
    axes_of_one_system: bool = False

    @property
    def name(self) -> str:
        """The operationId, which names SDK functions: ``rotations_convert``,
        ``rotations_angular_velocity`` (a path's hyphens are not in identifiers),
        ``rotations_convert_npy``."""
        return "_".join(self.path.strip("/").split("/")[1:]).replace("-", "_")

    @cached_property
    def media_types(self) -> list[str]:
        """The Content-Types of the requests it takes (415 otherwise)."""
        json = [] if self.binary_only else [JSON_MEDIA_TYPE]
        return [*json, *(npy.BINARY_MEDIA_TYPES if self.binary else ())]

    def binary_form(self) -> Operation:
        """The same exchange at ``path`` + ``/npy``, taking ``.npy`` and ``.npz`` bodies only.

        The spec declares the binary forms there, as operations of their own
        (``rotations_convert_npy``), so that a generated client's JSON call takes the
        request alone: on the JSON operation, the binary form's headers would be
        parameters of every JSON call (Java: ``rotationsConvert(request, null, null)``).
        The JSON path goes on taking the binary bodies too, as before.
        """
        assert self.binary is not None and not self.binary_only, self.path
        return replace(
            self,
            path=f"{self.path}{BINARY_FORM_SUFFIX}",
            summary=f"{self.summary} (.npy)",
            description=f"`{self.name}` with its arrays as a .npy or .npz body, the other "
            f"fields in the `{FIELDS_HEADER}` header; the same answers. {self.description}",
            binary_only=True,
        )


def with_binary_forms(operations: tuple[Operation, ...]) -> tuple[Operation, ...]:
    """``operations``, each that takes ``.npy`` followed by its binary form."""
    forms: list[Operation] = []
    for operation in operations:
        forms.append(operation)
        if operation.binary is not None:
            forms.append(operation.binary_form())
    return tuple(forms)


class OperationRoute(APIRoute):
    """The route of an :class:`Operation`: called with the Request, nothing resolved for it.

    The operation reads and validates its body itself and declares no
    parameters, so FastAPI's per-request parameter and dependency machinery
    has nothing to do; skipping it saves a tenth of a small call. The route is
    documented, matched and wrapped (exception handlers) as any other.
    """

    def get_route_handler(self) -> Callable[[Request], Any]:
        endpoint: Callable[[Request], Any] = self.endpoint
        return endpoint


async def handle(
    request: Request, operation: Operation, limits: Limits, account: BodyAccount
) -> Response:
    """Read, validate, compute and answer; large bodies off the event loop.

    The body's bytes are held in ``account`` (see :class:`~service.wire.body.HeldBytes`),
    which the caller closes once the answer is sent, however the request ends."""
    headers = headers_of(request.scope)
    content_type = headers.get(b"content-type")
    media_type = media_type_of(content_type)
    require_media_type(media_type, operation.media_types, charset_of(content_type))
    if media_type in npy.BINARY_MEDIA_TYPES:
        check_fields(headers.get(_FIELDS_HEADER_KEY))
    length = headers.get(b"content-length")
    declared = int(length) if length and length.isdigit() else None
    try:
        body = await read_body(
            request.receive, limits.max_body_bytes, declared, limits.pace, account
        )
    except ClientDisconnect:
        # Nobody reads this answer; its status says what happened (logs, metrics).
        raise ProblemError(CLIENT_CLOSED, "the client closed the connection mid-body") from None
    require_whole_body(headers, declared, len(body))
    held: list[bytes | bytearray] = [body]
    del body  # only ``held`` keeps it: the work lets go of it once parsed
    return await _answer(request, operation, limits, headers, media_type, held)


async def _answer(
    request: Request,
    operation: Operation,
    limits: Limits,
    headers: dict[bytes, bytes],
    media_type: str,
    held: list[bytes | bytearray],
) -> Response:
    """Validate, compute and answer the body that has arrived, the one item of ``held``."""
    binary = operation.binary
    binary_in = media_type in npy.BINARY_MEDIA_TYPES
    binary_out = None if binary is None else answer_type(headers.get(b"accept"))
    fields = headers.get(_FIELDS_HEADER_KEY)
    body_pointer = headers.get(_BODY_HEADER_KEY)
    answer_headers = {} if binary is None else {"vary": "Accept"}
    # What the work reads: the body, and a binary request's header (parsed whole).
    size = len(held[0]) + (len(fields or b"") if binary_in else 0)

    # From the end of the upload: what the client waits for the service alone.
    timeout = limits.request_timeout
    deadline = Deadline(timeout) if timeout else None

    def work() -> Response:
        # Overflow in a result is caught and reported (422), not warned about.
        with np.errstate(all="ignore"):
            data = held.pop()
            if binary_in:
                assert binary is not None
                parsed = parse_binary(operation.request, binary, data, fields, body_pointer)
            else:
                parsed = parse(operation.request, data, limits.max_batch, deadline)
            del data
            axes = request_axes(
                parsed, swap=operation.axes_swap, one_system=operation.axes_of_one_system
            )
            batches = Batches(limits.max_batch, axes, deadline)
            content = operation.run(parsed, batches)
            del parsed
            if batches.size is not None:
                # For the metrics (service.runtime.metrics reads the scope's state).
                request.state.batch_size = batches.size
            check(deadline)  # the work's last step before its answer is written
            if binary_out is not None:
                assert binary is not None
                answer = binary.answer(content)
                return npy_response(answer, binary_out, answer_headers, deadline)
            large = size > LARGE_BODY_BYTES
            return json_response(content, answer_headers, large=large, deadline=deadline)

    try:
        if size <= LARGE_BODY_BYTES:
            return work()
        return await run_in_threadpool(work)
    except DeadlineExceededError as exceeded:
        seconds = exceeded.seconds
    # Raised here, past the handler: the work's frames (its traceback) and all they held
    # (the body, its columns, the results) are let go before the answer is sent.
    raise deadline_problem(seconds)


def deadline_problem(seconds: float) -> ProblemError:
    """The answer to a request whose work ran past ROTATION_REQUEST_TIMEOUT: a 422, the
    request's own cost (docs/errors.md says why not a 503 or a 504)."""
    detail = (
        f"the request's work took longer than ROTATION_REQUEST_TIMEOUT ({seconds:g} s) "
        "allows; send it in smaller requests"
    )
    return ProblemError(
        422, detail, [{"pointer": "", "detail": detail}], title="Work limit exceeded"
    )


def _endpoint(operation: Operation) -> Callable[[Request], Any]:
    # Only the Request as a parameter: FastAPI reads the signature for the spec.
    async def endpoint(request: Request) -> Response:
        limits: Limits = request.app.state.limits
        # Reached only past the dispatcher (service.api.dispatch), which serves the
        # operations' paths itself; here the bytes are given back once the answer is made.
        with limits.held.account() as account:
            return await handle(request, operation, limits, account)

    return endpoint


def router(prefix: str, tag: str, operations: tuple[Operation, ...]) -> APIRouter:
    """The routes of ``operations`` under ``prefix``, documented with their error answers."""
    routes = APIRouter(prefix=prefix, tags=[tag], responses=openapi_parts.ERROR_RESPONSES)
    for operation in operations:
        routes.add_api_route(
            operation.path.removeprefix(prefix),
            _endpoint(operation),
            methods=["POST"],
            name=operation.name,
            operation_id=operation.name,
            summary=operation.summary,
            description=operation.description,
            response_model=operation.response,
            responses=openapi_parts.binary_answers(operation) if operation.binary else None,
            openapi_extra=openapi_parts.request_body(operation),
            route_class_override=OperationRoute,
        )
    return routes
