"""What the service does as a running process: readiness, CORS, the JSON access log, shutdown.

Through the real app (create_app with explicit settings, under Starlette's
TestClient), and at the end through ``python -m service`` itself on a free
loopback port: JSON lines on stdout, the worker count, and SIGTERM letting a
request in flight finish.
"""

from __future__ import annotations

import io
import json
import logging
import signal
import threading
import time
from collections.abc import Iterator
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from service.app import create_app
from service.runtime import readiness
from service.runtime.logging_json import (
    ACCESS_LOGGER,
    BackgroundStreamHandler,
    JsonFormatter,
)
from service.runtime.observe import ObservingMiddleware
from service.runtime.settings import Settings
from tests.live_server import STACKS, free_port, kill_process_group, start_service, wait_ready

ROOT = Path(__file__).resolve().parents[2]
CONVERT = "/v1/rotations/convert"
QUARTER_TURN = {"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 1.5707963267948966}}


# --- /ready ---------------------------------------------------------------------------


def test_ready_is_503_until_startup_then_200_until_shutdown() -> None:
    app = create_app(Settings())
    before = TestClient(app).get("/ready")  # no lifespan: the app has not started
    assert before.status_code == 503
    assert before.headers["content-type"] == "application/problem+json"
    assert before.json()["status"] == 503
    with TestClient(app) as client:
        assert client.get("/ready").json() == {"status": "ready"}
        assert client.get("/health").json() == {"status": "ok"}
    assert app.state.ready is False  # shutdown has run


def test_a_wrong_self_test_answer_fails_startup(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(readiness, "_EXPECTED_WXYZ", (1.0, 0.0, 0.0, 0.0))
    app = create_app(Settings())
    with pytest.raises(readiness.SelfTestError, match="startup self-test"), TestClient(app):
        pass
    assert app.state.ready is False


def test_ready_is_in_the_spec_with_its_model() -> None:
    operation = create_app(Settings()).openapi()["paths"]["/ready"]["get"]
    ok = operation["responses"]["200"]["content"]["application/json"]["schema"]
    assert ok == {"$ref": "#/components/schemas/Ready"}
    assert "application/problem+json" in operation["responses"]["503"]["content"]


# --- CORS ----------------------------------------------------------------------------------

ORIGIN = "https://app.example"
PREFLIGHT = {
    "origin": ORIGIN,
    "access-control-request-method": "POST",
    "access-control-request-headers": "content-type",
}


def test_cors_is_off_by_default() -> None:
    client = TestClient(create_app(Settings()))
    preflight = client.options(CONVERT, headers=PREFLIGHT)
    assert preflight.status_code == 405
    answer = client.post(CONVERT, json=QUARTER_TURN, headers={"origin": ORIGIN})
    assert answer.status_code == 200
    assert not any(name.startswith("access-control-") for name in answer.headers)


def test_cors_allows_the_configured_origins_only() -> None:
    client = TestClient(create_app(Settings(cors_origins=[ORIGIN, "http://localhost:3000"])))
    preflight = client.options(CONVERT, headers=PREFLIGHT)
    assert preflight.status_code == 200
    assert preflight.headers["access-control-allow-origin"] == ORIGIN
    assert "POST" in preflight.headers["access-control-allow-methods"]
    assert "content-type" in preflight.headers["access-control-allow-headers"].lower()
    answer = client.post(CONVERT, json=QUARTER_TURN, headers={"origin": ORIGIN})
    assert answer.status_code == 200
    assert answer.headers["access-control-allow-origin"] == ORIGIN
    # A problem answer carries the header too, so a browser can read the error.
    problem = client.post(CONVERT, json={}, headers={"origin": ORIGIN})
    assert problem.status_code == 422
    assert problem.headers["access-control-allow-origin"] == ORIGIN

    stranger = {**PREFLIGHT, "origin": "https://elsewhere.example"}
    refused = client.options(CONVERT, headers=stranger)
    assert refused.status_code == 400
    assert "access-control-allow-origin" not in refused.headers
    answer = client.post(CONVERT, json=QUARTER_TURN, headers={"origin": stranger["origin"]})
    assert "access-control-allow-origin" not in answer.headers


def test_cors_star_allows_any_origin() -> None:
    client = TestClient(create_app(Settings(cors_origins=["*"])))
    answer = client.post(CONVERT, json=QUARTER_TURN, headers={"origin": "https://any.example"})
    assert answer.headers["access-control-allow-origin"] == "*"


# --- the JSON access log ---------------------------------------------------------------------


def _parsed(stream_text: str) -> list[dict[str, Any]]:
    return [json.loads(line) for line in stream_text.splitlines()]


@pytest.fixture
def access_stream() -> Iterator[io.StringIO]:
    """The access log's JSON lines, as the app writes them through the real formatter."""
    stream = io.StringIO()
    handler = logging.StreamHandler(stream)
    handler.setFormatter(JsonFormatter())
    logger = logging.getLogger(ACCESS_LOGGER)
    level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    try:
        yield stream
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)


def test_one_json_access_line_per_request(access_stream: io.StringIO) -> None:
    client = TestClient(create_app(Settings()), headers={"user-agent": "sdk-test/1"})
    body = json.dumps(QUARTER_TURN).encode()
    ok = client.post(CONVERT, content=body, headers={"content-type": "application/json"})
    bad = client.post(CONVERT, json={"rotation": {"type": "quaternion", "wxyz": [0, 0, 0, 0]}})
    missing = client.get("/nowhere")
    first, second, third = _parsed(access_stream.getvalue())
    assert first["logger"] == ACCESS_LOGGER and first["level"] == "info"
    assert first["message"] == f"POST {CONVERT} 200"
    assert {key: first[key] for key in ("method", "path", "status", "http_version")} == {
        "method": "POST",
        "path": CONVERT,
        "status": 200,
        "http_version": "1.1",
    }
    assert first["request_bytes"] == len(body)
    assert first["response_bytes"] == len(ok.content)
    assert first["duration_ms"] > 0
    assert first["user_agent"] == "sdk-test/1"
    assert first["client"] == "testclient:50000"
    assert first["time"].endswith("+00:00") and isinstance(first["pid"], int)
    assert (second["status"], second["response_bytes"]) == (422, len(bad.content))
    assert (third["path"], third["status"]) == ("/nowhere", missing.status_code)


def test_the_access_log_can_be_switched_off(access_stream: io.StringIO) -> None:
    app = create_app(Settings(access_log=False, metrics=False))
    assert not any(m.cls is ObservingMiddleware for m in app.user_middleware)
    TestClient(app).post(CONVERT, json=QUARTER_TURN)
    assert access_stream.getvalue() == ""
    app = create_app(Settings(access_log=False))  # metrics still counted
    TestClient(app).post(CONVERT, json=QUARTER_TURN)
    assert access_stream.getvalue() == ""


def test_a_failure_before_any_answer_is_logged_as_500(access_stream: io.StringIO) -> None:
    async def broken(scope: Any, receive: Any, send: Any) -> None:
        raise RuntimeError("boom")

    middleware = ObservingMiddleware(broken, access_log=True, count=True)
    client = TestClient(middleware, raise_server_exceptions=False)
    assert client.get("/anything").status_code == 500
    (line,) = _parsed(access_stream.getvalue())
    assert (line["path"], line["status"]) == ("/anything", 500)


# --- the background handler ------------------------------------------------------------------


class _GatedStream(io.StringIO):
    """A stream whose writes wait for ``gate``: a log reader that has stalled."""

    def __init__(self) -> None:
        super().__init__()
        self.gate = threading.Event()

    def write(self, text: str) -> int:
        self.gate.wait(timeout=10)
        return super().write(text)


def _record(name: str, message: str) -> logging.LogRecord:
    return logging.LogRecord(name, logging.INFO, __file__, 0, message, (), None)


def test_background_handler_keeps_order_and_writes_everything_on_close() -> None:
    stream = io.StringIO()
    handler = BackgroundStreamHandler(stream)
    handler.setFormatter(JsonFormatter())
    for i in range(200):
        handler.handle(_record(ACCESS_LOGGER, f"access {i}"))
        if i % 50 == 0:  # a lifecycle line, written at once after what is queued
            handler.handle(_record("uvicorn.error", f"event {i}"))
    handler.close()
    messages = [line["message"] for line in _parsed(stream.getvalue())]
    expected = []
    for i in range(200):
        expected.append(f"access {i}")
        if i % 50 == 0:
            expected.append(f"event {i}")
    assert messages == expected


def test_background_handler_never_blocks_the_caller_and_counts_what_it_drops() -> None:
    stream = _GatedStream()
    handler = BackgroundStreamHandler(stream, capacity=5)
    handler.setFormatter(JsonFormatter())
    handler.handle(_record(ACCESS_LOGGER, "first"))  # the writer takes it, then waits on the gate
    deadline = time.monotonic() + 5
    while handler._queued and time.monotonic() < deadline:
        time.sleep(0.01)
    started = time.perf_counter()
    for i in range(20):
        handler.handle(_record(ACCESS_LOGGER, f"line {i}"))
    assert time.perf_counter() - started < 0.5, "emit waited for the stalled stream"
    assert handler.dropped == 15
    stream.gate.set()
    handler.close()
    messages = [line["message"] for line in _parsed(stream.getvalue())]
    assert messages[0] == "first"
    assert messages[1] == "15 log records dropped: the log stream did not keep up"
    assert messages[2:] == [f"line {i}" for i in range(5)]


# --- python -m service ----------------------------------------------------------------------


@pytest.mark.parametrize("stack", sorted(STACKS))
def test_python_m_service_logs_json_runs_the_workers_and_drains_on_sigterm(stack: str) -> None:
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    process = start_service(port, workers=2, stack=stack)
    try:
        wait_ready(base, process)
        assert httpx.post(f"{base}{CONVERT}", json=QUARTER_TURN).status_code == 200

        # A request whose body is still arriving when SIGTERM comes: it must be answered.
        body = json.dumps(QUARTER_TURN).encode()
        head, tail = body[:20], body[20:]
        sigterm_sent = threading.Event()

        def slow_body() -> Iterator[bytes]:
            yield head
            time.sleep(0.5)  # the server has the request by now
            process.send_signal(signal.SIGTERM)
            sigterm_sent.set()
            time.sleep(0.5)  # the server is shutting down by now
            yield tail

        in_flight = httpx.post(
            f"{base}{CONVERT}",
            content=slow_body(),
            headers={"content-type": "application/json"},
            timeout=20,
        )
        assert sigterm_sent.is_set()
        assert in_flight.status_code == 200, in_flight.text
        assert in_flight.json()["rotation"]["quaternion"]["wxyz"][0] == pytest.approx(0.5**0.5)
        output, _ = process.communicate(timeout=20)
    finally:
        if process.poll() is None:
            kill_process_group(process)
    assert process.returncode == 0, output

    lines = [json.loads(line) for line in output.splitlines()]  # every line is JSON
    messages = [line["message"] for line in lines]
    workers = {line["pid"] for line in lines if line["message"].startswith("Started server")}
    assert len(workers) == 2, messages
    access = [line for line in lines if line["logger"] == ACCESS_LOGGER]
    self_tests = [line for line in access if line["user_agent"] == "rotation-service-self-test"]
    assert len(self_tests) == 2  # one per worker
    ours = [line for line in access if line["client"] and line["path"] == CONVERT]
    assert [line["status"] for line in ours] == [200, 200]
    assert all(line["client"].startswith("127.0.0.1:") for line in ours)
    sigterm = messages.index("Received SIGTERM, exiting.")
    assert lines.index(ours[-1]) > sigterm, "the in-flight request was answered after SIGTERM"
    assert sum(m.startswith("Finished server process") for m in messages) == 2


def test_json_timestamps_are_utc_to_the_millisecond() -> None:
    formatter = JsonFormatter()
    for created in (0.0, 1_765_580_000.9994, 1_765_580_001.0, 1_765_580_001.5, time.time()):
        record = _record("x", "m")
        record.created = created
        written = datetime.fromisoformat(json.loads(formatter.format(record))["time"])
        assert written.utcoffset() == timedelta(0)
        assert abs(written.timestamp() - created) < 0.001
