"""The connection limits of service/runtime/protocols.py, on both protocols in process (a
fake transport, a real event loop), asyncio's accept path at the file limit
(service/runtime/loops.py) and the throttled log lines (service/runtime/throttle.py).
The live tests are in tests/hostile/test_connections.py."""

from __future__ import annotations

import asyncio
import errno
import logging
import socket
from collections.abc import Iterator
from typing import Any

import pytest
import uvicorn
from uvicorn.server import ServerState

from service.runtime import protocols
from service.runtime.loops import SelectorEventLoop
from service.runtime.protocols import H11Protocol, HttpToolsProtocol, Limits
from service.runtime.throttle import ThrottledLog

PROTOCOLS = {"httptools": HttpToolsProtocol, "h11": H11Protocol}
GET = b"GET / HTTP/1.1\r\nHost: test\r\n\r\n"


async def app(scope: Any, receive: Any, send: Any) -> None:
    await send({"type": "http.response.start", "status": 200, "headers": []})
    await send({"type": "http.response.body", "body": b"ok"})


class Transport(asyncio.Transport):
    """Records what the protocol writes and whether it closed."""

    def __init__(self) -> None:
        super().__init__()
        self.written = b""
        self.closed = False
        self.eof_written = False

    def write(self, data: bytes | bytearray | memoryview) -> None:
        self.written += bytes(data)

    def close(self) -> None:
        self.closed = True

    def is_closing(self) -> bool:
        return self.closed

    def can_write_eof(self) -> bool:
        return True

    def write_eof(self) -> None:
        self.eof_written = True

    def abort(self) -> None:
        self.closed = True

    def get_extra_info(self, name: str, default: Any = None) -> Any:
        return {"sockname": ("127.0.0.1", 8000), "peername": ("127.0.0.1", 50000)}.get(name)

    def pause_reading(self) -> None:
        pass

    def resume_reading(self) -> None:
        pass


@pytest.fixture
def loop() -> Iterator[asyncio.AbstractEventLoop]:
    loop = asyncio.new_event_loop()
    yield loop
    loop.close()


def connect(
    loop: asyncio.AbstractEventLoop,
    stack: str,
    limits: Limits,
    state: ServerState | None = None,
) -> tuple[Any, Transport]:
    config = uvicorn.Config(app=app, lifespan="off", log_level="critical")
    protocol = PROTOCOLS[stack](
        config=config, server_state=state or ServerState(), app_state={}, _loop=loop
    )
    protocol.limits = limits
    transport = Transport()
    protocol.connection_made(transport)
    return protocol, transport


def run_for(loop: asyncio.AbstractEventLoop, seconds: float) -> None:
    loop.run_until_complete(asyncio.sleep(seconds))


@pytest.mark.parametrize("stack", sorted(PROTOCOLS))
def test_a_partial_head_is_answered_408_at_the_timeout(
    loop: asyncio.AbstractEventLoop, stack: str
) -> None:
    protocol, transport = connect(loop, stack, Limits(0.1, 10, 100))
    protocol.data_received(b"GET / HTTP/1.1\r\nHost:")
    run_for(loop, 0.05)
    assert not transport.closed
    run_for(loop, 0.1)
    assert transport.closed
    assert transport.written.startswith(b"HTTP/1.1 408 Request Timeout\r\n")


@pytest.mark.parametrize("stack", sorted(PROTOCOLS))
def test_a_connection_that_sends_nothing_is_closed_without_an_answer(
    loop: asyncio.AbstractEventLoop, stack: str
) -> None:
    _, transport = connect(loop, stack, Limits(0.1, 10, 100))
    run_for(loop, 0.15)
    assert transport.closed and transport.written == b""


@pytest.mark.parametrize("stack", sorted(PROTOCOLS))
def test_a_whole_head_stops_the_timer_and_the_next_heads_first_byte_starts_it(
    loop: asyncio.AbstractEventLoop, stack: str
) -> None:
    protocol, transport = connect(loop, stack, Limits(0.1, 10, 100))
    protocol.data_received(GET)
    run_for(loop, 0.15)  # answered, then idle past the head timeout: kept alive
    assert transport.written.startswith(b"HTTP/1.1 200") and not transport.closed
    protocol.data_received(b"GET / HT")
    run_for(loop, 0.15)
    assert transport.closed
    assert transport.written.count(b"HTTP/1.1 408") == 1


