"""What a representation declares, and the two ways its conversions run.

A :class:`Representation` is everything the API knows of one way to write a
rotation: its wire schema (a model tagged by ``type``, whose batchable array
fields are found from their annotations), how its input becomes unit
quaternions, and how unit quaternions are written in it for output. Both
directions call the core's kernels through a :data:`Run`: :data:`ONE` for a
single item (Python floats, no numpy overhead), :data:`MANY` for arrays.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Annotated, Any

from pydantic import Field

from ..schemas.axes import Axes
from ..schemas.base import Omittable, StrictModel

#: How a kernel runs: ``run(kernel, *inputs, **options)``.
Run = Callable[..., Any]


def ONE(kernel: Any, *inputs: Any, **options: Any) -> Any:  # noqa: N802
    """Run a kernel on one item of each input (tuples of floats)."""
    return kernel.one(*inputs, **options)


def MANY(kernel: Any, *inputs: Any, **options: Any) -> Any:  # noqa: N802
    """Run a kernel on arrays (singles broadcast against batches)."""
    return kernel(*inputs, **options)


def run_for(q: Any) -> Run:
    """:data:`ONE` for a unit quaternion held as a 4-tuple, :data:`MANY` for an array."""
    return ONE if isinstance(q, tuple) else MANY


@dataclass(frozen=True)
class OutputOptions:
    """How results are written: the request's ``output`` and ``convention``."""

    passive: bool
    degrees: bool
    quaternion_order: str
    euler_sequence: str
    euler_intrinsic: bool
    quaternion_algebra: str = "hamilton"
    #: The normalised axes of output.davenport (3 rows), when it is given.
    davenport_axes: Any = None
    davenport_intrinsic: bool = True
    #: What one answer's representations share, computed once: (key, quaternions, value).
    shared: dict[str, tuple[Any, Any]] = field(default_factory=dict, compare=False)


def shared(options: OutputOptions, key: str, q: Any, compute: Callable[[], Any]) -> Any:
    """``compute()`` for these quaternions ``q``, once per answer (two representations of
    one answer, the axis-angle and the rotation vector, share their axis and angle)."""
    found = options.shared.get(key)
    if found is not None and found[0] is q:
        return found[1]
    value = compute()
    options.shared[key] = (q, value)
    return value


#: (rotation model, run, passive) -> unit quaternion(s): a 4-tuple or an (N, 4) array.
ToQuaternion = Callable[[Any, Run, bool], Any]
#: (canonical unit quaternion(s), run, options) -> the representation's answer.
FromQuaternion = Callable[[Any, Run, OutputOptions], Any]


@dataclass(frozen=True)
class Representation:
    """One representation of rotations, in and out.

    ``tag`` is the input object's ``type`` and the output key (a member of
    ``output.include``); ``model`` the input object's schema; ``output_model``
    the schema of its answer, with ``output_description`` and
    ``output_example``.
    """

    tag: str
    model: type[StrictModel]
    to_quaternion: ToQuaternion
    from_quaternion: FromQuaternion
    output_model: Any
    output_description: str
    output_example: Any
    default_output: bool = True
    #: What refuses unit quaternions it has no value for (InvalidValueError at the first),
    #: checked before any answer is written; None: every rotation has one.
    refuses: Callable[[Any], None] | None = None
    #: Whether its answer shows the quaternion's sign (the quaternion's does): it then
    #: takes output.quaternion_sign's continuous signs, where asked, and not canonical ones.
    shows_sign: bool = False

    @property
    def answers_one_array(self) -> bool:
        """Whether its answer is one array (``{"wxyz": [...]}`` counts): a .npy file holds it."""
        example = self.output_example
        while isinstance(example, dict) and len(example) == 1:
            example = next(iter(example.values()))
        return isinstance(example, list)

    #: The member naming the coordinate system its numbers are written in.
    system_field: str = "axes"

    def system(self, rotation: Any) -> str | None:
        """The coordinate system a rotation object of this representation names, or None."""
        name: str | None = getattr(rotation, self.system_field)
        return name

    def __post_init__(self) -> None:
        if self.system_field not in self.model.model_fields:
            raise ValueError(f"{self.model.__name__} needs {self.system_field}: RotationAxes")
        tag_field = self.model.model_fields["type"]
        if tag_field.annotation.__args__ != (self.tag,):  # type: ignore[union-attr]
            raise ValueError(f"{self.model.__name__}.type must be Literal[{self.tag!r}]")


TYPE_DESCRIPTION = "The representation: this object's tag."
#: Every rotation object's ``axes`` (the same member in each representation's schema).
RotationAxes = Annotated[
    Omittable[Axes],
    Field(
        description="The coordinate system the numbers are written in (see Axes); without "
        "it, that of the request's first rotation that names one. Vectors given with the "
        "rotation are written in it too.",
        examples=["unity"],
    ),
]
DEGREES_DESCRIPTION = "Angles in degrees instead of radians (reduced exactly)."
