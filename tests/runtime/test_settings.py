"""Settings: from ROTATION_* environment variables, validated, documented in docs/deployment.md."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from pydantic import ValidationError

from service.app import create_app
from service.runtime.settings import Settings, get_settings
from tests.docs import pages

DEPLOYMENT = pages.DOCS / "deployment.md"


@pytest.fixture(autouse=True)
def _clean_environment(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """No ROTATION_* variable of the shell leaks in; the settings cache starts and ends empty."""
    for name in Settings.model_fields:
        monkeypatch.delenv(f"ROTATION_{name.upper()}", raising=False)
    get_settings.cache_clear()
    yield
    get_settings.cache_clear()


def test_every_setting_comes_from_its_environment_variable(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    environment = {
        "ROTATION_HOST": "0.0.0.0",
        "ROTATION_PORT": "9000",
        "ROTATION_WORKERS": "4",
        "ROTATION_MAX_BATCH": "10",
        "ROTATION_MAX_BODY_BYTES": "2048",
        "ROTATION_BODY_TIMEOUT": "2.5",
        "ROTATION_HTTP": "h11",
        "ROTATION_LOOP": "asyncio",
        "ROTATION_LOG_LEVEL": "debug",
        "ROTATION_ACCESS_LOG": "false",
        "ROTATION_METRICS": "false",
        "ROTATION_CORS_ORIGINS": "https://app.example, http://localhost:3000",
        "ROTATION_GRACEFUL_TIMEOUT": "25",
        "ROTATION_KEEP_ALIVE_TIMEOUT": "75",
        "ROTATION_FORWARDED_ALLOW_IPS": "10.0.0.1,10.0.0.2",
        "ROTATION_LAME_DUCK": "3",
        "ROTATION_MIN_UPLOAD_RATE": "1000.5",
        "ROTATION_UPLOAD_GRACE": "3",
        "ROTATION_MAX_INFLIGHT_BYTES": "4096",
        "ROTATION_REQUEST_TIMEOUT": "0.5",
        "ROTATION_HEADER_TIMEOUT": "1.5",
        "ROTATION_MAX_CONNECTIONS": "64",
        "ROTATION_CONNECTION_MAX_AGE": "30",
        "ROTATION_CONNECTION_MAX_REQUESTS": "100",
        "ROTATION_API_KEYS_FILE": "/run/secrets/keys",
        "ROTATION_METRICS_KEYED": "true",
    }
    assert set(environment) == {f"ROTATION_{name.upper()}" for name in Settings.model_fields}
    for name, value in environment.items():
        monkeypatch.setenv(name, value)
    assert Settings().model_dump() == {
        "host": "0.0.0.0",
        "port": 9000,
        "workers": 4,
        "max_batch": 10,
        "max_body_bytes": 2048,
        "http": "h11",
        "loop": "asyncio",
        "body_timeout": 2.5,
        "log_level": "debug",
        "access_log": False,
        "metrics": False,
        "cors_origins": ["https://app.example", "http://localhost:3000"],
        "graceful_timeout": 25,
        "keep_alive_timeout": 75,
        "forwarded_allow_ips": "10.0.0.1,10.0.0.2",
        "lame_duck": 3,
        "min_upload_rate": 1000.5,
        "upload_grace": 3.0,
        "max_inflight_bytes": 4096,
        "request_timeout": 0.5,
        "header_timeout": 1.5,
        "max_connections": 64,
        "connection_max_age": 30,
        "connection_max_requests": 100,
        "api_keys_file": Path("/run/secrets/keys"),
        "metrics_keyed": True,
    }


@pytest.mark.parametrize(
    ("variable", "value", "complaint"),
    [
        ("ROTATION_PORT", "70000", "less than or equal to 65535"),
        ("ROTATION_WORKERS", "0", "greater than or equal to 1"),
        ("ROTATION_MAX_BATCH", "many", "valid integer"),
        ("ROTATION_LOG_LEVEL", "loud", "'critical', 'error', 'warning', 'info' or 'debug'"),
        ("ROTATION_ACCESS_LOG", "maybe", "valid boolean"),
        ("ROTATION_CORS_ORIGINS", "https://app.example/", "no path, no trailing slash"),
        ("ROTATION_CORS_ORIGINS", "app.example", "scheme://host[:port]"),
        ("ROTATION_GRACEFUL_TIMEOUT", "-1", "greater than or equal to 0"),
        ("ROTATION_BODY_TIMEOUT", "0", "greater than 0"),
        ("ROTATION_LAME_DUCK", "-1", "greater than or equal to 0"),
        ("ROTATION_LAME_DUCK", "61", "less than or equal to 60"),
        ("ROTATION_MIN_UPLOAD_RATE", "-1", "greater than or equal to 0"),
        ("ROTATION_UPLOAD_GRACE", "0", "greater than 0"),
        ("ROTATION_MAX_INFLIGHT_BYTES", "1000", "below max_body_bytes"),
        ("ROTATION_HEADER_TIMEOUT", "0", "greater than 0"),
        ("ROTATION_MAX_CONNECTIONS", "0", "greater than or equal to 1"),
        ("ROTATION_CONNECTION_MAX_REQUESTS", "0", "greater than or equal to 1"),
    ],
)
def test_a_bad_value_is_refused_with_its_name(
    monkeypatch: pytest.MonkeyPatch, variable: str, value: str, complaint: str
) -> None:
    monkeypatch.setenv(variable, value)
    with pytest.raises(ValidationError) as raised:
        Settings()
    message = str(raised.value)
    assert variable.removeprefix("ROTATION_").lower() in message and complaint in message


def test_cors_is_off_by_default_and_star_means_any() -> None:
    assert Settings().cors_origins == []
    assert Settings(cors_origins="*").cors_origins == ["*"]  # type: ignore[arg-type]


def test_the_app_takes_its_limits_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROTATION_MAX_BATCH", "2")
    monkeypatch.setenv("ROTATION_MAX_BODY_BYTES", "300")
    client = TestClient(create_app())  # no settings given: get_settings() reads the environment
    convert = "/v1/rotations/convert"
    two = {"rotation": {"type": "quaternion", "wxyz": [[1, 0, 0, 0]] * 2}}
    three = {"rotation": {"type": "quaternion", "wxyz": [[1, 0, 0, 0]] * 3}}
    assert client.post(convert, json=two).status_code == 200
    assert client.post(convert, json=three).status_code == 413
    padded = '{"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}}' + " " * 300
    response = client.post(convert, content=padded, headers={"content-type": "application/json"})
    assert response.status_code == 413


def _documented_settings_table() -> dict[str, str]:
    """variable -> documented default, from the Settings table of docs/deployment.md."""
    section = pages.section(pages.read(DEPLOYMENT), "## Settings")
    rows: dict[str, str] = {}
    for line in section.splitlines():
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if len(cells) == 3 and cells[0].startswith("`ROTATION_"):
            default = re.match(r"`([^`]*)`", cells[1])
            rows[cells[0].strip("`")] = default.group(1) if default else ""
    return rows


def test_the_docs_document_every_setting_with_its_default() -> None:
    documented = _documented_settings_table()
    defaults = Settings()
    expected = {}
    for name in Settings.model_fields:
        value = getattr(defaults, name)
        if value is None:  # an optional setting, unset: the docs say what that means
            value = ""
        elif isinstance(value, bool):
            value = str(value).lower()
        elif isinstance(value, list):
            value = ",".join(value)
        elif isinstance(value, float):
            value = f"{value:g}"  # 30.0 is written 30
        expected[f"ROTATION_{name.upper()}"] = str(value)
    assert documented == expected


@pytest.mark.parametrize("value", ["-1", "1e9", "soon"])
def test_a_bad_request_timeout_is_refused_naming_it(
    monkeypatch: pytest.MonkeyPatch, value: str
) -> None:
    monkeypatch.setenv("ROTATION_REQUEST_TIMEOUT", value)
    with pytest.raises(ValidationError, match="request_timeout"):
        Settings()


def test_a_request_timeout_of_zero_is_no_deadline() -> None:
    assert create_app(Settings(request_timeout=0)).state.limits.request_timeout is None
    assert create_app(Settings()).state.limits.request_timeout == 60.0
