"""SIGTERM to a live ``python -m service``, on both stacks: what clients see while it stops.

A request still in flight when the graceful timeout is up gets a problem+json
503 (not uvicorn's plain-text 500), with no traceback in the log; ``/ready``
answers 503 on a fresh connection through the lame duck, then connections
are refused; the server exits by itself. See docs/deployment.md#stopping.
"""

from __future__ import annotations

import json
import signal
import socket
import subprocess
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import pytest

from tests.live_server import STACKS, free_port, kill_process_group, start_service, wait_ready

CONVERT = "/v1/rotations/convert"
#: A head that promises 100 bytes of body, and the first few of them: the request stays in
#: flight, waiting for the rest, until the server gives up on it.
PARTIAL_REQUEST = (
    f"POST {CONVERT} HTTP/1.1\r\nhost: test\r\ncontent-type: application/json\r\n"
    "content-length: 100\r\n\r\n"
).encode() + b'{"rotation": '


class Stopped:
    """What ``python -m service`` wrote and how it ended, once it has exited."""

    def __init__(self, output: str, returncode: int) -> None:
        self.output = output
        self.returncode = returncode
        self.lines: list[dict[str, Any]] = [json.loads(line) for line in output.splitlines()]

    def messages(self) -> list[str]:
        return [line["message"] for line in self.lines]

    def access(self, path: str) -> list[dict[str, Any]]:
        return [
            line
            for line in self.lines
            if line["logger"] == "service.access"
            and line["path"] == path
            and line["user_agent"] != "rotation-service-self-test"
        ]

    def worker_pids(self) -> set[int]:
        return {line["pid"] for line in self.lines if line["message"].startswith("Started server")}


class Serving:
    """``python -m service`` with every worker started; what it has written so far."""

    def __init__(self, port: int, process: subprocess.Popen[str]) -> None:
        self.port = port
        self.process = process
        self.written: list[str] = []

    def wait_for_workers(self, workers: int) -> None:
        # /ready answers once one worker is up; a signal must find them all serving.
        assert self.process.stdout is not None
        started = 0
        while started < workers:
            line = self.process.stdout.readline()
            assert line, f"python -m service exited: {''.join(self.written)}"
            self.written.append(line)
            started += json.loads(line)["message"] == "Application startup complete."

    def stop(self) -> Stopped:
        """Wait for the server to exit by itself (a test that SIGKILLs it has failed)."""
        output, _ = self.process.communicate(timeout=20)
        return Stopped("".join(self.written) + output, self.process.returncode)


@contextmanager
def serving(stack: str, workers: int, **settings: str) -> Iterator[Serving]:
    """``python -m service`` on a free port, every worker ready."""
    port = free_port()
    process = start_service(port, workers, stack, settings)
    try:
        server = Serving(port, process)
        server.wait_for_workers(workers)
        wait_ready(f"http://127.0.0.1:{port}", process)
        yield server
    finally:
        if process.poll() is None:
            kill_process_group(process)


Answer = tuple[int, dict[str, str], bytes]


def read_answer(sock: socket.socket) -> Answer:
    """Status, headers and body of the next answer on ``sock`` (by its content-length, so
    a connection the server keeps open is not waited on)."""
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = sock.recv(65536)
        assert chunk, f"the connection closed after {data!r}"
        data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    status_line, *header_lines = head.decode("latin-1").split("\r\n")
    headers = {}
    for line in header_lines:
        name, _, value = line.partition(":")
        headers[name.strip().lower()] = value.strip()
    while len(body) < int(headers["content-length"]):
        chunk = sock.recv(65536)
        assert chunk, f"the connection closed after {body!r}"
        body += chunk
    return int(status_line.split()[1]), headers, body


def fresh_get(port: int, path: str) -> Answer | None:
    """GET ``path`` on a new keep-alive connection; None when no answer comes: the
    connection refused, or reset as the listener closed with it in the accept queue."""
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=5) as sock:
            sock.sendall(f"GET {path} HTTP/1.1\r\nhost: test\r\n\r\n".encode())
            return read_answer(sock)
    except (ConnectionRefusedError, ConnectionResetError):
        return None


