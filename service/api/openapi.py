"""The OpenAPI document: FastAPI's, completed from the operations themselves.

The request models come from the operations the app serves (given by the
app's wiring, which routes the same ones), so the spec is built from the
same schema objects that validate the requests. On top of FastAPI's document:

- ``info.description`` is docs/conventions.md (``conventions.md`` here links
  to it), so Swagger UI, ReDoc and generated SDKs carry the conventions;
- ``servers`` names the origin the spec is served from;
- every number is declared ``format: double`` (all numbers of the API are
  float64; without it generators pick float32 or decimals);
- request properties state their defaults in words (see :func:`_state_defaults_in_words`);
- the API key schemes, required of the operations (``/v1/``) where keys are set.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from importlib.resources import files
from typing import Any, Literal

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi
from pydantic import BaseModel
from pydantic.json_schema import models_json_schema

from . import openapi_parts
from .endpoint import Operation
from .schemas.problems import Problem

SUMMARY = "3D rotation computation and quaternion algebra."
SERVERS = [{"url": "/", "description": "The server this document is served by."}]


def conventions() -> str:
    """The conventions page (Markdown), the one statement of every convention."""
    return files("service.api").joinpath("conventions.md").read_text(encoding="utf-8")


def build_openapi(app: FastAPI, operations: Sequence[Operation]) -> dict[str, Any]:
    if app.openapi_schema is not None:
        return app.openapi_schema
    spec = get_openapi(
        title=app.title,
        version=app.version,
        summary=SUMMARY,
        description=conventions(),
        routes=app.routes,
        servers=SERVERS,
    )
    models: list[type[BaseModel]] = [operation.request for operation in operations]
    models.append(Problem)
    inputs: list[tuple[type[BaseModel], Literal["validation"]]] = [
        (model, "validation") for model in models
    ]
    _, definitions = models_json_schema(
        inputs,
        ref_template="#/components/schemas/{model}",
    )
    schemas = spec.setdefault("components", {}).setdefault("schemas", {})
    for name, schema in definitions.get("$defs", {}).items():
        schemas.setdefault(name, schema)
    for schema in schemas.values():
        _state_defaults_in_words(schema)
    spec["components"]["securitySchemes"] = openapi_parts.SECURITY_SCHEMES
    for path, methods in spec["paths"].items():
        if path.startswith("/v1/"):
            for operation in methods.values():
                operation["security"] = openapi_parts.OPERATION_SECURITY
    _numbers_are_doubles(spec)
    app.openapi_schema = spec
    return spec


def _numbers_are_doubles(node: Any) -> None:
    """``"format": "double"`` on every ``"type": "number"`` of the document."""
    if isinstance(node, dict):
        if node.get("type") == "number":
            node.setdefault("format", "double")
        for value in node.values():
            _numbers_are_doubles(value)
    elif isinstance(node, list):
        for value in node:
            _numbers_are_doubles(value)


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
