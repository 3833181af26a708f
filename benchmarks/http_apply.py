"""End-to-end time of /v1/rotations/apply with large JSON batches, over real HTTP.

Starts its own uvicorn on a free loopback port, sends each batch a few times
with httpx and prints the median time per request (and vectors per second).
Run: `.venv/bin/python benchmarks/http_apply.py [--sizes 100000 1000000] [--repeat 3]`.
"""

from __future__ import annotations

import argparse
import socket
import statistics
import subprocess
import sys
import time

import httpx
import numpy as np
import orjson


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def wait_until_up(base: str, timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"{base}/health", timeout=1.0).status_code == 200:
                return
        except httpx.HTTPError:
            time.sleep(0.1)
    raise RuntimeError("the server did not come up")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    port = free_port()
    base = f"http://127.0.0.1:{port}"
    server = subprocess.Popen(
        [
            *(sys.executable, "-m", "uvicorn", "service.app:app"),
            *("--port", str(port), "--log-level", "warning"),
        ],
    )
    try:
        wait_until_up(base)
        rng = np.random.default_rng(7)
        print(f"{'vectors':>10} {'body MB':>8} {'median s':>9} {'vectors/s':>12}")
        with httpx.Client(timeout=600.0) as client:
            for n in args.sizes:
                body = orjson.dumps(
                    {
                        "rotation": {"type": "axis_angle", "axis": [1, 2, 3], "angle": 0.7},
                        "vectors": rng.normal(size=(n, 3)),
                    },
                    option=orjson.OPT_SERIALIZE_NUMPY,
                )
                times = []
                for _ in range(args.repeat):
                    start = time.perf_counter()
                    response = client.post(
                        f"{base}/v1/rotations/apply",
                        content=body,
                        headers={"content-type": "application/json"},
                    )
                    response.raise_for_status()
                    # Received in full; the client's own JSON decode is not timed.
                    times.append(time.perf_counter() - start)
                median = statistics.median(times)
                print(f"{n:>10} {len(body) / 1e6:>8.1f} {median:>9.3f} {n / median:>12.3g}")
    finally:
        server.terminate()
        server.wait(timeout=10)
    return 0


if __name__ == "__main__":
    sys.exit(main())
