"""GET /health (liveness) and GET /ready (readiness)."""

from __future__ import annotations

from fastapi import APIRouter, Request

from ..wire.problems import PROBLEM_MEDIA_TYPE, ProblemError
from .schemas.health import Health, Ready

router = APIRouter(tags=["health"])


@router.get(
    "/health",
    summary="Liveness",
    description='Answers {"status": "ok"} while the process serves requests.',
    response_model=Health,
)
async def health() -> Health:
    return Health(status="ok")


@router.get(
    "/ready",
    summary="Readiness",
    description='Answers {"status": "ready"} once the app has started and its startup '
    "self-test (one rotation conversion, checked) has passed; 503 (problem+json) before "
    "that and once shutdown has begun. For load balancers and readiness probes; "
    "`/health` is the liveness probe.",
    response_model=Ready,
    responses={
        503: {
            "description": "Starting or stopping: send no traffic yet.",
            "content": {PROBLEM_MEDIA_TYPE: {"schema": {"$ref": "#/components/schemas/Problem"}}},
        }
    },
)
async def ready(request: Request) -> Ready:
    if not request.app.state.ready:
        raise ProblemError(503, "the service is starting or stopping", title="Not ready")
    return Ready(status="ready")
