"""A large answer written past its deadline is cut short, however it is held up."""

from __future__ import annotations

import asyncio
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from service.core import Deadline, DeadlineExceededError
from service.wire.responses import PiecesResponse, json_response


class _Blocks:
    """An answer's array computed a block at a time, as service.api.rotations.Column is."""

    def __init__(self, blocks: int) -> None:
        self.count = blocks
        self.made = 0

    def blocks(self) -> Iterator[np.ndarray]:
        for _ in range(self.count):
            self.made += 1
            yield np.ones((1 << 14, 3))


def _send(messages: list[dict[str, Any]], stall_after: int | None = None) -> Any:
    async def send(message: dict[str, Any]) -> None:
        messages.append(message)
        if stall_after is not None and len(messages) > stall_after:
            await asyncio.sleep(3600)  # a client that stopped reading (flow control)

    return send


async def _receive() -> dict[str, Any]:
    return {"type": "http.disconnect"}


def _past() -> Deadline:
    deadline = Deadline(0.05)
    deadline._end -= 1
    return deadline


def test_blocks_are_not_computed_past_the_deadline() -> None:
    blocks = _Blocks(100)
    response = json_response({"vectors": blocks}, deadline=_past())
    messages: list[dict[str, Any]] = []
    with pytest.raises(DeadlineExceededError):
        asyncio.run(response({"type": "http"}, _receive, _send(messages)))
    assert messages[0]["status"] == 200  # sent: the answer can only end short
    assert blocks.made <= 1
    assert not any(m.get("more_body") is False for m in messages)  # never completed


def test_a_client_that_stops_reading_is_cut_off_at_the_deadline() -> None:
    parts = [b"x" * 1000] * 10
    response = PiecesResponse(parts, "application/json", {}, deadline=Deadline(0.2))
    messages: list[dict[str, Any]] = []

    async def run() -> None:
        # Bounded generously: the deadline ends it, never this timeout.
        await asyncio.wait_for(response({"type": "http"}, _receive, _send(messages, 2)), 30)

    with pytest.raises(DeadlineExceededError):
        asyncio.run(run())
    assert not any(m.get("more_body") is False for m in messages)


def test_an_answer_within_its_deadline_is_whole() -> None:
    blocks = _Blocks(3)
    response = json_response({"vectors": blocks}, deadline=Deadline(3600))
    messages: list[dict[str, Any]] = []
    asyncio.run(response({"type": "http"}, _receive, _send(messages)))
    assert messages[-1]["more_body"] is False and blocks.made == 3
