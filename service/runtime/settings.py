"""Runtime settings, read once from the environment (prefix ``ROTATION_``).

Every setting is documented in docs/deployment.md's Settings table with its
environment variable (a test keeps the two in step).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Annotated, Any, Literal
from urllib.parse import urlsplit

from pydantic import Field, field_validator, model_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict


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
    body_timeout: float = Field(
        30.0,
        gt=0,
        le=3600,
        description="Seconds a request body may go without a byte arriving "
        "(ROTATION_BODY_TIMEOUT); then the answer is 408 and the connection is closed.",
    )
    http: Literal["httptools", "h11"] = Field(
        "httptools",
        description="HTTP/1.1 implementation (ROTATION_HTTP): httptools (C, the default) or "
        "h11 (pure Python).",
    )
    loop: Literal["uvloop", "asyncio"] = Field(
        "uvloop",
        description="Event loop (ROTATION_LOOP): uvloop (libuv, the default) or asyncio "
        "(the standard library's).",
    )
    log_level: Literal["critical", "error", "warning", "info", "debug"] = Field(
        "info", description="Level of the service's and uvicorn's logs (ROTATION_LOG_LEVEL)."
    )
    access_log: bool = Field(
        True,
        description="One JSON line per request, at level info, written after the response "
        "is sent (ROTATION_ACCESS_LOG).",
    )
    metrics: bool = Field(
        True,
        description="GET /metrics in the Prometheus text format, and the counting behind it "
        "(ROTATION_METRICS).",
    )
    cors_origins: Annotated[list[str], NoDecode] = Field(
        default_factory=list,
        description="Browser origins allowed by CORS, comma-separated, or * for any "
        "(ROTATION_CORS_ORIGINS). Empty (the default): no CORS headers at all.",
    )
    graceful_timeout: int = Field(
        8,
        ge=0,
        description="Seconds a stopping worker waits for requests in flight before it "
        "closes them (ROTATION_GRACEFUL_TIMEOUT); keep it below the orchestrator's grace "
        "period (docker stop: 10 s by default).",
    )
    keep_alive_timeout: int = Field(
        5,
        ge=1,
        description="Seconds an idle keep-alive connection stays open "
        "(ROTATION_KEEP_ALIVE_TIMEOUT); behind a load balancer, make it longer than the "
        "balancer's idle timeout.",
    )
    forwarded_allow_ips: str = Field(
        "127.0.0.1",
        description="Comma-separated proxy addresses (or *) whose X-Forwarded-For and "
        "X-Forwarded-Proto are trusted for the client address in the access log "
        "(ROTATION_FORWARDED_ALLOW_IPS).",
    )
    # Bodies (hostile load)
    min_upload_rate: float = Field(
        8192.0,
        ge=0,
        description="Bytes a second a request body must arrive at, on average since its "
        "start, once the grace period is over (ROTATION_MIN_UPLOAD_RATE); slower is 408 and "
        "the connection is closed. 0: no minimum (the body timeout still applies).",
    )
    upload_grace: float = Field(
        10.0,
        gt=0,  # at 0 a body would be late before its first byte could arrive
        le=3600,
        description="Seconds a request body may take before the minimum upload rate "
        "applies (ROTATION_UPLOAD_GRACE), for slow starts and small bodies.",
    )
    max_inflight_bytes: int = Field(
        256 * 1024 * 1024,
        ge=1,
        description="Request body bytes a worker may hold at once, counted as they arrive "
        "and held until the request is answered (ROTATION_MAX_INFLIGHT_BYTES); a body "
        "that would pass it is 503 with Retry-After, and the connection is closed. At "
        "least ROTATION_MAX_BODY_BYTES.",
    )
    request_timeout: float = Field(
        60.0,
        ge=0,
        le=86400,
        description="Seconds of wall time a request's work may take, from the end of its "
        "upload to the end of its answer: parsing, validation, computation and writing "
        "(ROTATION_REQUEST_TIMEOUT); past it the answer is 422 (Work limit exceeded), or, "
        "once a streamed answer has begun, the answer is cut short. 0: no limit.",
    )
    # Connections (hostile load)
    header_timeout: float = Field(
        10.0,
        gt=0,
        le=3600,
        description="Seconds a request head may take to arrive whole, from the connection's "
        "start or from a later request's first byte (ROTATION_HEADER_TIMEOUT); then the "
        "connection is closed (with a 408 if part of the head came).",
    )
    max_connections: int = Field(
        1000,
        ge=1,
        description="Open connections per worker (ROTATION_MAX_CONNECTIONS); one more is "
        "answered 503 at once, unread, and closed. Keep it below the file limit (ulimit -n), which "
        "is per process.",
    )
    connection_max_age: int = Field(
        60,
        ge=1,
        description="Seconds after which a keep-alive connection's next answer says "
        "Connection: close, 0 to 10 % early (ROTATION_CONNECTION_MAX_AGE), so clients "
        "reconnect and spread over the workers again.",
    )
    connection_max_requests: int = Field(
        100,
        ge=1,
        description="Requests per keep-alive connection; the last is answered with "
        "Connection: close (ROTATION_CONNECTION_MAX_REQUESTS).",
    )

    # Shutdown (hostile load)
    lame_duck: int = Field(
        0,
        ge=0,
        le=60,
        description="Seconds a stopping worker keeps its listener open after SIGTERM, "
        "answering /ready with 503 and closing each connection after its next answer, "
        "before the graceful timeout's drain begins (ROTATION_LAME_DUCK); 0 (the default) "
        "closes the listener at once. Lame duck plus graceful timeout must stay below the "
        "orchestrator's grace period.",
    )

    # API keys (service.runtime.api_keys, service.runtime.key_guard)
    api_keys_file: Path | None = Field(
        None,
        description="File of named API keys, one name:sha256-hex a line "
        "(ROTATION_API_KEYS_FILE); when set, every path but the open ones needs a key "
        "in Authorization: Bearer or X-API-Key, else 401. Read again when it changes.",
    )
    metrics_keyed: bool = Field(
        False,
        description="GET /metrics needs an API key too (ROTATION_METRICS_KEYED); only "
        "with ROTATION_API_KEYS_FILE.",
    )

    @field_validator("cors_origins", mode="before")
    @classmethod
    def _split_origins(cls, value: Any) -> Any:
        # Comma-separated in the environment; a list when given in code.
        if isinstance(value, str):
            return [part.strip() for part in value.split(",") if part.strip()]
        return value

    @field_validator("cors_origins")
    @classmethod
    def _check_origins(cls, origins: list[str]) -> list[str]:
        for origin in origins:
            if origin == "*":
                continue
            parts = urlsplit(origin)
            # A browser's Origin header is scheme://host[:port], never with a path:
            # "https://app.example/" would silently match nothing.
            if (
                parts.scheme not in ("http", "https")
                or not parts.netloc
                or parts.path
                or parts.query
                or parts.fragment
            ):
                raise ValueError(
                    f"CORS origin {origin!r} is not of the form scheme://host[:port] "
                    "(no path, no trailing slash) or *"
                )
        return origins

    @model_validator(mode="after")
    def _check_inflight(self) -> Settings:
        # Below the body limit, a body within the limit could never be answered.
        if self.max_inflight_bytes < self.max_body_bytes:
            raise ValueError(
                f"max_inflight_bytes ({self.max_inflight_bytes}) is below max_body_bytes "
                f"({self.max_body_bytes}): a body within the limit could never be held"
            )
        return self


@lru_cache
def get_settings() -> Settings:
    return Settings()
