"""RFC 9457 problem details: every error answer is ``application/problem+json``.

:class:`ProblemError` is raised anywhere in request handling and turned into
its answer by the app's exception handler (:func:`problem_response`). A 422
lists each invalid value with an RFC 6901 pointer into the request.
"""

from __future__ import annotations

from typing import Any

import orjson
from starlette.responses import Response

from ..core import InvalidValueError

PROBLEM_MEDIA_TYPE = "application/problem+json"

TITLES = {
    400: "Malformed request body",
    404: "Not found",
    405: "Method not allowed",
    406: "Not acceptable",
    408: "Request timeout",
    413: "Request too large",
    415: "Unsupported media type",
    422: "Invalid request values",
    499: "Client closed request",
    500: "Internal server error",
    503: "Service unavailable",
}

#: The status of a request whose client hung up before its answer (nginx's 499): never
#: seen by the client, it tells logs and metrics that the request was not the server's fault.
CLIENT_CLOSED = 499
#: Details echo request text (a sequence, a field name); longer echoes are cut.
MAX_DETAIL_LENGTH = 300

Path = tuple[str | int, ...]


def cut(text: str) -> str:
    return text if len(text) <= MAX_DETAIL_LENGTH else text[: MAX_DETAIL_LENGTH - 1] + "…"


def pointer(path: Path | list[str | int]) -> str:
    """RFC 6901 JSON pointer of a path of keys and indices."""
    return "".join("/" + str(part).replace("~", "~0").replace("/", "~1") for part in path)


class ProblemError(Exception):
    """An error answer: HTTP ``status`` with a problem+json body."""

    def __init__(
        self,
        status: int,
        detail: str,
        errors: list[dict[str, str]] | None = None,
        title: str | None = None,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(detail)
        self.status = status
        self.detail = detail
        self.errors = errors
        self.title = title or TITLES.get(status, "Error")
        self.headers = headers

    def body(self) -> dict[str, Any]:
        problem: dict[str, Any] = {
            "type": "about:blank",
            "title": self.title,
            "status": self.status,
            "detail": self.detail,
        }
        if self.errors is not None:
            problem["errors"] = self.errors
        return problem


def invalid(path: Path, detail: str) -> ProblemError:
    """A 422 naming one place in the request."""
    detail = cut(detail)
    where = pointer(path) or "the body"
    return ProblemError(422, f"{where}: {detail}", [{"pointer": pointer(path), "detail": detail}])


def too_many_items(path: Path, count: int, limit: int) -> ProblemError:
    """A 413 for a list at ``path`` longer than the limit."""
    where = pointer(path) or "the body"
    return ProblemError(413, f"{where} has {count} items, more than the limit of {limit}")


def problem_from_core(error: InvalidValueError) -> ProblemError:
    return invalid(error.path, error.reason)


def problem_response(problem: ProblemError) -> Response:
    return Response(
        orjson.dumps(problem.body()),
        status_code=problem.status,
        media_type=PROBLEM_MEDIA_TYPE,
        headers=problem.headers,
    )
