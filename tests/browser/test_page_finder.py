"""The converter page's convention finder, in headless Chromium, against
``POST /v1/conventions/identify`` (issue 17).

Numbers pasted as scipy prints a quaternion (scalar last) are read every way
the service knows; the page must show the service's matches for them, with the
converter's input as the pose they describe, and "use this" must load the
match into the converter, giving the same rotation. The screenshot
docs/converter-finder.png is taken here; refresh it with::

    UPDATE_DOCS_SCREENSHOT=1 .venv/bin/python -m pytest tests/browser/test_page_finder.py
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.browser.chrome import Browser

#: A quarter turn about z as scipy's Rotation.as_quat() prints it: x, y, z, w.
PASTED = "[0.         0.         0.70710678 0.70710678]"
POSE = "#type=axis_angle&axis=0, 0, 1&angle=90&in_degrees=true"
#: The worked example of docs/endpoints.md: a robot turned 90° about z, then 30° about its
#: new y, printed its orientation with 6 digits.
ROBOT = "#type=euler&sequence=zyx&intrinsic=true&angles=90, 30, 0&in_degrees=true"
ROBOT_PRINTED = "[-0.183013  0.183013  0.683013  0.683013]"
ROBOT_XYZW = [-0.183013, 0.183013, 0.683013, 0.683013]


@pytest.fixture(scope="module", autouse=True)
def the_finder_is_served(server_url: str) -> None:
    answer = httpx.post(f"{server_url}/v1/conventions/identify", json={"numbers": [0, 0, 0]})
    if answer.status_code == 404:
        pytest.fail(
            "POST /v1/conventions/identify is not served (404): the convention finder "
            "endpoint (issue 17) must be merged for the page's finder to work",
            pytrace=False,
        )


def find(browser: Browser, numbers: str) -> None:
    browser.type_into("finder-numbers", numbers)
    browser.element("#finder-run").click()
    browser.wait(
        lambda: (
            not browser.js("return window.converterPage.finding")
            and browser.js(
                "return document.querySelectorAll('#finder-matches li').length > 0"
                " || document.getElementById('err-finder').textContent !== ''"
                " || document.getElementById('err-finder-numbers').textContent !== ''"
            )
        ),
        "the finder did not answer",
    )


def identified(server_url: str, browser: Browser) -> dict[str, Any]:
    body = json.loads(browser.js("return window.converterPage.finderSent"))
    answer = httpx.post(f"{server_url}/v1/conventions/identify", json=body, timeout=60)
    assert answer.status_code == 200, answer.text
    return dict(answer.json())


def test_the_finder_proposes_the_services_readings(
    server_url: str, browser: Browser, tmp_path: Path
) -> None:
    browser.open(ROBOT)
    pose = browser.sent()["rotation"]
    find(browser, ROBOT_PRINTED)
    assert browser.error("finder") == "" and browser.error("finder-numbers") == ""
    sent = json.loads(browser.js("return window.converterPage.finderSent"))
    assert sent == {"numbers": ROBOT_XYZW, "known": pose}
    result = identified(server_url, browser)
    assert result["matches"], result
    shown = browser.js(
        "return [...document.querySelectorAll('#finder-matches li .description')]"
        ".map((e) => e.textContent)"
    )
    assert shown == [match["description"] for match in result["matches"]]
    orders = [match["interpretation"].get("order") for match in result["matches"]]
    assert "xyzw" in orders, orders
    summary = browser.js("return document.getElementById('finder-summary').textContent")
    assert f"{result['tried']} tried" in summary
    if not result["tied"]:  # how sure: the service's margin, as the page writes numbers
        margin = browser.js(
            "return document.getElementById('finder-summary').textContent"
            ".match(/misses by (\\S+) times/)[1]"
        )
        assert float(margin) == result["margin"]
    residuals = browser.js(
        "return [...document.querySelectorAll('#finder-matches li .residual')]"
        ".map((e) => e.textContent)"
    )
    shown_residual = residuals[0].split()[1]  # "residual 2e-7 rad (tolerance ...)"
    assert float(shown_residual) == result["matches"][0]["residual"]
    browser.js("document.getElementById('finder').scrollIntoView()")
    browser.screenshot("converter-finder.png", tmp_path)


def test_use_this_loads_the_reading_into_the_converter(server_url: str, browser: Browser) -> None:
    browser.open(POSE)
    before = browser.js("return window.converterPage.answer.quaternion.wxyz")
    find(browser, PASTED)
    result = identified(server_url, browser)
    first = result["matches"][0]
    browser.change(lambda: browser.element("#finder-matches li button").click())
    assert browser.sent()["rotation"]["type"] == first["rotation"]["type"]
    after = browser.js("return window.converterPage.answer.quaternion.wxyz")
    # The match is within the finder's tolerance of the pose (8 digits were pasted).
    assert max(abs(a - b) for a, b in zip(after, before, strict=True)) <= 1e-6


def test_a_passive_matrix_keeps_the_pages_convention(server_url: str, browser: Browser) -> None:
    # The frame transformation of a pose, printed row by row with 6 decimals (as MATLAB's
    # quat2dcm would); the page, passive, takes the reading back as the numbers pasted.
    browser.open(POSE + "&convention=passive")
    before = browser.js("return window.converterPage.answer.quaternion.wxyz")
    matrix = browser.js("return window.converterPage.answer.matrix")
    pasted = "\n".join(" ".join(f"{x:.6f}" for x in row) for row in matrix)
    find(browser, pasted)
    first = identified(server_url, browser)["matches"][0]
    assert first["interpretation"]["kind"] == "matrix", first
    browser.change(lambda: browser.element("#finder-matches li button").click())
    sent = browser.sent()
    assert sent["convention"] == "passive" and sent["rotation"]["type"] == "matrix"
    rows = [[round(x, 6) for x in row] for row in matrix]
    assert sent["rotation"]["matrix"] == rows, "the numbers as pasted, read passively"
    after = browser.js("return window.converterPage.answer.quaternion.wxyz")
    assert max(abs(a - b) for a, b in zip(after, before, strict=True)) <= 1e-5
