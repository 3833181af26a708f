"""The TypeScript SDK (openapi-typescript types + openapi-fetch) against a live uvicorn.

The types are generated from openapi/openapi.json as docs/sdks.md says; tsc
(strict) compiles ``typescript/sdk.test.ts`` and the docs' quickstart
against them, so a spec that generates unusable types fails here; then
``node --test`` runs the checks (every operation, values and typed errors).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from tests.clients import commands, tooling

TYPESCRIPT = tooling.TYPESCRIPT_DIR
SOURCES = ("sdk.test.ts", "quickstart.ts", "tsconfig.json")
GENERATE_TIMEOUT = 120
COMPILE_TIMEOUT = 300
RUN_TIMEOUT = 120


@pytest.fixture(scope="module")
def build(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with the generated types, the test sources, and their compiled JavaScript."""
    modules = tooling.node_modules()
    build = tmp_path_factory.mktemp("typescript-sdk")
    for name in SOURCES:
        shutil.copyfile(TYPESCRIPT / name, build / name)
    (build / "package.json").write_text('{"type": "module"}\n', encoding="utf-8")
    (build / "node_modules").symlink_to(modules, target_is_directory=True)

    generate = list(commands.TYPESCRIPT_GENERATE)
    assert generate[:2] == ["npx", "openapi-typescript"]
    sdk_file = Path(commands.TYPESCRIPT_SDK_FILE).name
    generate = [
        str(modules / ".bin" / "openapi-typescript"),
        *generate[2:],
    ]
    generate[generate.index(commands.TYPESCRIPT_SDK_FILE)] = str(build / sdk_file)
    tooling.run(generate, timeout=GENERATE_TIMEOUT)

    tooling.run(
        ["node", modules / "typescript" / "bin" / "tsc", "--project", build / "tsconfig.json"],
        cwd=build,
        timeout=COMPILE_TIMEOUT,
    )
    return build


def test_every_operation_through_the_sdk(
    build: Path, server_url: str, operation_ids: set[str]
) -> None:
    # node --test exits non-zero on any failed test, the coverage check in after() included.
    result = tooling.run(
        ["node", "--test", "--test-reporter=spec", build / "out" / "sdk.test.js"],
        cwd=build,
        timeout=RUN_TIMEOUT,
        env={"ROTATION_URL": server_url, "OPENAPI_SPEC": str(tooling.ROOT / commands.SPEC)},
    )
    passed = {line.split()[1] for line in result.stdout.splitlines() if line.startswith("✔ ")}
    assert passed == operation_ids, result.stdout
    assert "ℹ fail 0" in result.stdout, result.stdout


def test_docs_quickstart_runs(build: Path, server_url: str) -> None:
    result = tooling.run(
        ["node", build / "out" / "quickstart.js"],
        cwd=build,
        timeout=RUN_TIMEOUT,
        env={**os.environ, "ROTATION_URL": server_url},
    )
    assert result.stdout.splitlines() == ["[0,0,0,1]", "[90,0,0]", "422 /rotation/axis"]
