"""Structured logs: one JSON object per line, written off the event loop.

Three parts, each small:

- :class:`JsonFormatter` turns a log record into one JSON line;
- :class:`BackgroundStreamHandler` only enqueues access records; a thread of
  its own formats and writes them, so a slow log pipe (``docker logs``, a
  collector) never stalls request handling;
- :class:`AccessLog` makes the one ``service.access`` record of an answered
  request (:class:`~.observe.ObservingMiddleware` calls it once the answer is sent).

``python -m service`` installs them through :func:`uvicorn_log_config`, which
also turns uvicorn's own messages into JSON lines and switches off its plain
text access log (this one replaces it).
"""

from __future__ import annotations

import atexit
import logging
import os
import sys
import threading
import time
from collections import deque
from collections.abc import Iterable
from datetime import UTC, datetime
from typing import IO, Any

import orjson
from starlette.types import Scope

from .key_guard import KEY_NAME

ACCESS_LOGGER = "service.access"

#: Attributes every LogRecord has; anything else on a record came from ``extra=``.
_STANDARD_ATTRIBUTES = frozenset(logging.LogRecord("", 0, "", 0, "", (), None).__dict__) | {
    "message",
    "asctime",
    "color_message",
    "taskName",
}


class JsonFormatter(logging.Formatter):
    """``{"time", "level", "logger", "pid", "message", ...extra fields}`` on one line."""

    _second: tuple[int, str] = (-1, "")

    def format(self, record: logging.LogRecord) -> str:
        entry: dict[str, Any] = {
            "time": self._timestamp(record.created),
            "level": record.levelname.lower(),
            "logger": record.name,
            "pid": record.process,
            "message": record.getMessage(),
        }
        for key, value in record.__dict__.items():
            if key not in _STANDARD_ATTRIBUTES:
                entry[key] = value
        if record.exc_info:
            entry["exception"] = self.formatException(record.exc_info)
        return orjson.dumps(entry, default=str).decode()

    def _timestamp(self, created: float) -> str:
        """ISO 8601 in UTC to the millisecond; the date and time of day made once a second."""
        second = int(created)
        cached, prefix = self._second  # one tuple: threads never see half an update
        if second != cached:
            prefix = datetime.fromtimestamp(second, UTC).strftime("%Y-%m-%dT%H:%M:%S")
            self._second = (second, prefix)
        return f"{prefix}.{int((created - second) * 1000):03d}+00:00"


class BackgroundStreamHandler(logging.Handler):
    """A stream handler that writes the access log from a thread of its own.

    Records of the loggers in ``background`` (by default the access log, one
    record per request) are only put on a bounded queue by ``emit``; the
    thread formats and writes them, so a slow log pipe never stalls request
    handling. The thread wakes when the first record arrives in an empty
    queue, waits ``interval`` seconds for more, and writes them all at once:
    one wake-up and one write per interval under load, not one per request.
    When the queue is full the record is dropped rather than blocking, and
    the next line written says how many were lost.

    Every other record (startup, shutdown, errors: rare) is written at once,
    after whatever is queued, so lines keep their order and the last words
    of a process that a signal ends right after them are not lost.
    """

    def __init__(
        self,
        stream: IO[str] | None = None,
        capacity: int = 10_000,
        background: Iterable[str] = (ACCESS_LOGGER,),
        interval: float = 0.05,
    ) -> None:
        super().__init__()
        self.stream = stream if stream is not None else sys.stdout
        self.capacity = capacity
        self.interval = interval
        self.background = frozenset(background)
        self.dropped = 0
        self._queued: deque[logging.LogRecord] = deque()
        self._queue_changed = threading.Condition()
        # Held while taking records off the queue AND writing them: order is kept.
        self._writing = threading.Lock()
        self._stopping = False
        self._thread = threading.Thread(target=self._write_loop, name="log-writer", daemon=True)
        self._thread.start()
        atexit.register(self.close)

    def emit(self, record: logging.LogRecord) -> None:
        if record.name not in self.background:
            with self._writing:
                self._write([*self._take_queued(), record])
            return
        with self._queue_changed:
            waiting = len(self._queued)
            if waiting >= self.capacity:
                self.dropped += 1
                return
            self._queued.append(record)
            if not waiting:
                self._queue_changed.notify()

    def flush(self) -> None:
        with self._writing:
            self._write(self._take_queued())

    def close(self) -> None:
        """Write what is queued, then stop the thread (idempotent)."""
        with self._queue_changed:
            self._stopping = True
            self._queue_changed.notify()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout=5)
        self.flush()
        atexit.unregister(self.close)
        super().close()

    def _take_queued(self) -> list[logging.LogRecord]:
        with self._queue_changed:
            records = list(self._queued)
            self._queued.clear()
            return records

    def _write_loop(self) -> None:
        while True:
            with self._queue_changed:
                while not self._queued and not self._stopping:
                    self._queue_changed.wait()
                if self._stopping and not self._queued:
                    return
                stopping = self._stopping
            if not stopping:
                time.sleep(self.interval)  # let the batch gather
            self.flush()

    def _write(self, records: list[logging.LogRecord]) -> None:
        lines = []
        if self.dropped:
            with self._queue_changed:
                dropped, self.dropped = self.dropped, 0
            message = f"{dropped} log records dropped: the log stream did not keep up"
            lines.append(
                self.format(logging.LogRecord(__name__, logging.WARNING, "", 0, message, (), None))
            )
        for record in records:
            try:
                lines.append(self.format(record))
            except Exception:
                self.handleError(record)
        if not lines:
            return
        try:
            self.stream.write("\n".join(lines) + "\n")
            self.stream.flush()
        except Exception:
            if records:
                self.handleError(records[-1])


