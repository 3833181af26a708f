"""The API key check's answer (service.runtime.key_guard): a 401 problem+json.

The check lives in the runtime, which knows nothing of problem details; the
app's wiring hands it this, as it hands the shutdown guard its 503.
"""

from __future__ import annotations

from starlette.responses import Response

from ..wire.problems import ProblemError, problem_response


def unauthorized(detail: str, challenge: str) -> Response:
    """401 ``Unauthorized`` with ``detail``, and ``challenge`` as its WWW-Authenticate."""
    problem = ProblemError(
        401, detail, title="Unauthorized", headers={"www-authenticate": challenge}
    )
    return problem_response(problem)
