"""Runtime settings, read once from the environment (prefix ``ROTATION_``).

Every setting is documented in the README with its environment variable.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Literal

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="ROTATION_", extra="ignore")

    host: str = Field("127.0.0.1", description="Interface to bind (ROTATION_HOST).")
    port: int = Field(8000, ge=0, le=65535, description="TCP port (ROTATION_PORT).")
    workers: int = Field(1, ge=1, description="uvicorn worker processes (ROTATION_WORKERS).")
    max_batch: int = Field(
        1_000_000,
        ge=1,
        description="Longest list allowed anywhere in a request: batch N, and the lengths "
        "of rotations, factors and terms (ROTATION_MAX_BATCH). One more is 413.",
    )
    max_body_bytes: int = Field(
        64 * 1024 * 1024,
        ge=1,
        description="Largest request body in bytes, counted as it streams in "
        "(ROTATION_MAX_BODY_BYTES). One more is 413.",
    )
    log_level: Literal["critical", "error", "warning", "info", "debug"] = Field(
        "info", description="uvicorn log level (ROTATION_LOG_LEVEL)."
    )


@lru_cache
def get_settings() -> Settings:
    return Settings()
