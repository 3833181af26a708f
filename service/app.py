"""The ASGI application: wiring only (settings, routers, error handlers, the spec)."""

from __future__ import annotations

from fastapi import FastAPI
from starlette.middleware.cors import CORSMiddleware

from .api import health
from .api.docs_pages import install_docs
from .api.endpoint import Limits, router
from .api.errors import install_error_handlers
from .api.openapi import build_openapi
from .api.operations import quaternions, rotations
from .runtime import blas  # noqa: F401  (first: before numpy is imported)
from .runtime.metrics import metrics_endpoint
from .runtime.observe import ObservingMiddleware
from .runtime.readiness import readiness
from .runtime.settings import Settings, get_settings


def create_app(settings: Settings | None = None) -> FastAPI:
    # No redirect from a trailing slash: a 307 with an empty body is not an answer
    # an SDK expects; the path is simply not found (problem+json 404).
    application = FastAPI(
        title="Rotation service",
        version="1.1.0",
        redirect_slashes=False,
        lifespan=readiness,
        # /docs and /redoc from local assets (service.api.docs_pages), not FastAPI's CDN pages.
        docs_url=None,
        redoc_url=None,
        # Operation ids name SDK functions: `health`, not FastAPI's `health_health_get`.
        generate_unique_id_function=lambda route: route.name,
    )
    settings = settings or get_settings()
    application.state.settings = settings
    application.state.limits = Limits(
        max_batch=settings.max_batch,
        max_body_bytes=settings.max_body_bytes,
        body_timeout=settings.body_timeout,
    )
    application.state.ready = False
    install_error_handlers(application)
    install_docs(application)
    application.include_router(router(rotations.PREFIX, "rotations", rotations.OPERATIONS))
    application.include_router(router(quaternions.PREFIX, "quaternions", quaternions.OPERATIONS))
    operations = (*rotations.OPERATIONS, *quaternions.OPERATIONS)
    application.include_router(health.router)

    # Middleware added last runs first: the access log and the metrics see every answer,
    # CORS ones too.
    if settings.cors_origins:
        application.add_middleware(
            CORSMiddleware,
            allow_origins=settings.cors_origins,
            allow_methods=["GET", "POST"],
            allow_headers=["Content-Type"],
            max_age=600,
        )
    if settings.metrics:
        application.add_route("/metrics", metrics_endpoint, ["GET"], include_in_schema=False)
    if settings.access_log or settings.metrics:
        application.add_middleware(
            ObservingMiddleware, access_log=settings.access_log, count=settings.metrics
        )

    application.openapi = lambda: build_openapi(application, operations)  # type: ignore[method-assign]
    return application


app = create_app()
