"""Which coordinate system each of a request's numbers is written in, and its answer.

A rotation object may name the system its numbers are written in (``axes``), as
may a request whose inputs are vectors alone (align's ``axes``); ``output.axes``
names the system of the answer. :func:`request_axes` reads them before any number
is converted: the request's *given* system is the first one named (in the order of
the request's fields, a list's items in order), and every rotation that names
none is written in it; the answer is written in ``output.axes``, or else in the
given system. Each input is changed into the answer's system as it is read
(:class:`RequestAxes`), so the operations compute in that one system and their
results (rotations, rotated vectors, rates) are already written in it.

A change of basis is a signed permutation (:mod:`..core.axes`): exact. Rotations
and vectors of a body's system cannot be written in the world's (or back); a
request that asks so is a 422 at the rotation or field that names the system.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

from pydantic import BaseModel

from ..core import InvalidValueError
from ..core.axes import AxisSystem, ChangeOfBasis, axis_system, change_of_basis
from ..wire.problems import Path, invalid
from .list_columns import ListColumns
from .representations import BY_MODEL


@dataclass
class RequestAxes:
    """The given system of a request and its answer's (both None when none is named),
    and the changes of basis from each named system to the answer's."""

    given: AxisSystem | None = None
    answer: AxisSystem | None = None
    _changes: dict[str, ChangeOfBasis | None] = field(default_factory=dict)

    @property
    def name(self) -> str | None:
        """The answer's system as answers say it, or None when no system is named."""
        return None if self.answer is None else self.answer.name

    def change(self, spelling: str | None) -> ChangeOfBasis | None:
        """From the system ``spelling`` names (None: the given one) to the answer's;
        None where nothing changes."""
        key = spelling or ""
        if key not in self._changes:
            source = axis_system(spelling) if spelling else self.given
            found = None
            if source is not None and self.answer is not None:
                found = change_of_basis(source, self.answer)
            self._changes[key] = None if found is None or found.is_identity else found
        return self._changes[key]

    def rotation(self, q: Any, spelling: str | None) -> Any:
        """Unit quaternion(s) written in ``spelling``'s system, in the answer's: a 4-tuple
        (of floats or pairs) or an array ``(..., 4)`` or ``(..., 4, 2)``."""
        change = self.change(spelling)
        if change is None:
            return q
        return change.quaternion_one(q) if isinstance(q, tuple) else change.quaternions(q)

    def vectors(self, v: Any, spelling: str | None, *, axial: bool = False) -> Any:
        """Vectors written in ``spelling``'s system, in the answer's: a 3-tuple or an array
        ``(..., 3)``. ``axial``: rotation vectors and angular velocities (det P · P v)."""
        change = self.change(spelling)
        if change is None:
            return v
        if isinstance(v, tuple):
            return change.axial_vector_one(v) if axial else change.vector_one(v)
        return change.axial_vectors(v) if axial else change.vectors(v)

    def answered(self, content: dict[str, Any]) -> dict[str, Any]:
        """``content`` with the answer's system said in it, when one is named."""
        return content if self.name is None else {**content, "axes": self.name}


#: A request that names no system: nothing changes.
NO_AXES = RequestAxes()


def system_of(item: Any) -> str | None:
    """The system a rotation object names, or None (for anything else too)."""
    representation = BY_MODEL.get(type(item))
    return None if representation is None else representation.system(item)


def _named(request: BaseModel) -> Iterator[tuple[Path, str]]:
    """(path, system) of each input that names its system, in the request's order."""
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


def request_axes(request: BaseModel) -> RequestAxes:
    """The systems of a parsed request (:class:`RequestAxes`); a 422 at the field where
    a system cannot be changed into the answer's, or at ``output.axes`` when no input
    names the system it would change from."""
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
    given = axis_system(named[0][1])
    answer = axis_system(output) if output is not None else given
    axes = RequestAxes(given, answer)
    # The given system into the answer's is output.axes's question; each other one, its own.
    for path, spelling in [(("output", "axes"), None), *named]:
        try:
            axes.change(spelling)
        except InvalidValueError as error:
            raise invalid(path, error.reason) from None
    return axes
