"""Swagger UI at /docs and ReDoc at /redoc, with their assets served by the app: no CDN.

FastAPI's own pages load Swagger UI, ReDoc and Google Fonts from public CDNs,
which a machine without internet access cannot reach, and which a page of
this service should not depend on. The assets (Swagger UI 5, the ReDoc 2
standalone bundle, a favicon) come from the ``fastapi-offline`` package, a
runtime dependency, and are served under ``/docs-assets``; the pages are
FastAPI's ``get_swagger_ui_html`` and ``get_redoc_html`` pointed at them.

Each page carries a Content-Security-Policy (:func:`policy`): scripts from the
app only, and Swagger UI's one inline script (which starts it) by a nonce new
for each answer; styles inline too (both libraries set styles from script);
fetches to the app only; never framed.
"""

from __future__ import annotations

import secrets
from importlib.resources import files
from pathlib import Path

from fastapi import FastAPI, Request
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles

DOCS_URL = "/docs"
REDOC_URL = "/redoc"
ASSETS_URL = "/docs-assets"


def policy(nonce: str | None = None) -> str:
    """The pages' Content-Security-Policy; ``nonce`` allows the inline scripts that carry it."""
    scripts = "'self'" + (f" 'nonce-{nonce}'" if nonce else "")
    return (
        f"default-src 'none'; script-src {scripts}; style-src 'self' 'unsafe-inline'; "
        "img-src 'self' data:; font-src 'self' data:; connect-src 'self'; "
        "worker-src 'self' blob:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
    )


def with_policy(page: HTMLResponse) -> HTMLResponse:
    """``page`` with its inline scripts given a fresh nonce, and the policy that allows it."""
    nonce = secrets.token_urlsafe(18)
    body = bytes(page.body).replace(b"<script>", f'<script nonce="{nonce}">'.encode())
    return HTMLResponse(body, headers={"content-security-policy": policy(nonce)})


def assets_directory() -> Path:
    """The folder holding swagger-ui-bundle.js, swagger-ui.css, redoc.standalone.js."""
    return Path(str(files("fastapi_offline").joinpath("static")))


def install_docs(app: FastAPI) -> None:
    """Serve the documentation pages and their assets (create the app with docs_url=None)."""
    openapi_url = app.openapi_url
    if openapi_url is None:
        raise ValueError("the documentation pages need the app's openapi_url")
    app.mount(ASSETS_URL, StaticFiles(directory=assets_directory()), name="docs-assets")

    def local(request: Request, path: str) -> str:
        # Behind a proxy that strips a prefix, links must carry it (ASGI root_path).
        return f"{request.scope.get('root_path', '')}{path}"

    @app.get(DOCS_URL, include_in_schema=False)
    async def swagger_ui(request: Request) -> HTMLResponse:
        page = get_swagger_ui_html(
            openapi_url=local(request, openapi_url),
            title=f"{app.title} - Swagger UI",
            swagger_js_url=local(request, f"{ASSETS_URL}/swagger-ui-bundle.js"),
            swagger_css_url=local(request, f"{ASSETS_URL}/swagger-ui.css"),
            swagger_favicon_url=local(request, f"{ASSETS_URL}/favicon.png"),
            oauth2_redirect_url=None,
            swagger_ui_parameters=app.swagger_ui_parameters,
        )
        return with_policy(page)

    @app.get(REDOC_URL, include_in_schema=False)
    async def redoc(request: Request) -> HTMLResponse:
        page = get_redoc_html(
            openapi_url=local(request, openapi_url),
            title=f"{app.title} - ReDoc",
            redoc_js_url=local(request, f"{ASSETS_URL}/redoc.standalone.js"),
            redoc_favicon_url=local(request, f"{ASSETS_URL}/favicon.png"),
            with_google_fonts=False,
        )
        return with_policy(page)
