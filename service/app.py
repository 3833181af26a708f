"""The ASGI application: wiring only (settings, routers, error handlers, the spec)."""

from __future__ import annotations

from fastapi import FastAPI, Request
from starlette.middleware.cors import CORSMiddleware

from . import _blas  # noqa: F401  (first: before numpy is imported)
from .api_docs import build_openapi
from .docs import install_docs
from .errors import PROBLEM_MEDIA_TYPE, ProblemError, install_error_handlers
from .logging_json import AccessLogMiddleware
from .readiness import readiness
from .routes import quaternions, rotations
from .schemas.health import Health, Ready
from .settings import Settings, get_settings


def create_app(settings: Settings | None = None) -> FastAPI:
    # No redirect from a trailing slash: a 307 with an empty body is not an answer
    # an SDK expects; the path is simply not found (problem+json 404).
    application = FastAPI(
        title="Rotation service",
        version="1.0.0",
        redirect_slashes=False,
        lifespan=readiness,
        # /docs and /redoc from local assets (service.docs), not FastAPI's CDN pages.
        docs_url=None,
        redoc_url=None,
        # Operation ids name SDK functions: `health`, not FastAPI's `health_health_get`.
        generate_unique_id_function=lambda route: route.name,
    )
    settings = settings or get_settings()
    application.state.settings = settings
    application.state.ready = False
    install_error_handlers(application)
    install_docs(application)
    application.include_router(rotations.router)
    application.include_router(quaternions.router)

    @application.get(
        "/health",
        tags=["health"],
        summary="Liveness",
        description='Answers {"status": "ok"} while the process serves requests.',
        response_model=Health,
    )
    async def health() -> Health:
        return Health(status="ok")

    @application.get(
        "/ready",
        tags=["health"],
        summary="Readiness",
        description='Answers {"status": "ready"} once the app has started and its startup '
        "self-test (one rotation conversion, checked) has passed; 503 (problem+json) before "
        "that and once shutdown has begun. For load balancers and readiness probes; "
        "`/health` is the liveness probe.",
        response_model=Ready,
        responses={
            503: {
                "description": "Starting or stopping: send no traffic yet.",
                "content": {
                    PROBLEM_MEDIA_TYPE: {"schema": {"$ref": "#/components/schemas/Problem"}}
                },
            }
        },
    )
    async def ready(request: Request) -> Ready:
        if not request.app.state.ready:
            raise ProblemError(503, "the service is starting or stopping", title="Not ready")
        return Ready(status="ready")

    # Middleware added last runs first: the access log sees every answer, CORS ones too.
    if settings.cors_origins:
        application.add_middleware(
            CORSMiddleware,
            allow_origins=settings.cors_origins,
            allow_methods=["GET", "POST"],
            allow_headers=["Content-Type"],
            max_age=600,
        )
    if settings.access_log:
        application.add_middleware(AccessLogMiddleware)

    application.openapi = lambda: build_openapi(application)  # type: ignore[method-assign]
    return application


app = create_app()
