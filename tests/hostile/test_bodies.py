"""Hostile request bodies against a live server: memory follows the bytes received.

Each test starts ``python -m service`` and measures its worker processes from
``/proc/<pid>/status`` (VmRSS now, VmHWM its peak). Slow (seconds each), bounded.
"""

from __future__ import annotations

import io
import json
import select
import socket
import threading
import time
from collections import Counter
from contextlib import suppress

import httpx
import numpy as np
import pytest

from tests.hostile.servers import Server, memory, serving
from tests.live_server import STACKS

MiB = 1024 * 1024
CONVERT = "/v1/rotations/convert"
APPLY = "/v1/rotations/apply"
QUARTER_TURN = b'{"rotation": {"type": "quaternion", "wxyz": [0.7071, 0, 0, 0.7071]}}'
#: The documented defaults (docs/deployment.md, Memory per worker).
MAX_INFLIGHT_BYTES = 256 * MiB
PROCESSING_FACTOR = 4


def head(path: str, length: int, extra: bytes = b"") -> bytes:
    return (
        b"POST %s HTTP/1.1\r\nHost: test\r\nContent-Type: application/json\r\n"
        b"Content-Length: %d\r\n%s\r\n" % (path.encode(), length, extra)
    )


def answer_of(sock: socket.socket, timeout: float = 10.0) -> bytes:
    """What the server sends until it closes the connection (its first MiB: the head and
    any problem; the rest of a large answer is read and let go)."""
    sock.settimeout(timeout)
    answer = bytearray()
    with suppress(ConnectionResetError):
        while chunk := sock.recv(1024 * 1024):
            if len(answer) < MiB:
                answer += chunk
    return bytes(answer)


def post(server: Server, body: bytes) -> httpx.Response:
    headers = {"content-type": "application/json"}
    return httpx.post(f"{server.base}{CONVERT}", content=body, headers=headers, timeout=10)


def padded(body: bytes, size: int) -> bytes:
    """``body`` followed by spaces up to ``size`` bytes: still the same JSON."""
    return body + b" " * (size - len(body))


@pytest.mark.parametrize("stack", sorted(STACKS))
def test_twenty_declared_64_mib_bodies_of_one_byte_cost_kilobytes(stack: str) -> None:
    with serving(stack) as server:
        (worker,) = server.workers()
        before, _ = memory(worker)
        sockets = [socket.create_connection(("127.0.0.1", server.port)) for _ in range(20)]
        try:
            for sock in sockets:
                sock.sendall(head(CONVERT, 64 * MiB) + b"{")
            time.sleep(1.0)  # each has been read, its one byte in a buffer
            during, peak = memory(worker)
            grown = during - before
            print(
                f"\n{stack}: 20 x 64 MiB declared, 1 byte sent: RSS {before / MiB:.1f} -> "
                f"{during / MiB:.1f} MiB (+{grown / MiB:.1f}), HWM {peak / MiB:.1f} MiB"
            )
            assert grown < 100 * 1000 * 1000
            assert httpx.get(f"{server.base}/health", timeout=5).status_code == 200
        finally:
            for sock in sockets:
                sock.close()


@pytest.mark.parametrize("stack", sorted(STACKS))
def test_a_trickling_client_is_cut_off_by_the_minimum_rate(stack: str) -> None:
    # A byte every 0.5 s: each well within the 5 s body timeout, but 2 bytes/s on
    # average, below the minimum of 1000 once the grace of 2 s is over.
    settings = {
        "ROTATION_BODY_TIMEOUT": "5",
        "ROTATION_MIN_UPLOAD_RATE": "1000",
        "ROTATION_UPLOAD_GRACE": "2",
    }
    with serving(stack, **settings) as server:
        sock = socket.create_connection(("127.0.0.1", server.port))
        with sock:
            start = time.monotonic()
            sock.sendall(head(CONVERT, 1000))
            answered = b""
            while time.monotonic() - start < 15 and not answered:
                try:
                    sock.sendall(b" ")
                except (BrokenPipeError, ConnectionResetError):
                    break
                readable, _, _ = select.select([sock], [], [], 0.5)
                if readable:
                    answered = answer_of(sock)
            took = time.monotonic() - start
            answered = answered or answer_of(sock)
        print(f"\n{stack}: trickle of 2 bytes/s cut off after {took:.2f} s")
        status_line, _, rest = answered.partition(b"\r\n")
        assert status_line.startswith(b"HTTP/1.1 408 "), answered[:300]
        headers, _, body = rest.partition(b"\r\n\r\n")
        assert b"connection: close" in headers.lower()
        assert b"content-type: application/problem+json" in headers.lower()
        assert "slower than 1000 bytes/s" in json.loads(body)["detail"]
        assert 1.9 < took < 4.0  # at the end of the grace, long before a byte is 5 s late
        assert post(server, QUARTER_TURN).status_code == 200


