"""The converter page against crafted links, in headless Chromium, and the pages' framing.

A link sets the page's fields, so a link is input: its command ("Copy as
curl") must run nothing but curl however it is pasted, and no fragment may
break the page. No page of the service may be framed, and the docs pages run
under their policy.
"""

from __future__ import annotations

import json
import os
import pty
import select
import shutil
import subprocess
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import quote

import httpx
import pytest

from tests.browser.chrome import Browser

#: The review's link: a sequence that ends the command's quotes, a DEL before the ";"
#: (which a terminal's line editing takes for a backspace, erasing the quote).
CRAFTED = "#type=euler&sequence=%27%7F%3B%20touch%20PWNED%3B%20%23&angles=30%2C%2020%2C%2010"
SEQUENCE = "'\x7f; touch PWNED; #"
#: A stand-in for curl that writes its arguments, each ended by a NUL, to $ARGV_FILE.
STUB = '#!/bin/sh\nprintf \'%s\\0\' "$@" > "$ARGV_FILE"\n'


def shell(name: str) -> str:
    found = shutil.which(name)
    assert found is not None, f"{name} is needed to run the page's curl command"
    return found


def copied_command(browser: Browser, fragment: str) -> str:
    browser.open(f"/{fragment}")
    browser.element("#copy-curl").click()
    command = browser.js("return document.getElementById('curl').textContent")
    browser.wait(lambda: browser.js("return document.body.dataset.copied") == command, "copied")
    return str(command)


def stub_environment(tmp_path: Path) -> tuple[dict[str, str], Path, Path]:
    """An environment whose curl is :data:`STUB`; the folder to run in; its argv file."""
    bin_dir, work = tmp_path / "bin", tmp_path / "work"
    bin_dir.mkdir()
    work.mkdir()
    stub = bin_dir / "curl"
    stub.write_text(STUB)
    stub.chmod(0o755)
    argv_file = tmp_path / "argv"
    env = {
        "PATH": f"{bin_dir}:/usr/bin:/bin",
        "ARGV_FILE": str(argv_file),
        "HOME": str(work),
        "PS1": "$ ",
        "ENV": "",
    }
    return env, work, argv_file


def recorded(argv_file: Path) -> list[str]:
    assert argv_file.is_file(), "curl was not run"
    return argv_file.read_bytes().decode().split("\0")[:-1]


def pasted(program: str, command: str, env: dict[str, str], work: Path) -> None:
    """``command`` pasted into an interactive ``program`` on a terminal without bracketed
    paste: the terminal's line discipline edits it (DEL erases a character), as the shell
    reads it."""
    main, terminal = pty.openpty()
    process = subprocess.Popen(
        [program, "-i"], stdin=terminal, stdout=terminal, stderr=terminal, cwd=work, env=env
    )
    os.close(terminal)
    try:
        os.write(main, (command + "\nexit\n").encode())
        deadline = time.monotonic() + 10
        while process.poll() is None and time.monotonic() < deadline:
            ready, _, _ = select.select([main], [], [], 0.1)
            if ready:
                try:
                    os.read(main, 4096)  # what the shell echoes: read, so it never stalls
                except OSError:
                    break
        process.wait(timeout=10)
    finally:
        if process.poll() is None:
            process.kill()
        os.close(main)


def test_a_crafted_links_command_runs_curl_alone(
    server_url: str, browser: Browser, tmp_path: Path
) -> None:
    command = copied_command(browser, CRAFTED)
    sent = browser.sent()
    assert sent["rotation"]["sequence"] == SEQUENCE
    assert all(" " <= c <= "~" or c == "\n" for c in command), repr(command)
    expected = [
        "-s",
        f"{server_url}/v1/rotations/convert",
        "-H",
        "Content-Type: application/json",
        "-d",
    ]
    env, work, argv_file = stub_environment(tmp_path)
    runs = [
        ("bash -c", lambda: subprocess.run([shell("bash"), "-c", command], cwd=work, env=env)),
        ("dash -c", lambda: subprocess.run([shell("dash"), "-c", command], cwd=work, env=env)),
        ("pasted into dash", lambda: pasted(shell("dash"), command, env, work)),
        ("pasted into bash", lambda: pasted(shell("bash"), command, env, work)),
    ]
    for how, run in runs:
        argv_file.unlink(missing_ok=True)
        run()
        assert not (work / "PWNED").exists(), f"{how}: the command ran another program"
        argv = recorded(argv_file)
        assert argv[:-1] == expected, how
        # The same JSON the page sent, written in printable ASCII.
        assert json.loads(argv[-1]) == sent, how
        assert "\\u007f" in argv[-1] and "\\u0027" in argv[-1], how


def test_the_commands_url_is_quoted(server_url: str, browser: Browser) -> None:
    command = copied_command(browser, "#type=quaternion&quaternion=1, 0, 0, 0")
    assert command.startswith(f"curl -s '{server_url}/v1/rotations/convert' -H "), command
    # An ASCII body without quotes is the very text the page sent.
    body = command.split(" -d ", 1)[1]
    assert body == f"'{browser.js('return window.converterPage.sent')}'"


