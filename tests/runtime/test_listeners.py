"""Several workers: one SO_REUSEPORT socket each, so connections opened at once spread out.

With uvicorn's shared socket, all of a client's connections opened in one go
went to one worker (measured: 64 of 64, run after run); these tests run
``python -m service`` with two workers and check that both serve such a
burst, also after one is killed and restarted, and that a taken port still
fails at startup.
"""

from __future__ import annotations

import json
import os
import pickle
import signal
import socket
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest

from service.runtime.listeners import ReusePortListener, balances_connections, reserve
from service.runtime.logging_json import uvicorn_log_config
from tests.live_server import STACKS, free_port, kill_process_group, start_service, wait_ready

ROOT = Path(__file__).resolve().parents[2]
STARTUP_FAILURE = 3  # uvicorn's exit code when the server cannot start

pytestmark = pytest.mark.skipif(
    not balances_connections(), reason="SO_REUSEPORT spreads connections on Linux only"
)


LOG_CONFIG = uvicorn_log_config("info")


def test_a_listener_unpickles_as_a_socket_bound_with_reuse_port() -> None:
    with reserve("127.0.0.1", 0) as reservation:
        port = reservation.getsockname()[1]
        first = pickle.loads(pickle.dumps(ReusePortListener("127.0.0.1", port, LOG_CONFIG)))
        second = pickle.loads(pickle.dumps(ReusePortListener("127.0.0.1", port, LOG_CONFIG)))
        with first, second:
            for sock in (first, second):
                assert isinstance(sock, socket.socket)
                assert sock.getsockname() == ("127.0.0.1", port)
                assert sock.getsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT) == 1


def test_the_reservation_keeps_other_programs_off_the_port() -> None:
    with reserve("127.0.0.1", 0) as reservation:
        port = reservation.getsockname()[1]
        with socket.socket() as other:  # as most servers bind: SO_REUSEADDR, no SO_REUSEPORT
            other.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            with pytest.raises(OSError, match="in use"):
                other.bind(("127.0.0.1", port))


def test_reserving_fails_while_another_socket_listens_there() -> None:
    for options in ([], [socket.SO_REUSEADDR, socket.SO_REUSEPORT]):  # plain, or our own kind
        with socket.socket() as other:
            for option in options:
                other.setsockopt(socket.SOL_SOCKET, option, 1)
            other.bind(("127.0.0.1", 0))
            other.listen()
            with pytest.raises(OSError, match="in use"):
                reserve("127.0.0.1", other.getsockname()[1])


def test_reserving_works_beside_time_wait_of_an_earlier_server() -> None:
    # An earlier server without SO_REUSEPORT closed a connection first: TIME_WAIT.
    with socket.socket() as earlier:
        earlier.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        earlier.bind(("127.0.0.1", 0))
        earlier.listen()
        port = earlier.getsockname()[1]
        client = socket.create_connection(("127.0.0.1", port))
        accepted, _ = earlier.accept()
        accepted.close()
        time.sleep(0.1)
        client.close()
    with reserve("127.0.0.1", port) as reservation:
        assert reservation.getsockname()[1] == port


def test_a_worker_that_cannot_bind_exits_with_the_startup_failure_code() -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        unpickle = (
            "import pickle; from service.runtime.listeners import ReusePortListener;"
            "from service.runtime.logging_json import uvicorn_log_config;"
            f"pickle.loads(pickle.dumps(ReusePortListener('127.0.0.1', {port},"
            " uvicorn_log_config('info'))))"
        )
        done = subprocess.run(
            [sys.executable, "-c", unpickle], cwd=ROOT, capture_output=True, text=True, timeout=60
        )
    assert done.returncode == STARTUP_FAILURE, done.stdout + done.stderr
    logged = [json.loads(line) for line in done.stdout.splitlines()]
    assert [line["message"] for line in logged] == [
        f"worker cannot bind 127.0.0.1:{port}: [Errno 98] Address already in use"
    ]


def _listening_sockets(port: int) -> int:
    """How many sockets listen on this TCP port (IPv4), from /proc/net/tcp."""
    rows = Path("/proc/net/tcp").read_text().splitlines()[1:]
    local_and_state = (row.split()[1:4:2] for row in rows)  # "0100007F:1F40", "0A"
    return sum(
        1
        for local, state in local_and_state
        if state == "0A" and int(local.rsplit(":", 1)[1], 16) == port
    )


def _wait_listening(port: int, count: int, timeout: float = 60.0) -> None:
    """Until every worker listens: /ready answers as soon as the first one does."""
    deadline = time.monotonic() + timeout
    while _listening_sockets(port) != count:
        assert time.monotonic() < deadline, f"{_listening_sockets(port)} listeners, not {count}"
        time.sleep(0.1)


