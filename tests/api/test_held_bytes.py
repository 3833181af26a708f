"""The body bytes a worker holds are given back when a request ends, whatever its answer."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from service.app import create_app
from service.runtime.settings import Settings

CONVERT = "/v1/rotations/convert"
QUARTER_TURN = b'{"rotation": {"type": "quaternion", "wxyz": [0.7071, 0, 0, 0.7071]}}'


@pytest.mark.parametrize(
    ("body", "media_type", "status"),
    [
        (QUARTER_TURN, "application/json", 200),
        (b'{"rotation": {"type": "quaternion", "wxyz": [0, 0, 0, 0]}}', "application/json", 422),
        (b'{"rotation": ', "application/json", 400),
        (b" " * 2000, "application/json", 413),
        (b"\x93NUMPY", "application/x-npy", 422),
    ],
    ids=["200", "422", "400", "413", "npy-422"],
)
def test_what_a_request_held_is_given_back_after_its_answer(
    body: bytes, media_type: str, status: int
) -> None:
    app = create_app(Settings(max_body_bytes=1000, max_inflight_bytes=1000))
    held = app.state.limits.held
    with TestClient(app) as client:
        for _ in range(3):  # three times the bound in all: each gives its bytes back
            response = client.post(CONVERT, content=body, headers={"content-type": media_type})
            assert response.status_code == status
            assert held.now == 0


def test_one_body_at_the_limit_always_fits_the_default_bound() -> None:
    # The bound is at least the body limit (checked at start), by default four of them.
    settings = Settings()
    assert settings.max_inflight_bytes >= 2 * settings.max_body_bytes
    held = create_app(settings).state.limits.held
    assert held.limit == settings.max_inflight_bytes
