"""One listening socket per worker, so that the kernel spreads connections evenly.

uvicorn's own multi-worker mode binds one socket in the supervisor and shares
it with every worker. All workers then wait on one accept queue, and a worker
that wakes up accepts every connection waiting there (asyncio accepts up to
the backlog in one go). A client that opens its pool of keep-alive
connections at once, as load balancers and load generators do, lands all of
them on one worker: measured here, all 64 of wrk's connections went to one of
two workers, run after run, and two workers served no more than one.

With ``SO_REUSEPORT`` (Linux 3.9+) each worker binds a socket of its own to
the same address, and the kernel assigns each new connection to one of them
by a hash of its addresses and ports, so connections split evenly. uvicorn's
supervisor is kept as it is (restarts, signals, SIGHUP/SIGTTIN/SIGTTOU): it
hands its socket list to each worker it starts by pickling it (uvicorn starts
workers with multiprocessing's "spawn"), and the :class:`ReusePortListener`
placed in that list unpickles, in the worker, as a new socket bound there.

The supervisor first checks that nothing else uses the address (a socket
with SO_REUSEADDR alone cannot bind while any other socket listens there or
holds it, so a second copy of the service fails at startup instead of
silently sharing the port), then holds a socket with SO_REUSEPORT alone,
bound and never listening, until it exits. That resolves port 0 to one port
for all workers and keeps the port from other programs while workers
restart: only sockets with SO_REUSEPORT of the same user can bind beside it.
Linux routes connections only to listening sockets, so it receives none.

A worker that cannot bind its socket exits with uvicorn's startup-failure
code, so that the supervisor stops instead of restarting it forever.

Only Linux balances this way (macOS and the BSDs accept ``SO_REUSEPORT`` but
give every connection to one socket), so elsewhere uvicorn's shared socket is
used. The known cost: connections queued on a worker's socket but not yet
accepted when that worker stops are reset rather than passed to another.
"""

from __future__ import annotations

import logging
import logging.config
import socket
import sys
from typing import Any

from uvicorn.config import STARTUP_FAILURE


def balances_connections() -> bool:
    """Whether per-worker ``SO_REUSEPORT`` sockets spread connections on this system."""
    return sys.platform == "linux" and hasattr(socket, "SO_REUSEPORT")


def _tcp_socket(host: str, *options: int) -> socket.socket:
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    for option in options:
        sock.setsockopt(socket.SOL_SOCKET, option, 1)
    return sock


def _bound(sock: socket.socket, host: str, port: int) -> socket.socket:
    try:
        sock.bind((host, port))
    except BaseException:
        sock.close()
        raise
    return sock


def bind_reuse_port(host: str, port: int) -> socket.socket:
    """A worker's TCP socket, bound to (host, port) with SO_REUSEPORT, not yet listening.

    asyncio's ``create_server(sock=...)`` makes it non-blocking and listens.
    """
    return _bound(_tcp_socket(host, socket.SO_REUSEADDR, socket.SO_REUSEPORT), host, port)


def reserve(host: str, port: int) -> socket.socket:
    """The supervisor's socket: (host, port) checked free, then held with SO_REUSEPORT.

    Raises OSError (EADDRINUSE) when another socket listens on or holds the
    address, as a second copy of the service would.
    """
    with _bound(_tcp_socket(host, socket.SO_REUSEADDR), host, port) as probe:
        port = probe.getsockname()[1]  # port 0 becomes a port
    try:
        return _bound(_tcp_socket(host, socket.SO_REUSEPORT), host, port)
    except OSError:
        # Nothing listens (the probe bound), so connections in TIME_WAIT of an
        # earlier server without SO_REUSEPORT stand in the way; with SO_REUSEADDR
        # too the socket binds, and keeps out fewer programs.
        return _bound(_tcp_socket(host, socket.SO_REUSEADDR, socket.SO_REUSEPORT), host, port)


def bind_in_worker(host: str, port: int, log_config: dict[str, Any]) -> socket.socket:
    """:func:`bind_reuse_port`, run in a worker as it unpickles its arguments.

    On failure the worker logs why and exits with uvicorn's startup-failure
    code, which makes the supervisor stop (any other exit, it would restart
    the worker, which would fail again). uvicorn has not configured logging
    yet at that point, so it is configured here.
    """
    try:
        return bind_reuse_port(host, port)
    except OSError as error:
        logging.config.dictConfig(log_config)
        logging.getLogger("uvicorn.error").error(
            "worker cannot bind %s: %s", host_port(host, port), error
        )
        sys.exit(STARTUP_FAILURE)


def host_port(host: str, port: int) -> str:
    """``host:port`` as in a URL (IPv6 addresses in brackets)."""
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"


class ReusePortListener:
    """Stands for a listening socket in the list uvicorn passes to each worker.

    Pickled in the supervisor, it unpickles in the worker as a socket that the
    worker binds itself (:func:`bind_in_worker`).
    """

    def __init__(self, host: str, port: int, log_config: dict[str, Any]) -> None:
        self.host = host
        self.port = port
        self.log_config = log_config

    def __reduce__(self) -> tuple[Any, tuple[str, int, dict[str, Any]]]:
        return bind_in_worker, (self.host, self.port, self.log_config)
