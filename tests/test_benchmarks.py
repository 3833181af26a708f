"""The benchmark scripts work: run.py end to end in its smoke mode, and the
profile summary's arithmetic. Their figures are never asserted here (timing
belongs to the benchmark, not to a unit test)."""

from __future__ import annotations

import json
import math
import re
import socket
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))

import profile_small  # noqa: E402
import run as benchmark  # noqa: E402


def test_the_benchmark_measures_every_target_and_exits_zero(tmp_path: Path) -> None:
    results = tmp_path / "results.json"
    done = subprocess.run(
        [sys.executable, str(BENCHMARKS / "run.py"), "--smoke", "--json", str(results)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    report = json.loads(results.read_text())
    assert report["errors"] == []
    targets = [row["target"] for row in report["rows"]]
    assert targets == [
        "small convert vs plain FastAPI GET, stock uvicorn",
        "small convert vs GET /health",
        "small apply vs GET /health",
        "convert with metrics vs without",
        "apply 1e3 JSON vs in-process plain",
        "apply 1e3 JSON peak memory / body",
        "convert 1e3 JSON peak memory / body",
        "apply 1e3 .npy throughput",
        "apply 1e3 .npy peak memory / body",
        "convert, 2 workers vs 1",
    ]
    assert all(math.isfinite(row["ratio"]) and row["ratio"] >= 0 for row in report["rows"])
    assert "targets met in this run" in done.stdout


def test_the_exactness_benchmark_counts_and_times_and_exits_zero() -> None:
    done = subprocess.run(
        [sys.executable, str(BENCHMARKS / "exact.py"), "--smoke"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "every whole degree, zyx intrinsic" in done.stdout
    assert "1,000 rotations (ms)" in done.stdout
    # The core's column: every grid 100 % (its figures are the benchmark's to report).
    assert re.findall(r"(\d+\.\d+)%\s+\d+\.\d+%", done.stdout)[:4] == ["100.00"] * 4


def test_listening_sockets_counts_the_listeners_of_a_port() -> None:
    with socket.socket() as listener:
        listener.bind(("127.0.0.1", 0))
        port = listener.getsockname()[1]
        assert benchmark.listening_sockets(port) == 0  # bound, not listening
        listener.listen()
        assert benchmark.listening_sockets(port) == 1


OUTER = "main (service/runtime/serve.py:80);run (uvicorn/main.py:655)"
RAW = "\n".join(
    [
        f"{OUTER};handle (service/api/endpoint.py:10);apply (service/core/operations.py:385) 6",
        f"{OUTER};handle (service/api/endpoint.py:10);model_validate_json (pydantic/main.py:700) 3",
        f"{OUTER};write (asyncio/selector_events.py:1) 1",
    ]
)


def test_a_sample_counts_for_its_innermost_layer() -> None:
    total, layers, functions = profile_small.summarise(RAW)
    assert total == 10
    assert layers == {
        "service core: the math (service/core)": 6,
        "request validation (pydantic)": 3,
        "event loop, socket I/O (uvloop, or asyncio)": 1,
    }
    assert functions["apply (service/core/operations.py)"] == 6


@pytest.mark.parametrize(
    ("file", "layer"),
    [
        ("service/api/rotations.py", "service API: representations, operations (service/api)"),
        ("service/api/endpoint.py", "service HTTP layer (endpoint, validation, wire)"),
        ("service/wire/body.py", "service HTTP layer (endpoint, validation, wire)"),
        ("h11/_connection.py", "uvicorn: HTTP/1.1 (httptools, or h11)"),
        ("uvloop/__init__.py", "event loop, socket I/O (uvloop, or asyncio)"),
        ("starlette/routing.py", "FastAPI and Starlette: routing, middleware"),
        ("starlette/responses.py", "JSON answer (orjson) and response object"),
        ("threading.py", None),
    ],
)
def test_layers_by_file(file: str, layer: str | None) -> None:
    assert profile_small.layer_of(file) == layer


@pytest.mark.parametrize(
    "command",
    [
        ["motion.py", "--keyframes", "10", "--queries", "100", "--repeat", "1"],
        ["many_rotations.py", "--n", "200", "--repeat", "1"],
        ["conventions.py", "--repeat", "1"],
    ],
)
def test_the_operation_benchmarks_run(command: list[str]) -> None:
    """Each runs through a live server and prints its rows (the figures mean nothing here)."""
    done = subprocess.run(
        [sys.executable, str(BENCHMARKS / command[0]), *command[1:]],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert len(re.findall(r" m?s / ", done.stdout)) >= 5, done.stdout


def test_the_deadline_benchmark_runs() -> None:
    done = subprocess.run(
        [sys.executable, str(BENCHMARKS / "deadline.py"), "--smoke"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert len(re.findall(r"checked / unchecked: [0-9.]+ x", done.stdout)) == 4, done.stdout


def test_the_axes_benchmark_checks_its_answers_and_exits_zero() -> None:
    done = subprocess.run(
        [sys.executable, str(BENCHMARKS / "axes.py"), "--smoke"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "npy convert of 1000, opencv → opengl vs no axes" in done.stdout
