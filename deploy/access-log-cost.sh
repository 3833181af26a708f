#!/usr/bin/env bash
# What the JSON access log costs a small request, counted, not timed.
#
#   deploy/access-log-cost.sh [REQUESTS]      (default 300; about 10 minutes)
#
# Runs the server under valgrind's callgrind three ways: no access log
# (ROTATION_ACCESS_LOG=false), uvicorn's own plain-text access log (what
# `python -m service` wrote before the JSON one), and the JSON access log
# (`python -m service` as shipped). For each it sends REQUESTS requests over HTTP
# on 127.0.0.1 from one keep-alive client outside valgrind, and prints the
# instructions the server process spent per request (a run with 0 requests is
# subtracted: startup and shutdown cancel out). Instruction counts do not depend
# on what else the machine is doing, unlike requests per second.
set -euo pipefail
cd "$(dirname "$0")/.."
REQUESTS=${1:-300}
PY=.venv/bin/python
export PYTHONHASHSEED=0 OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1  # repeatable counts
LOG=$(mktemp)
trap 'rm -f "$LOG"' EXIT

instructions() {  # MODE N PATH -> instructions the server process ran
    local mode=$1 n=$2 path=$3 port pid
    port=$("$PY" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
    local server=("$PY" -m service)
    local access=true
    case $mode in
        off) access=false ;;
        uvicorn-text) access=false; server=("$PY" -m uvicorn service.app:app --port "$port") ;;
        json) ;;
    esac
    ROTATION_PORT=$port ROTATION_ACCESS_LOG=$access \
        valgrind --tool=callgrind --callgrind-out-file=/dev/null "${server[@]}" >"$LOG" 2>&1 &
    pid=$!
    "$PY" - "$port" "$n" "$path" <<'EOF'
import sys, time
import httpx
port, n, path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
base = f"http://127.0.0.1:{port}"
deadline = time.monotonic() + 300
while True:
    try:
        if httpx.get(base + "/ready", timeout=5).status_code == 200:
            break
    except httpx.HTTPError:
        pass
    if time.monotonic() > deadline:
        sys.exit("the server under valgrind did not get ready in 300 s")
    time.sleep(0.5)
body = b'{"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 0.5}, "output": {"include": ["quaternion"]}}'
with httpx.Client(base_url=base, timeout=60) as client:
    for _ in range(n):
        if path.startswith("/v1"):
            response = client.post(path, content=body, headers={"content-type": "application/json"})
        else:
            response = client.get(path)
        assert response.status_code == 200, response.text
EOF
    kill -TERM "$pid"
    wait "$pid" || true
    grep -oP 'Collected : \K\d+' "$LOG" | head -n1
}

printf '%-24s %-13s %s\n' path "access log" "instructions per request (server process)"
for path in /health /v1/rotations/convert; do
    for mode in off uvicorn-text json; do
        idle=$(instructions "$mode" 0 "$path")
        busy=$(instructions "$mode" "$REQUESTS" "$path")
        printf '%-24s %-13s %d\n' "$path" "$mode" $(((busy - idle) / REQUESTS))
    done
done
