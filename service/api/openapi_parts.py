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
    401: {
        "description": "Only where the deployment sets API keys (ROTATION_API_KEYS_FILE): no "
        "key, or one not in force, or a key in the query string (send it in a header).",
        "headers": {
            "WWW-Authenticate": {
                "description": 'Bearer realm="rotation-service", with error="invalid_token" '
                "for a key not in force.",
                "schema": {"type": "string"},
            }
        },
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
        "description": "Invalid values; errors[] points at each one. Or, titled Work limit "
        "exceeded, the request's work took longer than ROTATION_REQUEST_TIMEOUT seconds from "
        "the end of its upload: send it in smaller requests.",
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

#: The two headers a key may come in (service.runtime.key_guard); the schemes are
#: only in force where the deployment sets keys.
SECURITY_SCHEMES = {
    "bearerKey": {
        "type": "http",
        "scheme": "bearer",
        "description": "An API key as `Authorization: Bearer <key>`, where the deployment "
        "sets ROTATION_API_KEYS_FILE; never in the query string.",
    },
    "headerKey": {
        "type": "apiKey",
        "in": "header",
        "name": "X-API-Key",
        "description": "The same key as `X-API-Key: <key>`.",
    },
}
#: Either header, or none (the empty requirement): keys are off by default.
OPERATION_SECURITY: list[dict[str, list[str]]] = [{"bearerKey": []}, {"headerKey": []}, {}]


def request_body(operation: Operation) -> dict[str, Any]:
    """``openapi_extra`` documenting the request model as the JSON request body, or, for an
    operation's binary form, the .npy body standing for one of its arrays and the headers.

    The operations read the body themselves (:mod:`.endpoint`), so FastAPI does
    not see a body parameter; this puts the model back into the spec. A JSON
    operation declares JSON alone (though its path takes the binary bodies too):
    the headers, parameters of the operation, would be arguments of every JSON
    call a generated client makes.
    """
    model = operation.request
    binary = operation.binary
    if not operation.binary_only:
        ref = {"$ref": f"#/components/schemas/{model.__name__}"}
        json_body: dict[str, Any] = {
            "required": True,
            "content": {"application/json": {"schema": ref}},
        }
        if binary is not None:
            form = operation.binary_form()
            json_body["description"] = (
                f"The {model.__name__}. For large batches its arrays can go as .npy instead: "
                f"`{form.name}` (POST {form.path})."
            )
        return {"requestBody": json_body}
    assert binary is not None  # a binary form is made only of an operation that takes .npy
    # Documented as application/octet-stream, the binary type SDK generators know (a
    # generated client sends it); the server takes it and application/x-npy alike.
    body = {
        "required": True,
        "description": f"One of the {model.__name__}'s arrays as a .npy file (Content-Type "
        f"{npy.MEDIA_TYPE} or {npy.OCTET_STREAM}; float64 or float32; never unpickled): "
        f"{binary.body}, with every other field as one JSON object in the `{FIELDS_HEADER}` "
        f"header. `{BODY_HEADER}` names another array the body stands for. Or several "
        "arrays as one uncompressed .npz (numpy.savez), each member named by its field's "
        "JSON pointer without the leading slash (`rotation/wxyz.npy`).",
        "content": {npy.OCTET_STREAM: {"schema": {"type": "string", "format": "binary"}}},
    }
    leaves_out = binary.header_leaves_out
    header_schema = (
        _without(model, leaves_out)
        if leaves_out
        else {"$ref": f"#/components/schemas/{model.__name__}"}
    )
    parameters = [
        {
            "name": FIELDS_HEADER,
            "in": "header",
            "required": False,
            "description": f"The {model.__name__} fields but the array the body stands for, "
            "as one JSON object (validated as in a JSON request; errors point into it). "
            "Omitted, it is {}.",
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
            "description": "The member the body stands for, as a JSON pointer into the "
            f"request (e.g. /rotation/xyzw). Omitted: {binary.body}.",
            "schema": {"type": "string", "examples": ["/rotation/xyzw"]},
        },
    ]
    return {"requestBody": body, "parameters": parameters}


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
    """The 200, 406 and 415 answers of an operation that takes .npy, and the 400 of its
    binary form (its bodies are never JSON).

    The .npy answer is described, not listed as a second 200 content type:
    generated clients would type every answer as "JSON or bytes", which breaks
    the JSON users' code, while the binary answer only comes when Accept asks.
    """
    model = operation.response
    assert operation.binary is not None
    malformed: dict[int | str, dict[str, Any]] = {
        400: {
            "description": "A malformed .npy or .npz (magic, header, data length, archive "
            f"layout), or a `{FIELDS_HEADER}` header that is not JSON.",
            "content": _PROBLEM_CONTENT,
        }
    }
    return (malformed if operation.binary_only else {}) | {
        200: {
            "description": f"The {model.__name__} as JSON; with `Accept: {npy.MEDIA_TYPE}` (or "
            f"{npy.OCTET_STREAM}), {operation.binary.answers} as a .npy file of that "
            "Content-Type (float64, little-endian, C order), the answer also varying by "
            "Accept."
            if operation.binary.answers is not None
            else f"The {model.__name__} as JSON, whatever the body (an `Accept` that asks "
            f"for {npy.MEDIA_TYPE} alone is answered 406).",
        },
        406: {
            "description": "Accept asks for a .npy answer, and the answer is not one array.",
            "content": _PROBLEM_CONTENT,
        },
        415: {"description": _unsupported(operation), "content": _PROBLEM_CONTENT},
    }


def _unsupported(operation: Operation) -> str:
    binary_types = f"{npy.MEDIA_TYPE} or {npy.OCTET_STREAM}"
    if operation.binary_only:
        return f"Content-Type is not {binary_types}."
    form = operation.binary_form().name
    return f"Content-Type is not application/json, nor {binary_types} (`{form}`'s, taken here too)."
