#!/usr/bin/env bash
# The container check: build the Dockerfile and prove the image, without a Docker engine.
#
#   sudo deploy/container-check.sh [--keep] [--cache DIR]
#
# 1. makes a local base image: debootstrap of Debian bookworm (minbase, with
#    python3, python3-venv, python3-pip, ca-certificates), tarred, podman import
#    (DEBIAN_SUITE=trixie for Debian 13 and its Python 3.13 instead);
# 2. downloads the locked wheels (requirements.lock, hash-checked, --no-deps)
#    with that base's own pip, so that the build itself needs no package index
#    (PIP_NO_INDEX=1, the wheels mounted; the Dockerfile installs from the lock);
# 3. builds the Dockerfile with buildah (chroot isolation, --pull=never), then
#    once more after a code change, to show the dependency layer is reused;
# 4. runs the image with podman (read-only root, two workers, host network on
#    127.0.0.1 only: no network rules made) and checks with curl: /health,
#    /ready, a rotation conversion, /metrics summed over both workers, the
#    uid of every process (not root), the image's HEALTHCHECK, the JSON
#    access log;
# 5. stops it (podman stop = SIGTERM) while a large request is in flight, and
#    checks that the request still gets its full answer and the exit is clean.
#
# Slow (a few minutes, most of it debootstrap): run it by hand or in a release
# job, not with the tests. Needs root and Debian's packages debootstrap,
# buildah, podman, runc and curl. Everything lives under one temporary folder
# (podman's and buildah's own --root/--runroot included) that is removed at the
# end; --keep keeps it, --cache DIR keeps the base tarball and the wheels in DIR
# for the next run. Exits non-zero at the first check that fails.
set -euo pipefail

REPO=$(cd "$(dirname "$0")/.." && pwd)
KEEP=0
CACHE=""
while (($#)); do
    case "$1" in
        --keep) KEEP=1 ;;
        --cache) CACHE=$(mkdir -p "$2" && cd "$2" && pwd); shift ;;
        *) echo "usage: $0 [--keep] [--cache DIR]" >&2; exit 2 ;;
    esac
    shift
done

SUITE=${DEBIAN_SUITE:-bookworm}
BASE=localhost/rotation-base:$SUITE
IMAGE=localhost/rotation-service:check
NAME=rotation-check-$$
STORAGE_DRIVER=${STORAGE_DRIVER:-overlay}  # or vfs, where overlay mounts are not allowed (slow)
LIMITS=(--ulimit nofile=1024:1024 --ulimit nproc=1024:1024)
START=$SECONDS

step() { printf '\n== [%4ds] %s\n' "$((SECONDS - START))" "$*"; }
ok() { printf '   ok: %s\n' "$*"; }
fail() { printf '   FAILED: %s\n' "$*" >&2; exit 1; }

for tool in debootstrap buildah podman runc curl python3 tar; do
    command -v "$tool" >/dev/null || fail "$tool is missing (apt-get install debootstrap buildah podman runc curl)"
done
[[ $(id -u) == 0 ]] || fail "run as root (debootstrap, and podman's own storage)"

WORK=$(mktemp -d "${TMPDIR:-/var/tmp}/rotation-container-check.XXXXXX")
STORE=(--root "$WORK/storage" --runroot "$WORK/run" --storage-driver "$STORAGE_DRIVER")
BUILDAH=(buildah "${STORE[@]}")
PODMAN=(podman_quiet "${STORE[@]}" --tmpdir "$WORK/podman-tmp" --runtime runc
    --cgroup-manager=cgroupfs --events-backend=file)

# Without systemd, podman cannot schedule the image's HEALTHCHECK periodically: it
# says so at every start and stop (and runs the container all the same). That
# noise is dropped here; `podman healthcheck run` below runs the check once.
podman_quiet() {
    podman "$@" 2> >(grep -v 'unable to get systemd connection to .* healthchecks' >&2)
}

network_state() {
    { iptables-save 2>/dev/null | grep -v '^#' || true
      nft list ruleset 2>/dev/null || true
      ip -brief link 2>/dev/null | awk '{print $1}' || true; } | sort
}
NETWORK_BEFORE=$(network_state)

