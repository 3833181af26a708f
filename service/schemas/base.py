"""Building blocks shared by every request and response model.

Arrays on the wire may carry one leading batch dimension: a field typed
"vector or batch of vectors" takes ``[x, y, z]`` or ``[[x, y, z], ...]``. The
two shapes are told apart by looking at the first element (a tagged union
with a callable discriminator), so validation errors come from the shape the
client meant, not from every alternative.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    TypeAdapter,
    WithJsonSchema,
)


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


def _drop_default(schema: dict[str, Any]) -> None:
    # An omitted field means "not given"; there is no default value to document.
    schema.pop("default", None)


def fixed_size(length: int, description: str, item: Any = float) -> WithJsonSchema:
    """The JSON schema of a fixed-size tuple: an array of ``length`` items."""
    items = {"type": "number"} if item is float else TypeAdapter(item).json_schema()
    return WithJsonSchema(
        {
            "type": "array",
            "items": items,
            "minItems": length,
            "maxItems": length,
            "description": description,
        }
    )


__all__ = [
    "Omittable",
    "ResponseModel",
    "StrictModel",
    "batch_discriminator",
    "fixed_size",
]


if TYPE_CHECKING:
    from typing import Optional as Omittable
else:

    class Omittable:
        """An optional field without a default value: omit it, never send null.

        ``Omittable[X]`` validates as ``X`` alone, so a literal null is rejected
        like any other wrong type, while an omitted field is None (pydantic does
        not validate defaults); the spec shows neither null nor a default.
        Type checkers see ``X | None``. Use with ``= Field(None, ...)``.
        """

        def __class_getitem__(cls, kind: Any) -> Any:
            return Annotated[kind, Field(json_schema_extra=_drop_default)]
