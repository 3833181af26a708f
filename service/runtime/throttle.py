"""Log lines that a hostile client can provoke, at most one per second.

A flood of stalled or excess connections must not turn into a flood of log
lines: the log would cost more than the connections themselves (measured
before this: 152 MB in 23 s at the file limit). A :class:`ThrottledLog`
writes the first line of its kind, drops the others within the interval, and
says on its next line how many it dropped.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable


class ThrottledLog:
    """One kind of log line, written at most once per ``interval`` seconds."""

    def __init__(
        self,
        logger: logging.Logger,
        interval: float = 1.0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.logger = logger
        self.interval = interval
        self.clock = clock
        self.last: float | None = None
        self.suppressed = 0

    def log(self, level: int, message: str, *args: object) -> None:
        now = self.clock()
        if self.last is not None and now - self.last < self.interval:
            self.suppressed += 1
            return
        if self.suppressed:
            message += " (and %d more like it since the last such line)"
            args += (self.suppressed,)
        self.logger.log(level, message, *args)
        self.last = now
        self.suppressed = 0
