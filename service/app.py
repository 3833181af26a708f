"""The ASGI application: wiring only (routers, error handlers)."""

from __future__ import annotations

from fastapi import FastAPI


def create_app() -> FastAPI:
    application = FastAPI(title="Rotation service", version="1.0.0")

    @application.get("/health", tags=["health"], summary="Liveness")
    async def health() -> dict[str, str]:
        return {"status": "ok"}

    return application


app = create_app()
