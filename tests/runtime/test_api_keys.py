"""API keys in one process: the file's format, its reading again, and every refusal's answer.

The live server's keys rotated while serving are in test_api_keys_live.py; the
converter page's prompt in tests/browser/test_page_keys.py.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from service.app import create_app
from service.keys import main as keys_main
from service.runtime.api_keys import (
    MAX_KEY_LENGTH,
    KeyFileError,
    KeyRing,
    digest,
    entry,
    new_key,
    parse,
)
from service.runtime.settings import Settings
from tests.runtime.test_metrics import samples, value

CONVERT = "/v1/rotations/convert"
BODY = {"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 1.5}}
ALICE = "rk_alice-key-for-tests-0123456789abcdefghijklmnopq"
BOB = "rk_bob-key-for-tests-0123456789abcdefghijklmnopqrst"
REALM = 'Bearer realm="rotation-service"'


def write_keys(path: Path, text: str) -> None:
    """As the docs say to: a new file beside the old, renamed over it."""
    fresh = path.with_suffix(".new")
    fresh.write_text(text, encoding="utf-8")
    os.replace(fresh, path)


@pytest.fixture
def keys_file(tmp_path: Path) -> Path:
    path = tmp_path / "keys"
    write_keys(path, f"# the test's keys\n{entry('alice', ALICE)}  # alice's\n\n")
    return path


@pytest.fixture
def client(keys_file: Path) -> Iterator[TestClient]:
    with TestClient(create_app(Settings(api_keys_file=keys_file))) as test_client:
        yield test_client


def assert_refused(response: object, error: str | None, says: str) -> None:
    assert response.status_code == 401  # type: ignore[attr-defined]
    headers = response.headers  # type: ignore[attr-defined]
    assert headers["content-type"] == "application/problem+json"
    challenge = REALM if error is None else f'{REALM}, error="{error}"'
    assert headers["www-authenticate"] == challenge
    problem = response.json()  # type: ignore[attr-defined]
    assert problem["status"] == 401 and problem["title"] == "Unauthorized"
    assert problem["type"] == "about:blank"
    assert says in problem["detail"], problem["detail"]


# --- the file --------------------------------------------------------------------------


def test_an_entry_holds_the_keys_sha256_never_the_key() -> None:
    key = new_key()
    line = entry("ci", key)
    assert key not in line
    assert line == f"ci:{digest(key.encode()).hex()}"
    assert parse(line) == {digest(key.encode()): "ci"}
    assert key.startswith("rk_") and len(key) == 46  # 256 random bits, URL-safe base64


def test_the_command_prints_a_key_once_and_its_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert keys_main(["new", "ci-pipeline"]) == 0
    lines = capsys.readouterr().out.splitlines()
    key, line = lines[1], lines[3]
    assert line == entry("ci-pipeline", key)
    assert parse(line)[digest(key.encode())] == "ci-pipeline"


def test_the_check_command_reads_a_file_as_the_service(
    keys_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert keys_main(["check", str(keys_file)]) == 0
    assert capsys.readouterr().out.strip() == "1 keys: alice"
    broken = tmp_path / "broken"
    broken.write_text("alice\n")
    assert keys_main(["check", str(broken)]) == 1
    assert "line 1" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("text", "says"),
    [
        ("alice\n", "line 1: expected name:sha256-hex"),
        ("alice:abc\n", "line 1: expected"),
        (f"bad name:{'0' * 64}\n", "line 1: expected"),
        (f"{'n' * 65}:{'0' * 64}\n", "line 1: expected"),
        (f"a:{'0' * 64}\n\n# b\na:{'1' * 64}\n", "line 4: the name 'a' is also on line 1"),
        (f"a:{'0' * 64}\nb:{'0' * 64}\n", "line 2: the same key as 'a'"),
    ],
)
def test_a_wrong_line_is_an_error_naming_it(text: str, says: str) -> None:
    with pytest.raises(KeyFileError, match=says):
        parse(text)


def test_the_service_does_not_start_on_a_broken_file(tmp_path: Path) -> None:
    broken = tmp_path / "keys"
    broken.write_text("not a key line\n")
    with pytest.raises(KeyFileError, match="line 1"):
        create_app(Settings(api_keys_file=broken))
    with pytest.raises(KeyFileError, match="No such file"):
        create_app(Settings(api_keys_file=tmp_path / "missing"))


def test_the_file_is_read_again_at_most_once_a_second_and_a_broken_one_kept_out(
    keys_file: Path, caplog: pytest.LogCaptureFixture
) -> None:
    now = [0.0]
    ring = KeyRing(keys_file, clock=lambda: now[0])
    assert ring.current().name_of(ALICE.encode()) == "alice"
    write_keys(keys_file, entry("bob", BOB) + "\n")
    assert ring.current().name_of(BOB.encode()) is None  # within the second: not looked at
    now[0] = 1.0
    assert ring.current().name_of(BOB.encode()) == "bob"
    assert ring.current().name_of(ALICE.encode()) is None
    write_keys(keys_file, "bob:not-hex\n")
    now[0] = 2.0
    with caplog.at_level(logging.ERROR, logger="service.keys"):
        assert ring.current().name_of(BOB.encode()) == "bob"  # the last good set
        now[0] = 3.0
        assert ring.current().name_of(BOB.encode()) == "bob"
    errors = [record.getMessage() for record in caplog.records if record.levelno == logging.ERROR]
    assert len(errors) == 1, errors  # once per version of the file, not once a second
    assert "line 1" in errors[0] and "the 1 keys read before stay in force" in errors[0]
    keys_file.unlink()
    now[0] = 4.0
    assert ring.current().name_of(BOB.encode()) == "bob"
    write_keys(keys_file, entry("alice", ALICE) + "\n" + entry("bob", BOB) + "\n")
    now[0] = 5.0
    assert ring.current().name_of(ALICE.encode()) == "alice"


# --- requests --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "headers",
    [
        {"authorization": f"Bearer {ALICE}"},
        {"authorization": f"bearer   {ALICE}  "},
        {"x-api-key": ALICE},
        {"authorization": f"Bearer {ALICE}", "x-api-key": ALICE},
    ],
)
def test_a_key_in_force_is_taken_from_either_header(
    client: TestClient, headers: dict[str, str]
) -> None:
    response = client.post(CONVERT, json=BODY, headers=headers)
    assert response.status_code == 200, response.text
    assert "www-authenticate" not in response.headers


def test_no_key_is_401_with_a_bare_challenge(client: TestClient) -> None:
    assert_refused(client.post(CONVERT, json=BODY), None, "this path needs an API key")
    assert_refused(client.post("/v1/rotations/convert/npy"), None, "needs an API key")
    assert_refused(client.get("/no/such/path"), None, "needs an API key")


@pytest.mark.parametrize(
    ("headers", "error", "says"),
    [
        ({"x-api-key": BOB}, "invalid_token", "not one in force"),
        ({"authorization": f"Bearer {ALICE}x"}, "invalid_token", "not one in force"),
        ({"authorization": f"Bearer {ALICE[:-1]}"}, "invalid_token", "not one in force"),
        ({"authorization": "Bearer "}, "invalid_token", "the API key is empty"),
        ({"authorization": "Bearer"}, "invalid_token", "the API key is empty"),
        ({"x-api-key": ""}, "invalid_token", "the API key is empty"),
        ({"x-api-key": "   "}, "invalid_token", "the API key is empty"),
        ({"authorization": f"Basic {ALICE}"}, "invalid_request", "not of the Bearer scheme"),
        ({"authorization": ALICE}, "invalid_request", "not of the Bearer scheme"),
        (
            {"authorization": f"Bearer {ALICE}", "x-api-key": BOB},
            "invalid_request",
            "more than one API key, and they differ",
        ),
        ({"x-api-key": "k" * (MAX_KEY_LENGTH + 1)}, "invalid_token", "longer than any key"),
        ({"authorization": "Bearer " + "k" * 60_000}, "invalid_token", "longer than any key"),
        ({"x-api-key": "\u00e9\u00ff".encode("latin-1") * 10}, "invalid_token", "not one in force"),
    ],
)
def test_a_wrong_key_is_401_invalid_token_or_request(
    client: TestClient, headers: dict[str, str | bytes], error: str, says: str
) -> None:
    assert_refused(client.post(CONVERT, json=BODY, headers=headers), error, says)


def test_two_authorization_headers_that_differ_are_refused(client: TestClient) -> None:
    headers = [("authorization", f"Bearer {ALICE}"), ("authorization", f"Bearer {BOB}")]
    response = client.post(CONVERT, json=BODY, headers=headers)
    assert_refused(response, "invalid_request", "more than one API key")


@pytest.mark.parametrize("parameter", ["api_key", "apikey", "key", "access_token", "TOKEN"])
def test_a_key_in_the_query_string_is_refused_even_beside_a_good_header(
    client: TestClient, parameter: str
) -> None:
    response = client.post(
        f"{CONVERT}?{parameter}={ALICE}", json=BODY, headers={"x-api-key": ALICE}
    )
    assert_refused(response, "invalid_request", "in the query string is refused")
    assert "Authorization: Bearer header or an X-API-Key header" in response.json()["detail"]
    assert ALICE not in response.text
    # Another parameter is none of the check's business.
    other = client.post(f"{CONVERT}?pretty=1", json=BODY, headers={"x-api-key": ALICE})
    assert other.status_code == 200


@pytest.mark.parametrize(
    "path",
    [
        "/",
        "/health",
        "/ready",
        "/docs",
        "/redoc",
        "/openapi.json",
        "/page-assets/keys.js",
        "/metrics",
    ],
)
def test_probes_page_docs_and_metrics_stay_open(client: TestClient, path: str) -> None:
    assert client.get(path).status_code == 200


def test_metrics_can_be_keyed(keys_file: Path) -> None:
    settings = Settings(api_keys_file=keys_file, metrics_keyed=True)
    with TestClient(create_app(settings)) as keyed:
        assert_refused(keyed.get("/metrics"), None, "needs an API key")
        assert keyed.get("/metrics", headers={"x-api-key": ALICE}).status_code == 200
        assert keyed.get("/health").status_code == 200


def test_the_access_line_and_the_metric_carry_the_name_never_the_key(
    client: TestClient, caplog: pytest.LogCaptureFixture
) -> None:
    before = samples(client.get("/metrics").text)
    with caplog.at_level(logging.INFO, logger="service.access"):
        assert client.post(CONVERT, json=BODY, headers={"x-api-key": ALICE}).status_code == 200
        assert client.post(CONVERT, json=BODY, headers={"x-api-key": BOB}).status_code == 401
    lines = [record for record in caplog.records if record.name == "service.access"]
    assert [(line.status, line.key) for line in lines] == [(200, "alice"), (401, None)]  # type: ignore[attr-defined]
    for line in lines:
        assert ALICE not in json.dumps(line.__dict__, default=str)
    after = samples(client.get("/metrics").text)
    name = "rotation_key_requests_total"
    grown = value(after, name, key="alice", status="200") - value(
        before, name, key="alice", status="200"
    )
    assert grown == 1
    assert not any(ALICE in str(labels) for _, labels in after)


def test_without_the_setting_no_key_is_asked_for() -> None:
    with TestClient(create_app(Settings())) as open_client:
        assert open_client.post(CONVERT, json=BODY).status_code == 200
