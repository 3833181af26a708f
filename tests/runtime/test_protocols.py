"""A request that asks for an upgrade the server does not speak is answered as HTTP/1.1,
its body included, on both HTTP stacks (uvicorn's httptools protocol lost the body:
service/runtime/protocols.py)."""

from __future__ import annotations

import json
import socket
import time
from collections.abc import Iterator

import pytest

from tests.live_server import STACKS, running_server

BODY = b'{"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": true}}'
HEAD = (
    b"POST /v1/rotations/convert HTTP/1.1\r\nHost: test\r\nContent-Type: application/json\r\n"
    b"Upgrade: h2c\r\nConnection: Upgrade, HTTP2-Settings\r\n"
    b"HTTP2-Settings: AAMAAABkAAQCAAAAAAIAAAAA\r\n"
)
HEALTH = b"GET /health HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n"


@pytest.fixture(scope="module", params=sorted(STACKS))
def port(request: pytest.FixtureRequest) -> Iterator[int]:
    with running_server(stack=request.param) as base:
        yield int(base.rsplit(":", 1)[1])


def exchange(port: int, pieces: list[bytes]) -> bytes:
    """Send ``pieces`` (a pause between them), then read until the server closes."""
    with socket.create_connection(("127.0.0.1", port), timeout=10) as connection:
        for piece in pieces:
            connection.sendall(piece)
            time.sleep(0.05)
        received = b""
        while chunk := connection.recv(65536):
            received += chunk
    return received


def answers(received: bytes) -> list[tuple[bytes, bytes]]:
    """(status line, body) of each answer of a connection, in order."""
    found = []
    while received:
        head, _, rest = received.partition(b"\r\n\r\n")
        length = next(
            int(line.split(b":", 1)[1])
            for line in head.split(b"\r\n")
            if line.lower().startswith(b"content-length:")
        )
        found.append((head.split(b"\r\n", 1)[0], rest[:length]))
        received = rest[length:]
    return found


def check_convert(answer: tuple[bytes, bytes]) -> None:
    status, body = answer
    assert status.startswith(b"HTTP/1.1 200"), answer
    wxyz = json.loads(body)["rotation"]["quaternion"]["wxyz"]
    assert wxyz == [0.7071067811865476, 0.0, 0.0, 0.7071067811865476]


def test_a_content_length_body_after_a_declined_upgrade(port: int) -> None:
    request = HEAD + b"Content-Length: %d\r\n\r\n" % len(BODY) + BODY
    first, second = answers(exchange(port, [request, HEALTH]))
    check_convert(first)
    assert second == (b"HTTP/1.1 200 OK", b'{"status":"ok"}')


def test_a_chunked_body_in_pieces_after_a_declined_upgrade(port: int) -> None:
    head = HEAD + b"Transfer-Encoding: chunked\r\n\r\n"
    chunks = [b"%x\r\n%s\r\n" % (len(part), part) for part in (BODY[:30], BODY[30:])]
    received = exchange(
        port, [head, chunks[0][:7], chunks[0][7:] + chunks[1], b"0\r\n\r\n" + HEALTH]
    )
    first, second = answers(received)
    check_convert(first)
    assert second[0] == b"HTTP/1.1 200 OK"


def test_pipelined_in_one_packet(port: int) -> None:
    request = HEAD + b"Content-Length: %d\r\n\r\n" % len(BODY) + BODY
    first, second = answers(exchange(port, [request + HEALTH]))
    check_convert(first)
    assert second[0] == b"HTTP/1.1 200 OK"
