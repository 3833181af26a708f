"""A change of basis of a batch costs what a convert costs: 1e6 OpenCV camera
orientations written in OpenGL's axes, against the same convert without axes.

    .venv/bin/python benchmarks/axes.py            # about a minute on 2 CPUs
    .venv/bin/python benchmarks/axes.py --smoke    # a small batch: that it runs

Both sides go through a live ``python -m service`` (benchmarks/run.py's Server),
as .npy (body and answer: the quaternions) and as JSON (quaternions in, every
default representation out), alternating round by round; each ratio is the
median of the rounds' (with axes) / (without). The answers are checked: the
OpenGL quaternions are the plain ones with y and z negated (RDF to RUB is a half
turn about x: det P = +1, so q = (w, x, −y, −z)), bit for bit. Nothing here fails
on a missed target; only on a wrong answer or a server that does not start.
"""

from __future__ import annotations

import argparse
import io
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import orjson

sys.path.insert(0, str(Path(__file__).resolve().parent))

from run import BenchmarkError, Server, request

NPY = "application/x-npy"
FLIP = np.array([1.0, 1.0, -1.0, -1.0])  # RDF (OpenCV) to RUB (OpenGL)


def _npy(array: np.ndarray) -> bytes:
    stream = io.BytesIO()
    np.save(stream, array)
    return stream.getvalue()


def _npy_convert(port: int, body: bytes, axes: bool) -> tuple[float, np.ndarray]:
    header: dict[str, object] = {"rotation": {"type": "quaternion"}}
    header["output"] = {"include": ["quaternion"]}
    if axes:
        header = {"rotation": {"type": "quaternion", "axes": "opencv"},
                  "output": {"include": ["quaternion"], "axes": "opengl"}}  # fmt: skip
    headers = {"Content-Type": NPY, "Accept": NPY, "Rotation-Request": json.dumps(header)}
    start = time.perf_counter()
    status, _, answer = request(port, "POST", "/v1/rotations/convert", body, headers)
    took = time.perf_counter() - start
    if status != 200:
        raise BenchmarkError(f".npy convert answered {status}: {answer[:300]!r}")
    return took, np.load(io.BytesIO(answer))


def _json_convert(port: int, quaternions: np.ndarray, axes: bool) -> tuple[float, np.ndarray]:
    rotation: dict[str, object] = {"type": "quaternion", "wxyz": quaternions}
    document: dict[str, object] = {"rotation": rotation}
    if axes:
        rotation["axes"] = "opencv"
        document["output"] = {"axes": "opengl"}
    body = orjson.dumps(document, option=orjson.OPT_SERIALIZE_NUMPY)
    start = time.perf_counter()
    status, _, answer = request(port, "POST", "/v1/rotations/convert", body, {
        "Content-Type": "application/json"})  # fmt: skip
    took = time.perf_counter() - start
    if status != 200:
        raise BenchmarkError(f"JSON convert answered {status}: {answer[:300]!r}")
    return took, np.array(orjson.loads(answer)["rotation"]["quaternion"]["wxyz"])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--smoke", action="store_true", help="a small batch, one round")
    parser.add_argument("-n", type=int, default=1_000_000, help="rotations per batch")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    n, rounds = (1000, 1) if args.smoke else (args.n, args.rounds)
    # Six decimals, so that a million of them as JSON fit the 64 MiB body limit.
    quaternions = np.round(np.random.default_rng(5).normal(size=(n, 4)), 6)
    body = _npy(quaternions)
    ratios: dict[str, list[float]] = {"npy": [], "json": []}
    with Server(workers=1) as server:
        for form, call in (("npy", _npy_convert), ("json", _json_convert)):
            given = body if form == "npy" else quaternions
            call(server.port, given, False)  # warm up, both sides
            call(server.port, given, True)
            for _ in range(rounds):
                plain_time, plain = call(server.port, given, False)
                axes_time, changed = call(server.port, given, True)
                if (changed + 0.0).tobytes() != (plain * FLIP + 0.0).tobytes():
                    raise BenchmarkError(f"{form}: the OpenGL quaternions are not (w, x, −y, −z)")
                ratios[form].append(axes_time / plain_time)
                print(f"{form}: {n} plain {plain_time:.3f} s, opencv → opengl {axes_time:.3f} s")
    for form, found in ratios.items():
        print(
            f"{form} convert of {n}, opencv → opengl vs no axes: {statistics.median(found):.3f} x"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
