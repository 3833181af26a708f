"""The parts of the spec the operations document themselves: request bodies, answers.

The operations read their bodies themselves, so FastAPI does not see them;
these put the request models (and the .npy forms) back into each operation,
from the same models that validate the requests.
"""

from __future__ import annotations

import copy
import json
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel

from ..wire import npy
from ..wire.problems import PROBLEM_MEDIA_TYPE
from .binary import BODY_HEADER, FIELDS_HEADER

if TYPE_CHECKING:
    from .endpoint import Operation

_PROBLEM_CONTENT = {PROBLEM_MEDIA_TYPE: {"schema": {"$ref": "#/components/schemas/Problem"}}}

ERROR_RESPONSES: dict[int | str, dict[str, Any]] = {
    400: {
        "description": "Malformed JSON (syntax, NaN/Infinity, nesting > 64, number > 1000 chars).",
        "content": _PROBLEM_CONTENT,
    },
    408: {
        "description": "The body stopped arriving: no byte of it for ROTATION_BODY_TIMEOUT "
        "seconds, or slower than ROTATION_MIN_UPLOAD_RATE bytes/s on average after "
        "ROTATION_UPLOAD_GRACE seconds (the connection is then closed).",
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
    503: {
        "description": "The worker holds ROTATION_MAX_INFLIGHT_BYTES of request bodies already; "
        "try again after Retry-After seconds (the connection is then closed).",
        "headers": {
            "Retry-After": {"description": "Seconds to wait.", "schema": {"type": "integer"}}
        },
        "content": _PROBLEM_CONTENT,
    },
}


def request_body(operation: Operation) -> dict[str, Any]:
    """``openapi_extra`` documenting the request model as the JSON request body (and, for
    a binary operation, the .npy body standing for one of its arrays, plus the headers).

    The operations read the body themselves (:mod:`.endpoint`), so FastAPI does
    not see a body parameter; this puts the model back into the spec.
    """
    model = operation.request
    binary = operation.binary
    content: dict[str, Any] = {
        "application/json": {"schema": {"$ref": f"#/components/schemas/{model.__name__}"}}
    }
    extra: dict[str, Any] = {"requestBody": {"required": True, "content": content}}
    if binary is None:
        return extra
    # Documented as application/octet-stream, the binary type SDK generators know (a
    # generated client sends it); the server takes it and application/x-npy alike.
    content[npy.OCTET_STREAM] = {"schema": {"type": "string", "format": "binary"}}
    extra["requestBody"]["description"] = (
        f"The {model.__name__} as JSON; or, for large batches, one of its arrays as a .npy "
        f"file (Content-Type {npy.MEDIA_TYPE} or {npy.OCTET_STREAM}; float64 or float32; "
        f"never unpickled): {binary.body}, with every other field as one JSON object in "
        f"the `{FIELDS_HEADER}` header. `{BODY_HEADER}` names another array the body "
        "stands for."
    )
    leaves_out = binary.header_leaves_out
    header_schema = (
        _without(model, leaves_out)
        if leaves_out
        else {"$ref": f"#/components/schemas/{model.__name__}"}
    )
    extra["parameters"] = [
        {
            "name": FIELDS_HEADER,
            "in": "header",
            "required": False,
            "description": f"With a .npy body only: the {model.__name__} fields but the "
            "array the body stands for, as one JSON object (validated as in a JSON request; "
            "errors point into it). Omitted, it is {}.",
            "schema": {
                "type": "string",
                "contentMediaType": "application/json",
                "contentSchema": header_schema,
            },
            "examples": {
                "axis_angle": {
                    "summary": "A quarter turn about z",
                    "value": '{"rotation": {"type": "axis_angle", "axis": [0, 0, 1], '
                    '"angle": 90, "degrees": true}}',
                }
            },
        },
        {
            "name": BODY_HEADER,
            "in": "header",
            "required": False,
            "description": "With a .npy body only: the member the body stands for, as a "
            f"JSON pointer into the request (e.g. /rotation/xyzw). Omitted: {binary.body}.",
            "schema": {"type": "string", "examples": ["/rotation/xyzw"]},
        },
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


def binary_answers(operation: Operation) -> dict[int | str, dict[str, Any]]:
    """The 200, 406 and 415 answers of a binary operation.

    The .npy answer is described, not listed as a second 200 content type:
    generated clients would type every answer as "JSON or bytes", which breaks
    the JSON users' code, while the binary answer only comes when Accept asks.
    """
    model = operation.response
    assert operation.binary is not None
    return {
        200: {
            "description": f"The {model.__name__} as JSON; with `Accept: {npy.MEDIA_TYPE}` (or "
            f"{npy.OCTET_STREAM}), {operation.binary.answers} as a .npy file of that "
            "Content-Type (float64, little-endian, C order), the answer also varying by "
            "Accept.",
        },
        406: {
            "description": "Accept asks for a .npy answer, and the answer is not one array.",
            "content": _PROBLEM_CONTENT,
        },
        415: {
            "description": f"Content-Type is not application/json, {npy.MEDIA_TYPE} or "
            f"{npy.OCTET_STREAM}.",
            "content": _PROBLEM_CONTENT,
        },
    }
