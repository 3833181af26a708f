"""The deployment files, checked offline: the Kubernetes manifest, the Dockerfile, the scripts.

The manifest is validated against the Kubernetes API schemas that the
kubernetes-validate package carries, and cross-checked against the app (its
probes must hit real endpoints) and against the image (port, user, variables).
The Dockerfile and the container check script are linted with hadolint and
shellcheck (both shipped as binaries by PyPI packages of the test extra); a
missing linter fails the test. The dependency lock (requirements.lock, which the
image installs from) must agree with pyproject.toml, checked from the two files
alone. The image itself is built and run by deploy/container-check.sh, a
separate, slow check (see docs/deployment.md).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from fastapi.testclient import TestClient
from kubernetes_validate import utils as kubernetes_validate
from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet
from packaging.utils import canonicalize_name

from service.app import create_app
from service.runtime.settings import Settings

ROOT = Path(__file__).resolve().parent.parent
MANIFEST = ROOT / "deploy" / "kubernetes.yaml"
DOCKERFILE = ROOT / "Dockerfile"
CONTAINER_CHECK = ROOT / "deploy" / "container-check.sh"

#: The oldest Kubernetes the manifest is meant for (preStop ``sleep`` needs 1.30), and the newest.
KUBERNETES_VERSIONS = ["1.30", kubernetes_validate.latest_version()]


def _documents() -> list[dict[str, Any]]:
    return [doc for doc in yaml.safe_load_all(MANIFEST.read_text(encoding="utf-8")) if doc]


def _one(kind: str) -> dict[str, Any]:
    found = [doc for doc in _documents() if doc["kind"] == kind]
    assert len(found) == 1, f"expected one {kind} in {MANIFEST.name}, found {len(found)}"
    return found[0]


def _container() -> dict[str, Any]:
    containers = _one("Deployment")["spec"]["template"]["spec"]["containers"]
    assert len(containers) == 1
    container: dict[str, Any] = containers[0]
    return container


def _dockerfile_instructions() -> list[tuple[str, str]]:
    """(INSTRUCTION, arguments) for each instruction, continuation lines joined."""
    text = re.sub(r"\\\n", " ", DOCKERFILE.read_text(encoding="utf-8"))
    instructions = []
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            keyword, _, rest = line.partition(" ")
            instructions.append((keyword.upper(), rest.strip()))
    return instructions


def _dockerfile_env() -> dict[str, str]:
    env: dict[str, str] = {}
    for keyword, rest in _dockerfile_instructions():
        if keyword == "ENV":
            env.update(pair.split("=", 1) for pair in rest.split())  # type: ignore[misc]
    return env


def _tool(name: str) -> str:
    """The linter binary, next to this interpreter or on PATH; fail (not skip) without it."""
    found = shutil.which(name, path=str(Path(sys.executable).parent)) or shutil.which(name)
    if found is None:
        pytest.fail(f"{name} is not installed: `.venv/bin/pip install -e '.[test]'` brings it")
    return found


# --- the manifest ---------------------------------------------------------------------


@pytest.mark.parametrize("version", KUBERNETES_VERSIONS)
def test_manifest_validates_against_the_kubernetes_schemas(version: str) -> None:
    kinds = []
    for document in _documents():
        # strict: an unknown or misspelt field is an error, not silently dropped.
        kubernetes_validate.validate(document, version, strict=True)
        kinds.append(document["kind"])
    assert sorted(kinds) == [
        "Deployment",
        "HorizontalPodAutoscaler",
        "PodDisruptionBudget",
        "Service",
    ]


def test_probes_hit_real_endpoints_of_the_app() -> None:
    container = _container()
    probes = {
        kind: container[kind]["httpGet"]
        for kind in ("startupProbe", "readinessProbe", "livenessProbe")
    }
    assert probes["readinessProbe"]["path"] == "/ready"
    assert probes["livenessProbe"]["path"] == "/health"
    port_names = {port["name"] for port in container["ports"]}
    with TestClient(create_app(Settings())) as client:  # started: the lifespan has run
        for kind, probe in probes.items():
            assert probe["port"] in port_names, f"{kind} port {probe['port']!r} is not named"
            response = client.get(probe["path"])
            assert response.status_code == 200, (kind, probe["path"], response.text)


def test_ports_match_the_image_and_the_service() -> None:
    container = _container()
    (port,) = container["ports"]
    image_port = int(_dockerfile_env()["ROTATION_PORT"])
    exposed = [int(rest) for keyword, rest in _dockerfile_instructions() if keyword == "EXPOSE"]
    assert port["containerPort"] == image_port and exposed == [image_port]
    service = _one("Service")
    assert [p["targetPort"] for p in service["spec"]["ports"]] == [port["name"]]


def test_pods_are_annotated_for_prometheus_on_the_container_port() -> None:
    annotations = _one("Deployment")["spec"]["template"]["metadata"]["annotations"]
    (port,) = _container()["ports"]
    assert annotations["prometheus.io/scrape"] == "true"
    assert annotations["prometheus.io/port"] == str(port["containerPort"])
    env = {item["name"]: item["value"] for item in _container()["env"]}
    settings = Settings.model_validate({"metrics": env.get("ROTATION_METRICS", "true")})
    assert settings.metrics, "the pods are scraped, but the manifest switches /metrics off"
    with TestClient(create_app(settings)) as client:
        response = client.get(annotations["prometheus.io/path"])
    assert response.status_code == 200, response.text
    assert "# TYPE rotation_requests_total counter" in response.text


def test_selectors_and_targets_agree() -> None:
    deployment = _one("Deployment")
    labels = deployment["spec"]["template"]["metadata"]["labels"]
    for selector in (
        deployment["spec"]["selector"]["matchLabels"],
        _one("Service")["spec"]["selector"],
        _one("PodDisruptionBudget")["spec"]["selector"]["matchLabels"],
    ):
        assert selector.items() <= labels.items(), selector
    target = _one("HorizontalPodAutoscaler")["spec"]["scaleTargetRef"]
    assert (target["kind"], target["name"]) == ("Deployment", deployment["metadata"]["name"])


def test_the_pod_runs_as_the_image_user_with_requests_and_limits() -> None:
    pod = _one("Deployment")["spec"]["template"]["spec"]
    (user,) = [rest for keyword, rest in _dockerfile_instructions() if keyword == "USER"]
    uid, gid = (int(part) for part in user.split(":"))
    assert uid != 0
    assert pod["securityContext"]["runAsNonRoot"] is True
    assert (pod["securityContext"]["runAsUser"], pod["securityContext"]["runAsGroup"]) == (uid, gid)
    resources = _container()["resources"]
    for bound in ("requests", "limits"):
        assert set(resources[bound]) >= {"cpu", "memory"}, bound


#: docs/deployment.md, Memory per worker: a worker's request bodies take at most this many
#: times ROTATION_MAX_INFLIGHT_BYTES, on top of its memory at rest (about 70 MB).
PROCESSING_FACTOR = 4
AT_REST = 100 * 2**20


def test_the_memory_limit_holds_the_documented_worst_case() -> None:
    env = {item["name"]: item["value"] for item in _container()["env"]}
    settings = Settings(
        **{
            name.removeprefix("ROTATION_").lower(): value
            for name, value in env.items()
            if name.startswith("ROTATION_")
        }
    )
    limit = _container()["resources"]["limits"]["memory"]
    assert limit.endswith("Gi")
    worst = settings.workers * (PROCESSING_FACTOR * settings.max_inflight_bytes + AT_REST)
    assert int(limit.removesuffix("Gi")) * 2**30 >= worst


def test_the_grace_period_covers_the_drain() -> None:
    pod = _one("Deployment")["spec"]["template"]["spec"]
    container = _container()
    env = {item["name"]: item["value"] for item in container["env"]}
    settings = Settings(
        graceful_timeout=int(env["ROTATION_GRACEFUL_TIMEOUT"]),
        lame_duck=int(env["ROTATION_LAME_DUCK"]),
    )
    pre_stop = container["lifecycle"]["preStop"]["sleep"]["seconds"]
    stopping = pre_stop + settings.lame_duck + settings.graceful_timeout
    assert stopping < pod["terminationGracePeriodSeconds"]


def test_the_image_stops_inside_docker_stops_grace() -> None:
    image_env = {
        name.removeprefix("ROTATION_").lower(): value
        for name, value in _dockerfile_env().items()
        if name.startswith("ROTATION_")
    }
    settings = Settings(**image_env)
    assert settings.lame_duck + settings.graceful_timeout < 10  # docker stop's default -t


def _setting_names() -> set[str]:
    return {f"ROTATION_{name.upper()}" for name in Settings.model_fields}


def test_every_rotation_variable_in_the_manifest_and_image_is_a_valid_setting() -> None:
    manifest_env = {item["name"]: item["value"] for item in _container()["env"]}
    image_env = {k: v for k, v in _dockerfile_env().items() if k.startswith("ROTATION_")}
    for source, env in (("manifest", manifest_env), ("Dockerfile", image_env)):
        unknown = set(env) - _setting_names()
        assert not unknown, f"{source} sets {unknown}, which no setting reads (a typo?)"
        # The values must pass the settings' own validation.
        Settings(**{name.removeprefix("ROTATION_").lower(): value for name, value in env.items()})


# --- the Dockerfile and the scripts ---------------------------------------------------------


def test_hadolint_finds_nothing_in_the_dockerfile() -> None:
    result = subprocess.run(
        [_tool("hadolint"), "--no-color", str(DOCKERFILE)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0 and not result.stdout.strip(), result.stdout + result.stderr


def test_shellcheck_finds_nothing_in_the_deploy_scripts() -> None:
    scripts = sorted((ROOT / "deploy").glob("*.sh"))
    assert CONTAINER_CHECK in scripts
    result = subprocess.run(
        [_tool("shellcheck"), *map(str, scripts)], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_dockerfile_shape() -> None:
    """What the issue asks of the image, where a lint cannot see it."""
    instructions = _dockerfile_instructions()
    assert instructions[0] == ("ARG", "BASE_IMAGE=python:3.12-slim")
    stages = [i for i, (keyword, _) in enumerate(instructions) if keyword == "FROM"]
    assert len(stages) == 2 and all(
        instructions[i][1].startswith("${BASE_IMAGE}") for i in stages
    ), "two stages, both on the BASE_IMAGE argument"
    build = [f"{keyword} {rest}" for keyword, rest in instructions[stages[0] : stages[1]]]
    runtime = [f"{keyword} {rest}" for keyword, rest in instructions[stages[1] :]]

    def index(lines: list[str], pattern: str) -> int:
        return next(i for i, line in enumerate(lines) if re.search(pattern, line))

    # Dependencies are installed from the lock, exactly (hash-checked, nothing resolved), and
    # before the code is copied: a code change keeps that layer.
    install = index(build, r"pip install")
    assert index(build, r"^COPY requirements\.lock ") < install < index(build, r"^COPY service")
    assert re.search(
        r"pip install (--\S+\s+)*--require-hashes\s+(--\S+\s+)*--no-deps\s+(--\S+\s+)*"
        r"-r requirements\.lock",
        build[install],
    ), build[install]
    assert not any("pip install" in line for line in runtime), "the runtime installs nothing"
    assert any(re.fullmatch(r"USER [1-9]\d*:[1-9]\d*", line) for line in runtime)
    assert any(line.startswith("HEALTHCHECK") and "/health" in line for line in runtime)
    assert runtime[-1] == 'CMD ["python3", "-m", "service"]', "exec form: python is PID 1"


def test_the_container_check_downloads_exactly_the_locked_files() -> None:
    script = re.sub(r"\\\n\s*", "", CONTAINER_CHECK.read_text(encoding="utf-8"))
    (download,) = [line for line in script.splitlines() if "pip download" in line]
    assert re.search(r"--require-hashes .*--no-deps .*-r /lock/requirements\.lock$", download)
    assert '"$REPO/requirements.lock"' in script  # its context copy for the rebuild


def test_dockerignore_lets_in_exactly_what_the_dockerfile_copies() -> None:
    patterns = [
        line.strip()
        for line in (ROOT / ".dockerignore").read_text(encoding="utf-8").splitlines()
        if line.strip() and not line.startswith("#")
    ]
    assert patterns[0] == "*", "an allow-list: everything is ignored unless let in"
    allowed = {p[1:].rstrip("/") for p in patterns if p.startswith("!")}
    copied = {
        rest.split()[0].rstrip("/")
        for keyword, rest in _dockerfile_instructions()
        if keyword == "COPY" and not rest.startswith("--from")
    }
    assert copied == allowed


# --- the dependency lock ---------------------------------------------------------------------

LOCK = ROOT / "requirements.lock"
PYPROJECT = ROOT / "pyproject.toml"
#: What regenerates the lock; uv writes it into the lock's header, docs/deployment.md shows it.
LOCK_COMMAND = (
    "uv pip compile pyproject.toml --universal --python-version 3.11 --generate-hashes"
    " --no-strip-extras --output-file requirements.lock"
)
#: Where the lock is judged: the image's platform with each Python it is built on (3.11 on
#: bookworm, 3.12 in python:3.12-slim, 3.13 on trixie), and, the lock being universal,
#: macOS and Windows too (so that a marker such as uvloop's is seen to be carried over).
LOCK_PLATFORMS = {
    "linux-x86_64": {"sys_platform": "linux", "platform_system": "Linux", "os_name": "posix",
                     "platform_machine": "x86_64"},
    "darwin-arm64": {"sys_platform": "darwin", "platform_system": "Darwin", "os_name": "posix",
                     "platform_machine": "arm64"},
    "win32-amd64": {"sys_platform": "win32", "platform_system": "Windows", "os_name": "nt",
                    "platform_machine": "AMD64"},
}  # fmt: skip
LOCK_PYTHONS = ["3.11", "3.12", "3.13"]
SHA256 = re.compile(r"sha256:[0-9a-f]{64}")


@dataclass(frozen=True)
class Pin:
    """One entry of the lock: ``name[extras]==version ; marker``, its hashes, its parents."""

    requirement: Requirement
    hashes: tuple[str, ...]
    via: tuple[str, ...]  # what needs it: canonical package names, or the project's name

    @property
    def name(self) -> str:
        return canonicalize_name(self.requirement.name)

    def applies(self, environment: dict[str, str]) -> bool:
        return self.requirement.marker is None or self.requirement.marker.evaluate(environment)


def _environments() -> dict[str, dict[str, str]]:
    return {
        f"{platform} CPython {python}": {
            **default_environment(),
            **values,
            "implementation_name": "cpython",
            "platform_python_implementation": "CPython",
            "python_version": python,
            "python_full_version": f"{python}.0",
            "implementation_version": f"{python}.0",
            "extra": "",
        }
        for platform, values in LOCK_PLATFORMS.items()
        for python in LOCK_PYTHONS
    }


def _parse_lock(text: str, project: str) -> tuple[list[str], list[Pin]]:
    """The header (the comments before the first entry) and the entries of a requirements lock."""
    header: list[str] = []
    entries: list[tuple[str, list[str]]] = []  # (requirement and options, comments after it)
    continued = False
    for line in text.splitlines():
        stripped = line.strip()
        part = stripped.removesuffix("\\").strip()
        if continued:  # a continuation line of the entry above
            entries[-1] = (f"{entries[-1][0]} {part}", entries[-1][1])
        elif stripped.startswith("#"):
            (entries[-1][1] if entries else header).append(stripped.lstrip("#").strip())
        elif stripped:
            entries.append((part, []))
        continued = stripped.endswith("\\")
    pins = []
    for entry, comments in entries:
        requirement = entry.partition(" --")[0]
        hashes = tuple(re.findall(r"--hash=(\S+)", entry))
        via = []
        for comment in comments:  # "via a", or "via" then one parent a line
            parent = comment[len("via") :] if comment.split()[:1] == ["via"] else comment
            parent = parent.strip().removesuffix("(pyproject.toml)").strip()
            if parent:
                via.append(project if parent == project else canonicalize_name(parent))
        pins.append(Pin(Requirement(requirement), hashes, tuple(via)))
    return header, pins


def _pinned_version(pin: Pin) -> str | None:
    specifiers = list(pin.requirement.specifier)
    if len(specifiers) == 1 and specifiers[0].operator == "==" and "*" not in specifiers[0].version:
        return specifiers[0].version
    return None


def lock_disagreements(pyproject: dict[str, Any], lock: str) -> list[str]:
    """Where the lock and pyproject.toml's [project.dependencies] disagree; empty if nowhere."""
    project = pyproject["project"]["name"]
    declared = [Requirement(text) for text in pyproject["project"]["dependencies"]]
    header, pins = _parse_lock(lock, project)
    problems = []
    if LOCK_COMMAND not in header:
        problems.append(f"the lock's header does not name the command `{LOCK_COMMAND}`")

    for pin in pins:
        if _pinned_version(pin) is None:
            problems.append(f"{pin.requirement}: not pinned to one version (==)")
        if not any(SHA256.fullmatch(value) for value in pin.hashes):
            problems.append(f"{pin.requirement}: no sha256 hash")

    # Every declared requirement, wherever its marker applies: exactly one pin, at a version
    # its specifier allows, with its extras; and a package only the project needs is pinned
    # where the project needs it, nowhere else.
    # (Each problem found in some environments is reported once, naming them.)
    where: dict[str, list[str]] = {}
    for environment_name, environment in _environments().items():
        found_here: list[str] = []
        applying = [pin for pin in pins if pin.applies(environment)]
        for name in sorted({pin.name for pin in applying}):
            if sum(pin.name == name for pin in applying) > 1:
                found_here.append(f"{name}: more than one pin for {{where}}")
        for requirement in declared:
            name = canonicalize_name(requirement.name)
            wanted = requirement.marker is None or requirement.marker.evaluate(environment)
            found = [pin for pin in applying if pin.name == name]
            if wanted and not found:
                found_here.append(f"{requirement}: not pinned for {{where}}")
            elif wanted:
                version = _pinned_version(found[0])
                if version and not requirement.specifier.contains(version, prereleases=True):
                    found_here.append(f"{requirement}: the lock pins {version} for {{where}}")
                if not requirement.extras <= found[0].requirement.extras:
                    found_here.append(
                        f"{requirement}: the lock's {found[0].requirement} lacks its extras"
                    )
            elif found and set(found[0].via) == {project}:
                found_here.append(
                    f"{requirement}: pinned for {{where}}, where its marker excludes it"
                )
        for problem in found_here:
            where.setdefault(problem, []).append(environment_name)
    problems += [problem.format(where=", ".join(names)) for problem, names in where.items()]

    # Every pin is needed: the declared requirements, and what they need, transitively
    # (the `# via` lines of each pin name what needs it).
    declared_names = {canonicalize_name(requirement.name) for requirement in declared}
    for pin in pins:
        if project in pin.via and pin.name not in declared_names:
            problems.append(f"{pin.requirement}: locked for {project}, which does not declare it")
    needed = set(declared_names)
    while grown := {p.name for p in pins if p.name not in needed and needed & set(p.via)}:
        needed |= grown
    problems += [
        f"{p.requirement}: nothing declared needs it" for p in pins if p.name not in needed
    ]
    return problems


