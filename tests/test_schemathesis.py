"""schemathesis against a live uvicorn: the server keeps every promise the spec makes.

It runs its CLI on the checked-in openapi/openapi.json, with a fixed seed and
a bounded number of examples per operation, in all its phases (the spec's
examples, the coverage of boundaries and invalid values, and fuzzing with
valid and invalid data), and all its checks but one:

- ``not_a_server_error``: no 5xx, whatever the input;
- ``status_code_conformance``: only the statuses the spec documents;
- ``content_type_conformance``, ``response_headers_conformance`` and
  ``response_schema_conformance``: every answer is the one declared;
- ``negative_data_rejection``: a request the schema forbids is a 4xx;
- ``unsupported_method``, ``allow_header_conformance``, ``missing_required_header``
  and the rest.

``positive_data_acceptance`` (every schema-valid request is accepted) is left
out, because the contract has rules no JSON Schema can state, and so the
spec cannot carry them: an axis or a quaternion of norm below 1e-12, a matrix
that is not a rotation to 1e-6, a determinant <= 0, one Euler angle per
letter of the sequence, batched inputs of one request with the same N, the
coordinate systems one request names (``axes``) of one family, body or world,
and of one system each in a composition,
results that overflow float64 (exp of [1000, 0, 0, 0]), the zero quaternion's
inverse and log. schemathesis finds those at once and rightly gets a 422
(run this command with that check included to see them). What the schema can
state, it does: exactly one of wxyz or xyzw (minProperties/maxProperties),
the Euler sequence letters (a pattern), fixed lengths, no unknown fields.

One warning is expected, for the binary forms (``/v1/rotations/convert/npy``, ...)
and :data:`CROSS_FIELD` alone: "Schema validation mismatch" (``validation_mismatch``,
"operations mostly rejected generated data"). A binary form's body is a .npy or .npz
file, which no JSON Schema describes (it is ``format: binary``), and its
``Rotation-Request`` header a JSON object in a string, so nearly every generated
request is rightly a 400. A composition's generated requests mostly name ``axes``
where the rules across its rotations refuse them (``output.axes`` with no rotation
naming a system, a body's system beside the world's, an attitude), rightly a 422 at
the ``axes``; an identification's mostly give both ``known`` and ``vectors``, of
which it takes exactly one. Every check runs on them all the same. Only the report is
read for it: schemathesis 4.32 takes a per-operation ``warnings`` setting into
account when it decides to warn, but not when it records the warning, so the binary
forms cannot be left out in its configuration.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.clients import tooling
from tests.live_server import running_server

SPEC = tooling.ROOT / "openapi" / "openapi.json"
SEED = 20240611
MAX_EXAMPLES = 100
TIMEOUT = 900


@pytest.fixture(scope="module")
def server_url() -> Iterator[str]:
    with running_server() as base:
        yield base


def schemathesis_command(base_url: str) -> list[str]:
    return [
        str(tooling.venv_tool("schemathesis")),
        "run",
        str(SPEC),
        f"--url={base_url}",
        "--checks=all",
        "--exclude-checks=positive_data_acceptance",
        "--mode=all",
        f"--seed={SEED}",
        f"--max-examples={MAX_EXAMPLES}",
        "--workers=1",
        "--generation-database=none",
        "--request-timeout=30",
        "--no-color",
    ]


#: JSON operations whose generated requests are mostly refused by rules across their
#: rotation objects (see the module docstring).
CROSS_FIELD = frozenset({"POST /v1/rotations/compose", "POST /v1/conventions/identify"})


def binary_forms_mismatch_only(output: str) -> bool:
    """Whether the run passed every test case and its one warning is the validation
    mismatch of binary forms alone (see the module docstring)."""
    passed = re.search(r"^\s*(\d+) generated, \1 passed$", output, re.MULTILINE)
    if passed is None or "FAILURES" in output or "ERRORS" in output:
        return False
    sections = re.split(r"^=+ (\w+) =+$", output, flags=re.MULTILINE)
    named = dict(zip(sections[1::2], sections[2::2], strict=True))
    if set(named) != {"WARNINGS", "SUMMARY"}:
        return False
    lines = [line.strip() for line in named["WARNINGS"].splitlines() if line.strip()]
    listed = [line.removeprefix("- ") for line in lines[1:] if line.startswith("- ")]
    summary_warnings = re.findall(r"⚠️ (.*)", named["SUMMARY"])
    return (
        lines[0].startswith("Schema validation mismatch: ")
        and len(lines) == len(listed) + 2  # the heading, the operations, the 💡 hint
        and bool(listed)
        and all(
            re.fullmatch(r"POST /v1/\S+/npy", operation) or operation in CROSS_FIELD
            for operation in listed
        )
        and len(summary_warnings) == 1
        and summary_warnings[0].startswith("Schema validation mismatch")
    )


def test_schemathesis_finds_nothing(server_url: str, tmp_path: Path) -> None:
    # From a folder of its own: schemathesis keeps a cache of what it found in its cwd.
    result = tooling.run(
        schemathesis_command(server_url),
        cwd=tmp_path,
        timeout=TIMEOUT,
        env={"PYTHONIOENCODING": "utf-8"},
    )
    output = result.stdout + result.stderr
    assert "No issues found" in output or binary_forms_mismatch_only(output), output
    spec = json.loads(SPEC.read_text(encoding="utf-8"))
    operations = sum(len(methods) for methods in spec["paths"].values())
    assert f"Tested: {operations}\n" in output, output  # every operation, none skipped
