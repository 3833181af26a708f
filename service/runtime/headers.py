"""The headers every answer carries, and CORS for the API's paths only.

:class:`SecurityHeaders` adds, to the start of every answer that passes it
(the operations' fast path, FastAPI's routes and error handlers, the spec,
``/metrics``, ``/health``, static assets, the shutdown guard's 503), what a
browser needs to keep an answer from being misread or misused:

- ``X-Content-Type-Options: nosniff``: a JSON or .npy answer is never run as
  a script or shown as HTML, whatever its bytes look like;
- ``Referrer-Policy: no-referrer``: no address of the service (a fragment's
  rotation stays in the browser anyway) is sent to another site;
- ``Cross-Origin-Opener-Policy: same-origin``: a page of another origin that
  opened the converter gets no handle on its window;
- ``X-Frame-Options: DENY`` and, where the answer sets no policy of its own,
  ``Content-Security-Policy: default-src 'none'; frame-ancestors 'none'``: no
  answer can be framed (clickjacking), and an API answer opened in a browser
  runs nothing. The HTML pages (``/``, ``/docs``, ``/redoc``) set their own
  policy, each with ``frame-ancestors 'none'``.

:class:`ApiCORS` applies CORS to the API's paths (``/v1/...``) only: the
metrics, the spec, the docs pages and the converter page stay same-origin,
whatever ``ROTATION_CORS_ORIGINS`` allows.
"""

from __future__ import annotations

from collections.abc import Sequence

from starlette.middleware.cors import CORSMiddleware
from starlette.types import ASGIApp, Message, Receive, Scope, Send

#: Added to every answer.
COMMON = (
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"no-referrer"),
    (b"cross-origin-opener-policy", b"same-origin"),
    (b"x-frame-options", b"DENY"),
)
#: Added to an answer that sets no Content-Security-Policy of its own.
DEFAULT_POLICY = (b"content-security-policy", b"default-src 'none'; frame-ancestors 'none'")
_POLICY = DEFAULT_POLICY[0]
#: The paths CORS applies to (after the root path of a proxy).
API_PREFIX = "/v1/"


class SecurityHeaders:
    """ASGI middleware: :data:`COMMON`, and :data:`DEFAULT_POLICY` where none is set."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = [*message.get("headers", ()), *COMMON]
                if not any(name == _POLICY for name, _ in headers):
                    headers.append(DEFAULT_POLICY)
                message = {**message, "headers": headers}
            await send(message)

        await self.app(scope, receive, send_with_headers)


def api_path(scope: Scope) -> bool:
    """Whether the request is for the API (``/v1/...``), after the root path of a proxy."""
    path: str = scope.get("path", "")
    root: str = scope.get("root_path", "")
    if root and path.startswith(root):
        path = path[len(root) :]
    return path.startswith(API_PREFIX)


class ApiCORS:
    """ASGI middleware: requests for the API go through Starlette's CORS middleware
    (made around the same ``app``, with these options), every other request straight
    to ``app``."""

    def __init__(
        self,
        app: ASGIApp,
        *,
        allow_origins: Sequence[str],
        allow_methods: Sequence[str],
        allow_headers: Sequence[str],
        max_age: int,
    ) -> None:
        self.app = app
        self.cors = CORSMiddleware(
            app,
            allow_origins=allow_origins,
            allow_methods=allow_methods,
            allow_headers=allow_headers,
            max_age=max_age,
        )

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and api_path(scope):
            await self.cors(scope, receive, send)
        else:
            await self.app(scope, receive, send)