@pytest.mark.parametrize(
    "fragment",
    [
        "#a%22=1",
        "#convention=bogus",
        '#"]=1&[=2&type=bogus&in_degrees=maybe&orthonormalize=yes&system=nowhere&q_order=%22%5D',
        "#out_system=%22%3E&out_degrees=&intrinsic=sideways&constructor=1&__proto__=1",
    ],
)
def test_a_crafted_fragment_leaves_a_working_page(
    server_url: str, browser: Browser, fragment: str
) -> None:
    browser.open(f"/{fragment}")
    assert browser.script_errors() == []
    assert browser.js("return document.body.dataset.state") == "ok"
    sent = browser.sent()
    # What the link could not set keeps the form's default.
    assert sent["convention"] == "active" and sent["rotation"]["type"] == "euler"
    assert sent["rotation"]["degrees"] is True and sent["output"]["degrees"] is True
    answer = httpx.post(f"{server_url}/v1/rotations/convert", json=sent, timeout=30)
    assert answer.status_code == 200, answer.text
    # ... and the page still converts what is typed.
    browser.change(lambda: browser.type_into("in-angles", "90, 0, 0"))
    assert browser.sent()["rotation"]["angles"] == [90, 0, 0]


def test_known_names_beside_unknown_ones_still_apply(browser: Browser) -> None:
    angles = quote("1, 2, 3")
    browser.open(f"/#a%22=1&convention=passive&bogus=x&type=euler&angles={angles}&intrinsic=false")
    sent = browser.sent()
    assert sent["convention"] == "passive"
    assert sent["rotation"]["angles"] == [1, 2, 3] and sent["rotation"]["intrinsic"] is False


def test_a_bad_text_from_a_link_is_shown_at_its_field(browser: Browser) -> None:
    browser.open("/#type=euler&angles=1%2C%20two%2C%203")
    assert browser.error("angles") == "“two” is not a number"
    assert browser.js("return document.body.dataset.state") == "error"


def test_the_template_is_not_an_asset(server_url: str, browser: Browser) -> None:
    browser.driver.get(f"{server_url}/page-assets/index.html")
    assert "{{" not in browser.driver.page_source
    answer = httpx.get(f"{server_url}/page-assets/index.html")
    assert answer.status_code == 404
    assert answer.headers["content-type"] == "application/problem+json"
    for asset in ("page.js", "page.css", "favicon.svg"):
        assert httpx.get(f"{server_url}/page-assets/{asset}").status_code == 200, asset
    browser.script_errors()  # the 404 itself


FRAMED = ["/", "/docs", "/redoc", "/openapi.json", "/health", "/v1/rotations/convert"]


@contextmanager
def another_origin() -> Iterator[str]:
    """A plain server on another loopback port (another origin), without any header."""

    class Plain(BaseHTTPRequestHandler):
        def do_GET(self) -> None:
            body = b"<!doctype html><title>elsewhere</title><p>elsewhere</p>"
            self.send_response(200)
            self.send_header("content-type", "text/html")
            self.send_header("content-length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *_: object) -> None:
            pass

    server = ThreadingHTTPServer(("127.0.0.1", 0), Plain)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


def test_no_answer_can_be_framed(server_url: str, browser: Browser) -> None:
    with another_origin() as elsewhere:
        browser.driver.get(f"{elsewhere}/")
        for url in [f"{elsewhere}/own", *(f"{server_url}{path}" for path in FRAMED)]:
            browser.js(
                "const frame = document.createElement('iframe'); frame.src = arguments[0];"
                "document.body.append(frame);",
                url,
            )

        def where() -> list[str] | None:
            places = []
            for frame in browser.driver.find_elements("css selector", "iframe"):
                browser.driver.switch_to.frame(frame)
                places.append(str(browser.js("return location.href")))
                browser.driver.switch_to.default_content()
            return None if "about:blank" in places else places

        places = browser.wait(where, "every frame loaded or refused")
        # The other origin's own page is framed; every answer of the service is refused.
        assert places[0] == f"{elsewhere}/own"
        assert all(place.startswith("chrome-error://") for place in places[1:]), places
        browser.script_errors()  # the refusals
        # The other origin's requests, and the error pages' icons (data: URLs), are this
        # test's own: not the page's.
        browser.record()
        own = (elsewhere, "data:")
        browser.requests[:] = [r for r in browser.requests if not r["url"].startswith(own)]


@pytest.mark.parametrize(
    ("page", "rendered"), [("/docs", ".opblock"), ("/redoc", "[data-section-id]")]
)
def test_the_docs_pages_work_under_their_policy(
    server_url: str, browser: Browser, page: str, rendered: str
) -> None:
    policy = httpx.get(f"{server_url}{page}").headers["content-security-policy"]
    assert "default-src 'none'" in policy and "frame-ancestors 'none'" in policy
    browser.driver.get(f"{server_url}{page}")
    browser.wait(
        lambda: browser.js("return document.querySelectorAll(arguments[0]).length", rendered) > 10,
        f"{page} rendered",
    )
    # The policy blocks nothing of the app's own: at most ReDoc's logo from its CDN.
    blocked = [m for m in browser.script_errors() if "Content Security Policy" in m]
    assert all("https://cdn.redoc.ly/" in message for message in blocked), blocked
    # Swagger UI's icons are data: URLs, ReDoc's search worker a blob: of this origin; and
    # ReDoc's logo is asked for, but the policy refused it (it never reached the network).
    browser.record()
    inline = ("data:", f"blob:{server_url}/")
    browser.requests[:] = [
        r
        for r in browser.requests
        if not r["url"].startswith(inline) and not any(r["url"] in m for m in blocked)
    ]