def assert_no_traceback(stopped: Stopped) -> None:
    assert "Traceback" not in stopped.output
    assert not any("exception" in line for line in stopped.lines)
    assert "Exception in ASGI application" not in stopped.messages()


@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.parametrize("stack", sorted(STACKS))
def test_a_request_in_flight_at_the_graceful_timeout_gets_a_problem_503(
    stack: str, workers: int
) -> None:
    with serving(stack, workers, ROTATION_GRACEFUL_TIMEOUT="1") as server:
        with socket.create_connection(("127.0.0.1", server.port), timeout=15) as client:
            client.sendall(PARTIAL_REQUEST)
            time.sleep(0.5)  # the server has the head and is waiting for the body
            server.process.send_signal(signal.SIGTERM)
            sigterm = time.monotonic()
            status, headers, body = read_answer(client)
            waited = time.monotonic() - sigterm
            assert client.recv(1) == b"", "the connection was closed after the answer"
        stopped = server.stop()

    assert status == 503, body
    assert headers["content-type"] == "application/problem+json"
    assert headers["connection"] == "close"
    problem = json.loads(body)
    assert (problem["status"], problem["title"]) == (503, "Shutting down")
    assert "shutting down" in problem["detail"]
    assert 1 <= waited < 5, "the answer came at the graceful timeout, not before or long after"

    # One worker is uvicorn's server itself, which re-raises the signal once it has stopped
    # (so its parent sees why it ended); the supervisor of several exits 0.
    assert stopped.returncode == (0 if workers > 1 else -signal.SIGTERM), stopped.output
    assert_no_traceback(stopped)
    cut_off = [m for m in stopped.messages() if m.startswith("Cancel ")]
    assert cut_off == ["Cancel 1 running task(s), timeout graceful shutdown exceeded"]
    assert [line["status"] for line in stopped.access(CONVERT)] == [503]


@pytest.mark.parametrize("stack", sorted(STACKS))
def test_ready_is_503_through_the_lame_duck_then_connections_are_refused(stack: str) -> None:
    lame_duck = 2
    settings = {"ROTATION_LAME_DUCK": str(lame_duck), "ROTATION_GRACEFUL_TIMEOUT": "1"}
    with serving(stack, 2, **settings) as server:
        port = server.port
        server.process.send_signal(signal.SIGTERM)
        sigterm = time.monotonic()
        polled: list[tuple[float, int | None]] = []
        health = None
        while time.monotonic() - sigterm < lame_duck + 3:
            answer = fresh_get(port, "/ready")
            polled.append((time.monotonic() - sigterm, None if answer is None else answer[0]))
            if answer is not None and answer[0] == 503:
                assert answer[1]["content-type"] == "application/problem+json"
                assert json.loads(answer[2])["status"] == 503
                # Other requests are still answered in the lame duck; asked once every
                # worker is in it (the supervisor's half second, uvicorn's 0.1 s tick).
                if health is None and time.monotonic() - sigterm > 1:
                    health = fresh_get(port, "/health")
            if answer is None and len(polled) > 5 and all(s is None for _, s in polled[-5:]):
                break
            time.sleep(0.05)
        stopped = server.stop()

    statuses = [status for _, status in polled]
    # Ready (until the supervisor has passed the signal on), then not ready, then refused:
    # never back.
    phases = [s for i, s in enumerate(statuses) if i == 0 or s != statuses[i - 1]]
    assert phases in ([200, 503, None], [503, None]), polled
    first_503 = next(t for t, s in polled if s == 503)
    first_refused = next(t for t, s in polled if s is None)
    assert first_refused - first_503 > 1, "not ready for most of the lame duck"
    assert first_refused >= lame_duck - 0.1, "the listener closed before the lame duck ended"
    assert health is not None and health[0] == 200
    assert health[1]["connection"] == "close"  # a lame duck closes after each answer

    assert stopped.returncode == 0, stopped.output
    assert_no_traceback(stopped)
    not_ready_pids = {line["pid"] for line in stopped.access("/ready") if line["status"] == 503}
    assert not_ready_pids == stopped.worker_pids(), "each worker's listener was a lame duck"
