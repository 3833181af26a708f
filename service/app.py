"""The ASGI application: wiring only (settings, routers, error handlers, the spec)."""

from __future__ import annotations

from fastapi import FastAPI

from .api_docs import build_openapi
from .docs import install_docs
from .errors import install_error_handlers
from .routes import quaternions, rotations
from .schemas.health import Health
from .settings import Settings, get_settings


def create_app(settings: Settings | None = None) -> FastAPI:
    # No redirect from a trailing slash: a 307 with an empty body is not an answer
    # an SDK expects; the path is simply not found (problem+json 404).
    application = FastAPI(
        title="Rotation service",
        version="1.0.0",
        redirect_slashes=False,
        # /docs and /redoc from local assets (service.docs), not FastAPI's CDN pages.
        docs_url=None,
        redoc_url=None,
        # Operation ids name SDK functions: `health`, not FastAPI's `health_health_get`.
        generate_unique_id_function=lambda route: route.name,
    )
    application.state.settings = settings or get_settings()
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

    application.openapi = lambda: build_openapi(application)  # type: ignore[method-assign]
    return application


app = create_app()