cleanup() {
    local status=$?
    "${PODMAN[@]}" rm --force --time 0 "$NAME" >/dev/null 2>&1 || true
    if ((KEEP)); then
        echo "kept: $WORK (podman ${STORE[*]} ...)"
    else
        "${PODMAN[@]}" system reset --force >/dev/null 2>&1 || true
        # Whatever overlay mount the reset left, deepest first, before the folder goes.
        findmnt -rn -o TARGET | grep "^$WORK/" | sort -r | xargs -r umount || true
        rm -rf "$WORK"
        [[ ! -e $WORK ]] || { echo "could not remove $WORK"; status=1; }
    fi
    if [[ $(network_state) == "$NETWORK_BEFORE" ]]; then
        echo "network rules and links: unchanged"
    else
        echo "network rules or links CHANGED:"; diff <(echo "$NETWORK_BEFORE") <(network_state) || true
        status=1
    fi
    ((status == 0)) && echo "container check: PASSED in $((SECONDS - START)) s" \
        || echo "container check: FAILED (exit $status)"
    exit "$status"
}
trap cleanup EXIT

free_port() {
    python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# --- 1. a local base image ----------------------------------------------------------
step "base image $BASE: debootstrap $SUITE (minbase), tar, podman import"
BASE_TAR=${CACHE:-$WORK}/rootfs-$SUITE.tar
if [[ -s $BASE_TAR ]]; then
    ok "reusing $BASE_TAR"
else
    # The Debian mirror this machine's apt uses, if it names one; else debootstrap's default.
    MIRROR=${DEBIAN_MIRROR:-$(grep -h -m1 -oP '^URIs:\s*\K\S+' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -n1 || true)}
    debootstrap --variant=minbase --include=python3,python3-venv,python3-pip,ca-certificates \
        "$SUITE" "$WORK/rootfs" ${MIRROR:+"$MIRROR"} >"$WORK/debootstrap.log" 2>&1 \
        || { tail -n 20 "$WORK/debootstrap.log"; fail "debootstrap"; }
    rm -rf "$WORK/rootfs/var/cache/apt/archives/"*.deb "$WORK/rootfs/var/lib/apt/lists/"*
    tar --numeric-owner -C "$WORK/rootfs" -cf "$BASE_TAR" .
    rm -rf "$WORK/rootfs"
fi
"${PODMAN[@]}" import --quiet "$BASE_TAR" "$BASE" >/dev/null
ok "$("${PODMAN[@]}" run --rm --network host "${LIMITS[@]}" "$BASE" python3 --version) in $BASE"

# --- 2. the dependency wheels, for an offline build ---------------------------------
step "the locked wheels (requirements.lock), downloaded by the base's own pip, hash-checked"
# Exactly the lock's files for the base's Python and platform (its markers evaluated
# there; --no-deps: nothing resolved), each checked against the lock's hashes, so that
# the build itself needs no package index. The folder is named by the lock's digest:
# with --cache, a changed lock gets a folder of its own (and the old one goes).
LOCK=$REPO/requirements.lock
LOCK_DIGEST=$(sha256sum "$LOCK" | cut -c1-12)
WHEELS=${CACHE:-$WORK}/wheels-$SUITE-$LOCK_DIGEST
find "${CACHE:-$WORK}" -maxdepth 1 -name "wheels-$SUITE-*" ! -path "$WHEELS" -exec rm -rf {} +
mkdir -p "$WHEELS"
# The host's trust store and index settings, since this download goes out through
# the host's network (which may sit behind a TLS-inspecting proxy the base cannot know).
HOST_CA=${PIP_CERT:-/etc/ssl/certs/ca-certificates.crt}
"${PODMAN[@]}" run --rm --network host "${LIMITS[@]}" -v "$WHEELS:/wheels" \
    -v "$LOCK:/lock/requirements.lock:ro" -v "$HOST_CA:/etc/host-ca.crt:ro" -e PIP_CERT=/etc/host-ca.crt \
    ${PIP_INDEX_URL:+-e PIP_INDEX_URL} "$BASE" \
    python3 -m pip download --quiet --disable-pip-version-check --require-hashes --no-deps \
    --only-binary=:all: --dest /wheels -r /lock/requirements.lock
# Every file in the folder is one of the lock's (by its sha256), and nothing else is there.
for wheel in "$WHEELS"/*; do
    [[ $wheel == *.whl ]] || fail "not a wheel: $wheel"
    grep -q -- "--hash=sha256:$(sha256sum "$wheel" | cut -d' ' -f1)" "$LOCK" \
        || fail "$(basename "$wheel") is not in requirements.lock (by its sha256)"
done
ok "$(find "$WHEELS" -name '*.whl' | wc -l) wheels, each in the lock by its sha256: $(find "$WHEELS" -name '*.whl' -printf '%f\n' | sed -E 's/-(py|cp)[0-9].*//' | sort | tr '\n' ' ')"

# --- 3. build ---------------------------------------------------------------------------
build() {  # build CONTEXT LOG
    "${BUILDAH[@]}" bud --isolation chroot --pull=never --layers --format docker "${LIMITS[@]}" \
        --build-arg BASE_IMAGE="$BASE" --build-arg PIP_NO_INDEX=1 --build-arg PIP_FIND_LINKS=/wheels \
        --volume "$WHEELS:/wheels:ro" --tag "$IMAGE" --file "$1/Dockerfile" "$1" >"$2" 2>&1 \
        || { tail -n 40 "$2"; fail "buildah bud (log above)"; }
    grep -E '^(\[[0-9]+/[0-9]+\] )?STEP [0-9]+/[0-9]+|^--> Using cache' "$2" | cut -c1-150 \
        | sed 's/^/   /' || true
}
step "buildah bud --isolation chroot --pull=never --build-arg BASE_IMAGE=$BASE (context: the repository)"
build "$REPO" "$WORK/build.log"
ok "built $IMAGE: $("${PODMAN[@]}" image inspect --format '{{.Size}}' "$IMAGE" | awk '{printf "%.0f MB", $1 / 1e6}'), $("${PODMAN[@]}" image inspect --format '{{len .RootFS.Layers}}' "$IMAGE") layers"
CONTENTS=$("${PODMAN[@]}" run --rm --network host "${LIMITS[@]}" "$IMAGE" \
    sh -c 'ls /app; ls /opt/venv/bin | grep -c "^pip" || true')
[[ $(echo "$CONTENTS" | head -n1) == service && $(echo "$CONTENTS" | wc -l) == 2 ]] \
    || fail "/app should hold only service/ (the .dockerignore allow-list): $CONTENTS"
[[ $(echo "$CONTENTS" | tail -n1) == 0 ]] || fail "pip is still in the runtime's venv"
ok "/app holds only service/ (.dockerignore), no pip in the runtime venv"

step "rebuild after a code change: the dependency layer must come from the cache"
mkdir -p "$WORK/context"
cp -r "$REPO/Dockerfile" "$REPO/.dockerignore" "$REPO/requirements.lock" "$REPO/service" "$WORK/context/"
mkdir -p "$WORK/context/docs" && cp "$REPO/docs/conventions.md" "$WORK/context/docs/"
echo "# a code change" >>"$WORK/context/service/__init__.py"
build "$WORK/context" "$WORK/rebuild.log"
grep -A1 -E 'STEP [0-9]+/[0-9]+: RUN /opt/venv/bin/pip install .*--require-hashes' "$WORK/rebuild.log" | grep -q 'Using cache' \
    || fail "the dependency install ran again after a code-only change"
grep -A1 -E 'STEP [0-9]+/[0-9]+: COPY service' "$WORK/rebuild.log" | grep -q 'Using cache' \
    && fail "the code layer was not rebuilt after a code change"
ok "dependency layer reused, code layer rebuilt"
build "$REPO" "$WORK/build-again.log" >/dev/null  # the tag back on the repository's own code

# --- 4. run and check -----------------------------------------------------------------------
PORT=$(free_port)
step "podman run $IMAGE: read-only root, ROTATION_WORKERS=2, on 127.0.0.1:$PORT"
"${PODMAN[@]}" run --detach --name "$NAME" --network host --read-only "${LIMITS[@]}" \
    -e ROTATION_HOST=127.0.0.1 -e ROTATION_PORT="$PORT" -e ROTATION_WORKERS=2 "$IMAGE" >/dev/null
URL=http://127.0.0.1:$PORT
for _ in $(seq 1 100); do
    curl -fsS "$URL/ready" >/dev/null 2>&1 && break
    [[ $("${PODMAN[@]}" inspect --format '{{.State.Running}}' "$NAME") == true ]] \
        || { "${PODMAN[@]}" logs "$NAME"; fail "the container exited"; }
    sleep 0.3
done

check_json() {  # check_json LABEL BODY PYTHON-EXPRESSION-ON-b
    python3 -c "import json, sys; b = json.loads(sys.argv[1]); assert $3, b" "$2" \
        || fail "$1: unexpected answer $2"
    ok "$1 -> $2"
}
check_json "GET /health" "$(curl -fsS "$URL/health")" 'b == {"status": "ok"}'
check_json "GET /ready" "$(curl -fsS "$URL/ready")" 'b == {"status": "ready"}'
check_json "POST /v1/rotations/convert (90 deg about z)" "$(curl -fsS "$URL/v1/rotations/convert" \
    -H 'Content-Type: application/json' \
    -d '{"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": true}, "output": {"include": ["quaternion", "euler"], "degrees": true}}')" \
    'b["rotation"]["quaternion"]["wxyz"] == [0.5 ** 0.5, 0.0, 0.0, 0.5 ** 0.5] and b["rotation"]["euler"]["angles"] == [90.0, 0.0, 0.0]'
check_json "GET /openapi.json: the conventions page is its description" \
    "$(curl -fsS "$URL/openapi.json" | python3 -c 'import json, sys
described = json.load(sys.stdin)["info"]["description"]
page = open(sys.argv[1], encoding="utf-8").read()
print(json.dumps({"characters": len(described), "is docs/conventions.md": described == page}))' \
    "$REPO/docs/conventions.md")" \
    'b["is docs/conventions.md"]'
check_json "POST with a zero quaternion (problem+json)" "$(curl -sS "$URL/v1/rotations/convert" \
    -H 'Content-Type: application/json' -d '{"rotation": {"type": "quaternion", "wxyz": [0, 0, 0, 0]}}')" \
    'b["status"] == 422 and b["errors"][0]["pointer"] == "/rotation/wxyz"'
# Four more conversions, spread over both workers by the kernel; /metrics (answered by either)
# sums every worker's counts from the multiprocess files in the tmpfs /tmp of the read-only root.
for _ in 1 2 3 4; do
    curl -fsS -o /dev/null "$URL/v1/rotations/convert" -H 'Content-Type: application/json' \
        -d '{"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}}'
done
sleep 0.5  # each worker flushes its tally of answered requests within 0.2 s
METRICS=$(curl -fsS "$URL/metrics")
CONVERTED=$(echo "$METRICS" | awk '/^rotation_requests_total\{route="\/v1\/rotations\/convert",status="200"\}/ {print $2}')
INVALID=$(echo "$METRICS" | awk '/^rotation_rejections_total\{reason="invalid"\}/ {print $2}')
[[ $CONVERTED == 5.0 && $INVALID == 1.0 ]] \
    || fail "/metrics: convert 200 = '$CONVERTED' (expected 5.0), invalid = '$INVALID' (expected 1.0)"
ok "GET /metrics: rotation_requests_total{convert, 200} = $CONVERTED, rotation_rejections_total{invalid} = $INVALID"

UIDS=$("${PODMAN[@]}" top "$NAME" huser pid args | tail -n +2)
printf '   %s\n' "${UIDS//$'\n'/$'\n'   }"
[[ $(echo "$UIDS" | grep -c spawn_main) == 2 ]] || fail "expected 2 worker processes"
echo "$UIDS" | awk '$1 != "10001" {bad = 1} END {exit bad}' || fail "a process does not run as uid 10001"
# shellcheck disable=SC2016  # expanded inside the container
INSIDE=$("${PODMAN[@]}" exec "$NAME" sh -c 'echo "$(id -u):$(id -g) $(id -un)"')
[[ $INSIDE == "10001:10001 rotation" ]] || fail "exec in the container is $INSIDE"
ok "every process runs as uid 10001 (host view); inside: $INSIDE"

HEALTHCHECK=$("${PODMAN[@]}" image inspect --format '{{json .Config.Healthcheck.Test}}' "$IMAGE")
[[ $HEALTHCHECK == *"/health"* ]] || fail "the image has no HEALTHCHECK on /health: $HEALTHCHECK"
"${PODMAN[@]}" healthcheck run "$NAME" >/dev/null || fail "podman healthcheck run"
ok "HEALTHCHECK ${HEALTHCHECK:0:60}... passes (podman healthcheck run)"

ACCESS=$("${PODMAN[@]}" logs "$NAME" 2>&1 | python3 -c '
import json, sys
lines = [json.loads(line) for line in sys.stdin if line.strip()]  # every line is JSON
hits = [e for e in lines if e["logger"] == "service.access" and e["path"] == "/v1/rotations/convert"
        and e["status"] == 200 and e["user_agent"].startswith("curl/")]
assert hits, lines
print(len(lines), "lines, all JSON; e.g.", json.dumps(hits[0]))
') || fail "the access log is not JSON lines with the conversion in it"
ok "logs: $ACCESS"

# --- 5. stop while a request is in flight ---------------------------------------------------
step "podman stop (SIGTERM) while a 1,000,000-vector apply is in flight: it must finish"
python3 -c '
import json, sys
body = {"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 0.5}, "vectors": [[1.0, 2.0, 3.0]] * 1_000_000}
json.dump(body, open(sys.argv[1], "w"))' "$WORK/big.json"
# The 17 MB body is sent at 6 MB/s, so SIGTERM comes while it is still arriving:
# at full speed the service answers it in well under a second, before the stop.
curl -sS -o "$WORK/big.out" -w '%{http_code} %{size_download}\n' -H 'Content-Type: application/json' \
    --limit-rate 6M --data-binary @"$WORK/big.json" "$URL/v1/rotations/apply" >"$WORK/big.status" &
CURL_PID=$!
sleep 1
STOP_START=$SECONDS
"${PODMAN[@]}" stop --time 30 "$NAME" >/dev/null
wait "$CURL_PID" || fail "curl of the in-flight request failed: $(cat "$WORK/big.status")"
read -r CODE SIZE <"$WORK/big.status"
[[ $CODE == 200 ]] || fail "in-flight request answered $CODE"
python3 -c 'import json, sys; v = json.load(open(sys.argv[1]))["vectors"]; assert len(v) == 1_000_000, len(v)' \
    "$WORK/big.out" || fail "in-flight answer incomplete"
EXIT=$("${PODMAN[@]}" inspect --format '{{.State.ExitCode}}' "$NAME")
ORDER=$("${PODMAN[@]}" logs "$NAME" 2>&1 | python3 -c '
import json, sys
messages = [(e["message"], e.get("status")) for e in map(json.loads, sys.stdin)]
sigterm = next(i for i, (m, _) in enumerate(messages) if m.startswith("Received SIGTERM"))
apply = next(i for i, (m, s) in enumerate(messages) if m.startswith("POST /v1/rotations/apply"))
finished = sum(m.startswith("Finished server process") for m, _ in messages)
assert sigterm < apply and finished == 2, messages[sigterm:]
print(f"SIGTERM logged at line {sigterm + 1}, the apply answered at line {apply + 1}, {finished} workers finished")
') || fail "the log does not show the request answered after SIGTERM"
[[ $EXIT == 0 ]] || fail "exit code $EXIT"
ok "in-flight request answered 200 with all $SIZE bytes; $ORDER"
ok "stopped in $((SECONDS - STOP_START)) s, exit code $EXIT"
