"""Many rotations at once end to end: align N vector pairs and average N rotations,
through a live server.

    .venv/bin/python benchmarks/many_rotations.py [--n 1000000] [--repeat 3]

Starts one uvicorn worker (the production stack; its body limit raised to 256 MiB:
the JSON of 1e6 vector pairs is 117 MB, above the default 64 MiB) and posts JSON
requests: align of N
noisy vector pairs (with and without the sensitivity, and as an .npz), the chordal and the geodesic
mean of N rotations scattered about one (as JSON and as a .npy body), and distance
between two batches of N. Prints the best and median wall-clock time of each, request
sent to answer parsed; and, for scale, the core alone and scipy's align_vectors and
mean on the same data.
"""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path

import httpx
import numpy as np
import orjson

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from scipy.spatial.transform import Rotation  # noqa: E402
from timing import timed  # noqa: E402

from service.core.alignment import align  # noqa: E402
from service.core.arrays import checked_weights  # noqa: E402
from service.core.mean import mean  # noqa: E402
from tests.live_server import running_server  # noqa: E402


def _npy(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    rng = np.random.default_rng(2)
    n = args.n
    rotation = Rotation.from_rotvec([0.4, -1.1, 0.3])
    source = rng.normal(size=(n, 3))
    target = rotation.apply(source) + 1e-3 * rng.normal(size=(n, 3))
    scattered = Rotation.from_rotvec(rng.normal(scale=0.2, size=(n, 3))) * rotation
    q = scattered.as_quat(scalar_first=True)
    others = Rotation.random(n, rng=3).as_quat(scalar_first=True)
    print(f"N = {n}, best / median of {args.repeat}")

    requests: list[tuple[str, str, bytes, dict[str, str]]] = []
    json_type = {"content-type": "application/json"}
    for sensitivity in (False, True):
        body = {"target": target, "source": source, "sensitivity": sensitivity}
        label = f"align{' + sensitivity' if sensitivity else ''}"
        requests.append(
            (label, "align", orjson.dumps(body, option=orjson.OPT_SERIALIZE_NUMPY), json_type)
        )
    for method in ("chordal", "geodesic"):
        body = {"rotation": {"type": "quaternion", "wxyz": q}, "method": method}
        requests.append(
            (
                f"mean {method}",
                "mean",
                orjson.dumps(body, option=orjson.OPT_SERIALIZE_NUMPY),
                json_type,
            )
        )
    pairs = io.BytesIO()
    np.savez(pairs, target=target, source=source)
    requests.append(
        ("align, .npz", "align", pairs.getvalue(), {"content-type": "application/x-npy"})
    )
    header = orjson.dumps({"rotation": {"type": "quaternion"}}).decode()
    binary = {"content-type": "application/x-npy", "Rotation-Request": header}
    requests.append(("mean chordal, .npy", "mean", _npy(q), binary))
    body = {
        "rotation": {"type": "quaternion", "wxyz": q},
        "other": {"type": "quaternion", "wxyz": others},
    }
    requests.append(
        ("distance", "distance", orjson.dumps(body, option=orjson.OPT_SERIALIZE_NUMPY), json_type)
    )

    limit = {"ROTATION_MAX_BODY_BYTES": str(256 << 20)}
    with running_server(limit) as base, httpx.Client(base_url=base, timeout=600) as client:
        for label, operation, content, headers in requests:

            def call(
                content: bytes = content,
                headers: dict[str, str] = headers,
                operation: str = operation,
            ) -> None:
                answer = client.post(f"/v1/rotations/{operation}", content=content, headers=headers)
                answer.raise_for_status()
                orjson.loads(answer.content)

            best, median = timed(call, args.repeat)
            print(
                f"  HTTP {label:22} {best:7.3f} s / {median:7.3f} s  "
                f"(body {len(content) / 1e6:.0f} MB)"
            )

    weights = checked_weights(None, n)
    for label, work in (
        ("core align", lambda: align(target, source, weights)),
        ("core mean chordal", lambda: mean(q, weights[0])),
        ("core mean geodesic", lambda: mean(q, weights[0], method="geodesic")),
        ("scipy align_vectors", lambda: Rotation.align_vectors(target, source)),
        ("scipy mean", lambda: scattered.mean()),
    ):
        best, median = timed(work, args.repeat)
        print(f"  {label:27} {best:7.3f} s / {median:7.3f} s")


if __name__ == "__main__":
    main()
