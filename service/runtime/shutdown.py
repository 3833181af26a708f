"""Stopping well: not ready from the first signal, and a 503 for what the drain cuts off.

uvicorn stops a worker on SIGTERM or SIGINT in three phases: the lame duck
(``ROTATION_LAME_DUCK`` seconds: the listener stays open, and each connection
closes after its next answer), the drain (the listener closes, and the
requests in flight get up to ``ROTATION_GRACEFUL_TIMEOUT`` seconds), then the
ASGI lifespan's shutdown. Two things the app needs from this, uvicorn does not
give it:

- **Readiness.** The lifespan's shutdown comes last, so ``/ready`` would
  answer 200 through the lame duck and the drain, and a load balancer would
  learn that the process stops only when its connections are refused.
  :func:`not_ready_on_signal` therefore chains a handler before uvicorn's own
  for each signal uvicorn stops on: the first one marks the app not ready,
  then uvicorn's handler runs as before; a signal that came before the
  lifespan started (uvicorn's server already stopping) marks it at once.
  (uvicorn installs its handlers with :func:`signal.signal` before the
  lifespan starts, and restores the ones it found when it exits; only a
  Python handler is chained, so under a server that handles no signals in
  Python nothing changes.)
- **The answer to a cut-off request.** When the drain's time is up, uvicorn
  cancels the requests' tasks; the cancellation surfaces in the app as
  :class:`asyncio.CancelledError`, which uvicorn then logs with a traceback
  and answers with a plain-text 500. :class:`ShutdownMiddleware` catches it
  where it leaves the app and, if no answer has started, sends a problem+json
  503 (``Connection: close``) and ends the request there, so uvicorn logs
  nothing per request (its one "Cancel N running task(s)" line remains). An
  answer already under way cannot be replaced: uvicorn closes the connection
  (and says so in one line, without a traceback).
"""

from __future__ import annotations

import asyncio
import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

from starlette.types import ASGIApp, Message, Receive, Scope, Send

#: The signals uvicorn stops a worker on (uvicorn.server.HANDLED_SIGNALS, but SIGBREAK).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextmanager
def not_ready_on_signal(mark_not_ready: Callable[[], None]) -> Iterator[None]:
    """While inside, a stop signal first calls ``mark_not_ready``, then the handler it had.

    Outside the main thread (where signals cannot be handled, e.g. under
    Starlette's TestClient) nothing is installed.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous: dict[signal.Signals, Callable[[int, FrameType | None], Any]] = {}
    for stop in STOP_SIGNALS:
        handler = signal.getsignal(stop)
        if callable(handler):
            previous[stop] = handler

    def on_signal(sig: int, frame: FrameType | None) -> None:
        mark_not_ready()
        previous[signal.Signals(sig)](sig, frame)

    for stop in previous:
        signal.signal(stop, on_signal)
    # A signal that came while the worker was still starting (a supervisor stopping as its
    # workers start) reached uvicorn's handler alone; its server says so.
    if any(_stopping(handler) for handler in previous.values()):
        mark_not_ready()
    try:
        yield
    finally:
        for stop, handler in previous.items():
            signal.signal(stop, handler)


def _stopping(handler: Callable[..., Any]) -> bool:
    """Whether ``handler`` is a bound ``handle_exit`` of a server that is stopping already
    (uvicorn's ``Server.should_exit``); False for any other handler."""
    return getattr(getattr(handler, "__self__", None), "should_exit", False) is True


class ShutdownMiddleware:
    """ASGI middleware: a request cancelled by the server gets ``cut_off()``'s answer (the
    app's problem+json 503, :func:`service.api.errors.shutting_down`), not uvicorn's 500."""

    def __init__(self, app: ASGIApp, cut_off: Callable[[], ASGIApp]) -> None:
        self.app = app
        self.cut_off = cut_off

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def noting_send(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, receive, noting_send)
        except asyncio.CancelledError:
            task = asyncio.current_task()
            # Only the server cancels a request's task (a cancel scope inside the app
            # ends at its own boundary); a stray CancelledError is not ours to end.
            if task is None or not task.cancelling():
                raise
            # Ended here rather than re-raised: uvicorn would log a traceback per request.
            task.uncancel()
            if not started:
                await self.cut_off()(scope, receive, send)
