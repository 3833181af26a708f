"""A bound on the wall time of one piece of work, checked at its natural steps.

The core knows nothing of requests: a caller that wants work bounded makes a
:class:`Deadline` and hands it down (an optional ``deadline`` argument, None
by default: unbounded); long loops (the iterations of a mean, the solves of
a spline fit) call :meth:`Deadline.check` once a step, which raises
:class:`DeadlineExceededError` once the time is up. A check is one clock read
and a comparison (tens of nanoseconds), so steps of microseconds and more can
afford it; the work is not interrupted between checks, so they must come
often enough for the work to end soon after its deadline.

The error is not an :class:`~.errors.InvalidValueError`: the input is not
wrong, only too costly for the time allowed.
"""

from __future__ import annotations

import time

__all__ = ["Deadline", "DeadlineExceededError", "check"]


class DeadlineExceededError(Exception):
    """The work ran past its deadline of ``seconds`` (wall time since it started)."""

    def __init__(self, seconds: float) -> None:
        super().__init__(f"the work took longer than its limit of {seconds:g} s")
        self.seconds = seconds


class Deadline:
    """``seconds`` of wall time from now (the monotonic clock); :meth:`check` raises past it."""

    __slots__ = ("_end", "seconds")

    def __init__(self, seconds: float) -> None:
        self.seconds = seconds
        self._end = time.monotonic() + seconds

    def remaining(self) -> float:
        """Seconds left, 0 once past."""
        return max(0.0, self._end - time.monotonic())

    def check(self) -> None:
        if time.monotonic() > self._end:
            raise DeadlineExceededError(self.seconds)


def check(deadline: Deadline | None) -> None:
    """``deadline.check()``, or nothing for work without one."""
    if deadline is not None:
        deadline.check()
