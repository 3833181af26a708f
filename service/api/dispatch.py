"""The operations served without FastAPI's routing: the path looked up, the exchange run.

The operations are also routes of the app (so that the spec, the docs pages
and any other caller see them), but a call through Starlette's router and
FastAPI's route machinery (the exception middleware, the exit stack, the
router, the included router, the route, its request/response wrapper) cost a
small call as much as the service's own work on it, measured with
benchmarks/profile_small.py. This middleware sits in front of FastAPI's whole
stack (see service/app.py): a POST to an operation's path is handled here,
by the same :func:`~.endpoint.handle`, its problems and failures answered as
the app's exception handlers answer them (:mod:`.errors`); everything else
goes on to FastAPI unchanged.

``scope["route"]`` is set to the operation, as Starlette sets it to the route
it matched, so that the metrics name the route the same way.
"""

from __future__ import annotations

from collections.abc import Sequence

from starlette.requests import Request
from starlette.types import ASGIApp, Receive, Scope, Send

from ..wire.problems import ProblemError, problem_response
from .endpoint import Limits, Operation, handle
from .errors import unexpected_problem


class OperationDispatcher:
    """ASGI middleware: each operation's POST, straight to its exchange."""

    def __init__(self, app: ASGIApp, operations: Sequence[Operation], limits: Limits) -> None:
        self.app = app
        self.by_path = {operation.path: operation for operation in operations}
        self.limits = limits

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        operation = None
        if scope["type"] == "http" and scope["method"] == "POST":
            path = scope["path"]
            root = scope.get("root_path", "")
            if root and path.startswith(root):
                path = path[len(root) :]
            operation = self.by_path.get(path)
        if operation is None:
            await self.app(scope, receive, send)
            return
        scope["route"] = operation
        request = Request(scope, receive)
        # The body's bytes are held until its answer is sent (the answer is made from
        # them and is as big), however the request ends: given back on leaving the block.
        with self.limits.held.account() as account:
            try:
                response = await handle(request, operation, self.limits, account)
            except ProblemError as problem:
                response = problem_response(problem)
            except Exception as error:  # as the app's handler answers it: logged, 500 problem
                response = unexpected_problem(request, error)
            await response(scope, receive, send)
