"""Where a small call spends its time: py-spy on a live server under load, by layer.

    .venv/bin/pip install -e '.[profile]'          # py-spy
    .venv/bin/python benchmarks/profile_small.py   # convert; --call apply, --call health

It starts ``python -m service`` (one worker), drives one small call with the
same load generator as benchmarks/run.py, samples the server with
``py-spy record`` (which needs ptrace: root, or CAP_SYS_PTRACE in a
container), and prints each layer's share of the samples and what that is
per request in CPU microseconds (the server's CPU time over the requests it
answered while sampled; sampling slows the server by a few per cent).

A sample counts for the innermost frame that belongs to a layer: time in
numpy's C code counts for the Python function that called it, time in a
socket write for asyncio. ``--raw FILE`` keeps py-spy's raw output (one
stack per line) for a flame graph.
"""

from __future__ import annotations

import argparse
import collections
import re
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import run as benchmark  # benchmarks/run.py: the server, the load generators

# (layer, file path prefixes), innermost first: the first layer a frame's file
# starts with names it.
LAYERS = [
    ("service core: the math (service/core)", ("service/core/",)),
    (
        "service API: representations, operations (service/api)",
        ("service/api/representations/", "service/api/operations/", "service/api/rotations.py"),
    ),
    ("request validation (pydantic)", ("pydantic/", "pydantic_core/")),
    ("JSON answer (orjson) and response object", ("orjson", "starlette/responses.py")),
    ("service HTTP layer (endpoint, validation, wire)", ("service/",)),
    ("FastAPI and Starlette: routing, middleware", ("fastapi/", "starlette/", "anyio/")),
    ("uvicorn: HTTP/1.1 (httptools, or h11)", ("uvicorn/", "httptools/", "h11/")),
    (
        "event loop, socket I/O (uvloop, or asyncio)",
        ("uvloop/", "asyncio/", "selectors.py", "socket.py"),
    ),
]
FRAME = re.compile(r"^(?P<function>.*) \((?P<file>[^:()]*):\d+\)$")


def layer_of(file: str) -> str | None:
    for layer, prefixes in LAYERS:
        if file.startswith(prefixes):
            return layer
    return None


def summarise(raw: str) -> tuple[int, collections.Counter[str], collections.Counter[str]]:
    """(samples, samples per layer, samples per innermost function) of py-spy raw output."""
    total = 0
    layers: collections.Counter[str] = collections.Counter()
    functions: collections.Counter[str] = collections.Counter()
    for line in raw.splitlines():
        stack, _, count = line.rpartition(" ")
        if not stack or not count.isdigit():
            continue
        samples = int(count)
        total += samples
        frames = [FRAME.match(frame) for frame in stack.split(";")]
        parsed = [(m["function"], m["file"]) for m in frames if m]
        if parsed:
            function, file = parsed[-1]
            functions[f"{function} ({file})"] += samples
        layer = next((found for _, file in reversed(parsed) if (found := layer_of(file))), "other")
        layers[layer] += samples
    return total, layers, functions


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--call", choices=sorted(benchmark.SMALL_CALLS), default="convert")
    parser.add_argument("--seconds", type=float, default=10.0, help="how long to sample")
    parser.add_argument("--rate", type=int, default=250, help="py-spy samples per second")
    parser.add_argument("--raw", type=Path, help="keep py-spy's raw output here")
    args = parser.parse_args()
    py_spy = shutil.which("py-spy") or shutil.which("py-spy", path=str(Path(sys.executable).parent))
    if py_spy is None:
        print("py-spy is missing: .venv/bin/pip install -e '.[profile]'", file=sys.stderr)
        return 1
    wrk = benchmark.ensure_wrk()
    with benchmark.Server(workers=1) as server:
        assert server.process is not None
        pid = server.process.pid
        benchmark.check_small_answers(server.port)

        def drive(seconds: float) -> benchmark.Load:
            if wrk:
                return benchmark.run_wrk(wrk, server.port, args.call, seconds, 32)
            return benchmark.run_own_load(server.port, args.call, seconds, 32)

        drive(2.0)  # warm up
        loads: list[benchmark.Load] = []
        load = threading.Thread(target=lambda: loads.append(drive(args.seconds + 2)))
        load.start()
        threading.Event().wait(1.0)  # the load is on before sampling starts
        cpu_before = benchmark.cpu_seconds(pid)
        with tempfile.NamedTemporaryFile(suffix=".txt") as output:
            record = [py_spy, "record", "--pid", str(pid), "--duration", f"{args.seconds:g}",
                      "--rate", str(args.rate), "--format", "raw", "--output", output.name,
                      "--nonblocking"]  # fmt: skip
            done = subprocess.run(record, capture_output=True, text=True)
            cpu = benchmark.cpu_seconds(pid) - cpu_before
            raw = Path(output.name).read_text()
        load.join()
    if done.returncode != 0 or not raw:
        print(f"py-spy failed: {done.stderr.strip()}", file=sys.stderr)
        return 1
    if args.raw:
        args.raw.write_text(raw)
    requests = loads[0].requests_per_second * args.seconds if loads else 0.0
    per_request = 1e6 * cpu / requests if requests else float("nan")
    total, layers, functions = summarise(raw)
    method, path, _ = benchmark.SMALL_CALLS[args.call]
    print(
        f"{method} {path}: {loads[0].requests_per_second:,.0f} req/s while sampled, "
        f"{per_request:.0f} µs of server CPU per request; {total} samples"
    )
    print()
    width = max(len(layer) for layer, _ in LAYERS)
    print(f"{'layer':<{width}}  share  µs/request")
    for layer, samples in layers.most_common():
        share = samples / total
        print(f"{layer:<{width}}  {100 * share:4.1f}%  {share * per_request:10.1f}")
    print()
    print("innermost Python functions (time in C code counts for its caller):")
    for function, samples in functions.most_common(12):
        print(f"  {100 * samples / total:4.1f}%  {function}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