def _pyproject() -> dict[str, Any]:
    return tomllib.loads(PYPROJECT.read_text(encoding="utf-8"))


def test_the_lock_agrees_with_pyproject() -> None:
    problems = lock_disagreements(_pyproject(), LOCK.read_text(encoding="utf-8"))
    assert not problems, (
        "requirements.lock and pyproject.toml disagree; regenerate the lock with "
        f"`{LOCK_COMMAND}` (docs/deployment.md):\n  " + "\n  ".join(problems)
    )


def test_the_lock_covers_the_image_pythons() -> None:
    """The numbers the lock is judged on are the ones pyproject.toml and the image promise."""
    minimum = next(iter(SpecifierSet(_pyproject()["project"]["requires-python"])))
    assert (minimum.operator, minimum.version) == (">=", LOCK_PYTHONS[0])
    assert f"--python-version {LOCK_PYTHONS[0]}" in LOCK_COMMAND and "--universal" in LOCK_COMMAND
    base = _dockerfile_instructions()[0][1]  # the default base: BASE_IMAGE=python:3.12-slim
    default = re.fullmatch(r"BASE_IMAGE=python:(\d+\.\d+)-slim", base)
    assert default and default[1] in LOCK_PYTHONS, base


def test_the_regenerate_command_is_documented() -> None:
    assert LOCK_COMMAND in (ROOT / "docs" / "deployment.md").read_text(encoding="utf-8")


