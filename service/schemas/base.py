"""Building blocks shared by every request and response model.

Arrays on the wire may carry one leading batch dimension: a field typed
"vector or batch of vectors" takes ``[x, y, z]`` or ``[[x, y, z], ...]``. The
two shapes are told apart by looking at the first element (a tagged union
with a callable discriminator), so validation errors come from the shape the
client meant, not from every alternative.
"""

from __future__ import annotations

from typing import Annotated, Any, TypeVar

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    GetJsonSchemaHandler,
)
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import CoreSchema


class StrictModel(BaseModel):
    """Request models: unknown fields, nulls, strings-for-numbers and NaN are all 422."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class ResponseModel(BaseModel):
    """Response models document the wire format; the routes serialise numpy directly."""

    model_config = ConfigDict(extra="forbid")


def batch_discriminator(item_depth: int) -> Any:
    """Tells a batch from a single item by how deep lists nest at the first element.

    ``item_depth`` is the nesting of one item: 0 for a number, 1 for a vector,
    2 for a matrix.
    """

    def discriminate(value: Any) -> str:
        node = value
        for _ in range(item_depth):
            if not isinstance(node, list | tuple) or not node:
                return "single"
            node = node[0]
        return "batch" if isinstance(node, list | tuple) else "single"

    return Discriminator(discriminate)


def _reject_null(value: Any) -> Any:
    if value is None:
        raise ValueError("null is not a valid value; omit the field instead")
    return value


class _OmitNullFromSchema:
    """Documents an optional field as "may be omitted", not as "may be null"."""

    def __get_pydantic_json_schema__(
        self, core_schema: CoreSchema, handler: GetJsonSchemaHandler
    ) -> JsonSchemaValue:
        schema = handler(core_schema)
        options = schema.get("anyOf")
        if options is not None:
            rest = [option for option in options if option.get("type") != "null"]
            if len(rest) == 1:
                schema.pop("anyOf")
                schema = {**rest[0], **schema}
            else:
                schema["anyOf"] = rest
        return schema


def _drop_default(schema: dict[str, Any]) -> None:
    # An omitted field means "not given"; there is no default value to document.
    schema.pop("default", None)


T = TypeVar("T")

#: An optional field without a default value: omit it, never send null. Held
#: as ``T | None`` internally (None meaning omitted); a literal null on the
#: wire is rejected before ``T`` is validated. Use with ``= Field(None, ...)``.
Omittable = Annotated[
    T | None,
    BeforeValidator(_reject_null),
    _OmitNullFromSchema(),
    Field(json_schema_extra=_drop_default),
]
