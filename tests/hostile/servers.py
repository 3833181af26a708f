"""A live ``python -m service`` for the hostile-load tests, and the memory of its workers."""

from __future__ import annotations

import json
import subprocess
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from tests.live_server import free_port, kill_process_group, start_service, wait_ready


@dataclass
class Server:
    """A running ``python -m service``: its port, supervisor and the log lines so far."""

    port: int
    process: subprocess.Popen[str]
    lines: list[str] = field(default_factory=list)

    @property
    def base(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def workers(self) -> list[int]:
        """The worker pids: the process itself with one worker, else its spawned children."""
        pid = self.process.pid
        children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
        found = []
        for child in children:
            command = Path(f"/proc/{child}/cmdline").read_bytes()
            if b"multiprocessing" in command and b"resource_tracker" not in command:
                found.append(int(child))
        return found or [pid]

    def access_lines(self, since: int = 0) -> list[dict[str, object]]:
        entries = []
        for line in self.lines[since:]:
            try:
                entry = json.loads(line)
            except ValueError:
                continue
            if isinstance(entry, dict) and "status" in entry:
                entries.append(entry)
        return entries


def memory(pid: int) -> tuple[int, int]:
    """(VmRSS, VmHWM) of a process, in bytes."""
    values = {}
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        name, _, rest = line.partition(":")
        if name in ("VmRSS", "VmHWM"):
            values[name] = int(rest.split()[0]) * 1024
    return values["VmRSS"], values["VmHWM"]


@contextmanager
def serving(stack: str = "httptools", workers: int = 1, **settings: str) -> Iterator[Server]:
    """``python -m service`` with ``settings`` (ROTATION_ names), its log read as it comes."""
    port = free_port()
    env = {"ROTATION_ACCESS_LOG": "true", "ROTATION_LOG_LEVEL": "info", **settings}
    process = start_service(port, workers, stack, env)
    server = Server(port, process)

    def drain() -> None:  # a pipe nobody reads fills up and stalls the server
        assert process.stdout is not None
        for line in process.stdout:
            server.lines.append(line)

    reader = threading.Thread(target=drain, daemon=True)
    reader.start()
    try:
        wait_ready(server.base, process)
        time.sleep(0.5 if workers == 1 else 1.5)  # every worker past its self-test
        yield server
    finally:
        kill_process_group(process)
        reader.join(timeout=10)


def reset_peak(pid: int) -> None:
    """Start VmHWM afresh at the current VmRSS (Linux: clear_refs 5)."""
    Path(f"/proc/{pid}/clear_refs").write_text("5")
