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

The supervisor itself binds one such socket and never listens on it: that
checks the address before any worker starts (a port taken by another program
fails at once, as with uvicorn), resolves port 0 to one port for all workers,
and keeps the port from being taken while workers restart. Linux routes
connections only to listening sockets, so this one receives none.

Only Linux balances this way (macOS and the BSDs accept ``SO_REUSEPORT`` but
give every connection to one socket), so elsewhere uvicorn's shared socket is
used. The known cost: connections queued on a worker's socket but not yet
accepted when that worker stops are reset rather than passed to another.
"""

from __future__ import annotations

import socket
import sys
from typing import Any


def balances_connections() -> bool:
    """Whether per-worker ``SO_REUSEPORT`` sockets spread connections on this system."""
    return sys.platform == "linux" and hasattr(socket, "SO_REUSEPORT")


def bind_reuse_port(host: str, port: int) -> socket.socket:
    """A TCP socket bound to (host, port) with SO_REUSEPORT, not yet listening.

    asyncio's ``create_server(sock=...)`` makes it non-blocking and listens.
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
        sock.bind((host, port))
    except BaseException:
        sock.close()
        raise
    return sock


class ReusePortListener:
    """Stands for a listening socket in the list uvicorn passes to each worker.

    Pickled in the supervisor, it unpickles in the worker as a socket that the
    worker binds itself, with SO_REUSEPORT, to ``host`` and ``port``.
    """

    def __init__(self, host: str, port: int) -> None:
        self.host = host
        self.port = port

    def __reduce__(self) -> tuple[Any, tuple[str, int]]:
        return bind_reuse_port, (self.host, self.port)
