"""Fixtures: the real app behind a checking TestClient, with default or small limits."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from service.app import create_app
from service.runtime.settings import Settings
from tests.api import CheckedClient

DEFAULT_MAX_BATCH = 1_000_000
DEFAULT_MAX_BODY_BYTES = 64 * 1024 * 1024

#: The limits of the ``small_client`` app.
SMALL_MAX_BATCH = 3
SMALL_MAX_BODY_BYTES = 4096

MakeClient = Callable[..., CheckedClient]


def _client(**limits: int) -> CheckedClient:
    settings = Settings(
        max_batch=limits.get("max_batch", DEFAULT_MAX_BATCH),
        max_body_bytes=limits.get("max_body_bytes", DEFAULT_MAX_BODY_BYTES),
    )
    return CheckedClient(create_app(settings))


@pytest.fixture(scope="session")
def client() -> CheckedClient:
    """The app with the contract's default limits (given explicitly, not from the env)."""
    return _client()


@pytest.fixture(scope="session")
def small_client() -> CheckedClient:
    """The app with small limits, for 413 tests: max_batch 3, max_body_bytes 4096."""
    return _client(max_batch=SMALL_MAX_BATCH, max_body_bytes=SMALL_MAX_BODY_BYTES)


@pytest.fixture
def make_client() -> MakeClient:
    """A factory: ``make_client(max_batch=..., max_body_bytes=...)``."""
    return _client
