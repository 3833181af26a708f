"""The ASGI application: wiring only (settings, routers, error handlers, the spec).

Requests pass, outermost first: the security headers (added to every answer,
see :mod:`service.runtime.headers`), the observing middleware (access line and
metrics, for every answer), CORS (when configured, for the API's paths only), the shutdown guard (a
request the server cuts off at shutdown is answered 503, see
:mod:`service.runtime.shutdown`), the API key check (when keys are configured,
see :mod:`service.runtime.key_guard`), the operations' dispatcher (a POST to an
operation's path is handled there, see :mod:`service.api.dispatch`), then
FastAPI's own stack for everything else (docs, spec, health, metrics, 404s).
The first five wrap FastAPI's stack from outside (:class:`ServiceApp`), so
that a small call pays for none of FastAPI's layers it does not use.
"""

from __future__ import annotations

from fastapi import FastAPI
from starlette.middleware import Middleware
from starlette.types import ASGIApp

from .api import health
from .api.converter_page import install_page
from .api.dispatch import OperationDispatcher
from .api.docs_pages import install_docs
from .api.endpoint import Limits, router, with_binary_forms
from .api.errors import install_error_handlers, shutting_down
from .api.openapi import build_openapi
from .api.operations import conventions, motion, quaternions, rotations, statistics
from .api.unauthorized import unauthorized
from .runtime import blas  # noqa: F401  (first: before numpy is imported)
from .runtime.api_keys import KeyRing
from .runtime.headers import ApiCORS, SecurityHeaders
from .runtime.key_guard import KeyGuard
from .runtime.metrics import metrics_endpoint
from .runtime.observe import ObservingMiddleware
from .runtime.readiness import readiness
from .runtime.settings import Settings, get_settings
from .runtime.shutdown import ShutdownMiddleware
from .runtime.upgrades import mend_stock_httptools

# Each operation that takes .npy, then its binary form (`rotations_convert_npy` at
# /v1/rotations/convert/npy): see Operation.binary_form.
ROTATION_OPERATIONS = with_binary_forms(
    (*rotations.OPERATIONS, *motion.OPERATIONS, *statistics.OPERATIONS)
)
OPERATIONS = (*ROTATION_OPERATIONS, *quaternions.OPERATIONS, *conventions.OPERATIONS)


class ServiceApp(FastAPI):
    """FastAPI, with ``front`` middleware outside its whole stack (outermost first)."""

    front: tuple[Middleware, ...] = ()

    def build_middleware_stack(self) -> ASGIApp:
        stack = super().build_middleware_stack()
        for middleware in reversed(self.front):
            stack = middleware.cls(stack, *middleware.args, **middleware.kwargs)
        return stack


def create_app(settings: Settings | None = None) -> ServiceApp:
    # No redirect from a trailing slash: a 307 with an empty body is not an answer
    # an SDK expects; the path is simply not found (problem+json 404).
    application = ServiceApp(
        title="Rotation service",
        version="1.1.0",
        redirect_slashes=False,
        lifespan=readiness,
        # /docs and /redoc from local assets (service.api.docs_pages), not FastAPI's CDN pages.
        docs_url=None,
        redoc_url=None,
        # Operation ids name SDK functions: `health`, not FastAPI's `health_health_get`.
        generate_unique_id_function=lambda route: route.name,
        # The service's own metrics are Prometheus's (/metrics); FastAPI's OpenTelemetry
        # hooks would look for a configured provider on every request.
        telemetry={"tracing": False, "metrics": False, "logs": False},
    )
    settings = settings or get_settings()
    application.state.settings = settings
    limits = Limits(
        max_batch=settings.max_batch,
        max_body_bytes=settings.max_body_bytes,
        body_timeout=settings.body_timeout,
        min_upload_rate=settings.min_upload_rate,
        upload_grace=settings.upload_grace,
        max_inflight_bytes=settings.max_inflight_bytes,
        request_timeout=settings.request_timeout or None,
    )
    application.state.limits = limits
    application.state.ready = False
    install_error_handlers(application)
    install_docs(application)
    install_page(application)
    application.include_router(router(rotations.PREFIX, "rotations", ROTATION_OPERATIONS))
    application.include_router(router(quaternions.PREFIX, "quaternions", quaternions.OPERATIONS))
    application.include_router(router(conventions.PREFIX, "conventions", conventions.OPERATIONS))
    application.include_router(health.router)
    if settings.metrics:
        application.add_route("/metrics", metrics_endpoint, ["GET"], include_in_schema=False)

    # Outermost: every answer carries them, the others' refusals included.
    front = [Middleware(SecurityHeaders)]
    if settings.access_log or settings.metrics:
        front.append(
            Middleware(
                ObservingMiddleware,
                access_log=settings.access_log,
                count=settings.metrics,
                routes=application.router.routes,
            )
        )
    if settings.cors_origins:
        front.append(
            Middleware(
                ApiCORS,
                allow_origins=settings.cors_origins,
                allow_methods=["GET", "POST"],
                allow_headers=["Content-Type", "Authorization", "X-API-Key"],
                max_age=600,
            )
        )
    # Inside the observing middleware (its 503 is logged and counted) and CORS (a
    # browser can read it).
    front.append(Middleware(ShutdownMiddleware, cut_off=shutting_down))
    if settings.api_keys_file is not None:
        # In front of the dispatcher, so one check covers the operations and FastAPI's routes.
        keys = KeyRing(settings.api_keys_file)
        front.append(
            Middleware(
                KeyGuard, keys=keys, refuse=unauthorized, metrics_keyed=settings.metrics_keyed
            )
        )
    front.append(Middleware(OperationDispatcher, operations=OPERATIONS, limits=limits))
    application.front = tuple(front)

    application.openapi = lambda: build_openapi(application, OPERATIONS)  # type: ignore[method-assign]
    return application


# Served as `uvicorn service.app:app`, uvicorn's own httptools protocol would lose the
# body of a request that offers an upgrade (Upgrade: h2c): mended before the first
# connection (service.runtime.upgrades).
mend_stock_httptools()
app = create_app()
