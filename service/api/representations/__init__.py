"""The representation registry: every way to write a rotation, declared once each.

Each module here declares one representation (its wire schema, its
conversions to and from unit quaternions, its answer's schema), as a
:class:`~.base.Representation` named ``REPRESENTATION``; :data:`REGISTRY`
lists them, in the order answers list them. Everything else is derived from
it: the ``Rotation`` union of request objects (one component in the spec),
the ``OutputKind`` names of ``output.include``, and the ``RotationResult``
answer model. Adding a representation is one core module, one module here
and one line below.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any, Literal, Union

from pydantic import Field, create_model
from typing_extensions import TypeAliasType

from ..schemas.base import Omittable, ResponseModel
from . import axis_angle, davenport, euler, gibbs, matrix, mrp, quaternion, rotation_vector
from .base import MANY, ONE, OutputOptions, Representation, Run, run_for
from .davenport import DEFAULT_DAVENPORT_AXES

REGISTRY: tuple[Representation, ...] = (
    quaternion.REPRESENTATION,
    matrix.REPRESENTATION,
    axis_angle.REPRESENTATION,
    rotation_vector.REPRESENTATION,
    euler.REPRESENTATION,
    davenport.REPRESENTATION,
    mrp.REPRESENTATION,
    gibbs.REPRESENTATION,
)
BY_MODEL: dict[type, Representation] = {rep.model: rep for rep in REGISTRY}
BY_TAG: dict[str, type] = {rep.tag: rep.model for rep in REGISTRY}
DEFAULT_INCLUDE = [rep.tag for rep in REGISTRY if rep.default_output]

if TYPE_CHECKING:  # the derived types, as type checkers can see them
    Rotation = Any
    OutputKind = str
    RotationResult = ResponseModel
else:
    #: A rotation object in a request: exactly one representation, tagged by ``type``.
    Rotation = TypeAliasType(
        "Rotation",
        Annotated[
            Union[tuple(rep.model for rep in REGISTRY)],  # noqa: UP007
            Field(
                discriminator="type",
                description="A rotation: exactly one representation, tagged by type.",
            ),
        ],
    )
    #: A representation named in ``output.include``.
    OutputKind = TypeAliasType(
        "OutputKind",
        Annotated[
            Literal[tuple(rep.tag for rep in REGISTRY)],
            Field(description="A representation of a rotation result.", examples=["quaternion"]),
        ],
    )
    #: The ``rotation`` of an answer: one optional member per representation.
    RotationResult = create_model(
        "RotationResult",
        __base__=ResponseModel,
        __doc__="The rotation in each included representation (only those keys appear).",
        **{
            rep.tag: (
                Omittable[rep.output_model],
                Field(None, description=rep.output_description, examples=[rep.output_example]),
            )
            for rep in REGISTRY
        },
        degrees=(
            bool,
            Field(description="Whether output angles are in degrees.", examples=[False]),
        ),
        axes=(
            Omittable[str],
            Field(
                None,
                description="The coordinate system the rotation is written in (as Axes names "
                "it), when the request names one.",
                examples=["opengl"],
            ),
        ),
    )

__all__ = [
    "BY_MODEL",
    "BY_TAG",
    "DEFAULT_DAVENPORT_AXES",
    "DEFAULT_INCLUDE",
    "MANY",
    "ONE",
    "REGISTRY",
    "OutputKind",
    "OutputOptions",
    "Representation",
    "Rotation",
    "RotationResult",
    "Run",
    "run_for",
]
