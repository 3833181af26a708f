"""Rotation objects of a request to unit quaternions, and unit quaternions to answers.

Everything here is generic over the representations: it asks the registry
(:mod:`.representations`) what a rotation object's array fields are, which
conversion it takes, and how each output is written. Rotations are read as
the core's *precise* unit quaternions (double-double, :mod:`..core.unit`), and
answers are written from them, each number rounded once. A rotation whose
arrays are all single items is converted by the core's one-item path (4
pairs of floats); one with a batched array by the array path (``(N, 4, 2)``),
its single arrays broadcasting against the batch. Operations that work in
float64 (means, interpolation) take :func:`rotation_quaternion`, the precise
one rounded, and hand their float64 results to :func:`rotation_result` through
:func:`precise`.

Lists of rotations (compose) are converted in groups: the single items of
one kind (representation and options) are stacked and converted by one
vectorised call, so a list of a million rotations costs a handful of numpy
calls rather than a million.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from functools import cache
from typing import Any

import numpy as np
from pydantic import BaseModel

from .. import core
from ..core import Deadline, InvalidValueError
from ..core.arrays import FloatArray
from ..core.deadline import check
from ..wire.problems import Path, ProblemError, invalid, problem_from_core, too_many_items
from .axes import NO_AXES, RequestAxes, system_of
from .list_columns import ListColumns, is_batched, kind_of
from .representations import (
    BY_MODEL,
    DEFAULT_DAVENPORT_AXES,
    MANY,
    ONE,
    REGISTRY,
    OutputOptions,
    Representation,
    run_for,
)
from .schemas.arrays import ItemArray, item_of
from .schemas.rotations import OutputSpec


class Batches:
    """Collects the batch sizes of one request's batched inputs, as they are read.

    Raises 413 for a list over ``max_batch`` and 422 when a batched input
    disagrees with the first one on N (singles broadcast; a batch of one is
    still a batch). Each check is O(1), however many inputs a request has.
    It also carries the request's ``deadline``, for the operations to hand the
    core's long loops.
    """

    def __init__(
        self, max_batch: int, axes: RequestAxes = NO_AXES, deadline: Deadline | None = None
    ) -> None:
        self.max_batch = max_batch
        self.deadline = deadline
        #: The systems the request's numbers are written in, and its answer's.
        self.axes = axes
        self._first: tuple[Path, int] | None = None

    @property
    def size(self) -> int | None:
        """The common N, or None while every input seen is a single."""
        return None if self._first is None else self._first[1]

    def check_length(self, path: Path, length: int) -> None:
        if length > self.max_batch:
            raise too_many_items(path, length, self.max_batch)

    def record(self, path: Path, value: Any) -> None:
        """Note the batch size of ``value`` (an array field's value) found at ``path``."""
        if not isinstance(value, np.ndarray):
            return
        n = int(value.shape[0])
        self.check_length(path, n)
        if self._first is None:
            self._first = (path, n)
            return
        try:
            core.common_batch([self._first, (path, n)])
        except InvalidValueError as error:
            raise problem_from_core(error) from None


@cache
def array_fields(model: type[BaseModel]) -> tuple[tuple[str, ItemArray], ...]:
    """The batchable array fields of a model, in order, found from their annotations."""
    found = ((name, item_of(field)) for name, field in model.model_fields.items())
    return tuple((name, item) for name, item in found if item is not None)


def _located(error: InvalidValueError, rotation: BaseModel, path: Path) -> ProblemError:
    """A core error of a rotation's conversion, pointed at its (first given) array field."""
    given = [
        name for name, _ in array_fields(type(rotation)) if getattr(rotation, name) is not None
    ]
    return problem_from_core(error.within(*path, given[0]))


def rotation_quaternion(rotation: BaseModel, path: Path, passive: bool, batches: Batches) -> Any:
    """The float64 unit quaternion(s) of one rotation object found at ``path``: a 4-tuple
    for a single rotation, an ``(N, 4)`` array for a batch (:func:`rotation_precise`,
    rounded)."""
    q = rotation_precise(rotation, path, passive, batches)
    return run_for(q)(core.rounded, q)


def precise(q: Any) -> Any:
    """The precise form of float64 unit quaternion(s) (a 4-tuple or ``(N, 4)``), for
    :func:`rotation_result`."""
    return run_for(q)(core.precise_from_unit, q)


def rotation_precise(rotation: BaseModel, path: Path, passive: bool, batches: Batches) -> Any:
    """The precise unit quaternion(s) of one rotation object found at ``path``: 4 pairs
    of floats for a single rotation, an ``(N, 4, 2)`` array for a batch."""
    check(batches.deadline)  # a list of batched rotations is converted one by one
    for name, _ in array_fields(type(rotation)):
        batches.record((*path, name), getattr(rotation, name))
    run = MANY if is_batched(rotation) else ONE
    try:
        q = BY_MODEL[type(rotation)].to_quaternion(rotation, run, passive)
    except InvalidValueError as error:
        raise _located(error, rotation, path) from None
    return batches.axes.rotation(q, system_of(rotation))


def rotation_quaternions(
    rotations: Sequence[BaseModel], path: Path, passive: bool, batches: Batches
) -> Any:
    """Precise unit quaternions ``(n, 4, 2)``, or ``(n, N, 4, 2)`` if any is batched, of a
    list of rotations.

    The batched ones are converted first, in order (each records its N); then the single
    ones, kind by kind (:func:`~.list_columns.kind_of`), each kind stacked and converted
    by one vectorised call, in the order of its first item: a large body's list comes
    so, as columns; a small one is sorted so here.
    """
    batches.check_length(path, len(rotations))
    kinds: list[tuple[BaseModel, Any]]  # each kind stacked, and its items' indices
    if isinstance(rotations, ListColumns):
        batched = rotations.batched
        kinds = [(kind.stacked(), kind.rows) for kind in rotations.kinds]
        places = [kind.index for kind in rotations.kinds]
    else:
        batched = {i: rotation for i, rotation in enumerate(rotations) if is_batched(rotation)}
        kinds = [
            (_stacked([rotations[i] for i in members]), members)
            for members in _kinds(rotations, batched).values()
        ]
        places = [members for _, members in kinds]
    converted = {
        index: rotation_precise(rotation, (*path, index), passive, batches)
        for index, rotation in batched.items()
    }
    singles = np.empty((len(rotations), 4, 2))
    for (group, members), place in zip(kinds, places, strict=True):
        check(batches.deadline)  # a kind is one vectorised conversion of its items
        q = _group_quaternions(group, members, path, passive)
        singles[place] = batches.axes.rotation(q, system_of(group))
    n = batches.size
    if n is None:
        return singles
    stack = np.repeat(singles[:, None], n, axis=1)
    for index, q in converted.items():
        stack[index] = core.broadcast_to_batch(np.asarray(q), 2, n)
    return stack


def _kinds(rotations: Sequence[BaseModel], batched: dict[int, Any]) -> dict[Any, list[int]]:
    """The indices of the single rotations by kind, each kind in the order of its first."""
    groups: dict[Any, list[int]] = {}
    for index, rotation in enumerate(rotations):
        if index not in batched:
            groups.setdefault(kind_of(rotation), []).append(index)
    return groups


def _stacked(members: list[BaseModel]) -> BaseModel:
    """Single rotations of one kind as one, each array field a batch of their values."""
    first = members[0]
    stacked = {
        name: np.array([getattr(rotation, name) for rotation in members], dtype=np.float64)
        for name, _ in array_fields(type(first))
        if getattr(first, name) is not None
    }
    return type(first).model_construct(**{**dict(first), **stacked})


def _group_quaternions(
    group: BaseModel, members: Sequence[int] | np.ndarray, path: Path, passive: bool
) -> FloatArray:
    """The precise quaternions ``(n, 4, 2)`` of single rotations of one kind, stacked in ``group``;
    an error names the list item (``members`` maps the group's rows to the list's)."""
    try:
        q: FloatArray = BY_MODEL[type(group)].to_quaternion(group, MANY, passive)
    except InvalidValueError as error:
        position = error.path[0] if error.path else 0
        inner = InvalidValueError(error.reason, error.path[1:])
        raise _located(inner, group, (*path, members[int(position)])) from None
    return q


def output_options(output: OutputSpec, convention: str) -> tuple[set[str], OutputOptions]:
    """The representations an answer includes, and how it writes them."""
    include = set(output.include)
    euler, davenport = output.euler, output.davenport
    if euler is not None:
        include.add("euler")
    if davenport is not None:
        include.add("davenport")
    options = OutputOptions(
        passive=convention == "passive",
        degrees=output.degrees,
        quaternion_order=output.quaternion_order,
        quaternion_algebra=output.quaternion_algebra,
        euler_sequence="zyx" if euler is None else euler.sequence,
        euler_intrinsic=True if euler is None else euler.intrinsic,
        davenport_axes=DEFAULT_DAVENPORT_AXES if davenport is None else davenport.precise_axes,
        davenport_intrinsic=True if davenport is None else davenport.intrinsic,
    )
    return include, options


#: Batches from this many rotations on are answered a block at a time (:class:`Column`).
LAZY_ROWS = 1 << 15
#: Rotations per block of a :class:`Column`.
BLOCK_ROWS = 1 << 14


def rotation_result(
    q: Any, output: OutputSpec, convention: str, axes: RequestAxes
) -> dict[str, Any]:
    """The ``rotation`` answer of precise unit quaternion(s) ``q``, in the representations
    asked for, written in ``axes``'s answer system (and saying it, when one is named).

    A large batch's answer is made of :class:`Column` s, each computed from ``q`` a
    block at a time as the answer is written: the answer never holds all its arrays
    (for a million rotations, 160 MB of them), nor its text, at once.
    """
    include, options = output_options(output, convention)
    if not (isinstance(q[0], tuple) if isinstance(q, tuple) else np.shape(q)[-1:] == (2,)):
        raise TypeError("rotation_result takes precise quaternions (see precise())")
    run = run_for(q)
    reps = [rep for rep in REGISTRY if rep.tag in include]
    for rep in reps:
        if rep.refuses is not None:
            try:
                rep.refuses(q)
            except InvalidValueError as error:
                where = f"rotation {error.path[0]}" if error.path else "the rotation"
                raise invalid(("output", "include"), f"{where}: {error.reason}") from None
    # Continuous signs are a property of the whole batch: computed once, whole.
    continuous = output.quaternion_sign == "continuous" and np.ndim(q) == 3
    signed = _continuous(q) if continuous else None
    result: dict[str, Any]
    if run is MANY and len(q) >= LAZY_ROWS:
        result = {
            rep.tag: _columns(rep, signed, options, as_given=True)
            if signed is not None and rep.shows_sign
            else _columns(rep, q, options)
            for rep in reps
        }
    else:
        canonical = run(core.precise_canonical_kernel, q)
        result = {
            rep.tag: rep.from_quaternion(
                signed if signed is not None and rep.shows_sign else canonical, run, options
            )
            for rep in reps
        }
    result["degrees"] = options.degrees
    return axes.answered(result)


class Column:
    """One array of an answer: ``pick`` of ``rep``'s answer, computed a block at a time."""

    def __init__(
        self, q: Any, rep: Representation, options: OutputOptions, pick: Path, as_given: bool
    ) -> None:
        self.q, self.rep, self.options, self.pick = q, rep, options, pick
        self.as_given = as_given

    def blocks(self) -> Iterator[Any]:
        for start in range(0, len(self.q), BLOCK_ROWS):
            block = self.q[start : start + BLOCK_ROWS]
            yield _picked(_answer(self.rep, block, self.options, self.as_given), self.pick)


def _answer(rep: Representation, q: Any, options: OutputOptions, as_given: bool = False) -> Any:
    """``rep``'s answer for ``q``: of its canonical quaternions, or of ``q`` as given."""
    return rep.from_quaternion(
        q if as_given else MANY(core.precise_canonical_kernel, q), MANY, options
    )


def _continuous(q: Any) -> Any:
    """Precise quaternions ``(N, 4, 2)``, the first canonical and each next one of the sign
    that makes its dot product with the one before >= 0 (:func:`..core.sign_flips` of
    the rounded ones)."""
    canonical = MANY(core.precise_canonical_kernel, q)
    return canonical * core.sign_flips(canonical[..., 0])[:, None, None]


def _picked(answer: Any, path: Path) -> Any:
    for key in path:
        answer = answer[key]
    return answer


def _columns(rep: Representation, q: Any, options: OutputOptions, as_given: bool = False) -> Any:
    """``rep``'s answer for ``q`` with a :class:`Column` for each array in it (its shape
    read off the answer for one rotation), and its other members (Euler's sequence) as
    they are."""

    def walk(sample: Any, path: Path) -> Any:
        if isinstance(sample, dict):
            return {key: walk(value, (*path, key)) for key, value in sample.items()}
        if isinstance(sample, np.ndarray):
            return Column(q, rep, options, path, as_given)
        return sample

    return walk(_answer(rep, q[:1], options, as_given), ())
