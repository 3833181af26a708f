"""ROTATION_REQUEST_TIMEOUT against a live server: a request past it is answered (a 422
problem naming the limit) within a second of it, while the worker serves others.

On both HTTP stacks and with one and two workers. The body is modest (a compose of
3e5 rotations of two kinds taking turns, 16 MB: over a second of work on this
machine, several times the 0.2 s deadline), and every bound is generous: the
answer within deadline + 1 s of the upload's end, never a speed asserted.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator

import httpx
import pytest

from tests.live_server import STACKS, running_server

DEADLINE = 0.2
#: How long past the deadline the answer may come, on a slow machine.
SLACK = 1.0
_PAIR = (
    b'{"type": "quaternion", "wxyz": [0.5, 0.5, 0.5, 0.5]}, '
    b'{"type": "quaternion", "xyzw": [0.5, 0.5, 0.5, 0.5]}'
)
BODY = b'{"rotations": [' + b", ".join([_PAIR] * 150_000) + b"]}"


@pytest.fixture(
    scope="module",
    params=[(stack, workers) for stack in sorted(STACKS) for workers in (1, 2)],
    ids=lambda param: f"{param[0]}-{param[1]}w",
)
def base(request: pytest.FixtureRequest) -> Iterator[str]:
    stack, workers = request.param
    env = {"ROTATION_REQUEST_TIMEOUT": str(DEADLINE), "ROTATION_WORKERS": str(workers)}
    with running_server(env, stack=stack) as url:
        yield url


def test_past_the_deadline_the_answer_comes_within_a_second_while_others_are_served(
    base: str,
) -> None:
    uploaded: list[float] = []

    def body() -> Iterator[bytes]:
        yield BODY
        uploaded.append(time.monotonic())  # handed to the socket whole

    served: list[tuple[float, int]] = []  # when each /health answer came, and its status
    stop = threading.Event()

    def poll() -> None:
        with httpx.Client(base_url=base, timeout=30) as client:
            while not stop.is_set():
                status = client.get("/health").status_code
                served.append((time.monotonic(), status))
                time.sleep(0.01)

    poller = threading.Thread(target=poll)
    poller.start()
    try:
        with httpx.Client(base_url=base, timeout=60) as client:
            started = time.monotonic()
            answer = client.post(
                "/v1/rotations/compose",
                content=body(),
                headers={"content-type": "application/json"},
            )
            answered = time.monotonic()
    finally:
        stop.set()
        poller.join()
    assert answer.status_code == 422, answer.text
    assert answer.headers["content-type"] == "application/problem+json"
    problem = answer.json()
    assert problem["title"] == "Work limit exceeded"
    assert "ROTATION_REQUEST_TIMEOUT" in problem["detail"]
    assert f"{DEADLINE:g} s" in problem["detail"]
    assert answered - uploaded[0] <= DEADLINE + SLACK
    during = [status for at, status in served if started < at < answered]
    assert during and set(during) == {200}, served


def test_an_honest_request_is_answered_as_before(base: str) -> None:
    small = b'{"rotations": [' + b", ".join([_PAIR] * 10) + b"]}"
    answer = httpx.post(
        f"{base}/v1/rotations/compose",
        content=small,
        headers={"content-type": "application/json"},
        timeout=30,
    )
    assert answer.status_code == 200, answer.text
    # And the worker that refused the large one goes on serving after it.
    assert httpx.get(f"{base}/health", timeout=30).status_code == 200
