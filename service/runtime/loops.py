"""The event loops behind ROTATION_LOOP, with asyncio's accept path mended at the file limit.

When ``accept()`` fails for want of file descriptors (EMFILE, ENFILE) or
memory, CPython's selector loop (3.11, where it was measured) logs the
error, stops watching the listening socket and schedules a retry a second
later, as meant; but it then goes on with the same pass of its accept loop,
which tries up to ``backlog`` (uvicorn: 2048) times per readable event. Every
try fails again, logs again (a traceback each) and schedules one more retry;
the retries come back a second later as a burst, each starting a pass of its
own. Measured with two workers at a file limit of 128, flooded with idle
connections: 159 to 189 % of a core for the two, 84 to 86 MB of log in 17 s,
and a client already connected answered a third as often, the slowest
answer after 1.6 s.

:class:`SelectorEventLoop` ends the pass at the first such failure, so there
is one retry per second, and writes at most one log line per second about it
(:mod:`.throttle`). Out of descriptors, it does what libuv (uvloop) does: it
keeps one spare descriptor, and at the limit closes it, accepts each waiting
connection and closes it at once, then takes the spare again. So clients
that cannot be served are turned away within a second, instead of waiting in
the kernel's queue for as long as the limit lasts.
"""

from __future__ import annotations

import asyncio
import errno
import logging
import os
import socket
import sys
from typing import Any

from .throttle import ThrottledLog

#: What CPython's selector loop reports when accept() fails for want of resources.
ACCEPT_EXHAUSTED = "socket.accept() out of system resource"
EXHAUSTION = {errno.EMFILE, errno.ENFILE, errno.ENOBUFS, errno.ENOMEM}


#: Failures the spare descriptor helps with.
OUT_OF_DESCRIPTORS = {errno.EMFILE, errno.ENFILE}


def _spare() -> int | None:
    try:
        return os.open(os.devnull, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return None


class _OnePass:
    """The listening socket, for one pass of asyncio's accept loop: after the first
    failure for want of resources, it reports the queue empty, which ends the pass."""

    def __init__(self, sock: socket.socket, loop: SelectorEventLoop) -> None:
        self.sock = sock
        self.loop = loop
        self.exhausted = False

    def accept(self) -> tuple[socket.socket, Any]:
        if self.exhausted:
            raise BlockingIOError(errno.EAGAIN, "accept pass ended at exhaustion")
        try:
            return self.sock.accept()
        except OSError as error:
            if error.errno in EXHAUSTION:
                self.exhausted = True
            if error.errno in OUT_OF_DESCRIPTORS:
                self.loop.turn_away(self.sock)
            raise

    def __getattr__(self, name: str) -> Any:
        return getattr(self.sock, name)


class SelectorEventLoop(asyncio.SelectorEventLoop):
    """asyncio's selector loop, quiet and idle while it cannot accept connections."""

    def __init__(self) -> None:
        super().__init__()
        self.exhausted_log = ThrottledLog(logging.getLogger("service.connections"))
        self.spare = _spare()
        self.turned_away = 0

    def turn_away(self, sock: socket.socket) -> None:
        """With the spare descriptor freed, accept each waiting connection and close it."""
        if self.spare is None:
            return
        os.close(self.spare)
        self.spare = None
        try:
            while True:
                try:
                    connection, _ = sock.accept()
                except OSError:  # the queue is empty, or even the spare did not help
                    break
                connection.close()
                self.turned_away += 1
        finally:
            self.spare = _spare()

    def close(self) -> None:
        if self.spare is not None:
            os.close(self.spare)
            self.spare = None
        super().close()

    def _accept_connection(
        self, protocol_factory: Any, sock: Any, *args: Any, **kwargs: Any
    ) -> None:
        # The retry the loop schedules hands back the wrapper it was given.
        listening = sock.sock if isinstance(sock, _OnePass) else sock
        # Private in CPython (typeshed omits it); its other arguments pass through as given.
        accept = super()._accept_connection  # type: ignore[misc]
        accept(protocol_factory, _OnePass(listening, self), *args, **kwargs)

    def call_exception_handler(self, context: dict[str, Any]) -> None:
        if context.get("message") == ACCEPT_EXHAUSTED:
            self.exhausted_log.log(
                logging.WARNING,
                "cannot accept connections: %s; %d turned away so far, accepting again in a second",
                context.get("exception"),
                self.turned_away,
            )
            return
        super().call_exception_handler(context)


def asyncio_loop_factory() -> asyncio.AbstractEventLoop:
    """uvicorn's loop factory for ROTATION_LOOP=asyncio."""
    if sys.platform == "win32":  # uvicorn's own choice there; the mending is for selectors
        return asyncio.ProactorEventLoop()
    return SelectorEventLoop()
