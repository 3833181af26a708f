from __future__ import annotations

from typing import Literal

from pydantic import Field

from .base import ResponseModel


class Health(ResponseModel):
    """The process is alive."""

    status: Literal["ok"] = Field(
        description="Always 'ok' while the process serves.", examples=["ok"]
    )


class Ready(ResponseModel):
    """The process has started and takes requests; while it starts or stops, 503 instead."""

    status: Literal["ready"] = Field(
        description="Always 'ready' when the answer is 200.", examples=["ready"]
    )
