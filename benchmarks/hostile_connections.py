"""The figures of docs/deployment.md's "Connection limits", measured on a live server.

    .venv/bin/python benchmarks/hostile_connections.py file-limit --stack h11
    .venv/bin/python benchmarks/hostile_connections.py kill --stack httptools --seconds 10

``file-limit``: two workers at a file limit of 128 descriptors, flooded with
idle connections for 10 s, while one client asks ``GET /health`` every 0.1 s
on a connection it keeps: the workers' CPU, the log they wrote, that client's
answers, and whether a new client is turned away or left waiting.

``kill``: two workers, 16 keep-alive clients sending conversions; one worker
is killed with SIGKILL, and the replacement's share of the answers is
printed for each ``--step`` seconds after it was ready. ``--env NAME=VALUE``
adds a setting (``ROTATION_CONNECTION_MAX_REQUESTS=1000000`` and
``ROTATION_CONNECTION_MAX_AGE=3600`` are close to the service without its limits).

Both use the live tests' helpers (tests/hostile/test_connections.py).
"""

from __future__ import annotations

import argparse
import os
import socket
import sys
import tempfile
import time
from contextlib import ExitStack
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tests.hostile.test_connections import (
    FILE_LIMIT,
    Poller,
    answers_after_a_kill,
    cpu_seconds,
    port_of,
    service_at_file_limit,
)


def file_limit(stack: str, seconds: float) -> None:
    with tempfile.TemporaryFile() as log, service_at_file_limit(stack, log) as (base, workers):
        poller = Poller(base)
        poller.start()
        logged, used, started = log.seek(0, os.SEEK_END), cpu_seconds(workers), time.monotonic()
        with ExitStack() as flood:
            for _ in range(3 * FILE_LIMIT):
                flood.enter_context(socket.create_connection(("127.0.0.1", port_of(base))))
            time.sleep(seconds / 2)
            asked = time.monotonic()
            try:
                outcome = str(httpx.get(f"{base}/health", timeout=5).status_code)
            except httpx.HTTPError as error:
                outcome = type(error).__name__
            waited = time.monotonic() - asked
            time.sleep(seconds / 2)
            elapsed = time.monotonic() - started
            busy = (cpu_seconds(workers) - used) / elapsed
            poller.stop.set()
            poller.join()
            poller.client.close()
        written = log.seek(0, os.SEEK_END) - logged
    print(
        f"{stack}: {busy:.0%} of a core for the two workers over {elapsed:.1f} s, "
        f"{written} bytes of log; the connected client: {poller.answered} answers, "
        f"{poller.failed} failures, slowest {poller.slowest * 1000:.0f} ms; "
        f"a new client: {outcome} after {waited:.2f} s"
    )


def kill(stack: str, env: dict[str, str], seconds: float, step: float) -> None:
    answers = answers_after_a_kill(stack, env, seconds)
    shares = []
    start = 0.0
    while start < seconds:
        share = answers.shares(start, start + step)["replacement"]
        shares.append(f"{start:g}-{start + step:g} s: {share:.0%}")
        start += step
    print(f"{stack} {env}: {len(answers.after)} answers; the replacement's share:")
    print("  " + ", ".join(shares))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("what", choices=["file-limit", "kill"])
    parser.add_argument("--stack", choices=["httptools", "h11"], default="httptools")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--step", type=float, default=2.0)
    parser.add_argument("--env", action="append", default=[], metavar="NAME=VALUE")
    arguments = parser.parse_args()
    if arguments.what == "file-limit":
        file_limit(arguments.stack, arguments.seconds)
    else:
        env = dict(setting.split("=", 1) for setting in arguments.env)
        kill(arguments.stack, env, arguments.seconds, arguments.step)


if __name__ == "__main__":
    main()
