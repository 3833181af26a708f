"""The outside tools these tests drive: SDK generators, Node packages, Chromium.

Where each comes from:

- PyPI tools (openapi-python-client, schemathesis) arrive with the test extra,
  so ``pip install -e '.[test]'`` brings them;
- Node packages (openapi-typescript, typescript 5, openapi-fetch) are pinned by
  ``tests/clients/typescript/package-lock.json`` and installed with ``npm ci``
  into ``.cache/sdk-node/`` (ignored by git), once per lockfile;
- Chromium (and Node.js itself, should it be missing) comes from Debian's
  packages through ``apt-get``, when the tests run as root.

In CI (``CI=true``) a tool that is missing and cannot be installed fails the
test; on a developer's machine the test is skipped, saying what to install.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import NoReturn

import pytest

ROOT = Path(__file__).resolve().parents[2]
CACHE = ROOT / ".cache"
TYPESCRIPT_DIR = Path(__file__).resolve().parent / "typescript"
NODE_CACHE = CACHE / "sdk-node"
IN_CI = os.environ.get("CI", "").strip().lower() in {"1", "true", "yes"}

APT_UPDATE_TIMEOUT = 300
APT_INSTALL_TIMEOUT = 900
NPM_TIMEOUT = 600


def unavailable(reason: str) -> NoReturn:
    """Fail in CI, where every tool must be there; skip elsewhere."""
    if IN_CI:
        pytest.fail(f"{reason} (CI=true: a missing tool is a failure)", pytrace=False)
    pytest.skip(reason)


def run(
    command: Sequence[str | os.PathLike[str]],
    *,
    timeout: float,
    cwd: Path = ROOT,
    env: dict[str, str] | None = None,
) -> subprocess.CompletedProcess[str]:
    """Run ``command``; a non-zero exit or a time-out fails with its whole output."""
    shown = " ".join(str(part) for part in command)
    try:
        result = subprocess.run(
            [str(part) for part in command],
            cwd=cwd,
            env={**os.environ, **(env or {})},
            capture_output=True,
            text=True,
            timeout=timeout,
            stdin=subprocess.DEVNULL,
        )
    except subprocess.TimeoutExpired as expired:
        output = _text(expired.stdout) + _text(expired.stderr)
        pytest.fail(f"`{shown}` did not finish within {timeout} s:\n{output}", pytrace=False)
    if result.returncode != 0:
        pytest.fail(
            f"`{shown}` exited with {result.returncode}:\n{result.stdout}\n{result.stderr}",
            pytrace=False,
        )
    return result


def _text(output: str | bytes | None) -> str:
    if isinstance(output, bytes):
        return output.decode(errors="replace")
    return output or ""


def venv_tool(name: str) -> Path:
    """A console script of this interpreter's environment (from the test extra)."""
    path = Path(sys.executable).parent / name
    if not path.exists():
        unavailable(f"{name} is not installed here; run: .venv/bin/pip install -e '.[test]'")
    return path


def venv_env() -> dict[str, str]:
    """PATH with this environment's scripts first (generators call ruff, for one)."""
    return {"PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}


@contextmanager
def _locked(name: str) -> Iterator[None]:
    # Two test runs on one machine (two developers, or CI beside a session) must
    # not install into the same folder at once.
    CACHE.mkdir(exist_ok=True)
    with open(CACHE / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def debian_program(program: str, package: str) -> Path:
    """The path of ``program``, installing Debian's ``package`` first where it is missing."""
    found = shutil.which(program)
    if found:
        return Path(found)
    if not shutil.which("apt-get") or os.geteuid() != 0:
        unavailable(f"{program} is missing; install it with: apt-get install {package}")
    env = {"DEBIAN_FRONTEND": "noninteractive"}
    wait_for_lock = ["-o", "DPkg::Lock::Timeout=300"]
    with _locked("apt"):
        if not shutil.which(program):
            run(["apt-get", *wait_for_lock, "update", "-q"], timeout=APT_UPDATE_TIMEOUT, env=env)
            run(
                ["apt-get", *wait_for_lock, "install", "-y", "-q", package],
                timeout=APT_INSTALL_TIMEOUT,
                env=env,
            )
    found = shutil.which(program)
    if not found:
        pytest.fail(f"apt-get installed {package}, yet {program} is not on PATH", pytrace=False)
    return Path(found)


def chromium() -> Path:
    return debian_program("chromium", "chromium")


def node_modules() -> Path:
    """``.cache/sdk-node/node_modules`` as the committed lockfile pins it (``npm ci``)."""
    debian_program("node", "nodejs")
    npm = debian_program("npm", "npm")
    lockfile = TYPESCRIPT_DIR / "package-lock.json"
    stamp_text = hashlib.sha256(
        (TYPESCRIPT_DIR / "package.json").read_bytes() + lockfile.read_bytes()
    ).hexdigest()
    stamp = NODE_CACHE / "installed.sha256"
    with _locked("sdk-node"):
        if not (stamp.exists() and stamp.read_text() == stamp_text):
            shutil.rmtree(NODE_CACHE, ignore_errors=True)
            NODE_CACHE.mkdir(parents=True)
            for name in ("package.json", "package-lock.json"):
                shutil.copyfile(TYPESCRIPT_DIR / name, NODE_CACHE / name)
            run(
                [npm, "ci", "--no-audit", "--no-fund", "--loglevel=error"],
                cwd=NODE_CACHE,
                timeout=NPM_TIMEOUT,
            )
            stamp.write_text(stamp_text)
    return NODE_CACHE / "node_modules"