#: How the two fall out of step: each changes (the declared dependencies, the lock's text),
#: and the check must name what it finds (a pattern one of its problems matches).
MUTATIONS: dict[str, tuple[Callable[[list[str], str], tuple[list[str], str]], str]] = {
    "a bound the pin no longer meets": (
        lambda deps, lock: (_replace(deps, "numpy", "numpy>=99"), lock),
        r"^numpy>=99: the lock pins \S+ for linux-x86_64 CPython 3\.11",
    ),
    "a dependency added, not locked": (
        lambda deps, lock: ([*deps, "rich>=13"], lock),
        r"^rich>=13: not pinned for linux-x86_64",
    ),
    "an extra added, not locked": (
        lambda deps, lock: (_replace(deps, "uvicorn", "uvicorn[standard]>=0.56"), lock),
        r"^uvicorn\[standard\]>=0\.56: the lock's uvicorn==\S+ lacks its extras",
    ),
    "a marker widened": (
        lambda deps, lock: (_replace(deps, "uvloop", "uvloop>=0.19"), lock),
        r"^uvloop>=0\.19: not pinned for win32-amd64",
    ),
    "a marker narrowed": (
        lambda deps, lock: (_replace(deps, "uvloop", "uvloop>=0.19; sys_platform=='linux'"), lock),
        r"^uvloop.*: pinned for darwin-arm64 .*, where its marker excludes it",
    ),
    "a dependency removed, still locked": (
        lambda deps, lock: (_replace(deps, "orjson", None), lock),
        r"^orjson==\S+: locked for rotation-service, which does not declare it",
    ),
    "a pin nothing needs": (
        lambda deps, lock: (deps, f"{lock}left-pad==1.0 --hash=sha256:{'0' * 64}\n# via nobody\n"),
        r"^left-pad==1\.0: nothing declared needs it",
    ),
    "a pin without a hash": (
        lambda deps, lock: (deps, re.sub(r"(?m)^(h11==\S+) \\\n(?:\s+--hash.*\n)+", r"\1\n", lock)),
        r"^h11==\S+: no sha256 hash",
    ),
    "a pin not pinned": (
        lambda deps, lock: (deps, lock.replace("\nh11==", "\nh11>=")),
        r"^h11>=\S+: not pinned to one version",
    ),
    "a needed pin missing": (
        lambda deps, lock: (deps, re.sub(r"(?ms)^httptools==.*?(?=^\S)", "", lock)),
        r"^httptools>=0\.6: not pinned for linux-x86_64 CPython 3\.11",
    ),
    "a header without the command": (
        lambda deps, lock: (deps, lock.replace("--generate-hashes ", "", 1)),
        r"^the lock's header does not name the command",
    ),
}  # fmt: skip


def _replace(dependencies: list[str], name: str, new: str | None) -> list[str]:
    kept = [d for d in dependencies if canonicalize_name(Requirement(d).name) != name]
    assert len(kept) == len(dependencies) - 1, f"{name} is not declared"
    return kept + ([new] if new else [])


@pytest.mark.parametrize("mutation", MUTATIONS)
def test_the_lock_check_finds(mutation: str) -> None:
    """The agreement check itself: each way out of step is caught, and named."""
    change, expected = MUTATIONS[mutation]
    pyproject = _pyproject()
    lock = LOCK.read_text(encoding="utf-8")
    assert not any(re.search(expected, problem) for problem in lock_disagreements(pyproject, lock))
    pyproject["project"]["dependencies"], lock = change(pyproject["project"]["dependencies"], lock)
    problems = lock_disagreements(pyproject, lock)
    assert any(re.search(expected, problem) for problem in problems), problems
