from __future__ import annotations

from typing import Literal

from pydantic import Field

from .base import ResponseModel


class Health(ResponseModel):
    """The process is alive."""

    status: Literal["ok"] = Field(
        description="Always 'ok' while the process serves.", examples=["ok"]
    )
