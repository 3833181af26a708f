"""Which coordinate systems a request's numbers are written in, and its answer.

A rotation object may name the systems its numbers are written in (``axes``: one
system, or two as target/source, a body's attitude in the world), as may a
request whose inputs are vectors alone (align's ``axes``); ``output.axes`` names
the systems of the answer. :func:`request_axes` reads them before any number is
converted: the request's *given* systems are the first named (in the order of the
request's fields, a list's items in order), and every rotation that names none is
written in them; the request works in ``output.axes``, or else in the given
systems, and each input is changed into those as it is read (:class:`RequestAxes`),
so the operations compute in one system and their results (rotations, rotated
vectors, rates) are already written in it. An inverse's answer has its input's
systems swapped (:attr:`~.endpoint.Operation.axes_swap`); a composition chains
rotations of one system each (:attr:`~.endpoint.Operation.axes_of_one_system`).

Changing one system into another is a signed permutation (:mod:`..core.axes`):
exact. A target or a source cannot change between a body's system and the
world's; a request that asks so is a 422 at the field that names the system.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

from pydantic import BaseModel

from ..core import InvalidValueError
from ..core.axes import ChangeOfBasis, RotationAxes, RotationChange, rotation_axes, rotation_change
from ..wire.problems import Path, invalid
from .list_columns import ListColumns
from .representations import BY_MODEL


@dataclass
class RequestAxes:
    """The given systems of a request, those it works in, and its answer's (all None when
    none is named), with the changes from each named spelling into the working ones."""

    given: RotationAxes | None = None
    working: RotationAxes | None = None
    answer: RotationAxes | None = None
    _changes: dict[str, RotationChange | None] = field(default_factory=dict)

    @property
    def name(self) -> str | None:
        """The answer's systems as answers say them, or None when no system is named."""
        return None if self.answer is None else self.answer.name

    def change(self, spelling: str | None) -> RotationChange | None:
        """From the systems ``spelling`` names (None: the given ones) into the working
        ones; None where nothing changes."""
        key = spelling or ""
        if key not in self._changes:
            source = rotation_axes(spelling) if spelling else self.given
            found = None
            if source is not None and self.working is not None:
                found = rotation_change(source, self.working)
            self._changes[key] = None if found is None or found.is_identity else found
        return self._changes[key]

    def rotation(self, q: Any, spelling: str | None) -> Any:
        """Precise unit quaternion(s) written in ``spelling``'s systems, in the working
        ones: 4 (high, low) pairs, or an array ``(..., 4, 2)``."""
        change = self.change(spelling)
        return q if change is None else change.precise(q)

    def vectors(
        self, v: Any, spelling: str | None, *, side: str = "source", axial: bool = False
    ) -> Any:
        """Vectors written in the ``side`` ("source" or "target") system of ``spelling``'s
        systems, in the working one: a 3-tuple or an array ``(..., 3)``. ``axial``:
        rotation vectors and angular velocities (det P · P v)."""
        change = self.change(spelling)
        basis: ChangeOfBasis | None = None if change is None else getattr(change, side)
        if basis is None or basis.is_identity:
            return v
        if isinstance(v, tuple):
            return basis.axial_vector_one(v) if axial else basis.vector_one(v)
        return basis.axial_vectors(v) if axial else basis.vectors(v)

    def answered(self, content: dict[str, Any], side: str | None = None) -> dict[str, Any]:
        """``content`` with the answer's systems said in it (``side``: only the target's
        or the source's, for vectors), when one is named."""
        if self.answer is None:
            return content
        name = self.answer.name if side is None else getattr(self.answer, side).name
        return {**content, "axes": name}


#: A request that names no system: nothing changes.
NO_AXES = RequestAxes()


def system_of(item: Any) -> str | None:
    """The systems a rotation object names, or None (for anything else too)."""
    representation = BY_MODEL.get(type(item))
    return None if representation is None else representation.system(item)


def _named(request: BaseModel) -> Iterator[tuple[Path, str]]:
    """(path, systems) of each input that names its systems, in the request's order."""
    for name in type(request).model_fields:
        value = getattr(request, name)
        if name == "axes" and isinstance(value, str):
            yield (name,), value
            continue
        if isinstance(value, ListColumns):
            items: Any = ((index, getattr(e, "template", e)) for index, e in value.entries())
        elif isinstance(value, list):
            items = enumerate(value)
        else:
            items = [(None, value)]
        for index, item in items:
            system = system_of(item)
            if system is not None:
                member = BY_MODEL[type(item)].system_field
                yield ((name, member) if index is None else (name, index, member)), system


def request_axes(
    request: BaseModel, *, swap: bool = False, one_system: bool = False
) -> RequestAxes:
    """The systems of a parsed request (:class:`RequestAxes`); a 422 at the field where
    a system cannot be changed into the working one, or at ``output.axes`` when no
    input names the systems it would change from.

    ``swap``: the answer's systems are the working ones swapped (an inverse), so the
    request works in ``output.axes`` swapped. ``one_system``: two systems (target/source)
    are refused."""
    named = list(_named(request))
    output = getattr(getattr(request, "output", None), "axes", None)
    if not named and output is None:
        return NO_AXES
    if not named:
        raise invalid(
            ("output", "axes"),
            "no input names the system its numbers are written in (a rotation's axes), so "
            "there is nothing to write in these axes",
        )
    if one_system:
        for path, spelling in [*named, *([(("output", "axes"), output)] if output else [])]:
            systems = rotation_axes(spelling)
            if systems.target != systems.source:
                raise invalid(
                    path,
                    f"{spelling} names two systems (target/source, an attitude); this "
                    "operation chains rotations written in one system each",
                )
    given = rotation_axes(named[0][1])
    if output is None:
        working = given
    else:
        wanted = rotation_axes(output)
        working = wanted.inverse() if swap else wanted
    answer = working.inverse() if swap else working
    axes = RequestAxes(given, working, answer)
    # The given systems into the working ones are output.axes's question; each other, its own.
    for path, spelling in [(("output", "axes"), None), *named]:
        try:
            axes.change(spelling)
        except InvalidValueError as error:
            raise invalid(path, error.reason) from None
    return axes
