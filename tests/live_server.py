"""A real uvicorn serving the app on a free loopback port, for tests that need one."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from typing import IO, Any

import httpx


def kill_process_group(process: subprocess.Popen[Any]) -> None:
    """SIGKILL a server started with ``start_new_session=True`` and every process it
    started (uvicorn's workers): killing the supervisor alone leaves its workers
    holding the output pipe, and reading the pipe to its end would then never end."""
    with suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)
    process.communicate(timeout=30)


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


@contextmanager
def running_server(env: dict[str, str] | None = None, timeout: float = 30.0) -> Iterator[str]:
    """Start ``python -m uvicorn service.app:app``; yield its base URL; stop it after."""
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    # Logs go to a file, not a pipe: a pipe nobody reads fills up and stalls the server.
    with tempfile.TemporaryFile() as log:
        process = subprocess.Popen(
            [sys.executable, "-m", "uvicorn", "service.app:app", "--port", str(port)],
            env={**os.environ, **(env or {})},
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        try:
            _wait_for_health(process, base, log, timeout)
            yield base
        finally:
            process.terminate()
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def _wait_for_health(
    process: subprocess.Popen[bytes], base: str, log: IO[bytes], timeout: float
) -> None:
    deadline = time.monotonic() + timeout
    while True:
        if process.poll() is not None:
            log.seek(0)
            output = log.read().decode(errors="replace")
            raise RuntimeError(f"uvicorn exited with {process.returncode}: {output}")
        try:
            if httpx.get(f"{base}/health", timeout=1.0).status_code == 200:
                return
        except httpx.HTTPError:
            pass
        if time.monotonic() > deadline:
            raise RuntimeError(f"uvicorn did not answer /health within {timeout} s")
        time.sleep(0.1)
