"""The README's SDK and docs sections show what the tests run, so they cannot rot."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.clients import commands, tooling

README = (tooling.ROOT / "README.md").read_text(encoding="utf-8")
HERE = Path(__file__).parent


@pytest.mark.parametrize(
    ("language", "snippet"),
    [("python", HERE / "python" / "quickstart.py"), ("ts", HERE / "typescript" / "quickstart.ts")],
)
def test_readme_snippet_is_the_tested_file(language: str, snippet: Path) -> None:
    block = f"```{language}\n{snippet.read_text(encoding='utf-8')}```\n"
    assert block in README, f"README's {language} snippet differs from {snippet.name}"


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
def test_readme_gives_the_tested_command(command: list[str]) -> None:
    assert commands.shell(command) in README


def test_typescript_install_pins_what_the_tests_use() -> None:
    pinned = (tooling.TYPESCRIPT_DIR / "package.json").read_text(encoding="utf-8")
    for package in [*commands.TYPESCRIPT_INSTALL[0][2:], *commands.TYPESCRIPT_INSTALL[1][3:]]:
        name, version = package.rsplit("@", 1)
        assert f'"{name}": "{version}"' in pinned, package


def test_readme_links_the_docs_screenshot() -> None:
    assert "(docs/swagger-ui.png)" in README
    assert (tooling.ROOT / "docs" / "swagger-ui.png").is_file()
