"""Swagger UI (/docs) and ReDoc (/redoc) render offline, in headless Chromium.

Chromium runs with no host but loopback resolvable, so a page that needed a
CDN (FastAPI's default pages load Swagger UI, ReDoc and fonts from one)
would render nothing. The rendered DOM must show every operation of the
spec. The screenshot linked from the README, docs/swagger-ui.png, is taken
by the same test; refresh it with::

    UPDATE_DOCS_SCREENSHOT=1 .venv/bin/python -m pytest tests/docs/test_docs_ui.py
"""

from __future__ import annotations

import json
import os
import re
import shutil
import struct
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.clients import tooling
from tests.live_server import running_server

SCREENSHOT = tooling.ROOT / "docs" / "swagger-ui.png"
WINDOW = (1280, 1300)
CHROMIUM_TIMEOUT = 120
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
    "--hide-scrollbars",
    # Offline: every host name but the loopback address fails to resolve.
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
    # Let the page's scripts fetch the spec and render before the DOM is read.
    "--virtual-time-budget=20000",
]


@pytest.fixture(scope="module")
def server_url() -> Iterator[str]:
    with running_server() as base:
        yield base


@pytest.fixture(scope="module")
def operations() -> list[dict[str, Any]]:
    spec = json.loads((tooling.ROOT / "openapi" / "openapi.json").read_text(encoding="utf-8"))
    return [
        {"path": path, "method": method, **operation}
        for path, methods in spec["paths"].items()
        for method, operation in methods.items()
    ]


def chromium(tmp_path: Path, *arguments: str) -> str:
    profile = tmp_path / f"profile-{len(list(tmp_path.iterdir()))}"  # a new, empty one each run
    profile.mkdir()
    result = tooling.run(
        [tooling.chromium(), *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *arguments],
        timeout=CHROMIUM_TIMEOUT,
        cwd=tmp_path,
    )
    return result.stdout


@pytest.mark.parametrize("page", ["/docs", "/redoc"])
def test_page_loads_only_assets_the_app_serves(server_url: str, page: str) -> None:
    html = httpx.get(f"{server_url}{page}").text
    links = re.findall(r'(?:src|href|spec-url)="([^"]+)"', html)
    links += re.findall(r"url: '([^']+)'", html)  # Swagger UI's spec URL
    assert links, html
    for link in links:
        assert link.startswith("/"), f"{page} links outside the app: {link}"
        answer = httpx.get(f"{server_url}{link}")
        assert answer.status_code == 200, (link, answer.status_code)
    assert "://" not in html, f"{page} names an outside address"


def test_swagger_ui_renders_every_operation(
    server_url: str, operations: list[dict[str, Any]], tmp_path: Path
) -> None:
    dom = chromium(tmp_path, "--dump-dom", f"{server_url}/docs")
    assert "swagger-ui" in dom, dom[:2000]
    for operation in operations:
        tag = operation["tags"][0]
        assert f'id="operations-{tag}-{operation["operationId"]}"' in dom, operation["operationId"]
        assert f'data-path="{operation["path"]}"' in dom, operation["path"]
        assert operation["summary"] in dom, operation["summary"]


def test_redoc_renders_every_operation(
    server_url: str, operations: list[dict[str, Any]], tmp_path: Path
) -> None:
    dom = chromium(tmp_path, "--dump-dom", f"{server_url}/redoc")
    for operation in operations:
        assert f'operation/{operation["operationId"]}"' in dom, operation["operationId"]
        assert operation["summary"] in dom, operation["summary"]


def png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", "not a PNG"
    width, height = struct.unpack(">II", data[16:24])
    return width, height


def test_swagger_ui_screenshot(server_url: str, tmp_path: Path) -> None:
    shot = tmp_path / "swagger-ui.png"
    width, height = WINDOW
    chromium(
        tmp_path, f"--window-size={width},{height}", f"--screenshot={shot}", f"{server_url}/docs"
    )
    data = shot.read_bytes()
    assert png_size(data) == WINDOW
    # A blank page compresses to a few kilobytes; the rendered one is far larger.
    assert len(data) > 50_000, f"the screenshot is {len(data)} bytes: nothing rendered?"
    if os.environ.get("UPDATE_DOCS_SCREENSHOT") == "1":
        SCREENSHOT.parent.mkdir(exist_ok=True)
        shutil.copyfile(shot, SCREENSHOT)
    assert png_size(SCREENSHOT.read_bytes()) == WINDOW, f"{SCREENSHOT} is missing or stale"
