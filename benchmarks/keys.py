"""What the API key check costs a small convert: keyed app against an unkeyed one, one run.

    PYTHONPATH=. .venv/bin/python benchmarks/keys.py            # about 20 s
    PYTHONPATH=. .venv/bin/python benchmarks/keys.py --rounds 5 --calls 2000

Both apps are made in this process from the same settings but
``api_keys_file`` (a file of 100 keys; the request carries the 50th, as
``Authorization: Bearer``), and called straight through ASGI (no socket, no
HTTP parser), so the check's share is as large as it can be: over HTTP a
call costs more and the check the same. Rounds alternate the two sides (so
the machine's drift touches both), and the ratio reported is the median of
the rounds' ratios of calls per second, keyed over unkeyed (1.0: free).
It also times the check alone (:meth:`KeyGuard.check`, best of 5 repeats).
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import sys
import tempfile
import time
import timeit
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from service.api.unauthorized import unauthorized  # noqa: E402
from service.app import create_app  # noqa: E402
from service.runtime.api_keys import KeyRing, entry, new_key  # noqa: E402
from service.runtime.key_guard import KeyGuard  # noqa: E402
from service.runtime.settings import Settings  # noqa: E402

BODY = b'{"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 0.5}}'


def scope(headers: list[tuple[bytes, bytes]]) -> dict[str, Any]:
    return {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": "POST",
        "scheme": "http",
        "path": "/v1/rotations/convert",
        "raw_path": b"/v1/rotations/convert",
        "root_path": "",
        "query_string": b"",
        "headers": [
            (b"content-type", b"application/json"),
            (b"content-length", str(len(BODY)).encode()),
            *headers,
        ],
        "client": ("127.0.0.1", 50000),
        "server": ("127.0.0.1", 8000),
        "state": {},
    }


async def calls_per_second(app: Any, headers: list[tuple[bytes, bytes]], calls: int) -> float:
    statuses: list[int] = []

    async def receive() -> dict[str, Any]:
        return {"type": "http.request", "body": BODY, "more_body": False}

    async def send(message: dict[str, Any]) -> None:
        if message["type"] == "http.response.start":
            statuses.append(message["status"])

    start = time.perf_counter()
    for _ in range(calls):
        await app(scope(headers), receive, send)
    elapsed = time.perf_counter() - start
    if set(statuses) != {200}:
        raise SystemExit(f"a call was not answered 200: {sorted(set(statuses))}")
    return calls / elapsed


async def measure(rounds: int, calls: int) -> None:
    with tempfile.TemporaryDirectory() as folder:
        keys = [new_key() for _ in range(100)]
        path = Path(folder) / "keys"
        path.write_text("".join(f"{entry(f'k{i}', key)}\n" for i, key in enumerate(keys)))
        # The access log and metrics as deployed (on): the key's name is logged and counted.
        plain = create_app(Settings())
        keyed = create_app(Settings(api_keys_file=path))
        header = [(b"authorization", f"Bearer {keys[50]}".encode())]
        sides = [(plain, []), (keyed, header)]
        for app, headers in sides:  # warm up (the first call builds the middleware stack)
            await calls_per_second(app, headers, calls // 10 or 1)
        pairs = []
        for _ in range(rounds):
            unkeyed = await calls_per_second(plain, [], calls)
            with_key = await calls_per_second(keyed, header, calls)
            pairs.append((with_key, unkeyed))
            print(f"  keyed {with_key:,.0f} calls/s, unkeyed {unkeyed:,.0f} calls/s")
        guard = KeyGuard(plain, KeyRing(path), unauthorized)
        request = scope(header)
        alone = min(timeit.repeat(lambda: guard.check(request), number=10_000, repeat=5))
    ratio = statistics.median(a / b for a, b in pairs)
    per_call = statistics.median(1e6 / a - 1e6 / b for a, b in pairs)
    print(f"the check alone (KeyGuard.check, best of 5): {alone / 10_000 * 1e6:.2f} µs a call")
    print(
        f"small convert, in process: keyed / unkeyed = {ratio:.3f} (median of {rounds} "
        f"alternating rounds of {calls} calls); the check adds {per_call:.1f} µs a call"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=21)
    parser.add_argument("--calls", type=int, default=1000)
    options = parser.parse_args()
    asyncio.run(measure(options.rounds, options.calls))


if __name__ == "__main__":
    main()
