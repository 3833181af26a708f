"""Building blocks shared by every request and response model.

Every number of the wire is a float64: its JSON schema says
``"type": "number", "format": "double"`` (:data:`NUMBER` here; the spec
states it of the fields pydantic describes itself, see
:mod:`service.api.openapi`), so that generated clients use doubles.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, WithJsonSchema, WrapValidator
from pydantic_core.core_schema import ValidatorFunctionWrapHandler

from ...wire.json_outline import CONTEXT_KEY

#: The JSON schema of a float64.
NUMBER: dict[str, Any] = {"type": "number", "format": "double"}


class StrictModel(BaseModel):
    """Request models: unknown fields, nulls, strings-for-numbers and NaN are all 422."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class ResponseModel(BaseModel):
    """Response models document the wire format; the endpoints serialise numpy directly."""

    model_config = ConfigDict(extra="forbid")


def _drop_default(schema: dict[str, Any]) -> None:
    # An omitted field means "not given"; there is no default value to document.
    schema.pop("default", None)


def fixed_size(shape: tuple[int, ...], description: str) -> WithJsonSchema:
    """The JSON schema of a fixed-size (nested) array of numbers, e.g. (3, 3) for a matrix."""
    schema: dict[str, Any] = dict(NUMBER)
    for size in reversed(shape):
        schema = {"type": "array", "items": schema, "minItems": size, "maxItems": size}
    return WithJsonSchema({**schema, "description": description})


def outlined(value: Any, info: ValidationInfo) -> Any:
    """What a marker of a large body's outline stands for (:mod:`service.wire.json_outline`),
    or ``value`` itself when it is not one."""
    if type(value) is str and info.context:
        return info.context.get(CONTEXT_KEY, {}).get(value, value)
    return value


def _outlined_list(value: Any, handler: ValidatorFunctionWrapHandler, info: ValidationInfo) -> Any:
    found = outlined(value, info)
    # A list of a large body's outline was validated a group of items at a time.
    return found if found is not value else handler(value)


#: On a list field: it may come validated apart, as the items of a large body's list.
OUTLINED_LIST = WrapValidator(_outlined_list)


__all__ = [
    "NUMBER",
    "OUTLINED_LIST",
    "Omittable",
    "ResponseModel",
    "StrictModel",
    "fixed_size",
    "outlined",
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
