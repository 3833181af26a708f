"""The converter page at /, in headless Chromium: it shows exactly what the API answers.

Each test drives the page as a user would (typing, clicking, keys), then asks
the API the same question itself, with the body the page sent, and compares
every number shown with the answer, bit for bit. The screenshots in docs/
(converter.png, converter-error.png) are taken here; refresh them with::

    UPDATE_DOCS_SCREENSHOT=1 .venv/bin/python -m pytest tests/browser
"""

from __future__ import annotations

import json
import re
import shlex
import shutil
import subprocess
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, urlencode, urlsplit

import httpx
import pytest

from tests.browser.chrome import PHONE, WINDOW, Browser

KINDS = [
    "quaternion",
    "matrix",
    "axis_angle",
    "rotation_vector",
    "euler",
    "davenport",
    "mrp",
    "gibbs",
]
#: apply answers q v q* by its own formula; the page's axes come from the matrix.
ROUNDING = 1e-15


def convert(server_url: str, body: dict[str, Any]) -> httpx.Response:
    return httpx.post(f"{server_url}/v1/rotations/convert", json=body, timeout=30)


def numbers_of(kind: str, result: dict[str, Any]) -> list[float]:
    """The numbers of one representation of an answer, in the order the page shows them."""
    value = result[kind]
    if kind == "quaternion":
        (order,) = [key for key in value if key in ("wxyz", "xyzw")]
        return list(value[order])
    if kind == "matrix":
        return [entry for row in value for entry in row]
    if kind == "axis_angle":
        return [*value["axis"], value["angle"]]
    if kind in ("euler", "davenport"):
        return list(value["angles"])
    return list(value)


def assert_shows(browser: Browser, result: dict[str, Any]) -> None:
    """Every representation the answer holds is on the page, each number exactly."""
    for kind in KINDS:
        if kind in result:
            assert browser.shown(kind) == numbers_of(kind, result), kind


def answered(browser: Browser, server_url: str) -> dict[str, Any]:
    """The API's answer to the body the page sent last (it must be a 200)."""
    answer = convert(server_url, browser.sent())
    assert answer.status_code == 200, answer.text
    return dict(answer.json()["rotation"])


def body_axes(browser: Browser) -> list[list[float]]:
    axes = browser.js("return document.getElementById('scene').dataset.bodyAxes")
    return list(json.loads(axes))


