"""Write openapi/openapi.json from the app: `python openapi/write_spec.py`.

The checked-in spec is what SDK generators and reviewers read; a test fails
when it drifts from what the app serves, and this script brings it back.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

SPEC_PATH = Path(__file__).with_name("openapi.json")


def render(spec: dict[str, Any]) -> str:
    return json.dumps(spec, indent=2, ensure_ascii=False) + "\n"


def current_spec() -> dict[str, Any]:
    from service.app import create_app
    from service.runtime.settings import Settings

    # Default settings, whatever this shell's environment says: the spec is the same for all.
    spec: dict[str, Any] = create_app(Settings()).openapi()
    return spec


def main() -> None:
    SPEC_PATH.write_text(render(current_spec()), encoding="utf-8")
    print(f"wrote {SPEC_PATH}")


if __name__ == "__main__":
    main()
