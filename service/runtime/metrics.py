"""Prometheus metrics: what every request did, counted off the request's own path.

``GET /metrics`` answers in the Prometheus text format. With several workers
(``python -m service`` with ROTATION_WORKERS > 1, or any process that sets
``PROMETHEUS_MULTIPROC_DIR``) each worker writes its values to memory-mapped
files in that folder and a scrape, whichever worker answers it, adds them
all up (prometheus-client's multiprocess mode): counters and histograms sum
over every worker that ever ran, the in-flight gauge over the live ones.

Recorded by :class:`~.logging_json.ObservingMiddleware` once a request is
answered (the middleware that writes the access line): nothing is counted on
the event loop before the answer is sent, and each record is a few
increments of memory-mapped floats.

- ``rotation_requests_total{route, status}``: answers; ``status`` is the HTTP
  status, or ``499`` for a client that hung up before the answer;
- ``rotation_request_duration_seconds{route}``: first byte in to last byte out;
- ``rotation_batch_size{route}``: N of batched requests (a single item is not
  a batch and is not observed);
- ``rotation_request_bodies_in_flight``: bodies being received right now;
- ``rotation_rejections_total{reason}``: 408 ``body_timeout``, 413
  ``too_large``, 415 ``media_type``, 422 ``invalid``, 503 ``unavailable``,
  and ``client_closed`` for a client that hung up.

``route`` is the matched route's path (``/v1/rotations/convert``), never the
raw request path, so unknown paths cannot grow the label set; they count as
``unmatched``.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Any

from prometheus_client import (
    CONTENT_TYPE_LATEST,
    CollectorRegistry,
    Counter,
    Gauge,
    Histogram,
    generate_latest,
    multiprocess,
)
from starlette.requests import Request
from starlette.responses import Response
from starlette.types import Scope

MULTIPROCESS_DIRECTORY = "PROMETHEUS_MULTIPROC_DIR"
#: The status the service records for a client that hung up before its answer (nginx's).
CLIENT_CLOSED = 499
#: Where an endpoint leaves the batch size of its request, in the ASGI scope's state.
BATCH_SIZE_KEY = "batch_size"

REASONS = {
    408: "body_timeout",
    413: "too_large",
    415: "media_type",
    422: "invalid",
    503: "unavailable",
    CLIENT_CLOSED: "client_closed",
}

REQUESTS = Counter(
    "rotation_requests", "Answered requests, by route and HTTP status.", ["route", "status"]
)
DURATION = Histogram(
    "rotation_request_duration_seconds",
    "From the first byte of a request to the last byte of its answer.",
    ["route"],
    buckets=(0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 30),
)
BATCH_SIZE = Histogram(
    "rotation_batch_size",
    "N of each batched request (singles are not batches).",
    ["route"],
    buckets=(0, 1, 10, 100, 1_000, 10_000, 100_000, 1_000_000),
)
BODIES_IN_FLIGHT = Gauge(
    "rotation_request_bodies_in_flight",
    "Request bodies being received now.",
    multiprocess_mode="livesum",
)
REJECTIONS = Counter("rotation_rejections", "Requests refused, by reason.", ["reason"])


def route_of(scope: Scope) -> str:
    """The matched route's path template, or ``unmatched``."""
    route = scope.get("route")
    path = getattr(route, "path", None)
    return path if isinstance(path, str) else "unmatched"


@functools.cache
def _children(route: str, status: int) -> tuple[Any, Any, Any, Any]:
    """The labelled metrics of one (route, status): looked up once, not per request."""
    reason = REASONS.get(status)
    return (
        REQUESTS.labels(route, str(status)),
        DURATION.labels(route),
        BATCH_SIZE.labels(route),
        None if reason is None else REJECTIONS.labels(reason),
    )


def record(scope: Scope, status: int, seconds: float) -> None:
    """Count one answered request (see the module docstring)."""
    requests, duration, batch_size, rejections = _children(route_of(scope), status)
    requests.inc()
    duration.observe(seconds)
    if rejections is not None:
        rejections.inc()
    size = scope.get("state", {}).get(BATCH_SIZE_KEY)
    if size is not None:
        batch_size.observe(size)


def prepare_directory(directory: Path) -> None:
    """Empty the multiprocess folder before the workers start (a file left by an
    earlier run would add its counts to this one's)."""
    directory.mkdir(parents=True, exist_ok=True)
    for stale in directory.glob("*.db"):
        stale.unlink()


def _forget_dead_workers(directory: str) -> None:
    """Drop the live gauges of workers that are gone (uvicorn restarts them unseen)."""
    for path in Path(directory).glob("gauge_live*_*.db"):
        pid = path.stem.rsplit("_", 1)[-1]
        if pid.isdigit() and not Path(f"/proc/{pid}").exists():
            multiprocess.mark_process_dead(int(pid), directory)  # type: ignore[no-untyped-call]


def exposition() -> bytes:
    """The metrics of every worker (or of this process), in the Prometheus text format."""
    directory = os.environ.get(MULTIPROCESS_DIRECTORY)
    if not directory:
        from prometheus_client import REGISTRY

        return generate_latest(REGISTRY)
    if Path("/proc").is_dir():
        _forget_dead_workers(directory)
    registry = CollectorRegistry()
    multiprocess.MultiProcessCollector(registry, path=directory)  # type: ignore[no-untyped-call]
    return generate_latest(registry)


async def metrics_endpoint(request: Request) -> Response:
    """``GET /metrics``."""
    return Response(exposition(), media_type=CONTENT_TYPE_LATEST)
