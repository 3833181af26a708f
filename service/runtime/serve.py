"""``python -m service``: serve the API with uvicorn, configured from the environment.

Logs are JSON lines on stdout (see :mod:`.logging_json`); uvicorn's
plain-text access log is off, the app's own JSON access log replaces it.
On SIGTERM or SIGINT uvicorn keeps its listener open for ``ROTATION_LAME_DUCK``
seconds (``/ready`` answering 503, see :mod:`.shutdown`), stops accepting
connections, lets the requests in flight finish (up to
``ROTATION_GRACEFUL_TIMEOUT`` seconds) and exits; with several workers, the
supervisor passes the signal on to each of them.

With several workers on Linux, each worker listens on a socket of its own
(``SO_REUSEPORT``) so that connections are spread evenly among them; see
:mod:`.listeners` for why uvicorn's shared socket is not used there.
"""

from __future__ import annotations

import logging
import os
import socket
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, cast

import uvicorn
from uvicorn.config import STARTUP_FAILURE
from uvicorn.supervisors import Multiprocess

from .listeners import ReusePortListener, balances_connections, host_port, reserve
from .logging_json import uvicorn_log_config
from .metrics import MULTIPROCESS_DIRECTORY, prepare_directory
from .settings import Settings, get_settings

APP = "service.app:app"
#: The HTTP protocol classes behind ROTATION_HTTP.
PROTOCOLS = {
    "httptools": "service.runtime.protocols:HttpToolsProtocol",
    "h11": "service.runtime.protocols:H11Protocol",
}
#: The event loops behind ROTATION_LOOP (asyncio's mended at the file limit: .loops).
LOOPS = {"uvloop": "uvloop", "asyncio": "service.runtime.loops:asyncio_loop_factory"}


def uvicorn_options(settings: Settings) -> dict[str, Any]:
    return {
        "host": settings.host,
        "port": settings.port,
        "workers": settings.workers,
        "http": PROTOCOLS[settings.http],
        "loop": LOOPS[settings.loop],
        "log_level": settings.log_level,
        "log_config": uvicorn_log_config(settings.log_level),
        "access_log": False,
        "timeout_graceful_shutdown": settings.graceful_timeout,
        "timeout_lame_duck": settings.lame_duck,
        "timeout_keep_alive": settings.keep_alive_timeout,
        "limit_connection_max_age": settings.connection_max_age,
        "forwarded_allow_ips": settings.forwarded_allow_ips,
    }


def serve_balanced(config: uvicorn.Config, log_config: dict[str, Any]) -> None:
    """uvicorn's supervisor, with a SO_REUSEPORT socket bound by each worker."""
    logger = logging.getLogger("uvicorn.error")
    try:
        # Held, never listened on, until the supervisor exits (see service.listeners).
        reservation = reserve(config.host, config.port)
    except OSError as error:
        logger.error("cannot bind %s: %s", host_port(config.host, config.port), error)
        sys.exit(STARTUP_FAILURE)
    with reservation:
        port = reservation.getsockname()[1]
        logger.info(
            "Uvicorn running on http://%s with %d workers, one SO_REUSEPORT socket each",
            host_port(config.host, port),
            config.workers,
        )
        # Each worker unpickles the listener as a socket it binds itself.
        listener = cast(socket.socket, ReusePortListener(config.host, port, log_config))
        supervisor = Multiprocess(config, sockets=[listener])
        supervisor.run()
    # uvicorn's supervisor stops when a worker fails to start, but exits 0.
    if any(worker.exitcode == STARTUP_FAILURE for worker in supervisor.processes):
        sys.exit(STARTUP_FAILURE)


@contextmanager
def metrics_directory(settings: Settings) -> Iterator[None]:
    """With several workers, a folder their metrics meet in (prometheus-client's
    multiprocess mode): the one ``PROMETHEUS_MULTIPROC_DIR`` names, emptied first,
    or a temporary one, removed after. Set before any worker starts (and imports
    prometheus-client), so that every worker sees it."""
    given = os.environ.get(MULTIPROCESS_DIRECTORY)
    if not settings.metrics or (settings.workers == 1 and not given):
        yield
        return
    if given:
        prepare_directory(Path(given))
        yield
        return
    with tempfile.TemporaryDirectory(prefix="rotation-metrics-") as folder:
        os.environ[MULTIPROCESS_DIRECTORY] = folder
        try:
            yield
        finally:
            del os.environ[MULTIPROCESS_DIRECTORY]


def main() -> None:
    settings = get_settings()
    options = uvicorn_options(settings)
    with metrics_directory(settings):
        if settings.workers > 1 and balances_connections():
            serve_balanced(uvicorn.Config(APP, **options), options["log_config"])
        else:
            uvicorn.run(APP, **options)
