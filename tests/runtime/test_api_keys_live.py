"""API keys on a live server: keys rotated in the file while it serves, on both HTTP stacks."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import httpx
import pytest

from service.runtime.api_keys import entry
from tests.live_server import STACKS, running_server
from tests.runtime.test_api_keys import ALICE, BOB, BODY, CONVERT, write_keys

CAROL = "rk_carol-key-for-tests-0123456789abcdefghijklmnopq"


def status_with(base: str, key: str) -> int:
    return httpx.post(
        f"{base}{CONVERT}", json=BODY, headers={"x-api-key": key}, timeout=10
    ).status_code


def eventually(condition: Callable[[], bool], what: str, timeout: float = 5.0) -> None:
    """The file is looked at once a second at most: give it a few."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"{what} within {timeout} s"
        time.sleep(0.1)


@pytest.mark.parametrize("stack", list(STACKS))
def test_keys_rotated_in_the_file_take_over_without_a_restart(tmp_path: Path, stack: str) -> None:
    keys = tmp_path / "keys"
    write_keys(keys, entry("alice", ALICE) + "\n")
    with running_server(env={"ROTATION_API_KEYS_FILE": str(keys)}, stack=stack) as base:
        assert status_with(base, ALICE) == 200
        assert status_with(base, BOB) == 401
        assert httpx.get(f"{base}/ready").status_code == 200  # the self-test passed the check

        # Rotation: bob added beside alice, then alice removed.
        write_keys(keys, entry("alice", ALICE) + "\n" + entry("bob", BOB) + "\n")
        eventually(lambda: status_with(base, BOB) == 200, "bob's key was not taken")
        assert status_with(base, ALICE) == 200
        write_keys(keys, entry("bob", BOB) + "\n")
        eventually(lambda: status_with(base, ALICE) == 401, "alice's key was not dropped")
        assert status_with(base, BOB) == 200

        # A broken file keeps the last good set; a fixed one is read again.
        write_keys(keys, "bob:this is no digest\n")
        time.sleep(2.5)
        assert status_with(base, BOB) == 200
        assert status_with(base, CAROL) == 401
        keys.write_text(entry("carol", CAROL) + "\n")  # rewritten in place, too
        eventually(lambda: status_with(base, CAROL) == 200, "carol's key was not taken")
        assert status_with(base, BOB) == 401
        # Every refusal on the way was a readable 401.
        refused = httpx.post(f"{base}{CONVERT}", json=BODY, timeout=10)
        assert refused.status_code == 401
        assert refused.headers["content-type"] == "application/problem+json"
        assert refused.headers["www-authenticate"] == 'Bearer realm="rotation-service"'
