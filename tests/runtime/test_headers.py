"""Every answer carries the security headers (service/runtime/headers.py), and CORS is
the API's only: through the app (TestClient) and a live server, on both HTTP stacks."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from service.api import dispatch
from service.app import create_app
from service.runtime.settings import Settings
from tests.live_server import running_server

CONVERT = "/v1/rotations/convert"
QUARTER_TURN = {"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 1.5}}
HEADERS = {
    "x-content-type-options": "nosniff",
    "referrer-policy": "no-referrer",
    "cross-origin-opener-policy": "same-origin",
    "x-frame-options": "DENY",
}
#: (method, path, keyword arguments, the status expected): one of each kind of answer.
ANSWERS: list[tuple[str, str, dict[str, Any], int]] = [
    ("POST", CONVERT, {"json": QUARTER_TURN}, 200),  # the operations' fast path
    ("POST", "/v1/rotations/convert/npy", {"content": b"not npy"}, 415),
    ("POST", CONVERT, {"json": {"rotation": {"type": "nope"}}}, 422),
    (
        "POST",
        CONVERT,
        {"content": b"x" * 2048, "headers": {"content-type": "application/json"}},
        413,
    ),
    ("GET", CONVERT, {}, 405),
    ("GET", "/nowhere", {}, 404),
    ("GET", "/page-assets/index.html", {}, 404),
    ("GET", "/page-assets/page.js", {}, 200),
    ("GET", "/docs-assets/swagger-ui.css", {}, 200),
    ("GET", "/openapi.json", {}, 200),
    ("GET", "/metrics", {}, 200),
    ("GET", "/health", {}, 200),
    ("GET", "/ready", {}, 200),
    ("GET", "/", {}, 200),
    ("GET", "/docs", {}, 200),
    ("GET", "/redoc", {}, 200),
]


def assert_hardened(answer: httpx.Response) -> None:
    for name, value in HEADERS.items():
        assert answer.headers.get_list(name) == [value], (answer.request.url, name)
    (policy,) = answer.headers.get_list("content-security-policy")
    assert "frame-ancestors 'none'" in policy, answer.request.url
    if not answer.headers["content-type"].startswith("text/html"):
        assert policy == "default-src 'none'; frame-ancestors 'none'", answer.request.url


@pytest.fixture(scope="module")
def client() -> Iterator[TestClient]:
    with TestClient(create_app(Settings(max_body_bytes=1024, cors_origins=["*"]))) as client:
        yield client


@pytest.mark.parametrize(("method", "path", "arguments", "status"), ANSWERS)
def test_every_kind_of_answer_carries_the_headers(
    client: TestClient, method: str, path: str, arguments: dict[str, Any], status: int
) -> None:
    answer = client.request(method, path, **arguments)
    assert answer.status_code == status, answer.text
    assert_hardened(answer)


def test_a_500_carries_them_on_the_fast_path_and_through_fastapi(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    async def broken(*_: Any) -> Any:
        raise RuntimeError("boom")

    monkeypatch.setattr(dispatch, "handle", broken)
    app = create_app(Settings())

    @app.get("/broken")
    async def failing() -> None:
        raise RuntimeError("boom")

    client = TestClient(app, raise_server_exceptions=False)
    for answer in (client.post(CONVERT, json=QUARTER_TURN), client.get("/broken")):
        assert answer.status_code == 500
        assert answer.headers["content-type"] == "application/problem+json"
        assert_hardened(answer)


def test_the_html_pages_keep_their_own_policy(client: TestClient) -> None:
    page = client.get("/").headers.get_list("content-security-policy")
    assert len(page) == 1 and "connect-src 'self'" in page[0]
    first, second = (client.get("/docs") for _ in range(2))
    nonces = [
        a.headers["content-security-policy"].split("'nonce-")[1][:24] for a in (first, second)
    ]
    assert nonces[0] != nonces[1], "a new nonce for each answer"
    assert f'<script nonce="{nonces[0]}">' in first.text and "<script>" not in first.text


ORIGIN = "https://elsewhere.example"


def test_cors_is_the_apis_only(client: TestClient) -> None:
    cross = {"origin": ORIGIN}
    assert (
        client.post(CONVERT, json=QUARTER_TURN, headers=cross).headers[
            "access-control-allow-origin"
        ]
        == "*"
    )
    preflight = {**cross, "access-control-request-method": "POST"}
    assert client.options(CONVERT, headers=preflight).status_code == 200
    for path in (
        "/metrics",
        "/openapi.json",
        "/docs",
        "/redoc",
        "/",
        "/health",
        "/page-assets/page.js",
    ):
        for answer in (client.get(path, headers=cross), client.options(path, headers=preflight)):
            assert "access-control-allow-origin" not in answer.headers, path
            assert_hardened(answer)


@pytest.mark.parametrize("stack", ["httptools", "h11"])
def test_a_live_server_answers_with_them(stack: str) -> None:
    settings = {"ROTATION_MAX_BODY_BYTES": "1024", "ROTATION_CORS_ORIGINS": "*"}
    with running_server(stack=stack, env=settings) as base, httpx.Client(base_url=base) as http:
        for method, path, arguments, status in ANSWERS:
            answer = http.request(method, path, **arguments)
            assert answer.status_code == status, (path, answer.text)
            assert_hardened(answer)
        metrics = http.get("/metrics", headers={"origin": ORIGIN})
        assert "access-control-allow-origin" not in metrics.headers
