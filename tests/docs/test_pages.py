"""The user docs (README.md, docs/*.md) hold together: short README, working links, no rot.

- README.md stays a front page: at most 250 lines.
- Every relative link and image resolves to a file of the repository, and a
  ``#anchor`` into a Markdown page to one of its headings (GitHub's slugs).
- No page names a commit: a measured figure says which command reproduces it,
  not which commit or machine it came from.
- README.md's test command is the one CI runs (``.ci/run``).
- docs/conventions.md is also the spec's description (Swagger UI, ReDoc): it
  stands alone, with no relative links, no images and no level-1 heading.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tests.docs import pages

README_MAX_LINES = 250
CONVENTIONS = pages.DOCS / "conventions.md"
#: Every representation's conventions on one page, short enough to be the spec's description
#: (with the test each quantitative claim names, the table of what is exact, and the
#: documented exceptions to correct rounding, the other tools' coordinate systems, and
#: the finder's reading of short prints and of other axes).
CONVENTIONS_MAX_LINES = 900

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
HEADING = re.compile(r"^(#{1,6})\s+(.+?)\s*#*\s*$", re.MULTILINE)
#: 7 to 40 hex digits with at least one letter and one digit, standing alone:
#: not part of a word, a path, or a float such as 2.220446049250313e-16.
COMMIT = re.compile(
    r"(?<![\w.\-/])(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}(?![\w/]|[.+\-]\d)",
    re.IGNORECASE,
)
ANECDOTES = ("build machine", "measured here")

DOC_IDS = [pages.name(page) for page in pages.user_docs()]


def slug(heading: str) -> str:
    """The anchor GitHub gives a heading: its text, lower case, punctuation dropped."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # links: their text
    text = re.sub(r"[`*_]", "", text)
    text = re.sub(r"[^\w\- ]", "", text.lower())
    return text.replace(" ", "-")


def anchors(page: Path) -> set[str]:
    seen: dict[str, int] = {}
    found = set()
    for _, text in HEADING.findall(pages.FENCE.sub("", pages.read(page))):
        base = slug(text)
        count = seen.get(base, 0)
        seen[base] = count + 1
        found.add(base if count == 0 else f"{base}-{count}")
    return found


def relative_links(page: Path) -> list[str]:
    text = re.sub(r"`[^`\n]*`", "", pages.FENCE.sub("", pages.read(page)))
    return [
        target
        for target in LINK.findall(text)
        if not re.match(r"[a-z][a-z0-9+.\-]*:", target, re.IGNORECASE)  # http:, mailto:
    ]


def test_there_are_docs_pages() -> None:
    assert len(pages.user_docs()) > 1


def test_the_readme_is_short() -> None:
    lines = pages.read(pages.README).count("\n")
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines; move topics to docs/"


@pytest.mark.parametrize("page", pages.user_docs(), ids=DOC_IDS)
def test_relative_links_resolve(page: Path) -> None:
    broken = []
    for target in relative_links(page):
        path, _, anchor = target.partition("#")
        file = (page.parent / path).resolve() if path else page
        if not file.is_file() or pages.ROOT not in file.parents:
            broken.append(f"{target}: no such file")
        elif anchor and file.suffix == ".md" and anchor not in anchors(file):
            broken.append(f"{target}: no heading #{anchor} in {pages.name(file)}")
    assert not broken, broken


@pytest.mark.parametrize("page", pages.user_docs(), ids=DOC_IDS)
def test_no_commit_hashes_or_machine_anecdotes(page: Path) -> None:
    text = pages.read(page)
    assert COMMIT.findall(text) == [], "name the command that reproduces it, not the commit"
    lowered = text.lower()
    assert [phrase for phrase in ANECDOTES if phrase in lowered] == []


def test_the_commit_pattern() -> None:
    text = "commit 4300f7e; b010f26. 1000000 2.220446049250313e-16 1.17e+07 sha deadbeef"
    assert COMMIT.findall(text) == ["4300f7e", "b010f26"]


def test_the_readme_shows_the_docs_screenshot() -> None:
    assert "(docs/swagger-ui.png)" in pages.read(pages.README)
    assert (pages.DOCS / "swagger-ui.png").is_file()


def test_the_readme_gives_the_command_ci_runs() -> None:
    run = (pages.ROOT / ".ci" / "run").read_text(encoding="utf-8").strip().splitlines()[-1]
    tests = pages.section(pages.read(pages.README), "## Run the tests")
    assert f"```sh\n{run}\n```" in tests


def test_the_conventions_page_can_be_the_spec_description() -> None:
    text = pages.read(CONVENTIONS)
    assert text.count("\n") <= CONVENTIONS_MAX_LINES
    assert relative_links(CONVENTIONS) == [], "the served description cannot follow repo links"
    assert "![" not in text, "no images in the served description"
    levels = {len(marks) for marks, _ in HEADING.findall(pages.FENCE.sub("", text))}
    assert min(levels) >= 2, "headings start at ##: the spec's title is the page's title"


def test_the_slugs_are_githubs() -> None:
    assert slug("`POST /v1/rotations/convert`") == "post-v1rotationsconvert"
    assert slug("Binary batches (`.npy`)") == "binary-batches-npy"
    assert slug("Axis-angle and rotation vectors") == "axis-angle-and-rotation-vectors"
