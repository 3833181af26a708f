"""GET / serves the converter page from the app's own files (its behaviour in a browser
is tested in tests/browser/)."""

from __future__ import annotations

import html
import json
import re

from fastapi.testclient import TestClient

from service.api.converter_page import CONTENT_SECURITY_POLICY, page_directory
from service.app import create_app
from service.core.axes import NAMED, axis_system


def test_the_page_and_its_assets_are_served() -> None:
    client = TestClient(create_app())
    page = client.get("/")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert page.headers["content-security-policy"] == CONTENT_SECURITY_POLICY
    assert "{{" not in page.text
    types = {"page.js": "text/javascript", "page.css": "text/css", "favicon.svg": "image/svg+xml"}
    for name, media_type in types.items():
        asset = client.get(f"/page-assets/{name}")
        assert asset.status_code == 200 and asset.headers["content-type"].startswith(media_type)
        assert asset.content == (page_directory() / name).read_bytes()


def test_links_carry_the_root_path_of_a_proxy() -> None:
    page = TestClient(create_app(), root_path="/rotations").get("/")
    links = re.findall(r'(?:src|href)="(/[^"]*)"', page.text)
    assert links and all(link.startswith("/rotations/") for link in links), links
    assert '<meta name="api-root" content="/rotations">' in page.text


def test_the_page_is_no_operation_of_the_spec() -> None:
    spec = create_app().openapi()
    assert "/" not in spec["paths"] and not any(p.startswith("/page-assets") for p in spec["paths"])


def test_both_system_selectors_offer_every_named_system() -> None:
    page = TestClient(create_app()).get("/").text
    for select in ("in-system", "out-system"):
        block = re.search(rf'<select id="{select}".*?</select>', page, re.S)
        assert block, select
        options = re.findall(
            r'<option value="([^"]*)"(?: data-letters="([A-Z]{3})")?[^>]*>', block[0]
        )
        named = {value: letters for value, letters in options if letters}
        assert named == {name: axis_system(name).letters for name in NAMED}, select
        assert [value for value, letters in options if not letters] == ["", "letters"], select
    assert "Unity — x right, y up, z forward (left-handed)</option>" in page
    assert "NED — x north, y east, z down (right-handed)</option>" in page


def test_the_page_knows_each_letters_word_and_direction() -> None:
    page = TestClient(create_app()).get("/").text
    (raw,) = re.findall(r'<fieldset id="systems" data-letters="([^"]*)"', page)
    letters = json.loads(html.unescape(raw))
    assert sorted(letters) == sorted("FBLRUDEWNS")
    for name in NAMED:
        system = axis_system(name)
        assert [letters[letter][0] for letter in system.letters] == list(system.words)
        assert [tuple(letters[letter][1]) for letter in system.letters] == list(system.rows)
