"""The deadline's checks cost honest calls nothing: the same calls against a server
with ROTATION_REQUEST_TIMEOUT=60 (the default: checked) and one with 0 (no deadline,
no checks), alternating round by round in one run.

    .venv/bin/python benchmarks/deadline.py            # about a minute on 2 CPUs
    .venv/bin/python benchmarks/deadline.py --smoke    # small calls, one round: that it runs

The calls: a small convert (one rotation; the time of 200 of them), a compose of
N rotations of two kinds taking turns (its body parsed a group at a time, its
reduction level by level), a convert of a batch of N quaternions (its answer
written a block at a time) and a geodesic mean of N rotations (its iterations).
Each ratio is the median of the rounds' (checked) / (unchecked); about 1.00 is
the claim, the spread of the rounds is the noise. Nothing here fails on a missed
target; only on a wrong answer or a server that does not start.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import orjson

sys.path.insert(0, str(Path(__file__).resolve().parent))

from run import BenchmarkError, Server, request

JSON = {"Content-Type": "application/json"}


def _bodies(n: int) -> dict[str, tuple[str, bytes, int]]:
    """Each call's path, body and how many times a round makes it."""
    rng = np.random.default_rng(7)
    q = np.round(rng.normal(size=(n, 4)), 6)
    near = np.round(np.array([1.0, 0, 0, 0]) + 0.1 * rng.normal(size=(n, 4)), 6)
    pair = (
        b'{"type": "quaternion", "wxyz": [0.5, 0.5, 0.5, 0.5]}, '
        b'{"type": "quaternion", "xyzw": [0.5, 0.5, 0.5, 0.5]}'
    )
    return {
        "small convert": (
            "/v1/rotations/convert",
            b'{"rotation": {"type": "euler", "sequence": "zyx", "intrinsic": true, '
            b'"angles": [10, 20, 30], "degrees": true}}',
            200,
        ),
        f"compose of {n}": (
            "/v1/rotations/compose",
            b'{"rotations": [' + b", ".join([pair] * (n // 2)) + b"]}",
            1,
        ),
        f"convert of {n}": (
            "/v1/rotations/convert",
            orjson.dumps(
                {"rotation": {"type": "quaternion", "wxyz": q}}, option=orjson.OPT_SERIALIZE_NUMPY
            ),
            1,
        ),
        f"geodesic mean of {n}": (
            "/v1/rotations/mean",
            orjson.dumps(
                {"rotation": {"type": "quaternion", "wxyz": near}, "method": "geodesic"},
                option=orjson.OPT_SERIALIZE_NUMPY,
            ),
            1,
        ),
    }


def _timed(port: int, path: str, body: bytes, times: int) -> float:
    start = time.perf_counter()
    for _ in range(times):
        status, _, answer = request(port, "POST", path, body, JSON)
        if status != 200:
            raise BenchmarkError(f"{path} answered {status}: {answer[:300]!r}")
    return time.perf_counter() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--smoke", action="store_true", help="small calls, one round")
    parser.add_argument("-n", type=int, default=200_000, help="rotations of the large calls")
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    n, rounds = (1000, 1) if args.smoke else (args.n, args.rounds)
    calls = _bodies(n)
    ratios: dict[str, list[float]] = {name: [] for name in calls}
    checked = Server(settings={"ROTATION_REQUEST_TIMEOUT": "60"})
    unchecked = Server(settings={"ROTATION_REQUEST_TIMEOUT": "0"})
    with checked, unchecked:
        for name, call in calls.items():
            _timed(checked.port, *call), _timed(unchecked.port, *call)  # warm up, both sides
            for round_ in range(rounds):
                # Which goes first alternates too: neither side always follows the other.
                first, second = (checked, unchecked) if round_ % 2 == 0 else (unchecked, checked)
                took = {
                    id(first): _timed(first.port, *call),
                    id(second): _timed(second.port, *call),
                }
                ratios[name].append(took[id(checked)] / took[id(unchecked)])
                print(
                    f"{name}: checked {took[id(checked)]:.4f} s, "
                    f"unchecked {took[id(unchecked)]:.4f} s"
                )
    for name, found in ratios.items():
        spread = f" (rounds {min(found):.3f} to {max(found):.3f})" if len(found) > 1 else ""
        print(f"{name}, checked / unchecked: {statistics.median(found):.3f} x{spread}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
