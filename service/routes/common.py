"""What every /v1 endpoint shares: the documented error answers and the request plumbing."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from fastapi import APIRouter
from pydantic import BaseModel
from starlette.requests import Request
from starlette.responses import Response

from ..errors import PROBLEM_MEDIA_TYPE
from ..http_io import handle
from ..settings import Settings

Model = TypeVar("Model", bound=BaseModel)

_PROBLEM_CONTENT = {PROBLEM_MEDIA_TYPE: {"schema": {"$ref": "#/components/schemas/Problem"}}}

ERROR_RESPONSES: dict[int | str, dict[str, Any]] = {
    400: {
        "description": "Malformed JSON (syntax, NaN/Infinity, nesting > 64, number > 1000 chars).",
        "content": _PROBLEM_CONTENT,
    },
    413: {
        "description": "Body or a list longer than the configured limits.",
        "content": _PROBLEM_CONTENT,
    },
    415: {
        "description": "Content-Type is not application/json.",
        "content": _PROBLEM_CONTENT,
    },
    422: {
        "description": "Invalid values; errors[] points at each one.",
        "content": _PROBLEM_CONTENT,
    },
}

#: Request models whose schema the OpenAPI document must carry (see service.api_docs).
REQUEST_MODELS: list[type[BaseModel]] = []


def request_body(model: type[BaseModel]) -> dict[str, Any]:
    """``openapi_extra`` documenting ``model`` as the JSON request body.

    The routes read the body themselves (see service.http_io), so FastAPI
    does not see a body parameter; this puts the model back into the spec.
    """
    REQUEST_MODELS.append(model)
    return {
        "requestBody": {
            "required": True,
            "content": {
                "application/json": {"schema": {"$ref": f"#/components/schemas/{model.__name__}"}}
            },
        }
    }


def add_endpoint(
    router: APIRouter,
    path: str,
    request_model: type[Model],
    response_model: type[BaseModel],
    compute: Callable[[Model, int], Any],
    *,
    summary: str,
    description: str,
) -> None:
    """A POST endpoint: body validated as ``request_model``, answer ``compute(body, max_batch)``."""

    async def run(request: Request) -> Response:
        settings: Settings = request.app.state.settings
        return await handle(
            request,
            request_model,
            settings.max_body_bytes,
            lambda parsed: compute(parsed, settings.max_batch),
        )

    name = f"{router.tags[0]}_{path.strip('/')}"
    router.add_api_route(
        path,
        run,
        methods=["POST"],
        name=name,
        operation_id=name,
        summary=summary,
        description=description,
        response_model=response_model,
        openapi_extra=request_body(request_model),
    )
