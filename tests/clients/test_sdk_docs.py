"""docs/sdks.md shows what the tests run, so it cannot rot."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.clients import commands, tooling

SDKS = (tooling.ROOT / "docs" / "sdks.md").read_text(encoding="utf-8")
HERE = Path(__file__).parent


@pytest.mark.parametrize(
    ("language", "snippet"),
    [("python", HERE / "python" / "quickstart.py"), ("ts", HERE / "typescript" / "quickstart.ts")],
)
def test_docs_snippet_is_the_tested_file(language: str, snippet: Path) -> None:
    block = f"```{language}\n{snippet.read_text(encoding='utf-8')}```\n"
    assert block in SDKS, f"docs/sdks.md's {language} snippet differs from {snippet.name}"


@pytest.mark.parametrize(
    "command",
    [
        commands.PYTHON_GENERATE,
        commands.PYTHON_INSTALL,
        *commands.TYPESCRIPT_INSTALL,
        commands.TYPESCRIPT_GENERATE,
    ],
    ids=commands.shell,
)
def test_docs_give_the_tested_command(command: list[str]) -> None:
    assert commands.shell(command) in SDKS


def test_typescript_install_pins_what_the_tests_use() -> None:
    pinned = (tooling.TYPESCRIPT_DIR / "package.json").read_text(encoding="utf-8")
    for package in [*commands.TYPESCRIPT_INSTALL[0][2:], *commands.TYPESCRIPT_INSTALL[1][3:]]:
        name, version = package.rsplit("@", 1)
        assert f'"{name}": "{version}"' in pinned, package