def _burst(port: int, marker: str, connections: int = 32) -> None:
    """Open every connection first, then send one request on each, as a pool does."""
    sockets = [
        socket.create_connection(("127.0.0.1", port), timeout=10) for _ in range(connections)
    ]
    try:
        request = f"GET /health HTTP/1.1\r\nHost: x\r\nUser-Agent: {marker}\r\n\r\n".encode()
        for sock in sockets:
            sock.sendall(request)
        for sock in sockets:
            assert sock.recv(65536).startswith(b"HTTP/1.1 200")
    finally:
        for sock in sockets:
            sock.close()


def _workers(supervisor: int) -> list[int]:
    """The supervisor's worker processes (not multiprocessing's resource tracker)."""
    found = subprocess.run(
        ["pgrep", "-P", str(supervisor), "-f", "spawn_main"], capture_output=True, text=True
    )
    return [int(pid) for pid in found.stdout.split()]


def _served_by(lines: list[dict[str, object]], marker: str) -> Counter[object]:
    return Counter(line["pid"] for line in lines if line.get("user_agent") == marker)


@pytest.mark.parametrize("stack", sorted(STACKS))
def test_two_workers_share_a_burst_of_connections_also_after_a_restart(stack: str) -> None:
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    process = start_service(port, workers=2, stack=stack)
    try:
        wait_ready(base, process)
        _wait_listening(port, 2)
        _burst(port, "burst-1")

        time.sleep(1)  # the access log lines are written (by a background thread)

        # Kill one worker: uvicorn's supervisor starts another, which binds its own socket.
        killed = max(_workers(process.pid))
        os.kill(killed, signal.SIGKILL)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            workers = _workers(process.pid)
            if len(workers) == 2 and killed not in workers:
                break
            time.sleep(0.2)
        wait_ready(base, process)
        _wait_listening(port, 2)
        _burst(port, "burst-2")
        time.sleep(1)
        process.send_signal(signal.SIGTERM)
        output, _ = process.communicate(timeout=30)
    finally:
        if process.poll() is None:
            kill_process_group(process)
    assert process.returncode == 0, output
    lines = [json.loads(line) for line in output.splitlines()]
    first, second = _served_by(lines, "burst-1"), _served_by(lines, "burst-2")
    assert sum(first.values()) == sum(second.values()) == 32
    # Each connection goes to a worker by a hash of its ports: both get some
    # (all 32 on one worker has probability 2 / 2**32).
    assert len(first) == 2, first
    assert len(second) == 2, second
    assert killed in first and killed not in second, (killed, first, second)


def test_a_taken_port_fails_at_startup_with_several_workers() -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        process = start_service(taken.getsockname()[1], workers=2)
        output, _ = process.communicate(timeout=60)
    assert process.returncode == STARTUP_FAILURE, output
    errors = [json.loads(line) for line in output.splitlines()]
    assert any("cannot bind" in line["message"] for line in errors), output


def test_a_second_copy_on_the_same_port_fails_at_startup() -> None:
    port = free_port()
    first = start_service(port, workers=2)
    try:
        wait_ready(f"http://127.0.0.1:{port}", first)
        second = start_service(port, workers=2)
        try:
            output, _ = second.communicate(timeout=60)
        finally:
            if second.poll() is None:
                kill_process_group(second)
        assert second.returncode == STARTUP_FAILURE, output
        assert any("cannot bind" in json.loads(line)["message"] for line in output.splitlines())
        assert first.poll() is None  # the first copy serves on
    finally:
        kill_process_group(first)


async def failing_app(scope: dict[str, object], receive: object, send: object) -> None:
    """An ASGI app whose startup fails, as the service's does when its self-test fails."""
    assert scope["type"] == "lifespan"
    await receive()  # type: ignore[operator]
    await send({"type": "lifespan.startup.failed", "message": "self-test failed"})  # type: ignore[operator]


def test_the_supervisor_exits_with_the_startup_failure_code_when_a_worker_fails() -> None:
    # uvicorn's own supervisor stops then, but exits 0: an orchestrator would not know.
    serve = (
        "import uvicorn; from service.runtime.serve import serve_balanced;"
        "from service.runtime.logging_json import uvicorn_log_config;"
        "log = uvicorn_log_config('info');"
        "serve_balanced(uvicorn.Config('tests.runtime.test_listeners:failing_app',"
        " host='127.0.0.1', port=0, workers=2, log_config=log), log)"
    )
    done = subprocess.run(
        [sys.executable, "-c", serve], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == STARTUP_FAILURE, done.stdout + done.stderr
    messages = [json.loads(line)["message"] for line in done.stdout.splitlines()]
    assert any("failed to start, stopping the parent process" in m for m in messages), messages
