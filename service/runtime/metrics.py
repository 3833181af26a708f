"""Prometheus metrics: what every request did, counted off the request's own path.

``GET /metrics`` answers in the Prometheus text format. With several workers
(``python -m service`` with ROTATION_WORKERS > 1, or any process that sets
``PROMETHEUS_MULTIPROC_DIR``) each worker writes its values to memory-mapped
files in that folder and a scrape, whichever worker answers it, adds them
all up (prometheus-client's multiprocess mode): counters and histograms sum
over every worker that ever ran, the in-flight gauge over the live ones.

Recorded by :class:`~.observe.ObservingMiddleware` once a request is
answered (the middleware that writes the access line): a request is tallied
in memory, and the tally written to the metrics in aggregate five times a
second and before each scrape (:class:`_Tally`), off the request's path.

- ``rotation_requests_total{route, status}``: answers; ``status`` is the HTTP
  status, or ``499`` for a client that hung up before the answer;
- ``rotation_request_duration_seconds{route}``: first byte in to last byte out;
- ``rotation_batch_size{route}``: N of batched requests (a single item is not
  a batch and is not observed);
- ``rotation_request_bodies_in_flight``: bodies being received right now (from
  a first piece that says more is coming to the last piece: a body that
  arrives in one piece is not waited for, and not counted);
- ``rotation_key_requests_total{key, status}``: answers to requests with an
  accepted API key, by the key's name (never the key; only with
  ROTATION_API_KEYS_FILE: the names are the file's, so the label set is bounded);
- ``rotation_rejections_total{reason}``: 408 ``body_timeout``, 413
  ``too_large``, 415 ``media_type``, 422 ``invalid``, 503 ``unavailable``,
  and ``client_closed`` for a client that hung up.

``route`` is the matched route's path template (``/v1/rotations/convert``,
``/docs-assets/{path}``), never the raw request path, so unknown paths cannot
grow the label set; they count as ``unmatched``.
"""

from __future__ import annotations

import bisect
import collections
import functools
import logging
import math
import os
import threading
import time
from collections.abc import Iterable, Mapping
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
from starlette.routing import BaseRoute, Mount, Route
from starlette.types import Scope

from .key_guard import KEY_NAME
from .throttle import ThrottledLog

MULTIPROCESS_DIRECTORY = "PROMETHEUS_MULTIPROC_DIR"
#: The status the service records for a client that hung up before its answer (nginx's).
CLIENT_CLOSED = 499
#: Where an endpoint leaves the batch size of its request, in the ASGI scope's state.
BATCH_SIZE_KEY = "batch_size"
#: Set in the state of a request the service sends itself (the startup self-test):
#: not a client's, so not counted.
UNCOUNTED_KEY = "uncounted"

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
    "Request bodies being received now (those that arrive in more than one piece).",
    multiprocess_mode="livesum",
)
KEY_REQUESTS = Counter(
    "rotation_key_requests",
    "Answered requests with an accepted API key, by the key's name and HTTP status.",
    ["key", "status"],
)
REJECTIONS = Counter("rotation_rejections", "Requests refused, by reason.", ["reason"])


def endpoint_paths(routes: Iterable[BaseRoute]) -> dict[Any, str]:
    """The path template of each plain Starlette route and mount, by its endpoint.

    FastAPI's routes (and the operations) leave themselves in the scope as
    ``route``; a plain ``Route`` (``/metrics``, ``/openapi.json``) or ``Mount``
    (the docs assets) leaves only its ``endpoint``.
    """
    paths: dict[Any, str] = {}
    for route in routes:
        if isinstance(route, Route):
            paths[route.endpoint] = route.path
        elif isinstance(route, Mount):
            paths[route.app] = route.path_format
    return paths


def route_of(scope: Scope, endpoints: Mapping[Any, str]) -> str:
    """The matched route's path template, or ``unmatched``."""
    path = getattr(scope.get("route"), "path", None)
    if isinstance(path, str):
        return path
    try:
        return endpoints.get(scope.get("endpoint"), "unmatched")
    except TypeError:  # an endpoint that cannot be hashed is none of ours
        return "unmatched"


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


