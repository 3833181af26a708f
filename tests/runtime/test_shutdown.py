"""Stopping, in process: the stop signal marks the app not ready, a cut-off request gets a 503.

The live counterparts (SIGTERM to ``python -m service`` on both stacks) are in
tests/hostile/test_shutdown.py.
"""

from __future__ import annotations

import asyncio
import signal
import threading
from collections.abc import Iterator
from types import FrameType
from typing import Any

import orjson
import pytest
from starlette.types import Message, Receive, Scope, Send

from service.api.errors import SHUTTING_DOWN_DETAIL, shutting_down
from service.app import create_app
from service.runtime.readiness import readiness
from service.runtime.settings import Settings
from service.runtime.shutdown import ShutdownMiddleware, not_ready_on_signal

CONVERT = "/v1/rotations/convert"


def _scope(path: str = CONVERT) -> dict[str, Any]:
    return {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": "POST",
        "scheme": "http",
        "path": path,
        "raw_path": path.encode(),
        "root_path": "",
        "query_string": b"",
        "headers": [(b"content-type", b"application/json"), (b"content-length", b"100")],
        "client": ("127.0.0.1", 50000),
        "server": ("127.0.0.1", 8000),
        "state": {},
    }


async def _cut_off(app: Any, scope: dict[str, Any]) -> tuple[list[Message], asyncio.Task[None]]:
    """Run ``app`` on a request whose body stops after its first piece; cancel its task
    as uvicorn does when the graceful timeout is up; what it sent, and the task."""
    sent: list[Message] = []
    pieces = [{"type": "http.request", "body": b'{"rot', "more_body": True}]
    waiting = asyncio.Event()

    async def receive() -> Message:
        if pieces:
            return pieces.pop()
        waiting.set()
        await asyncio.Event().wait()  # the rest of the body never comes
        raise AssertionError("unreachable")

    async def send(message: Message) -> None:
        sent.append(message)

    task = asyncio.create_task(app(scope, receive, send))
    await asyncio.wait_for(waiting.wait(), timeout=5)
    task.cancel(msg="Task cancelled, timeout graceful shutdown exceeded")
    await asyncio.wait([task], timeout=5)
    return sent, task


def _answer(sent: list[Message]) -> tuple[int, dict[bytes, bytes], bytes]:
    (start,) = [m for m in sent if m["type"] == "http.response.start"]
    body = b"".join(m.get("body", b"") for m in sent if m["type"] == "http.response.body")
    return start["status"], dict(start["headers"]), body


def test_a_request_cut_off_by_the_server_gets_a_problem_503_through_the_whole_app() -> None:
    app = create_app(Settings())
    sent, task = asyncio.run(_cut_off(app, _scope()))
    assert task.done() and not task.cancelled() and task.exception() is None
    status, headers, body = _answer(sent)
    assert status == 503
    assert headers[b"content-type"] == b"application/problem+json"
    assert headers[b"connection"] == b"close"
    assert orjson.loads(body) == {
        "type": "about:blank",
        "title": "Shutting down",
        "status": 503,
        "detail": SHUTTING_DOWN_DETAIL,
    }
    assert sent[-1].get("more_body", False) is False


def test_an_answer_under_way_is_not_replaced_and_the_request_ends_quietly() -> None:
    async def streaming(scope: Scope, receive: Receive, send: Send) -> None:
        await send({"type": "http.response.start", "status": 200, "headers": []})
        await send({"type": "http.response.body", "body": b"part", "more_body": True})
        await receive()
        await receive()  # blocks: cancelled here

    guarded = ShutdownMiddleware(streaming, cut_off=shutting_down)
    sent, task = asyncio.run(_cut_off(guarded, _scope()))
    assert task.done() and not task.cancelled() and task.exception() is None
    assert [m["type"] for m in sent] == ["http.response.start", "http.response.body"]


def test_a_cancelled_error_the_server_did_not_send_is_not_swallowed() -> None:
    async def raising(scope: Scope, receive: Receive, send: Send) -> None:
        raise asyncio.CancelledError  # no one cancelled the task

    async def run() -> list[Message]:
        sent: list[Message] = []

        async def send(message: Message) -> None:
            sent.append(message)

        async def receive() -> Message:
            return {"type": "http.request"}

        with pytest.raises(asyncio.CancelledError):
            await ShutdownMiddleware(raising, cut_off=shutting_down)(_scope(), receive, send)
        return sent

    assert asyncio.run(run()) == []


@pytest.fixture
def recorded_sigterm() -> Iterator[list[int]]:
    """SIGTERM handled by a recorder (as uvicorn's handler would be) for the test."""
    received: list[int] = []

    def recorder(sig: int, frame: FrameType | None) -> None:
        received.append(sig)

    previous = signal.signal(signal.SIGTERM, recorder)
    try:
        yield received
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_a_stop_signal_marks_not_ready_then_runs_the_handler_it_had(
    recorded_sigterm: list[int],
) -> None:
    installed = signal.getsignal(signal.SIGTERM)
    marks: list[str] = []
    with not_ready_on_signal(lambda: marks.append("not ready")):
        assert signal.getsignal(signal.SIGTERM) is not installed
        signal.raise_signal(signal.SIGTERM)
        assert marks == ["not ready"]
        assert recorded_sigterm == [signal.SIGTERM]
    assert signal.getsignal(signal.SIGTERM) is installed
    signal.raise_signal(signal.SIGTERM)
    assert marks == ["not ready"]  # no longer chained
    assert recorded_sigterm == [signal.SIGTERM, signal.SIGTERM]


def test_outside_the_main_thread_no_handler_is_installed(recorded_sigterm: list[int]) -> None:
    installed = signal.getsignal(signal.SIGTERM)
    seen: list[object] = []

    def in_thread() -> None:
        with not_ready_on_signal(lambda: None):
            seen.append(signal.getsignal(signal.SIGTERM))

    thread = threading.Thread(target=in_thread)
    thread.start()
    thread.join()
    assert seen == [installed]


def test_the_lifespan_is_not_ready_from_the_stop_signal_on(recorded_sigterm: list[int]) -> None:
    app = create_app(Settings())

    async def lifespan() -> list[bool]:
        states = []
        async with readiness(app):
            states.append(app.state.ready)
            signal.raise_signal(signal.SIGTERM)
            states.append(app.state.ready)
        return states

    assert asyncio.run(lifespan()) == [True, False]
    assert recorded_sigterm == [signal.SIGTERM]


class _StoppingServer:
    """Stands for uvicorn's Server that a signal reached before the lifespan started."""

    should_exit = True

    def handle_exit(self, sig: int, frame: FrameType | None) -> None:
        raise AssertionError("not called again: no signal comes after")


def test_a_signal_before_the_lifespan_started_marks_not_ready_at_once() -> None:
    server = _StoppingServer()
    previous = signal.signal(signal.SIGTERM, server.handle_exit)
    marks: list[str] = []
    try:
        with not_ready_on_signal(lambda: marks.append("not ready")):
            assert marks == ["not ready"]
        server.should_exit = False
        with not_ready_on_signal(lambda: marks.append("again")):
            assert marks == ["not ready"]  # a server still serving is left ready
    finally:
        signal.signal(signal.SIGTERM, previous)
