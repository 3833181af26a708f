"""RFC 9457 problem details, as every error response carries them."""

from __future__ import annotations

from pydantic import Field

from .base import Omittable, ResponseModel


class ProblemItem(ResponseModel):
    """One invalid value: where it is, and what is wrong with it."""

    pointer: str = Field(
        description="RFC 6901 JSON pointer into the request body ('' is the whole body).",
        examples=["/rotation/wxyz"],
    )
    detail: str = Field(
        description="What is wrong there.", examples=["quaternion has norm 0, below 1e-12"]
    )


class Problem(ResponseModel):
    """An RFC 9457 problem details object (application/problem+json)."""

    type: str = Field(description="A URI naming the kind of problem.", examples=["about:blank"])
    title: str = Field(
        description="Short summary of the kind of problem.", examples=["Invalid request values"]
    )
    status: int = Field(description="The HTTP status code, repeated.", examples=[422])
    detail: str = Field(
        description="What went wrong with this request.",
        examples=["/rotation/wxyz: quaternion has norm 0, below 1e-12"],
    )
    errors: Omittable[list[ProblemItem]] = Field(
        None,
        description="Each invalid value and where it is in the request; present on 422.",
        examples=[[{"pointer": "/rotation/wxyz", "detail": "quaternion has norm 0, below 1e-12"}]],
    )
