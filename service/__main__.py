"""``python -m service``: serve the API with uvicorn, configured from the environment.

Logs are JSON lines on stdout (see :mod:`service.logging_json`); uvicorn's
plain-text access log is off, the app's own JSON access log replaces it.
On SIGTERM or SIGINT uvicorn stops accepting connections, lets the requests
in flight finish (up to ``ROTATION_GRACEFUL_TIMEOUT`` seconds) and exits; with
several workers, the supervisor passes the signal on to each of them.
"""

from __future__ import annotations

import uvicorn

from .logging_json import uvicorn_log_config
from .settings import get_settings


def main() -> None:
    settings = get_settings()
    uvicorn.run(
        "service.app:app",
        host=settings.host,
        port=settings.port,
        workers=settings.workers,
        log_level=settings.log_level,
        log_config=uvicorn_log_config(settings.log_level),
        access_log=False,
        timeout_graceful_shutdown=settings.graceful_timeout,
        timeout_keep_alive=settings.keep_alive_timeout,
        forwarded_allow_ips=settings.forwarded_allow_ips,
    )


if __name__ == "__main__":
    main()