@pytest.mark.parametrize("stack", sorted(PROTOCOLS))
def test_past_the_cap_a_connection_is_answered_503_and_closed_unread(
    loop: asyncio.AbstractEventLoop, stack: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(protocols, "REFUSAL_LINGER", 0.1)
    state = ServerState()
    within = [connect(loop, stack, Limits(10, 2, 100), state) for _ in range(2)]
    assert len(state.connections) == 2
    protocol, transport = connect(loop, stack, Limits(10, 2, 100), state)
    assert transport.written.startswith(b"HTTP/1.1 503 Service Unavailable\r\n")
    assert transport.eof_written and not transport.closed
    assert len(state.connections) == 2
    protocol.data_received(GET)  # dropped, unread
    run_for(loop, 0.15)
    assert transport.closed  # the client did not close: aborted after the linger
    protocol.connection_lost(None)
    assert transport.written.count(b"HTTP/1.1") == 1
    assert not any(t.closed for _, t in within)


@pytest.mark.parametrize("stack", sorted(PROTOCOLS))
def test_the_last_request_allowed_on_a_connection_closes_it(
    loop: asyncio.AbstractEventLoop, stack: str
) -> None:
    protocol, transport = connect(loop, stack, Limits(10, 10, 3))
    for _ in range(2):
        protocol.data_received(GET)
        run_for(loop, 0.01)
    assert b"connection: close" not in transport.written.lower() and not transport.closed
    protocol.data_received(GET)
    run_for(loop, 0.01)
    answers = transport.written.split(b"HTTP/1.1 200")[1:]
    assert len(answers) == 3 and b"connection: close" in answers[2].lower()
    assert transport.closed


class Exhausted:
    """A listening socket at the file limit: accept() fails with EMFILE while the loop
    holds its spare descriptor; with the spare freed, it hands out the waiting
    connections."""

    def __init__(self, sock: socket.socket, loop: SelectorEventLoop, waiting: list[Any]):
        self.sock = sock
        self.loop = loop
        self.waiting = waiting
        self.tries = 0

    def accept(self) -> tuple[socket.socket, Any]:
        self.tries += 1
        if self.loop.spare is not None:
            raise OSError(errno.EMFILE, "Too many open files")
        if not self.waiting:
            raise BlockingIOError(errno.EAGAIN, "no connection waiting")
        return self.waiting.pop(), None

    def fileno(self) -> int:
        return self.sock.fileno()


def test_asyncio_at_the_file_limit_turns_clients_away_and_logs_once_a_second(
    caplog: pytest.LogCaptureFixture,
) -> None:
    loop = SelectorEventLoop()
    pairs = [socket.socketpair() for _ in range(2)]
    try:
        with socket.socket() as sock:
            listening = Exhausted(sock, loop, [server for server, _ in pairs])
            with caplog.at_level(logging.WARNING, logger="service.connections"):
                for _ in range(3):
                    loop._accept_connection(lambda: None, listening, None, None, 2048)
            # CPython's own loop tries backlog (2048) times a pass, logging each time.
            assert listening.tries < 10
            assert loop.turned_away == 2
            for _, client in pairs:
                assert client.recv(1) == b""  # closed by the server
            lines = [r.getMessage() for r in caplog.records if r.name == "service.connections"]
            assert lines == [
                "cannot accept connections: [Errno 24] Too many open files; "
                "2 turned away so far, accepting again in a second"
            ]
            assert loop.spare is not None
    finally:
        loop.close()
        for server, client in pairs:
            server.close()
            client.close()


def test_a_throttled_log_writes_one_line_a_second_and_counts_the_rest(
    caplog: pytest.LogCaptureFixture,
) -> None:
    now = [0.0]
    log = ThrottledLog(logging.getLogger("tests.throttle"), clock=lambda: now[0])
    with caplog.at_level(logging.INFO, logger="tests.throttle"):
        for at in (0.0, 0.4, 0.9, 1.0, 1.5, 3.0):
            now[0] = at
            log.log(logging.INFO, "refused %s", "x")
    assert [r.getMessage() for r in caplog.records] == [
        "refused x",
        "refused x (and 2 more like it since the last such line)",
        "refused x (and 1 more like it since the last such line)",
    ]
