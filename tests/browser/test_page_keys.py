"""The converter page on a keyed service, in headless Chromium: it asks for the key on a
401, sends it as a header, keeps it in the tab only (sessionStorage, never the address)."""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest

from service.runtime.api_keys import entry
from tests.browser.chrome import Browser
from tests.live_server import running_server

KEY = "rk_page-key-for-tests-0123456789abcdefghijklmnopqr"
CONVERT = "/v1/rotations/convert"
DIALOG_OPEN = "const d = document.getElementById('key-dialog'); return !!d && d.open"


@pytest.fixture(scope="module")
def server_url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    keys = tmp_path_factory.mktemp("keys") / "keys"
    keys.write_text(entry("page-user", KEY) + "\n")
    with running_server(env={"ROTATION_API_KEYS_FILE": str(keys)}) as base:
        yield base


def load(browser: Browser, clear: bool) -> None:
    browser.driver.get("about:blank")
    browser.driver.get(f"{browser.origin}/")
    if clear:
        browser.js("sessionStorage.clear()")
        browser.driver.get(f"{browser.origin}/")


def enter(browser: Browser, key: str) -> None:
    field = browser.element("#key-input")
    field.send_keys(key)
    browser.element("#key-use").click()


def detail(browser: Browser) -> str:
    return str(browser.js("return document.getElementById('key-detail').textContent"))


def test_the_page_asks_for_the_key_and_sends_it_as_a_header(browser: Browser) -> None:
    load(browser, clear=True)
    browser.wait(lambda: browser.js(DIALOG_OPEN), "the key dialog did not open")
    assert "needs an API key" in detail(browser)

    enter(browser, "rk_wrong")
    browser.wait(lambda: "not one in force" in detail(browser), "the wrong key was not refused")
    assert browser.js(DIALOG_OPEN)
    assert browser.js("return sessionStorage.getItem('rotation-api-key')") is None

    enter(browser, KEY)
    browser.wait_settled(0)
    assert not browser.js(DIALOG_OPEN)
    # What it shows is what the API answers to the same body, with the key.
    answer = httpx.post(
        f"{browser.origin}{CONVERT}", json=browser.sent(), headers={"x-api-key": KEY}
    ).json()["rotation"]
    assert browser.shown("quaternion") == answer["quaternion"]["wxyz"]
    assert browser.error("general") == ""

    # Kept in the tab, never in the address; sent as Authorization: Bearer.
    assert browser.js("return sessionStorage.getItem('rotation-api-key')") == KEY
    assert KEY not in browser.js("return location.href")
    requests = browser.record()
    assert all(KEY not in request["url"] for request in requests)
    converts = [r for r in requests if r["url"].endswith(CONVERT) and r["method"] == "POST"]
    headers = {name.lower(): value for name, value in converts[-1]["headers"].items()}
    assert headers["authorization"] == f"Bearer {KEY}"

    # A reload in the same tab needs no asking.
    load(browser, clear=False)
    browser.wait_settled(0)
    assert not browser.js(DIALOG_OPEN)
    assert browser.shown("quaternion") == answer["quaternion"]["wxyz"]


def test_cancel_shows_the_services_refusal_and_stops_asking(browser: Browser) -> None:
    load(browser, clear=True)
    browser.wait(lambda: browser.js(DIALOG_OPEN), "the key dialog did not open")
    browser.element("#key-cancel").click()
    browser.wait_settled(0)
    assert not browser.js(DIALOG_OPEN)
    assert "needs an API key" in browser.error("general")
    # The next conversion is refused at once, without a dialog.
    browser.change(lambda: browser.type_into("in-angles", "45, 0, 0"))
    assert not browser.js(DIALOG_OPEN)
    assert "needs an API key" in browser.error("general")


def test_the_page_its_assets_and_the_docs_need_no_key(browser: Browser) -> None:
    for path in ("/", "/page-assets/keys.js", "/page-assets/page.js", "/docs"):
        assert httpx.get(f"{browser.origin}{path}").status_code == 200
