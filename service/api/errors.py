"""The app's exception handlers: every error answer is problem+json, never a traceback.

:class:`~service.wire.problems.ProblemError` carries its own answer; Starlette's
HTTP exceptions (404, 405) and FastAPI's parameter validation become problems
too; anything unforeseen is logged and answered 500 (problem+json).
"""

from __future__ import annotations

import logging

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.responses import Response

from ..wire.problems import ProblemError, pointer, problem_response

logger = logging.getLogger("service.errors")


async def _on_problem(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, ProblemError)
    return problem_response(exc)


async def _on_http_exception(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, StarletteHTTPException)
    response = problem_response(ProblemError(exc.status_code, str(exc.detail)))
    for name, value in (exc.headers or {}).items():
        response.headers[name] = value
    return response


async def _on_request_validation(request: Request, exc: Exception) -> Response:
    # Only reachable for parameters FastAPI itself validates (none carry a body).
    assert isinstance(exc, RequestValidationError)
    items = [
        {"pointer": pointer([str(p) for p in e["loc"][1:]]), "detail": e["msg"]}
        for e in exc.errors()
    ]
    return problem_response(ProblemError(422, "invalid request parameters", items))


def unexpected_problem(request: Request, exc: Exception) -> Response:
    """The answer to a failure nobody foresaw: logged with its traceback, a 500 problem."""
    logger.error("unhandled error on %s %s", request.method, request.url.path, exc_info=exc)
    return problem_response(ProblemError(500, "the server failed to handle this request"))


SHUTTING_DOWN_DETAIL = (
    "the server is shutting down and stopped this request before answering it; send it again"
)


def shutting_down() -> Response:
    """The answer to a request the server cut off as it stopped (service.runtime.shutdown):
    a 503 problem that closes the connection."""
    problem = ProblemError(
        503, SHUTTING_DOWN_DETAIL, title="Shutting down", headers={"connection": "close"}
    )
    return problem_response(problem)


async def _on_unexpected(request: Request, exc: Exception) -> Response:
    return unexpected_problem(request, exc)


def install_error_handlers(app: FastAPI) -> None:
    app.add_exception_handler(ProblemError, _on_problem)
    app.add_exception_handler(StarletteHTTPException, _on_http_exception)
    app.add_exception_handler(RequestValidationError, _on_request_validation)
    app.add_exception_handler(Exception, _on_unexpected)
