"""GET /metrics counts what it says: in one process, and summed over two live workers."""

from __future__ import annotations

import json
import socket
import time
from typing import Any

import httpx
from fastapi.testclient import TestClient
from prometheus_client.parser import text_string_to_metric_families

from service.app import create_app
from service.runtime.settings import Settings
from tests.live_server import (
    free_port,
    kill_process_group,
    running_server,
    start_service,
    wait_ready,
)

CONVERT = "/v1/rotations/convert"
QUARTER_TURN = {"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 1.5}}
BATCH = {"rotation": {"type": "rotation_vector", "vector": [[0, 0, 1], [1, 0, 0], [0, 1, 0]]}}


def samples(text: str) -> dict[tuple[str, tuple[tuple[str, str], ...]], float]:
    """Every sample of a Prometheus text exposition, by name and sorted labels."""
    found = {}
    for family in text_string_to_metric_families(text):
        for sample in family.samples:
            found[(sample.name, tuple(sorted(sample.labels.items())))] = sample.value
    return found


def value(found: dict[Any, float], name: str, **labels: str) -> float:
    return found.get((name, tuple(sorted(labels.items()))), 0.0)


def test_metrics_count_requests_statuses_rejections_and_batches() -> None:
    client = TestClient(create_app(Settings()))
    before = samples(client.get("/metrics").text)
    assert client.post(CONVERT, json=QUARTER_TURN).status_code == 200
    assert client.post(CONVERT, json=BATCH).status_code == 200
    assert client.post(CONVERT, json={"rotation": {"type": "quaternion"}}).status_code == 422
    assert (
        client.post(CONVERT, content=b"x", headers={"content-type": "text/plain"}).status_code
        == 415
    )
    assert client.get("/no/such/path").status_code == 404
    response = client.get("/metrics")
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/plain")
    after = samples(response.text)

    def grew(name: str, **labels: str) -> float:
        return value(after, name, **labels) - value(before, name, **labels)

    assert grew("rotation_requests_total", route=CONVERT, status="200") == 2
    assert grew("rotation_requests_total", route=CONVERT, status="422") == 1
    assert grew("rotation_requests_total", route=CONVERT, status="415") == 1
    assert grew("rotation_requests_total", route="unmatched", status="404") == 1
    assert grew("rotation_rejections_total", reason="invalid") == 1
    assert grew("rotation_rejections_total", reason="media_type") == 1
    assert grew("rotation_request_duration_seconds_count", route=CONVERT) == 4
    # The batch of three counts once in the batch-size histogram; singles do not.
    assert grew("rotation_batch_size_count", route=CONVERT) == 1
    assert grew("rotation_batch_size_sum", route=CONVERT) == 3
    assert grew("rotation_batch_size_bucket", route=CONVERT, le="1.0") == 0
    assert grew("rotation_batch_size_bucket", route=CONVERT, le="10.0") == 1
    assert value(after, "rotation_request_bodies_in_flight") == 0


def test_metrics_can_be_switched_off() -> None:
    client = TestClient(create_app(Settings(metrics=False)))
    assert client.get("/metrics").status_code == 404


def _scrape(base: str) -> dict[Any, float]:
    # A connection of its own each time: with one SO_REUSEPORT socket per worker,
    # successive scrapes land on either worker.
    with httpx.Client(base_url=base, timeout=10) as client:
        return samples(client.get("/metrics").text)


def test_every_route_is_labelled_by_its_template_and_unknown_paths_by_one_label() -> None:
    client = TestClient(create_app(Settings()))
    with client:  # the lifespan's self-test runs, and is not counted
        page = client.get("/docs").text
        asset = next(link for link in page.split('"') if link.startswith("/docs-assets/"))
        before = samples(client.get("/metrics").text)  # counted once it is answered
        for path in ("/health", "/openapi.json", asset, "/no/such/path", "/docs"):
            client.get(path)
        after = samples(client.get("/metrics").text)

    def requests(found: dict[Any, float]) -> dict[tuple[str, str], float]:
        return {
            (dict(labels)["route"], dict(labels)["status"]): count
            for (name, labels), count in found.items()
            if name == "rotation_requests_total"
        }

    counted, earlier = requests(after), requests(before)
    grown = {key: count - earlier.get(key, 0) for key, count in counted.items()}
    assert {key: count for key, count in grown.items() if count} == {
        ("/docs", "200"): 1,
        ("/health", "200"): 1,
        ("/openapi.json", "200"): 1,
        ("/docs-assets/{path}", "200"): 1,
        ("unmatched", "404"): 1,
        ("/metrics", "200"): 1,
    }


def test_two_workers_sum_their_counts_whichever_answers_the_scrape() -> None:
    port = free_port()
    process = start_service(port, workers=2)
    base = f"http://127.0.0.1:{port}"
    try:
        wait_ready(base, process)
        time.sleep(1.0)  # both workers up, each past its startup self-test
        start = _scrape(base)
        # The self-tests (one per worker, in process) are not client requests: not counted.
        assert value(start, "rotation_requests_total", route=CONVERT, status="200") == 0
        sent = 40
        for _ in range(sent):  # a new connection each: both workers serve some
            with httpx.Client(base_url=base, timeout=10) as client:
                assert client.post(CONVERT, json=QUARTER_TURN).status_code == 200
        # A client that declares 100 bytes, sends 10 and hangs up: 499, not 500.
        with socket.create_connection(("127.0.0.1", port)) as raw:
            raw.sendall(
                b"POST /v1/rotations/convert HTTP/1.1\r\nHost: test\r\n"
                b"Content-Type: application/json\r\nContent-Length: 100\r\n\r\n0123456789"
            )
            time.sleep(0.2)
        time.sleep(0.5)
        for _ in range(6):
            found = _scrape(base)
            grown = value(found, "rotation_requests_total", route=CONVERT, status="200") - value(
                start, "rotation_requests_total", route=CONVERT, status="200"
            )
            assert grown == sent
            assert value(found, "rotation_requests_total", route=CONVERT, status="499") == 1
            assert value(found, "rotation_requests_total", route=CONVERT, status="500") == 0
            assert value(found, "rotation_rejections_total", reason="client_closed") == 1
            assert value(found, "rotation_request_bodies_in_flight") == 0
    finally:
        kill_process_group(process)


def test_a_body_still_arriving_is_in_flight_until_its_last_piece() -> None:
    with running_server() as base:
        port = int(base.rsplit(":", 1)[1])
        body = json.dumps(QUARTER_TURN).encode()
        with socket.create_connection(("127.0.0.1", port)) as raw:
            raw.sendall(
                b"POST /v1/rotations/convert HTTP/1.1\r\nHost: test\r\n"
                b"Content-Type: application/json\r\nContent-Length: %d\r\n\r\n"
                % len(body)
                + body[:10]
            )
            time.sleep(0.3)
            assert value(_scrape(base), "rotation_request_bodies_in_flight") == 1
            raw.sendall(body[10:])
            assert raw.recv(65536).startswith(b"HTTP/1.1 200")
        assert value(_scrape(base), "rotation_request_bodies_in_flight") == 0


def test_a_tally_writes_histograms_as_observing_each_amount_would() -> None:
    """The aggregate write (prometheus-client's bucket values, increased by their hit
    counts) gives the same exposition as one observe() per amount."""
    from prometheus_client import CollectorRegistry, Histogram, generate_latest

    from service.runtime.metrics import observe_all

    amounts = [0.0, 0.0004, 0.0005, 0.0007, 0.003, 0.5, 1.0, 29.0, 31.0, 1e9]
    registry = CollectorRegistry()
    buckets = (0.0005, 0.001, 0.01, 1, 30)
    one = Histogram("one", "each", ["route"], buckets=buckets, registry=registry)
    batched = Histogram("batched", "all", ["route"], buckets=buckets, registry=registry)
    for amount in amounts:
        one.labels("r").observe(amount)
    observe_all(batched.labels("r"), amounts)
    exposed = samples(generate_latest(registry).decode())
    for (name, labels), number in exposed.items():
        if name.startswith("one_") and not name.endswith("_created"):
            twin = ("batched_" + name.removeprefix("one_"), labels)
            assert exposed[twin] == number, (name, labels)
