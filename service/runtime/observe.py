"""Every request observed once it is answered: its access line and its metrics.

One ASGI middleware, outermost, so that it sees every answer (CORS, errors
and ``/metrics`` included): it counts the bytes that pass, notes the status,
and after the last byte of the answer is sent writes the access line
(:class:`~.logging_json.AccessLog`, when the access log is on) and records
the metrics (:mod:`.metrics`, when they are on). A request that fails before
any answer is recorded with status 500.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from starlette.routing import BaseRoute
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from . import metrics
from .logging_json import AccessLog


class ObservingMiddleware:
    """``routes``: the app's routes (the list itself, read when the first request is
    recorded: routes added after this middleware is made are included)."""

    def __init__(
        self, app: ASGIApp, *, access_log: bool, count: bool, routes: Sequence[BaseRoute] = ()
    ) -> None:
        self.app = app
        self.access_log = AccessLog() if access_log else None
        self.count = count
        self.routes = routes
        self.endpoints: dict[Any, str] | None = None

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        writing = self.access_log is not None and self.access_log.enabled()
        if scope["type"] != "http" or not (writing or self.count):
            await self.app(scope, receive, send)
            return
        start = time.perf_counter()
        status = 0
        request_bytes = 0
        response_bytes = 0
        # A body counts as in flight from its first piece that says more is coming to
        # its last (one that arrives whole is never waited for, and is not counted).
        receiving = False

        async def counting_receive() -> Message:
            nonlocal request_bytes, receiving
            message = await receive()
            request_bytes += len(message.get("body", b""))
            if self.count:
                more = message.get("more_body", False)
                if more and not receiving:
                    receiving = True
                    metrics.BODIES_IN_FLIGHT.inc()
                elif receiving and not more:
                    receiving = False
                    metrics.BODIES_IN_FLIGHT.dec()
            return message

        async def counting_send(message: Message) -> None:
            nonlocal status, response_bytes
            if message["type"] == "http.response.start":
                status = message["status"]
            elif message["type"] == "http.response.body":
                response_bytes += len(message.get("body", b""))
            await send(message)

        try:
            await self.app(scope, counting_receive, counting_send)
        finally:
            if receiving:
                metrics.BODIES_IN_FLIGHT.dec()
            seconds = time.perf_counter() - start
            status = status or 500
            if self.count:
                if self.endpoints is None:
                    self.endpoints = metrics.endpoint_paths(self.routes)
                metrics.record(scope, status, seconds, self.endpoints)
            if writing:
                assert self.access_log is not None
                self.access_log.log(scope, status, seconds, request_bytes, response_bytes)
