"""Debian's Chromium, driven by its chromedriver through Selenium, offline.

Both come from Debian's packages (``chromium``, ``chromium-driver``), installed
by :func:`tests.clients.tooling.debian_program` where they are missing and the
tests run as root; Selenium (the test extra) is told where they are, so it
downloads nothing. Every host name but 127.0.0.1 fails to resolve
(``--host-resolver-rules``), and the driver's performance log records every
request the page makes, so that a test can show that none left the origin.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from tests.clients import tooling
from tests.docs.test_docs_ui import png_size

DOCS = tooling.ROOT / "docs"
#: The size of the screenshots in docs/ (a laptop's window).
WINDOW = (1280, 1100)
PHONE = (390, 844)
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--hide-scrollbars",
    "--force-device-scale-factor=1",
    # Offline: every host name but the loopback address fails to resolve.
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
]
TIMEOUT = 20.0


class Browser:
    """A Chromium window on the service at ``origin``, with every request it made."""

    def __init__(self, driver: Any, origin: str) -> None:
        self.driver = driver
        self.origin = origin
        self.requests: list[dict[str, Any]] = []

    # --- what the page asked for --------------------------------------------------------
    def record(self) -> list[dict[str, Any]]:
        """Every request the page made so far (URL, method, body), oldest first."""
        for entry in self.driver.get_log("performance"):
            message = json.loads(entry["message"])["message"]
            if message["method"] == "Network.requestWillBeSent":
                self.requests.append(message["params"]["request"])
        return self.requests

    def assert_only_origin(self) -> None:
        requests = self.record()
        outside = [r["url"] for r in requests if not r["url"].startswith(f"{self.origin}/")]
        assert outside == [], f"requests left the origin {self.origin}: {outside}"

    def script_errors(self) -> list[str]:
        """The page's JavaScript errors since the last call (an answer's HTTP status, which
        Chromium logs too, is none)."""
        entries = self.driver.get_log("browser")
        return [
            entry["message"]
            for entry in entries
            if entry["level"] == "SEVERE" and entry.get("source") != "network"
        ]

    # --- driving it ---------------------------------------------------------------------
    def viewport(self, width: int, height: int, mobile: bool = False) -> None:
        """The page's viewport, exactly (a phone's, with ``mobile``)."""
        metrics = {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": mobile}
        self.driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", metrics)

    def js(self, script: str, *arguments: Any) -> Any:
        return self.driver.execute_script(script, *arguments)

    def open(self, path_and_fragment: str = "/") -> None:
        self.driver.get("about:blank")
        self.driver.get(f"{self.origin}{path_and_fragment}")
        self.wait_settled(0)

    def settled(self) -> int:
        return int(self.js("return window.converterPage ? window.converterPage.settled : -1"))

    def wait_settled(self, after: int) -> None:
        """Until the page finished a conversion past the ``after``-th, with none due."""
        self.wait(
            lambda: self.js(
                "const p = window.converterPage; return !!p && !p.busy && p.settled > arguments[0]",
                after,
            ),
            "the page did not finish converting",
        )

    def wait(self, condition: Callable[[], Any], what: str, timeout: float = TIMEOUT) -> Any:
        deadline = time.monotonic() + timeout
        while True:
            value = condition()
            if value:
                return value
            if time.monotonic() > deadline:
                raise AssertionError(f"{what} within {timeout} s")
            time.sleep(0.05)

    def change(self, action: Callable[[], None]) -> None:
        """Do ``action`` (typing, a click) and wait for the conversion it causes."""
        before = self.settled()
        action()
        self.wait_settled(before)

    def element(self, css: str) -> Any:
        from selenium.webdriver.common.by import By

        return self.driver.find_element(By.CSS_SELECTOR, css)

    def type_into(self, element_id: str, text: str) -> None:
        """Select the field's text and type ``text`` over it, key by key."""
        from selenium.webdriver.common.keys import Keys

        field = self.element(f"#{element_id}")
        field.click()
        field.send_keys(Keys.CONTROL, "a")
        field.send_keys(Keys.DELETE)
        field.send_keys(text)

    def paste(self, element_id: str, text: str) -> None:
        """Put ``text`` into the field at once, as a paste does (one input event)."""
        self.js(
            "const e = document.getElementById(arguments[0]); e.focus(); e.value = arguments[1];"
            "const how = {bubbles: true, inputType: 'insertFromPaste'};"
            "e.dispatchEvent(new InputEvent('input', how));",
            element_id,
            text,
        )

    def choose(self, select_id: str, value: str) -> None:
        from selenium.webdriver.support.select import Select

        Select(self.element(f"#{select_id}")).select_by_value(value)

    def click_radio(self, name: str, value: str) -> None:
        self.element(f'input[name="{name}"][value="{value}"]').click()

    def shown(self, kind: str) -> list[float]:
        """The numbers an output card shows, read from the page's text."""
        texts = self.js(
            "return [...document.querySelectorAll(`.card[data-output='${arguments[0]}'] .num`)]"
            ".map((e) => e.textContent)",
            kind,
        )
        return [float(text) for text in texts]

    def error(self, field: str) -> str:
        script = "return document.getElementById(arguments[0]).textContent"
        return str(self.js(script, f"err-{field}"))

    def sent(self) -> dict[str, Any]:
        """The body of the last conversion request the page sent, as JSON."""
        return json.loads(self.js("return window.converterPage.sent"))

    def screenshot(self, name: str, tmp_path: Path) -> Path:
        """Save a screenshot in ``tmp_path``; copy it to docs/ with UPDATE_DOCS_SCREENSHOT=1.

        Either way docs/<name> must then exist, a PNG of the window's size."""
        shot = tmp_path / name
        self.driver.save_screenshot(str(shot))
        data = shot.read_bytes()
        # A blank page compresses to a few kilobytes; the rendered one is far larger.
        assert len(data) > 40_000, f"the screenshot is {len(data)} bytes: nothing rendered?"
        size = png_size(data)
        if os.environ.get("UPDATE_DOCS_SCREENSHOT") == "1":
            shutil.copyfile(shot, DOCS / name)
        kept = DOCS / name
        assert kept.is_file(), f"{kept} is missing: run with UPDATE_DOCS_SCREENSHOT=1"
        assert png_size(kept.read_bytes()) == size, f"{kept} is stale"
        return shot