@pytest.mark.parametrize("stack", sorted(STACKS))
def test_past_the_bytes_held_is_503_with_retry_after_and_small_calls_still_served(
    stack: str,
) -> None:
    settings = {"ROTATION_MAX_BODY_BYTES": str(MiB), "ROTATION_MAX_INFLIGHT_BYTES": str(2 * MiB)}
    with serving(stack, **settings) as server:
        whole = padded(QUARTER_TURN, MiB)
        holders = [socket.create_connection(("127.0.0.1", server.port)) for _ in range(2)]
        for holder in holders:  # two bodies 900 kB into 1 MiB each: 1.8 MB of 2 MiB held
            holder.sendall(head(CONVERT, MiB, b"Connection: close\r\n") + whole[:900_000])
        time.sleep(0.5)
        third = padded(QUARTER_TURN, 300_000)
        with socket.create_connection(("127.0.0.1", server.port)) as refused:
            refused.sendall(head(CONVERT, len(third)) + third)
            answer = answer_of(refused)
        status_line, _, rest = answer.partition(b"\r\n")
        assert status_line.startswith(b"HTTP/1.1 503 "), answer[:300]
        headers, _, body = rest.partition(b"\r\n\r\n")
        assert b"retry-after: 2" in headers.lower()
        assert b"connection: close" in headers.lower()
        assert b"content-type: application/problem+json" in headers.lower()
        assert json.loads(body)["status"] == 503
        # A small call fits beside the two: served.
        assert post(server, QUARTER_TURN).status_code == 200
        for holder in holders:  # the two finish and are answered
            with holder:
                holder.sendall(whole[900_000:])
                assert answer_of(holder).startswith(b"HTTP/1.1 200 ")
        # Their bytes are given back: the body refused before now fits.
        assert post(server, third).status_code == 200


@pytest.mark.parametrize("stack", sorted(STACKS))
def test_a_client_that_hangs_up_mid_body_is_logged_and_counted_as_499(stack: str) -> None:
    with serving(stack) as server:
        time.sleep(0.5)
        seen = len(server.lines)  # the startup self-test's line is not the client's
        with socket.create_connection(("127.0.0.1", server.port)) as sock:
            sock.sendall(head(CONVERT, 1000) + QUARTER_TURN[:20])
            time.sleep(0.3)
        time.sleep(0.5)
        metrics = httpx.get(f"{server.base}/metrics", timeout=5).text
        time.sleep(0.5)  # the access lines are written in the background
        statuses = [
            entry["status"] for entry in server.access_lines(seen) if entry.get("path") == CONVERT
        ]
        assert statuses == [499]
        assert f'rotation_requests_total{{route="{CONVERT}",status="499"}} 1.0' in metrics
        assert 'rotation_rejections_total{reason="client_closed"} 1.0' in metrics
        assert 'status="500"' not in metrics


def _npy_apply(count: int) -> tuple[bytes, bytes]:
    """The head and ``.npy`` body of an apply of ``count`` vectors, its answer as ``.npy``."""
    vectors = np.random.default_rng(13).normal(size=(count, 3))
    buffer = io.BytesIO()
    np.save(buffer, vectors)
    body = buffer.getvalue()
    fields = b'{"rotation": {"type": "quaternion", "wxyz": [0.7071, 0, 0, 0.7071]}}'
    head = (
        b"POST %s HTTP/1.1\r\nHost: test\r\nContent-Type: application/x-npy\r\n"
        b"Accept: application/x-npy\r\nRotation-Request: %s\r\nConnection: close\r\n"
        b"Content-Length: %d\r\n\r\n" % (APPLY.encode(), fields, len(body))
    )
    return head, body


def test_fifty_61_mb_bodies_on_two_workers_stay_under_the_documented_bound() -> None:
    # .npy in and out, so that the seconds go to the bodies, not to JSON; on httptools
    # only, the production stack (h11 would parse 3 GB in pure Python).
    request_head, body = _npy_apply(2_540_000)
    assert 60_000_000 < len(body) <= 64 * MiB
    with serving("httptools", workers=2, ROTATION_MAX_BATCH="3000000") as server:
        workers = server.workers()
        assert len(workers) == 2
        at_rest = {pid: memory(pid)[0] for pid in workers}
        outcomes: list[str] = []

        def send() -> None:
            with socket.create_connection(("127.0.0.1", server.port)) as sock:
                # Refused mid-body, the send fails; the answer, if it came first, is read.
                with suppress(BrokenPipeError, ConnectionResetError):
                    sock.sendall(request_head)
                    sock.sendall(body)  # the one body, not a copy per thread
                answer = answer_of(sock, timeout=60)
            outcomes.append(answer[9:12].decode() if answer else "reset")

        start = time.monotonic()
        threads = [threading.Thread(target=send) for _ in range(50)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(timeout=120)
        took = time.monotonic() - start
        peaks = {pid: memory(pid)[1] for pid in workers}
    bound = PROCESSING_FACTOR * MAX_INFLIGHT_BYTES
    grown = {pid: peaks[pid] - at_rest[pid] for pid in workers}
    print(
        f"\n50 x {len(body) / 1e6:.0f} MB in {took:.1f} s: {dict(Counter(outcomes))}; peak "
        f"growth per worker {[round(g / MiB) for g in grown.values()]} MiB, "
        f"bound {bound // MiB} MiB"
    )
    assert len(outcomes) == 50
    assert set(outcomes) <= {"200", "503", "reset"}
    assert outcomes.count("200") >= 2  # served, while the bound turned the rest away
    assert outcomes.count("200") < 50
    assert all(growth < bound for growth in grown.values())