class _Tally:
    """Answered requests not yet written to the metrics, and the thread that writes them.

    Writing a request to prometheus-client's memory-mapped values takes three
    locked writes, about 10 µs in multiprocess mode: a few per cent of a small
    call. So a request is only appended here (a fraction of a microsecond);
    every ``INTERVAL`` seconds, and before each scrape, the tally is written in
    aggregate: one increment per (route, status), one per histogram bucket hit.
    A scrape therefore sees the other workers' counts up to ``INTERVAL`` late.
    """

    INTERVAL = 0.2

    def __init__(self) -> None:
        self.pending: list[tuple[str, int, float, int | None, str | None]] = []
        self.swapping = threading.Lock()  # held for an append or a swap of ``pending``
        self.lock = threading.Lock()  # one flush at a time
        self.thread: threading.Thread | None = None

    def add(
        self, route: str, status: int, seconds: float, size: int | None, key: str | None = None
    ) -> None:
        with self.swapping:
            self.pending.append((route, status, seconds, size, key))
        if self.thread is None:
            self.thread = threading.Thread(target=self._run, name="metrics", daemon=True)
            self.thread.start()

    def _run(self) -> None:
        failures = ThrottledLog(logging.getLogger("service.metrics"))
        while True:
            time.sleep(self.INTERVAL)
            try:
                self.flush()
            except OSError as error:
                # At the file limit, a new label's memory-mapped file cannot be opened:
                # that tally is lost, but the thread lives on (it used to die, and the
                # worker's metrics with it, after one traceback on stderr).
                failures.log(logging.WARNING, "metrics not written: %s", error)

    def flush(self) -> None:
        with self.lock:
            with self.swapping:
                taken, self.pending = self.pending, []
            if not taken:
                return
            counts: collections.Counter[tuple[str, int]] = collections.Counter()
            durations: dict[str, list[float]] = collections.defaultdict(list)
            sizes: dict[str, list[float]] = collections.defaultdict(list)
            keys: collections.Counter[tuple[str, int]] = collections.Counter()
            for route, status, seconds, size, key in taken:
                counts[route, status] += 1
                if key is not None:
                    keys[key, status] += 1
                durations[route].append(seconds)
                if size is not None:
                    sizes[route].append(size)
            for (route, status), count in counts.items():
                requests, _, _, rejections = _children(route, status)
                requests.inc(count)
                if rejections is not None:
                    rejections.inc(count)
            for (key, status), count in keys.items():
                KEY_REQUESTS.labels(key, str(status)).inc(count)
            for route, observed in durations.items():
                observe_all(DURATION.labels(route), observed)
            for route, observed in sizes.items():
                observe_all(BATCH_SIZE.labels(route), observed)


def observe_all(histogram: Any, amounts: list[float]) -> None:
    """``histogram.observe(a)`` for every amount, as one write per bucket hit.

    prometheus-client keeps a histogram's sum and the count of each bucket (an
    observation counts in the first bucket whose upper bound it does not
    exceed) as values of its own; here each is increased once, by the total.
    """
    bounds = histogram._upper_bounds
    hits = collections.Counter(bisect.bisect_left(bounds, amount) for amount in amounts)
    histogram._sum.inc(math.fsum(amounts))
    for index, count in hits.items():
        histogram._buckets[index].inc(count)


TALLY = _Tally()


def record(scope: Scope, status: int, seconds: float, endpoints: Mapping[Any, str]) -> None:
    """Count one answered request (see the module docstring): tallied, written soon.

    ``endpoints`` is :func:`endpoint_paths` of the app's routes."""
    state = scope.get("state", {})
    if state.get(UNCOUNTED_KEY):
        return
    TALLY.add(
        route_of(scope, endpoints), status, seconds, state.get(BATCH_SIZE_KEY), state.get(KEY_NAME)
    )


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
    TALLY.flush()  # this worker's own requests, up to now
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
