"""The OpenAPI document: FastAPI's, plus the request models the routes read themselves."""

from __future__ import annotations

import json
from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi
from pydantic import BaseModel
from pydantic.json_schema import models_json_schema

from .routes.common import REQUEST_MODELS
from .schemas.problems import Problem

DESCRIPTION = """\
3D rotation computation and quaternion algebra.

Rotations go in as quaternions, matrices, Euler angles, axis-angle or rotation
vectors, each array optionally with one leading batch dimension; results come
out in the representations you ask for. Conventions (component order, active
and passive, intrinsic and extrinsic, output ranges, gimbal lock) are stated
once in the project's README. Errors are RFC 9457 `application/problem+json`.
"""


def build_openapi(app: FastAPI) -> dict[str, Any]:
    if app.openapi_schema is not None:
        return app.openapi_schema
    spec = get_openapi(
        title=app.title, version=app.version, description=DESCRIPTION, routes=app.routes
    )
    models: list[type[BaseModel]] = [*REQUEST_MODELS, Problem]
    _, definitions = models_json_schema(
        [(model, "validation") for model in models],
        ref_template="#/components/schemas/{model}",
    )
    schemas = spec.setdefault("components", {}).setdefault("schemas", {})
    for name, schema in definitions.get("$defs", {}).items():
        schemas.setdefault(name, schema)
    for schema in schemas.values():
        _state_defaults_in_words(schema)
    app.openapi_schema = spec
    return spec


def _state_defaults_in_words(schema: dict[str, Any]) -> None:
    """Move each property's ``default`` into its description.

    SDK generators read a documented default as "always present": openapi-typescript
    makes such a property required, so a TypeScript caller would have to send every
    `convention`, `order` and `degrees`. In a request they are optional (the server
    fills them in), which is what a property outside ``required`` and without a
    ``default`` says to every generator; the description still names the default.
    """
    for field in schema.get("properties", {}).values():
        if "default" in field:
            default = json.dumps(field.pop("default"))
            field["description"] = f"{field['description'].rstrip()} Default: {default}."
