"""The outside tools these tests drive: SDK generators, Node packages, Chromium.

Where each comes from:

- PyPI tools (openapi-python-client, schemathesis) arrive with the test extra,
  so ``pip install -e '.[test]'`` brings them;
- Node packages (openapi-typescript, typescript 5, openapi-fetch) are pinned by
  ``tests/clients/typescript/package-lock.json`` and installed with ``npm ci``
  into ``.cache/sdk-node/`` (ignored by git), once per lockfile;
- Chromium (and Node.js itself, should it be missing) comes from Debian's
  packages through ``apt-get``, when the tests run as root;
- the OpenAPI Generator CLI jar (``OPENAPI_GENERATOR_VERSION``) is downloaded
  from Maven Central into ``.cache/openapi-generator/`` and checked against its
  pinned SHA-256; Java and Maven come from Debian's packages where missing, Go
  must be on PATH (Debian's is too old for the generated go.mod).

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
import urllib.request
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
DOWNLOAD_TIMEOUT = 300

OPENAPI_GENERATOR_VERSION = "7.27.0"
OPENAPI_GENERATOR_URL = (
    "https://repo1.maven.org/maven2/org/openapitools/openapi-generator-cli/"
    f"{OPENAPI_GENERATOR_VERSION}/openapi-generator-cli-{OPENAPI_GENERATOR_VERSION}.jar"
)
OPENAPI_GENERATOR_SHA256 = "db9c4b738727698748746144394cb7ee96512fe50166555baaeeca9311ee1dba"
OPENAPI_GENERATOR_CACHE = CACHE / "openapi-generator"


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
def locked(name: str) -> Iterator[None]:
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
    with locked("apt"):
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


def node_modules(package: Path = TYPESCRIPT_DIR, cache: Path = NODE_CACHE) -> Path:
    """``cache/node_modules`` as the lockfile committed in ``package`` pins it (``npm ci``).

    By default the SDK tests' packages (``.cache/sdk-node/``)."""
    debian_program("node", "nodejs")
    npm = debian_program("npm", "npm")
    lockfile = package / "package-lock.json"
    stamp_text = hashlib.sha256(
        (package / "package.json").read_bytes() + lockfile.read_bytes()
    ).hexdigest()
    stamp = cache / "installed.sha256"
    with locked(cache.name):
        if not (stamp.exists() and stamp.read_text() == stamp_text):
            shutil.rmtree(cache, ignore_errors=True)
            cache.mkdir(parents=True)
            for name in ("package.json", "package-lock.json"):
                shutil.copyfile(package / name, cache / name)
            run(
                [npm, "ci", "--no-audit", "--no-fund", "--loglevel=error"],
                cwd=cache,
                timeout=NPM_TIMEOUT,
            )
            stamp.write_text(stamp_text)
    return cache / "node_modules"


def java() -> Path:
    """``java``, with ``javac`` beside it (Debian's default JDK where missing)."""
    debian_program("javac", "default-jdk-headless")
    return debian_program("java", "default-jdk-headless")


def maven() -> Path:
    return debian_program("mvn", "maven")


def go() -> Path:
    """The ``go`` command; Debian's golang is older than the generated go.mod's ``go 1.23``."""
    found = shutil.which("go")
    if not found:
        unavailable("go (1.23 or newer) is missing; install it from https://go.dev/dl/")
    return Path(found)


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def openapi_generator_jar() -> Path:
    """The OpenAPI Generator CLI jar, downloaded once from Maven Central into the cache.

    The download is checked against ``OPENAPI_GENERATOR_SHA256``; a failed or
    corrupt download fails in CI (``unavailable``) and skips elsewhere."""
    java()
    jar = OPENAPI_GENERATOR_CACHE / OPENAPI_GENERATOR_URL.rsplit("/", 1)[1]
    with locked("openapi-generator"):
        if jar.exists() and _sha256(jar) == OPENAPI_GENERATOR_SHA256:
            return jar
        OPENAPI_GENERATOR_CACHE.mkdir(parents=True, exist_ok=True)
        partial = jar.with_name(jar.name + ".partial")
        try:
            with (
                urllib.request.urlopen(OPENAPI_GENERATOR_URL, timeout=DOWNLOAD_TIMEOUT) as answer,
                open(partial, "wb") as out,
            ):
                shutil.copyfileobj(answer, out)
        except OSError as error:  # urllib's URLError and HTTPError are OSErrors
            partial.unlink(missing_ok=True)
            unavailable(f"could not download {OPENAPI_GENERATOR_URL}: {error}")
        found = _sha256(partial)
        if found != OPENAPI_GENERATOR_SHA256:
            partial.unlink()
            unavailable(
                f"{OPENAPI_GENERATOR_URL} has SHA-256 {found}, "
                f"not the pinned {OPENAPI_GENERATOR_SHA256}"
            )
        partial.replace(jar)
        for other in OPENAPI_GENERATOR_CACHE.glob("openapi-generator-cli-*.jar"):
            if other != jar:
                other.unlink()  # an older pinned version
    return jar
