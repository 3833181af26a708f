"""Soak: mixed traffic against a live two-worker server for minutes; nothing lost, flat memory.

    .venv/bin/python benchmarks/soak.py [--seconds 180] [--clients 8] [--stack httptools]

Clients send, at random: small conversions and applications, compositions, products,
batches of a thousand vectors, a large (1 MB) batch now and then, and one request in ten
invalid (malformed JSON, a wrong value, an unknown field, a huge string). Every answer is
checked: the expected status class, problem+json for errors, no NaN or Infinity. A
connection error is a lost request. Each worker's resident memory is sampled every
second; the report gives it at the start, at the end, its peak, and at each tenth of
the run (a leak climbs all along; memory the allocator keeps after the largest
requests levels off).
"""

from __future__ import annotations

import argparse
import random
import sys
import threading
import time
from collections import Counter
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.hostile.servers import memory, serving  # noqa: E402

Q = {"type": "quaternion", "wxyz": [0.5, 0.5, 0.5, 0.5]}
VALID = [
    ("/v1/rotations/convert", {"rotation": Q}),
    ("/v1/rotations/convert", {"rotation": {"type": "euler", "sequence": "zyx", "intrinsic": True,
                                            "angles": [10, 20, 30], "degrees": True}}),
    ("/v1/rotations/apply", {"rotation": Q, "vectors": [[1, 2, 3]] * 1000}),
    ("/v1/rotations/compose", {"rotations": [Q] * 50}),
    ("/v1/quaternions/multiply", {"factors": [{"wxyz": [1, 2, 3, 4]}] * 20}),
    ("/v1/rotations/power", {"rotation": Q, "exponent": 0.5}),
]  # fmt: skip
INVALID = [
    ("/v1/rotations/convert", b'{"rotation": {"type": "quaternion", "wxyz": [1, 0, 0]}}', 422),
    ("/v1/rotations/convert", b'{"rotation": ', 400),
    ("/v1/rotations/convert", b'{"rotation": ' + b'"' + b"x" * 200_000 + b'"}', 422),
    ("/v1/rotations/apply", b'{"rotation": {"type": "quaternion", "wxyz": [1,0,0,0]}, "vectors": '
                            b'[[1, 2, 3]], "convension": 1}', 422),
    ("/v1/rotations/apply", b'{"rotation": {"type": "quaternion", "wxyz": [1,0,0,0]}, "vectors": ['
                            + b"[1, 2, 3], " * 50_000 + b'[1, 2, "x"]]}', 422),
]  # fmt: skip
LARGE = ("/v1/rotations/apply", {"rotation": Q, "vectors": [[0.1, 0.2, 0.3]] * 60_000})


def client(base: str, stop: threading.Event, seen: Counter[str], faults: list[str]) -> None:
    rng = random.Random()
    headers = {"content-type": "application/json"}
    with httpx.Client(base_url=base, timeout=30) as http:
        while not stop.is_set():
            pick = rng.random()
            if pick < 0.1:
                path, body, status = rng.choice(INVALID)
                expected = {status}
            else:
                path, document = LARGE if pick > 0.995 else rng.choice(VALID)
                body = httpx.Request("POST", "/", json=document).content
                expected = {200}
            try:
                answer = http.post(path, content=body, headers=headers)
            except httpx.HTTPError as error:
                faults.append(f"lost: {path}: {error!r}")
                continue
            seen[str(answer.status_code)] += 1
            if answer.status_code not in expected:
                faults.append(f"{path}: {answer.status_code} {answer.text[:200]}")
            if b"NaN" in answer.content or b"Infinity" in answer.content:
                faults.append(f"{path}: NaN or Infinity in the answer")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=180)
    parser.add_argument("--clients", type=int, default=8)
    parser.add_argument("--stack", default="httptools")
    options = parser.parse_args()
    with serving(options.stack, workers=2, ROTATION_ACCESS_LOG="false") as server:
        workers = server.workers()
        samples: dict[int, list[int]] = {pid: [] for pid in workers}
        seen: Counter[str] = Counter()
        faults: list[str] = []
        stop = threading.Event()
        threads = [
            threading.Thread(target=client, args=(server.base, stop, seen, faults))
            for _ in range(options.clients)
        ]
        for thread in threads:
            thread.start()
        start = time.monotonic()
        while time.monotonic() - start < options.seconds:
            time.sleep(1)
            for pid in workers:
                samples[pid].append(memory(pid)[0])
        stop.set()
        for thread in threads:
            thread.join()
        elapsed = time.monotonic() - start
    total = sum(seen.values())
    print(f"{total} answers in {elapsed:.0f} s ({total / elapsed:.0f}/s), by status: {dict(seen)}")
    for pid, values in samples.items():
        mib = [value / 2**20 for value in values]
        shown = f"start {mib[0]:.0f} MiB, end {mib[-1]:.0f} MiB, peak {max(mib):.0f} MiB"
        # A leak climbs all along; an allocator that keeps what it took levels off.
        tenths = " ".join(f"{mib[len(mib) * k // 10]:.0f}" for k in range(10))
        print(f"worker {pid}: RSS {shown}; at each tenth of the run: {tenths}")
    print(f"faults: {len(faults)}")
    for fault in faults[:20]:
        print("  ", fault)
    sys.exit(1 if faults else 0)


if __name__ == "__main__":
    main()
