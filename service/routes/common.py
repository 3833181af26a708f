"""What every /v1 endpoint shares: the documented error answers and the request plumbing."""

from __future__ import annotations

import copy
import json
from collections.abc import Callable, Iterator
from typing import Any, TypeVar, get_args, get_origin

from fastapi import APIRouter
from fastapi.routing import APIRoute
from pydantic import BaseModel
from starlette.requests import Request
from starlette.responses import Response

from .. import npy
from ..errors import PROBLEM_MEDIA_TYPE
from ..http_io import FIELDS_HEADER, Endpoint, handle
from ..json_arrays import ArrayField
from ..settings import Settings

Model = TypeVar("Model", bound=BaseModel)

_PROBLEM_CONTENT = {PROBLEM_MEDIA_TYPE: {"schema": {"$ref": "#/components/schemas/Problem"}}}

ERROR_RESPONSES: dict[int | str, dict[str, Any]] = {
    400: {
        "description": "Malformed JSON (syntax, NaN/Infinity, nesting > 64, number > 1000 chars).",
        "content": _PROBLEM_CONTENT,
    },
    408: {
        "description": "The body stopped arriving: no byte of it for ROTATION_BODY_TIMEOUT "
        "seconds (the connection is then closed).",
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

#: The contract's batchable array fields and the shape of one item (None: any length >= 1).
BATCH_ITEM_SHAPES: dict[str, tuple[int | None, ...]] = {
    "wxyz": (4,),
    "xyzw": (4,),
    "matrix": (3, 3),
    "axis": (3,),
    "angle": (),
    "vector": (3,),
    "vectors": (3,),
    "angles": (None,),
}

#: Endpoints that also take their one large array as a .npy body (the request's other
#: fields in the Rotation-Request header) and answer .npy when asked (Accept).
BINARY_ENDPOINTS: dict[str, str] = {"rotations_apply": "vectors"}


def _models_in(annotation: Any) -> Iterator[type[BaseModel]]:
    """The models an annotation holds directly (through unions and Annotated, not lists)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        yield annotation
        return
    if get_origin(annotation) in (list, tuple, set, frozenset, dict):
        return  # the items of a list are not members of the request object
    for argument in get_args(annotation):
        yield from _models_in(argument)


def batch_fields(model: type[BaseModel]) -> tuple[ArrayField, ...]:
    """The batchable array members of ``model``'s JSON: its own (``vectors``) and those of
    the objects it holds (``rotation.wxyz``, ``quaternion.xyzw``, ...)."""
    found: dict[tuple[str, ...], ArrayField] = {}
    for name, info in model.model_fields.items():
        if name in BATCH_ITEM_SHAPES:
            found[(name,)] = ArrayField((name,), BATCH_ITEM_SHAPES[name])
            continue
        for nested in _models_in(info.annotation):
            for inner in nested.model_fields:
                if inner in BATCH_ITEM_SHAPES:
                    path = (name, inner)
                    found[path] = ArrayField(path, BATCH_ITEM_SHAPES[inner])
    return tuple(found.values())


class DirectRoute(APIRoute):
    """An APIRoute whose endpoint is called with the Request, nothing resolved for it.

    The endpoints read and validate their bodies themselves (service.http_io) and
    declare no parameters, so FastAPI's per-request parameter and dependency
    machinery has nothing to do; skipping it saves a tenth of a small call. The
    route is documented, matched and wrapped (exception handlers) as any other.
    """

    def get_route_handler(self) -> Callable[[Request], Any]:
        endpoint: Callable[[Request], Any] = self.endpoint
        return endpoint


def request_body(model: type[BaseModel], binary_field: str | None = None) -> dict[str, Any]:
    """``openapi_extra`` documenting ``model`` as the JSON request body (and, with
    ``binary_field``, the .npy body standing for that field plus its header).

    The routes read the body themselves (see service.http_io), so FastAPI
    does not see a body parameter; this puts the model back into the spec.
    """
    REQUEST_MODELS.append(model)
    content: dict[str, Any] = {
        "application/json": {"schema": {"$ref": f"#/components/schemas/{model.__name__}"}}
    }
    extra: dict[str, Any] = {"requestBody": {"required": True, "content": content}}
    if binary_field is None:
        return extra
    # Documented as application/octet-stream, the binary type SDK generators know (a
    # generated client sends it); the server takes it and application/x-npy alike.
    content[npy.OCTET_STREAM] = {"schema": {"type": "string", "format": "binary"}}
    extra["requestBody"]["description"] = (
        f"The {model.__name__} as JSON; or, for large batches, `{binary_field}` alone as a "
        f".npy file (Content-Type {npy.MEDIA_TYPE} or {npy.OCTET_STREAM}; float64 or "
        f"float32, shape 3 or N×3; never unpickled) with every other field as one JSON "
        f"object in the `{FIELDS_HEADER}` header."
    )
    extra["parameters"] = [
        {
            "name": FIELDS_HEADER,
            "in": "header",
            "required": False,
            "description": f"With a .npy body only: the {model.__name__} fields other than "
            f"`{binary_field}`, as one JSON object (validated as in a JSON request; errors "
            "point into it). Omitted, it is {}.",
            "schema": {
                "type": "string",
                "contentMediaType": "application/json",
                "contentSchema": _without(model, binary_field),
            },
            "examples": {
                "axis_angle": {
                    "summary": "A quarter turn about z",
                    "value": '{"rotation": {"type": "axis_angle", "axis": [0, 0, 1], '
                    '"angle": 90, "degrees": true}}',
                }
            },
        }
    ]
    return extra


def _without(model: type[BaseModel], field: str) -> dict[str, Any]:
    """The JSON schema of ``model``'s object without ``field``, from the model itself."""
    schema = copy.deepcopy(model.model_json_schema(ref_template="#/components/schemas/{model}"))
    schema.pop("$defs", None)
    schema.pop("title", None)
    schema["properties"].pop(field)
    schema["required"] = [name for name in schema.get("required", []) if name != field]
    for example in schema.get("examples", []):
        example.pop(field, None)
    for member in schema["properties"].values():
        if "default" in member:  # stated in words, as service.api_docs does for components
            default = json.dumps(member.pop("default"))
            member["description"] = f"{member['description'].rstrip()} Default: {default}."
    schema["description"] = f"{model.__name__} without `{field}`."
    return schema


def binary_answer(model: type[BaseModel]) -> dict[int | str, dict[str, Any]]:
    """The 200 and 415 answers of a binary endpoint.

    The .npy answer is described, not listed as a second 200 content type:
    generated clients would type every answer as "JSON or bytes", which breaks
    the JSON users' code, while the binary answer only comes when Accept asks.
    """
    return {
        200: {
            "description": f"The {model.__name__} as JSON; with `Accept: {npy.MEDIA_TYPE}` (or "
            f"{npy.OCTET_STREAM}), the vectors alone as a .npy file of that Content-Type "
            "(float64, little-endian, C order, shape 3 or N×3), the answer also varying "
            "by Accept.",
        },
        415: {
            "description": f"Content-Type is not application/json, {npy.MEDIA_TYPE} or "
            f"{npy.OCTET_STREAM}.",
            "content": _PROBLEM_CONTENT,
        },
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
    name = f"{router.tags[0]}_{path.strip('/')}"
    binary = BINARY_ENDPOINTS.get(name)
    fields = batch_fields(request_model)
    by_name = {field.path: field for field in fields}
    endpoints: dict[int, Endpoint] = {}

    def endpoint_for(max_batch: int) -> Endpoint:
        # One Endpoint per limit (an app has one; tests make apps with others).
        found = endpoints.get(max_batch)
        if found is None:
            found = endpoints[max_batch] = Endpoint(
                model=request_model,
                compute=lambda parsed: compute(parsed, max_batch),
                batch_fields=fields,
                binary_field=None if binary is None else by_name[(binary,)],
                binary_answer=binary,
                headers={} if binary is None else {"vary": "Accept"},
            )
        return found

    async def run(request: Request) -> Response:
        settings: Settings = request.app.state.settings
        return await handle(
            request,
            endpoint_for(settings.max_batch),
            settings.max_body_bytes,
            settings.body_timeout,
        )

    router.add_api_route(
        path,
        run,
        methods=["POST"],
        name=name,
        operation_id=name,
        summary=summary,
        description=description,
        response_model=response_model,
        responses=None if binary is None else binary_answer(response_model),
        openapi_extra=request_body(request_model, binary),
        route_class_override=DirectRoute,
    )