def images_of_the_axes(server_url: str, rotation: dict[str, Any]) -> list[list[float]]:
    """Where the rotation takes the reference x, y and z axes (apply, active)."""
    answer = httpx.post(
        f"{server_url}/v1/rotations/apply",
        json={"rotation": rotation, "vectors": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
        timeout=30,
    )
    assert answer.status_code == 200, answer.text
    return list(answer.json()["vectors"])


def close(actual: list[list[float]], expected: list[list[float]]) -> bool:
    return all(
        abs(a - e) <= ROUNDING
        for row, other in zip(actual, expected, strict=True)
        for a, e in zip(row, other, strict=True)
    )


def test_the_page_is_served_by_the_app_alone(server_url: str, browser: Browser) -> None:
    page = httpx.get(f"{server_url}/")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    policy = page.headers["content-security-policy"]
    assert "default-src 'none'" in policy and "connect-src 'self'" in policy
    links = re.findall(r'(?:src|href)="([^"#]+)"', page.text)
    assert len(links) >= 5, links
    for link in links:
        assert link.startswith("/"), f"/ links outside the app: {link}"
        assert httpx.get(f"{server_url}{link}").status_code == 200, link
        if link.endswith((".js", ".css")):  # (an SVG's xmlns is a name, not an address)
            assert "://" not in httpx.get(f"{server_url}{link}").text, f"{link} names an address"
    assert "://" not in page.text
    assert "/" not in httpx.get(f"{server_url}/openapi.json").json()["paths"]
    for other in ("/docs", "/redoc"):
        assert httpx.get(f"{server_url}{other}").status_code == 200, other


def test_no_request_leaves_the_origin(server_url: str, browser: Browser) -> None:
    browser.open("/")
    requests = browser.record()
    urls = [request["url"] for request in requests]
    for path in ("/", "/page-assets/page.js", "/page-assets/page.css", "/v1/rotations/convert"):
        assert f"{server_url}{path}" in urls, (path, urls)
    browser.assert_only_origin()


def test_a_typed_rotation_shows_the_apis_answer(
    server_url: str, browser: Browser, tmp_path: Path
) -> None:
    browser.open("/")
    browser.change(lambda: browser.choose("in-type", "axis_angle"))

    def typing() -> None:
        browser.type_into("in-axis", "1, -2, 3")
        browser.type_into("in-angle", "123.5")

    browser.change(typing)
    sent = browser.sent()
    assert sent["rotation"] == {
        "type": "axis_angle",
        "axis": [1, -2, 3],
        "angle": 123.5,
        "degrees": True,
    }
    assert sent["convention"] == "active" and sorted(sent["output"]["include"]) == sorted(KINDS)
    result = answered(browser, server_url)
    assert_shows(browser, result)
    # Full precision: at least one number needs all 16 or 17 digits, and shows them.
    assert any(len(repr(n).lstrip("-0.")) >= 16 for n in numbers_of("quaternion", result))

    # "Copy as curl" is the very request the page sent, and answers what the page shows.
    command = browser.js("return document.getElementById('curl').textContent")
    posted = [r for r in browser.record() if r["url"] == f"{server_url}/v1/rotations/convert"]
    argv = shlex.split(command.replace("\\\n", " "))
    assert argv[argv.index("-d") + 1] == posted[-1]["postData"]
    curl = shutil.which("curl")
    assert curl is not None, "curl is needed to run the page's curl command"
    output = subprocess.run([curl, *argv[1:]], capture_output=True, text=True, check=True).stdout
    assert json.loads(output)["rotation"] == result
    browser.element("#copy-curl").click()
    browser.wait(lambda: browser.js("return document.body.dataset.copied") == command, "copied")
    browser.element('.card[data-output="quaternion"] .copy').click()

    # The copy is asynchronous: until it lands, the mark still holds the curl command.
    def new_copy() -> Any:
        value = browser.js("return document.body.dataset.copied")
        return value if value != command else None

    copied = browser.wait(new_copy, "copied")
    assert json.loads(copied) == numbers_of("quaternion", result)


def test_changing_a_convention_changes_the_outputs(server_url: str, browser: Browser) -> None:
    browser.open("#type=quaternion&quaternion=0.9, 0.1, -0.3, 0.2")
    active = answered(browser, server_url)
    assert_shows(browser, active)

    browser.change(lambda: browser.click_radio("convention", "passive"))
    assert browser.sent()["convention"] == "passive"
    passive = answered(browser, server_url)
    assert_shows(browser, passive)
    assert passive["matrix"] == [list(row) for row in zip(*active["matrix"], strict=True)]
    assert passive["quaternion"] == active["quaternion"]

    browser.change(lambda: browser.click_radio("out_degrees", "false"))
    radians = answered(browser, server_url)
    assert_shows(browser, radians)
    assert radians["degrees"] is False and radians["euler"]["angles"] != active["euler"]["angles"]

    browser.change(lambda: browser.click_radio("out_order", "xyzw"))
    browser.change(lambda: browser.click_radio("out_intrinsic", "false"))
    last = answered(browser, server_url)
    assert "xyzw" in last["quaternion"] and last["euler"]["intrinsic"] is False
    assert_shows(browser, last)


def test_the_body_frame_follows_the_convention(server_url: str, browser: Browser) -> None:
    # A quaternion means the same rotation in both conventions: the same body frame,
    # the images of the reference axes (the active matrix's columns).
    browser.open("#type=quaternion&quaternion=0.9, 0.1, -0.3, 0.2")
    rotation = browser.sent()["rotation"]
    images = images_of_the_axes(server_url, rotation)
    active = answered(browser, server_url)
    assert body_axes(browser) == [list(col) for col in zip(*active["matrix"], strict=True)]
    assert close(body_axes(browser), images)
    browser.change(lambda: browser.click_radio("convention", "passive"))
    passive = answered(browser, server_url)
    assert body_axes(browser) == passive["matrix"]  # the passive matrix's rows
    assert close(body_axes(browser), images)

    # A matrix read passively is the frame transformation: its rows are the body axes.
    matrix = active["matrix"]
    lines = "\n".join(", ".join(repr(x) for x in row) for row in matrix)
    browser.open("#" + urlencode({"type": "matrix", "convention": "passive", "matrix": lines}))
    sent = browser.sent()
    assert sent["convention"] == "passive" and sent["rotation"]["matrix"] == matrix
    quaternion = answered(browser, server_url)["quaternion"]
    images = images_of_the_axes(server_url, {"type": "quaternion", **quaternion})
    assert close(body_axes(browser), images)
    assert close(body_axes(browser), matrix)
    browser.change(lambda: browser.click_radio("convention", "active"))
    columns = [list(col) for col in zip(*matrix, strict=True)]
    assert close(body_axes(browser), columns)


def test_a_shared_link_reproduces_the_conversion(server_url: str, browser: Browser) -> None:
    browser.open("#type=quaternion")
    browser.change(lambda: browser.choose("in-type", "euler"))

    def setting() -> None:
        browser.type_into("in-sequence", "zxz")
        browser.click_radio("intrinsic", "false")
        browser.type_into("in-angles", "10, 80, -35")
        browser.click_radio("convention", "passive")
        browser.click_radio("out_degrees", "false")
        browser.click_radio("out_algebra", "jpl")

    browser.change(setting)
    link = browser.driver.current_url
    sent = browser.sent()
    shown = {kind: browser.shown(kind) for kind in KINDS}
    fragment = parse_qs(urlsplit(link).fragment)
    assert fragment["type"] == ["euler"] and fragment["convention"] == ["passive"]

    browser.open(link[len(server_url) :])
    assert browser.sent() == sent
    assert {kind: browser.shown(kind) for kind in KINDS} == shown
    assert browser.js("return document.getElementById('in-angles').value") == "10, 80, -35"
    assert browser.js("return document.getElementById('in-type').value") == "euler"
    assert_shows(browser, answered(browser, server_url))


def test_a_bad_value_is_shown_at_its_field(
    server_url: str, browser: Browser, tmp_path: Path
) -> None:
    browser.open("#type=quaternion&quaternion=1, 0, 0, 0")
    browser.change(lambda: browser.type_into("in-quaternion", "0, 0, 0, 0"))
    answer = convert(server_url, browser.sent())
    assert answer.status_code == 422
    (error,) = answer.json()["errors"]
    assert error["pointer"] == "/rotation/wxyz"
    assert browser.error("quaternion") == error["detail"]
    field = browser.element("#in-quaternion")
    assert field.get_attribute("aria-invalid") == "true"
    assert "err-quaternion" in field.get_attribute("aria-describedby")
    assert browser.element("#err-quaternion").get_attribute("role") == "alert"
    assert browser.js("return document.body.dataset.state") == "error"
    browser.screenshot("converter-error.png", tmp_path)

    browser.change(lambda: browser.type_into("in-quaternion", "1, 2, 3"))
    detail = convert(server_url, browser.sent()).json()["errors"][0]["detail"]
    assert browser.error("quaternion") == detail and "got 3 numbers" in detail

    before = browser.sent()
    # Pasted, not typed: typed key by key, "1, 2, " would be sent on the way.
    browser.change(lambda: browser.paste("in-quaternion", "1, 2, x, 4"))
    assert browser.error("quaternion") == "“x” is not a number"
    assert browser.sent() == before, "nothing is sent for a field that holds no numbers"

    browser.change(lambda: browser.type_into("in-quaternion", "1, 0, 0, 0"))
    assert browser.error("quaternion") == ""
    assert field.get_attribute("aria-invalid") is None
    browser.change(lambda: browser.type_into("out-sequence", "zzy"))
    (error,) = convert(server_url, browser.sent()).json()["errors"]
    assert error["pointer"] == "/output/euler/sequence"
    assert browser.error("out-sequence") == error["detail"]


def test_a_half_turn_has_no_gibbs_vector_and_the_rest_is_shown(
    server_url: str, browser: Browser
) -> None:
    browser.open("#type=axis_angle&axis=0, 0, 1&angle=180&in_degrees=true")
    gibbs = dict(browser.sent(), output={**browser.sent()["output"], "include": KINDS})
    (error,) = convert(server_url, gibbs).json()["errors"]
    assert error["pointer"] == "/output/include"
    assert browser.error("out-gibbs") == error["detail"]
    result = answered(browser, server_url)
    assert "gibbs" not in result and browser.shown("gibbs") == []
    assert_shows(browser, result)


def test_gimbal_lock_is_flagged(server_url: str, browser: Browser) -> None:
    browser.open("#type=euler&sequence=zyx&intrinsic=true&angles=10, 90, 0&in_degrees=true")
    result = answered(browser, server_url)
    assert result["euler"]["gimbal_lock"] is True
    for kind in ("euler", "davenport"):
        lock = browser.element(f'.card[data-output="{kind}"] .lock')
        assert lock.is_displayed() and lock.text == "gimbal lock", kind
    browser.change(lambda: browser.type_into("in-angles", "10, 45, 0"))
    assert not browser.element('.card[data-output="euler"] .lock').is_displayed()


def test_the_view_orbits_by_drag_and_by_keys(browser: Browser, tmp_path: Path) -> None:
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    browser.open("/")
    canvas = browser.element("#scene")

    def camera() -> list[float]:
        return list(json.loads(canvas.get_attribute("data-camera")))

    home = camera()
    colours = browser.js(
        "const c = document.getElementById('scene'); const d = c.getContext('2d')"
        ".getImageData(0, 0, c.width, c.height).data; const n = [0, 0, 0];"
        "for (let i = 0; i < d.length; i += 4) {"
        "  if (d[i] > 180 && d[i + 1] < 90 && d[i + 2] < 90) n[0]++;"
        "  if (d[i + 1] > 130 && d[i] < 90 && d[i + 2] < 90) n[1]++;"
        "  if (d[i + 2] > 180 && d[i] < 90 && d[i + 1] < 140) n[2]++; }"
        "return n;"
    )
    assert min(colours) > 50, f"the body axes are not drawn in red, green, blue: {colours}"
    ActionChains(browser.driver).move_to_element(canvas).click_and_hold().move_by_offset(
        80, 30
    ).release().perform()
    dragged = camera()
    assert dragged[0] < home[0] and dragged[1] > home[1], (home, dragged)
    canvas.send_keys(Keys.ARROW_LEFT)
    assert camera()[0] == dragged[0] - 5
    canvas.send_keys(Keys.HOME)
    assert camera() == home


def test_keyboard_and_screen_reader_use(server_url: str, browser: Browser) -> None:
    browser.open("/")
    unnamed = browser.js(
        "return [...document.querySelectorAll('input, select, textarea, button, canvas')]"
        ".filter((e) => e.offsetParent !== null)"
        ".filter((e) => !(e.labels && e.labels.length) && !e.getAttribute('aria-label')"
        "  && !(e.tagName === 'BUTTON' && e.textContent.trim())"
        "  && !e.getAttribute('aria-labelledby'))"
        ".map((e) => e.outerHTML.slice(0, 80))"
    )
    assert unnamed == [], f"controls without an accessible name: {unnamed}"
    assert browser.element("#scene").get_attribute("tabindex") == "0"
    assert "Body frame" in browser.element("#scene").get_attribute("aria-label")
    from selenium.webdriver.common.keys import Keys

    active = browser.element('input[name="convention"][value="active"]')
    browser.js("arguments[0].focus()", active)
    browser.change(lambda: active.send_keys(Keys.ARROW_RIGHT))
    assert browser.sent()["convention"] == "passive"
    assert_shows(browser, answered(browser, server_url))
    browser.js("document.getElementById('in-type').focus()")
    browser.element("#in-type").send_keys(Keys.TAB)
    focused = browser.js("return document.activeElement.id")
    assert focused == "in-sequence", focused


def test_the_page_fits_a_phone(server_url: str, browser: Browser) -> None:
    try:
        browser.viewport(*PHONE, mobile=True)
        browser.open("/")
        overflow = browser.js(
            "return [document.documentElement.scrollWidth, window.innerWidth,"
            " ...[...document.querySelectorAll('.panel, canvas, .card')]"
            ".map((e) => e.getBoundingClientRect().right)]"
        )
        width = overflow[1]
        assert width == PHONE[0]
        assert max(overflow[0], *overflow[2:]) <= width, overflow
        assert_shows(browser, answered(browser, server_url))
    finally:
        browser.viewport(*WINDOW)


def test_screenshot_of_a_conversion(browser: Browser, tmp_path: Path) -> None:
    browser.open("#type=euler&sequence=zyx&intrinsic=true&angles=30, 20, 10&in_degrees=true")
    assert browser.js("return document.body.dataset.state") == "ok"
    browser.screenshot("converter.png", tmp_path)


@pytest.mark.parametrize("kind", KINDS)
def test_switching_the_input_keeps_the_rotation(
    server_url: str, browser: Browser, kind: str
) -> None:
    start = "quaternion" if kind == "euler" else "euler"
    browser.open(f"#type={start}&sequence=zyx&intrinsic=true&angles=30, 20, 10&in_degrees=true")
    before = answered(browser, server_url)["quaternion"]["wxyz"]
    browser.change(lambda: browser.choose("in-type", kind))
    assert browser.sent()["rotation"]["type"] == kind
    after = answered(browser, server_url)["quaternion"]["wxyz"]
    assert max(abs(a - b) for a, b in zip(after, before, strict=True)) <= ROUNDING


def test_the_finder_marks_what_is_not_a_number(browser: Browser) -> None:
    # Caught before anything is sent; the finder's answers are in test_page_finder.py.
    browser.open("/")
    browser.type_into("finder-numbers", "0.1 0.2 zero")
    browser.element("#finder-run").click()
    assert browser.error("finder-numbers") == "“zero” is not a number"
    assert browser.element("#finder-numbers").get_attribute("aria-invalid") == "true"
    assert browser.js("return window.converterPage.finderSent") is None


BAD_VALUES = {
    "matrix": ({"type": "matrix", "matrix": "1, 0, 0\n0, 1, 0\n0, 0, 2"}, "/rotation/matrix"),
    "axes": ({"type": "davenport", "axes": "1, 0, 0\n1, 0, 0\n0, 0, 1"}, "/rotation/axes"),
    "sequence": ({"type": "euler", "sequence": "zzx"}, "/rotation/sequence"),
    "angles": ({"type": "euler", "angles": "1, 2"}, "/rotation/angles"),
    "axis": ({"type": "axis_angle", "axis": "0, 0, 0"}, "/rotation/axis"),
    "angle": ({"type": "axis_angle", "angle": "1e400"}, "/rotation/angle"),
    "mrp": ({"type": "mrp", "mrp": "1, 2"}, "/rotation/mrp"),
    "out-axes": ({"type": "euler", "out_axes": "1, 0, 0\n1, 0, 0\n0, 0, 1"}, "/output/davenport"),
}


@pytest.mark.parametrize("field", sorted(BAD_VALUES))
def test_each_error_is_shown_at_the_field_its_pointer_names(
    server_url: str, browser: Browser, field: str
) -> None:
    state, pointer = BAD_VALUES[field]
    browser.open("#" + urlencode(state))
    # The very bytes the page sent (1e400 is no Python float to send again).
    answer = httpx.post(
        f"{server_url}/v1/rotations/convert",
        content=browser.js("return window.converterPage.sent"),
        headers={"Content-Type": "application/json"},
        timeout=30,
    )
    assert answer.status_code == 422, answer.text
    errors = answer.json()["errors"]
    assert all(error["pointer"].startswith(pointer) for error in errors), errors
    assert browser.error(field) == " ".join(error["detail"] for error in errors)
    assert browser.error("general") == ""


def test_a_jpl_quaternion_is_the_rotation_of_the_same_four_numbers(
    server_url: str, browser: Browser
) -> None:
    # docs/conventions.md: JPL [x, y, z, w] is the Hamilton w + xi + yj + zk: one body frame.
    numbers = "0, 0, 0.7071067811865476, 0.7071067811865476"
    frames = []
    for algebra in ("jpl", "hamilton"):
        state = {
            "type": "quaternion",
            "q_order": "xyzw",
            "q_algebra": algebra,
            "quaternion": numbers,
        }
        browser.open("#" + urlencode(state))
        rotation = browser.sent()["rotation"]
        assert rotation.get("algebra", "hamilton") == algebra and "xyzw" in rotation
        assert_shows(browser, answered(browser, server_url))
        assert close(body_axes(browser), images_of_the_axes(server_url, rotation))
        frames.append(body_axes(browser))
    assert frames[0] == frames[1]
    assert close(frames[0], [[0, 1, 0], [-1, 0, 0], [0, 0, 1]])  # a quarter turn about z


def axis_labels(browser: Browser) -> list[str]:
    return list(
        json.loads(browser.js("return document.getElementById('scene').dataset.axisLabels"))
    )


def test_a_unity_quaternion_answered_in_ros_axes(server_url: str, browser: Browser) -> None:
    browser.open("#type=quaternion&quaternion=0.9, 0.1, 0.2, 0.3")
    assert axis_labels(browser) == ["x", "y", "z"]
    assert "axes" not in browser.sent()["rotation"] and "axes" not in browser.sent()["output"]
    assert browser.element("#out-system").get_attribute("disabled") is not None
    label = browser.js(
        "return document.querySelector('#in-system option[value=\"unity\"]').textContent"
    )
    assert label == "Unity — x right, y up, z forward (left-handed)"

    browser.change(lambda: browser.choose("in-system", "unity"))
    assert browser.sent()["rotation"]["axes"] == "unity"
    assert "axes" not in browser.sent()["output"], "the answer's system: the input's"
    assert axis_labels(browser) == ["x right", "y up", "z forward"]
    assert answered(browser, server_url)["axes"] == "unity"

    browser.change(lambda: browser.choose("out-system", "ros"))
    sent = browser.sent()
    assert sent["rotation"] == {"type": "quaternion", "wxyz": [0.9, 0.1, 0.2, 0.3], "axes": "unity"}
    assert sent["output"]["axes"] == "ros"
    # The API's own answer to the same question, asked by hand.
    own = convert(
        server_url,
        {"rotation": sent["rotation"], "output": {"axes": "ros", "include": KINDS}},
    ).json()["rotation"]
    result = answered(browser, server_url)
    assert result["axes"] == own["axes"] == "ros"
    assert result["quaternion"] == own["quaternion"]
    assert_shows(browser, result)
    assert axis_labels(browser) == ["x forward", "y left", "z up"]
    assert "x forward along" in browser.element("#scene").get_attribute("aria-label")
    assert browser.element("#answer-system").text.startswith("Written in ROS — x forward")
    columns = [list(column) for column in zip(*result["matrix"], strict=True)]
    assert body_axes(browser) == columns

    # The state is in the link.
    link = browser.driver.current_url
    fragment = parse_qs(urlsplit(link).fragment)
    assert fragment["system"] == ["unity"] and fragment["out_system"] == ["ros"]
    browser.open(link[len(server_url) :])
    assert browser.sent() == sent
    assert axis_labels(browser) == ["x forward", "y left", "z up"]

    # Switching the input's type keeps the rotation: it is loaded in the answer's system.
    browser.change(lambda: browser.choose("in-type", "euler"))
    assert browser.sent()["rotation"]["axes"] == "ros"
    again = answered(browser, server_url)["quaternion"]["wxyz"]
    assert max(abs(a - b) for a, b in zip(again, own["quaternion"]["wxyz"], strict=True)) <= 1e-15

    # None again: nothing is sent, and the answer's selector follows.
    browser.change(lambda: browser.choose("in-system", ""))
    assert "axes" not in browser.sent()["rotation"] and "axes" not in browser.sent()["output"]
    assert browser.js("return document.getElementById('out-system').value") == ""
    assert axis_labels(browser) == ["x", "y", "z"]


def test_a_system_spelled_in_letters_and_a_davenport_system(
    server_url: str, browser: Browser
) -> None:
    browser.open("#type=quaternion&quaternion=1, 0, 0, 0")
    assert not browser.element("#in-system-letters").is_displayed()
    browser.change(lambda: browser.choose("in-system", "letters"))
    assert browser.error("system") == "type three letters here, such as RDF"
    browser.change(lambda: browser.type_into("in-system-letters", "RDF"))
    assert browser.sent()["rotation"]["axes"] == "RDF"
    assert axis_labels(browser) == ["x right", "y down", "z forward"]
    browser.change(lambda: browser.choose("out-system", "opengl"))
    assert answered(browser, server_url)["axes"] == "opengl"
    assert axis_labels(browser) == ["x right", "y up", "z back"]
    browser.change(lambda: browser.type_into("in-system-letters", "RDX"))
    (error,) = convert(server_url, browser.sent()).json()["errors"]
    assert error["pointer"] == "/rotation/axes"
    assert browser.error("system") == error["detail"]
    assert browser.element("#in-system-letters").get_attribute("aria-invalid") == "true"

    # A Davenport rotation's axes are its turns': its system is sent as system.
    browser.open("#type=davenport&d_angles=10, 20, 30&system=ned&out_system=enu")
    rotation = browser.sent()["rotation"]
    assert rotation["system"] == "ned" and rotation["axes"] == [[0, 0, 1], [0, 1, 0], [1, 0, 0]]
    result = answered(browser, server_url)
    assert result["axes"] == "enu"
    assert_shows(browser, result)
    assert axis_labels(browser) == ["x east", "y north", "z up"]


def test_a_body_answered_in_the_worlds_axes_shows_the_422(
    server_url: str, browser: Browser
) -> None:
    browser.open("#type=quaternion&quaternion=0.9, 0.1, 0.2, 0.3&system=ros")
    browser.change(lambda: browser.choose("out-system", "ned"))
    answer = convert(server_url, browser.sent())
    assert answer.status_code == 422
    (error,) = answer.json()["errors"]
    assert error["pointer"] == "/output/axes" and "no change of basis" in error["detail"]
    assert browser.error("out-system") == error["detail"]
    assert browser.element("#out-system").get_attribute("aria-invalid") == "true"
    assert browser.js("return document.body.dataset.state") == "error"
    assert browser.error("general") == ""
    browser.change(lambda: browser.choose("out-system", "frd"))
    assert browser.error("out-system") == ""
    assert axis_labels(browser) == ["x forward", "y right", "z down"]
