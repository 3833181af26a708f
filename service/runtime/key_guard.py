"""The API key check: every request but the open paths carries a key of the keys file.

On when ``ROTATION_API_KEYS_FILE`` is set (:mod:`.api_keys` has the file). An
ASGI middleware in front of the operations' dispatcher and of FastAPI's
stack, so that one check covers both; inside the observing middleware and
CORS, so that its 401 is logged, counted and readable by a browser.

A key is taken from ``Authorization: Bearer <key>`` or ``X-API-Key: <key>``
(both may be sent if they agree). Open without a key: ``/health`` and
``/ready`` (probes carry no secrets), the converter page and its assets, the
docs pages, their assets and the spec (the page asks for the key itself,
see service/api/page/keys.js), and ``/metrics`` unless
``ROTATION_METRICS_KEYED``. Everything else needs a key, unknown paths too:
a path added later is closed until it is opened here.

A refusal is a 401 problem+json with ``WWW-Authenticate: Bearer realm=...``
(RFC 6750): without ``error`` when no key came, ``error="invalid_token"``
when one came and is not in force. A key in the query string is refused
whatever the headers say: URLs end up in proxies' logs and browser
histories, so that key must be taken as leaked; the detail says where to
send it. The accepted key's name (never the key) is left in the scope's
state (:data:`KEY_NAME`) for the access log and the metrics.
"""

from __future__ import annotations

from collections.abc import Callable
from urllib.parse import parse_qsl

from starlette.types import ASGIApp, Receive, Scope, Send

from .api_keys import MAX_KEY_LENGTH, KeyRing

#: Where the accepted key's name is left, in the scope's state.
KEY_NAME = "api_key"
#: Set in the state of a request the service sends itself (the startup self-test):
#: no client can set a scope's state, so this lets that one request through.
TRUSTED = "trusted"
REALM = "rotation-service"
OPEN_PATHS = frozenset({"/", "/health", "/ready", "/docs", "/redoc", "/openapi.json"})
OPEN_PREFIXES = ("/page-assets/", "/docs-assets/")
METRICS_PATH = "/metrics"
#: Query parameters that clients and tutorials use for keys.
QUERY_KEY_NAMES = frozenset(
    {"api_key", "apikey", "api-key", "key", "x-api-key", "access_token", "token", "bearer"}
)
_HOW = "send it in an Authorization: Bearer header or an X-API-Key header"


class RefusedKeyError(Exception):
    """The request is refused: ``detail`` for the client, ``error`` (RFC 6750) or None."""

    def __init__(self, detail: str, error: str | None) -> None:
        super().__init__(detail)
        self.detail = detail
        self.error = error

    def challenge(self) -> str:
        """The answer's WWW-Authenticate."""
        challenge = f'Bearer realm="{REALM}"'
        if self.error is not None:
            challenge += f', error="{self.error}"'
        return challenge


class KeyGuard:
    """ASGI middleware: a request to a keyed path goes on only with a key in force.

    ``refuse(detail, challenge)`` makes the 401 answer (the app's problem+json,
    :func:`service.api.unauthorized.unauthorized`)."""

    def __init__(
        self,
        app: ASGIApp,
        keys: KeyRing,
        refuse: Callable[[str, str], ASGIApp],
        metrics_keyed: bool = False,
    ) -> None:
        self.app = app
        self.keys = keys
        self.refuse = refuse
        self.open_paths = OPEN_PATHS if metrics_keyed else OPEN_PATHS | {METRICS_PATH}

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or self._is_open(scope):
            await self.app(scope, receive, send)
            return
        try:
            name = self.check(scope)
        except RefusedKeyError as refusal:
            await self.refuse(refusal.detail, refusal.challenge())(scope, receive, send)
            return
        scope.setdefault("state", {})[KEY_NAME] = name
        await self.app(scope, receive, send)

    def _is_open(self, scope: Scope) -> bool:
        path: str = scope["path"]
        root = scope.get("root_path", "")
        if root and path.startswith(root):
            path = path[len(root) :]
        if path in self.open_paths or path.startswith(OPEN_PREFIXES):
            return True
        return bool(scope.get("state", {}).get(TRUSTED))

    def check(self, scope: Scope) -> str:
        """The name of the request's key; :class:`RefusedKeyError` if it has none in force."""
        query = scope.get("query_string", b"")
        if query and _names_a_key(query):
            raise RefusedKeyError(
                f"an API key in the query string is refused (URLs are logged): {_HOW}, "
                "and replace the key, which the URL has exposed",
                "invalid_request",
            )
        key = _key_of(scope["headers"])
        if key is None:
            raise RefusedKeyError(f"this path needs an API key: {_HOW}", None)
        name = self.keys.current().name_of(key)
        if name is None:
            raise RefusedKeyError("the API key is not one in force", "invalid_token")
        return name


def _names_a_key(query: bytes) -> bool:
    pairs = parse_qsl(query.decode("latin-1"), keep_blank_values=True)
    return any(name.lower() in QUERY_KEY_NAMES for name, _ in pairs)


def _key_of(headers: list[tuple[bytes, bytes]]) -> bytes | None:
    """The key the headers carry, None if none; :class:`RefusedKeyError` if they carry a
    malformed one, or two different ones."""
    found: list[bytes] = []
    for name, value in headers:
        if name == b"authorization":
            scheme, _, credentials = value.strip().partition(b" ")
            if scheme.lower() != b"bearer":
                raise RefusedKeyError(
                    "the Authorization header is not of the Bearer scheme: "
                    "send Authorization: Bearer <key>",
                    "invalid_request",
                )
            found.append(credentials.strip())
        elif name == b"x-api-key":
            found.append(value.strip())
    if not found:
        return None
    key = found[0]
    if any(other != key for other in found[1:]):
        raise RefusedKeyError(
            "the request carries more than one API key, and they differ", "invalid_request"
        )
    if not key:
        raise RefusedKeyError(f"the API key is empty: {_HOW}", "invalid_token")
    if len(key) > MAX_KEY_LENGTH:
        raise RefusedKeyError(
            f"the API key is longer than any key ({MAX_KEY_LENGTH} characters at most)",
            "invalid_token",
        )
    return key
