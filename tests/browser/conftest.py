"""One live server and one headless Chromium per test module; after every test, no
request the page made may have left the server's origin, and its script raised no error."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.browser.chrome import Browser, chromium
from tests.live_server import running_server


@pytest.fixture(scope="module")
def server_url() -> Iterator[str]:
    with running_server() as base:
        yield base


@pytest.fixture(scope="module")
def browser(server_url: str) -> Iterator[Browser]:
    with chromium(server_url) as window:
        yield window


@pytest.fixture(autouse=True)
def only_the_origin(browser: Browser) -> Iterator[None]:
    yield
    browser.assert_only_origin()
    assert browser.script_errors() == [], "the page's script failed"