def chromedriver() -> Path:
    return tooling.debian_program("chromedriver", "chromium-driver")


@contextmanager
def chromium(origin: str, window: tuple[int, int] = WINDOW) -> Iterator[Browser]:
    """A headless Chromium with a fresh profile, driven by Debian's chromedriver."""
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.fail("selenium is missing: run .venv/bin/pip install -e '.[test]'", pytrace=False)
    try:
        binary, driver_path = tooling.chromium(), chromedriver()
    except pytest.skip.Exception as missing:
        # Never skipped: the page's tests say what to install, and fail.
        pytest.fail(f"{missing.msg} (the converter page's tests need it)", pytrace=False)
    with tempfile.TemporaryDirectory(prefix="converter-profile-") as profile:
        options = webdriver.ChromeOptions()
        options.binary_location = str(binary)
        for flag in [*FLAGS, f"--user-data-dir={profile}"]:
            options.add_argument(flag)
        options.set_capability("goog:loggingPrefs", {"performance": "ALL", "browser": "ALL"})
        # Both paths given: Selenium Manager is never asked for a driver or a browser.
        service = Service(executable_path=str(driver_path))
        driver = webdriver.Chrome(service=service, options=options)
        try:
            browser = Browser(driver, origin)
            browser.viewport(*window)
            driver.get_log("performance")  # the start-up tab's own (chrome://) pages: not ours
            yield browser
        finally:
            driver.quit()
