"""The README's curl examples, run as written against a live server, answer as documented."""

from __future__ import annotations

import json
import re
import shlex
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.live_server import running_server

README = Path(__file__).resolve().parent.parent / "README.md"
DOCUMENTED_BASE = "http://127.0.0.1:8000"
EXAMPLE = re.compile(r"```sh\n(curl [^`]*?)\n```\n```json\n([^`]*?)\n```")


def examples() -> list[tuple[str, str]]:
    return EXAMPLE.findall(README.read_text(encoding="utf-8"))


def test_readme_documents_every_endpoint() -> None:
    from service.app import app

    documented = {re.search(r"127\.0\.0\.1:8000(\S+)", cmd).group(1) for cmd, _ in examples()}  # type: ignore[union-attr]
    served = set(app.openapi()["paths"])
    assert served <= documented, f"no README example for {sorted(served - documented)}"


@pytest.fixture(scope="module")
def base_url() -> Iterator[str]:
    with running_server() as base:
        yield base


def close(actual: Any, expected: Any, path: str = "") -> None:
    """Equal structure; numbers equal to 1e-12 (the last digits of a float may vary by libm)."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict) and actual.keys() == expected.keys(), path
        for key in expected:
            close(actual[key], expected[key], f"{path}/{key}")
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(actual) == len(expected), path
        for index, (a, e) in enumerate(zip(actual, expected, strict=True)):
            close(a, e, f"{path}/{index}")
    elif isinstance(expected, bool) or not isinstance(expected, int | float):
        assert actual == expected, path
    else:
        assert isinstance(actual, int | float) and not isinstance(actual, bool), path
        assert abs(actual - expected) <= 1e-12, (path, actual, expected)


@pytest.mark.parametrize(("command", "documented"), examples(), ids=lambda v: v[:60])
def test_example_answers_as_documented(base_url: str, command: str, documented: str) -> None:
    curl = shutil.which("curl")
    assert curl is not None, "curl is needed to run the README's examples"
    argv = shlex.split(command.replace("\\\n", " "))
    argv = [curl if arg == "curl" else arg.replace(DOCUMENTED_BASE, base_url) for arg in argv]
    result = subprocess.run(argv, capture_output=True, text=True, timeout=60, check=True)
    close(json.loads(result.stdout), json.loads(documented))
