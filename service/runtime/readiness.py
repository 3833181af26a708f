"""What ``GET /ready`` means: the app has answered one real rotation request correctly.

At startup (the ASGI lifespan) the app sends itself a conversion of a quarter
turn about z, in process, through its whole middleware stack: request
validation, the numpy core and the JSON writer all run once, and the answer
is checked (the access log shows it, with user agent
``rotation-service-self-test``; the metrics do not count it). Only then
does ``/ready`` answer 200, so a load balancer or a readiness probe sends no
traffic to a process whose math does not work (a broken numpy build, say); a
failed self-test fails startup, and uvicorn exits with an error.

Not ready again from the moment shutdown begins: the stop signal itself marks
it (:mod:`.shutdown`), so ``/ready`` answers 503 through uvicorn's lame duck
and drain, before the listener closes.
"""

from __future__ import annotations

import math
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

import orjson
from fastapi import FastAPI
from starlette.types import Message

from .key_guard import TRUSTED
from .metrics import UNCOUNTED_KEY
from .shutdown import not_ready_on_signal

_SELF_TEST_PATH = "/v1/rotations/convert"
_SELF_TEST_BODY = (
    b'{"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": true},'
    b' "output": {"include": ["quaternion"]}}'
)
SELF_TEST_USER_AGENT = "rotation-service-self-test"
_EXPECTED_WXYZ = (math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4))


class SelfTestError(RuntimeError):
    """The startup self-test got a wrong answer: the process must not serve."""


async def self_test(application: FastAPI) -> None:
    """One conversion through the app; :class:`SelfTestError` unless it is right."""
    scope = {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": "POST",
        "scheme": "http",
        "path": _SELF_TEST_PATH,
        "raw_path": _SELF_TEST_PATH.encode(),
        "root_path": "",
        "query_string": b"",
        "headers": [
            (b"content-type", b"application/json"),
            (b"content-length", str(len(_SELF_TEST_BODY)).encode()),
            (b"user-agent", SELF_TEST_USER_AGENT.encode()),
        ],
        "client": None,
        "server": None,
        # In the access log, not in the metrics; let through the API key check.
        "state": {UNCOUNTED_KEY: True, TRUSTED: True},
    }
    sent: list[Message] = []

    async def receive() -> Message:
        return {"type": "http.request", "body": _SELF_TEST_BODY, "more_body": False}

    async def send(message: Message) -> None:
        sent.append(message)

    await application(scope, receive, send)
    status = next((m["status"] for m in sent if m["type"] == "http.response.start"), None)
    body = b"".join(m.get("body", b"") for m in sent if m["type"] == "http.response.body")
    try:
        wxyz = orjson.loads(body)["rotation"]["quaternion"]["wxyz"]
        right = status == 200 and all(
            math.isclose(got, want, abs_tol=1e-15)
            for got, want in zip(wxyz, _EXPECTED_WXYZ, strict=True)
        )
    except (orjson.JSONDecodeError, KeyError, TypeError, ValueError):
        right = False
    if not right:
        raise SelfTestError(
            f"startup self-test: POST {_SELF_TEST_PATH} answered {status} {body[:300]!r}, "
            f"expected 200 with wxyz {list(_EXPECTED_WXYZ)}"
        )


@asynccontextmanager
async def readiness(application: FastAPI) -> AsyncIterator[None]:
    """The lifespan: ready after the self-test passes, not ready once shutdown begins."""
    await self_test(application)

    def mark_not_ready() -> None:
        application.state.ready = False

    application.state.ready = True
    with not_ready_on_signal(mark_not_ready):
        yield
    application.state.ready = False