class AccessLog:
    """Writes the ``service.access`` record of one answered request.

    Fields: method, path, status, duration_ms (first byte in to last byte out),
    request_bytes, response_bytes, client ("host:port", as uvicorn resolved it,
    X-Forwarded-For included from trusted proxies), http_version, user_agent,
    key (the accepted API key's name, never the key; null without one).
    """

    def __init__(self) -> None:
        self.logger = logging.getLogger(ACCESS_LOGGER)
        template = logging.LogRecord(ACCESS_LOGGER, logging.INFO, __file__, 0, "", (), None)
        self._template = template.__dict__.copy()
        self._since = template.relativeCreated

    def enabled(self) -> bool:
        return self.logger.isEnabledFor(logging.INFO)

    def log(
        self, scope: Scope, status: int, seconds: float, request_bytes: int, response_bytes: int
    ) -> None:
        client = scope.get("client")
        user_agent = None
        for name, value in scope["headers"]:
            if name == b"user-agent":
                user_agent = value.decode("latin-1")
                break
        method, path = scope["method"], scope["path"]
        fields = {
            "method": method,
            "path": path,
            "status": status,
            "duration_ms": round(seconds * 1000, 3),
            "request_bytes": request_bytes,
            "response_bytes": response_bytes,
            "client": f"{client[0]}:{client[1]}" if client else None,
            "http_version": scope.get("http_version"),
            "user_agent": user_agent,
            "key": scope.get("state", {}).get(KEY_NAME),
        }
        self.logger.handle(self._record(f"{method} {path} {status}", fields))

    def _record(self, message: str, fields: dict[str, Any]) -> logging.LogRecord:
        """The record ``logger.info(message, extra=fields)`` would make, made cheaply.

        ``LogRecord.__init__`` (and ``logger.info``'s search for the calling line)
        spends more per request than the rest of the access line: source file
        names, process and thread names. Here the attributes that never change
        come from a template record, and only the per-request ones are set.
        """
        record = logging.LogRecord.__new__(logging.LogRecord)
        attributes = record.__dict__
        attributes.update(self._template)
        attributes.update(fields)
        now = time.time()
        attributes["msg"] = message
        attributes["created"] = now
        attributes["msecs"] = (now * 1000) % 1000
        attributes["relativeCreated"] = (now - self._template["created"]) * 1000 + self._since
        attributes["thread"] = threading.get_ident()
        attributes["threadName"] = threading.current_thread().name
        attributes["process"] = os.getpid()
        return record


def uvicorn_log_config(level: str) -> dict[str, Any]:
    """The ``logging.config.dictConfig`` for uvicorn: every logger as JSON lines on stdout."""
    level = level.upper()
    return {
        "version": 1,
        "disable_existing_loggers": False,
        "formatters": {"json": {"()": f"{__name__}.JsonFormatter"}},
        "handlers": {
            "stdout": {"()": f"{__name__}.BackgroundStreamHandler", "formatter": "json"},
        },
        "loggers": {
            "uvicorn": {"handlers": ["stdout"], "level": level, "propagate": False},
            "uvicorn.access": {"handlers": [], "level": level, "propagate": False},
            "service": {"handlers": ["stdout"], "level": level, "propagate": False},
        },
        "root": {"handlers": ["stdout"], "level": "WARNING"},
    }
