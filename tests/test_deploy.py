"""The deployment files, checked offline: the Kubernetes manifest, the Dockerfile, the scripts.

The manifest is validated against the Kubernetes API schemas that the
kubernetes-validate package carries, and cross-checked against the app (its
probes must hit real endpoints) and against the image (port, user, variables).
The Dockerfile and the container check script are linted with hadolint and
shellcheck (both shipped as binaries by PyPI packages of the test extra); a
missing linter fails the test. The image itself is built and run by
deploy/container-check.sh, a separate, slow check (see docs/deployment.md).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml
from fastapi.testclient import TestClient
from kubernetes_validate import utils as kubernetes_validate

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


def test_the_grace_period_covers_the_drain() -> None:
    pod = _one("Deployment")["spec"]["template"]["spec"]
    container = _container()
    env = {item["name"]: item["value"] for item in container["env"]}
    drain = Settings(graceful_timeout=int(env["ROTATION_GRACEFUL_TIMEOUT"])).graceful_timeout
    pre_stop = container["lifecycle"]["preStop"]["sleep"]["seconds"]
    assert pre_stop + drain < pod["terminationGracePeriodSeconds"]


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
