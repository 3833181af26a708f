"""The SDK commands docs/sdks.md gives, as the tests run them (a test checks the page has them).

The page's commands write into ``build/sdk/`` (ignored by git); the tests
run the same commands with the output in a temporary folder instead.
"""

from __future__ import annotations

SPEC = "openapi/openapi.json"

PYTHON_SDK_DIR = "build/sdk/python"
PYTHON_GENERATE = [
    "openapi-python-client",
    "generate",
    "--path",
    SPEC,
    "--output-path",
    PYTHON_SDK_DIR,
    "--overwrite",
]
PYTHON_INSTALL = ["pip", "install", PYTHON_SDK_DIR]
#: The import name openapi-python-client derives from the spec's title.
PYTHON_PACKAGE = "rotation_service_client"
#: Warnings the Python generator may give, each detail line with the reason it is
#: expected (e.g. "Unsupported content type application/x-npy": openapi-python-client
#: models JSON, form, multipart and octet-stream bodies, and skips other media types).
#: Any other warning fails the SDK tests: it means a part of the spec left out.
PYTHON_EXPECTED_WARNINGS: dict[str, str] = {}

TYPESCRIPT_SDK_FILE = "src/rotation-service.d.ts"
TYPESCRIPT_INSTALL = [
    ["npm", "install", "openapi-fetch@0.17.0"],
    ["npm", "install", "--save-dev", "openapi-typescript@7.13.0", "typescript@5.9.3"],
]
TYPESCRIPT_GENERATE = ["npx", "openapi-typescript", SPEC, "--output", TYPESCRIPT_SDK_FILE]


def shell(command: list[str]) -> str:
    return " ".join(command)
