"""The one error type the core raises for bad input values.

``InvalidValueError`` carries *where* (a path of keys and indices, relative to
the argument the caller passed in) and *why* (a sentence for a human). Callers
that know more of the surrounding structure prepend to the path with
:meth:`InvalidValueError.within`; the HTTP layer turns the path into an
RFC 6901 JSON pointer.
"""

from __future__ import annotations

PathPart = str | int


class InvalidValueError(ValueError):
    """A value that the core cannot accept: wrong shape, non-finite, zero norm,
    not a rotation, a bad Euler sequence, or a result that is not finite."""

    def __init__(self, reason: str, path: tuple[PathPart, ...] = ()) -> None:
        super().__init__(reason)
        self.reason = reason
        self.path = path

    def within(self, *prefix: PathPart) -> InvalidValueError:
        """The same error, located inside ``prefix``."""
        return InvalidValueError(self.reason, (*prefix, *self.path))

    def __str__(self) -> str:
        where = "/".join(str(part) for part in self.path)
        return f"{where}: {self.reason}" if where else self.reason
