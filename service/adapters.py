"""From validated request models to the core and back: no math here.

Each public function takes a validated request model and returns the
response content (dicts holding numpy arrays, serialised by orjson). Core
errors come out as :class:`ProblemError` 422s pointing into the request;
list lengths over the configured limit as 413s.

Lists of rotations or quaternions (compose, multiply, add) are converted in
groups: all single items of one kind are stacked and converted by one
vectorised core call, so a list of a million rotations costs a handful of
numpy calls rather than a million.

A single rotation (convert, inverse, power, and apply to one vector) takes
:mod:`service.core.single` instead, the same arithmetic in Python floats: on
3- and 4-element arrays numpy's per-call overhead, not the math, is the cost.
Its results are bit for bit the array path's; wherever it declines (an
input to reject, an extreme scale), the array path runs, so errors and edge
cases are the array path's own.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from itertools import chain
from typing import Any

import numpy as np

from . import core
from .core import InvalidValueError, single
from .core.arrays import FloatArray, batch_size, non_negative_zero
from .errors import ProblemError, invalid, problem_from_core
from .schemas import quaternions as qs
from .schemas import rotations as rs

Path = tuple[str | int, ...]
_ITEM_SHAPES: dict[str, tuple[int, ...]] = {
    "wxyz": (4,),
    "xyzw": (4,),
    "matrix": (3, 3),
    "axis": (3,),
    "angle": (),
    "vector": (3,),
}


class Batches:
    """Collects the batch sizes of one request's batched inputs, as they are read.

    Raises 413 for a list over ``max_batch`` and 422 when a batched input
    disagrees with the first one on N (singles broadcast; a batch of one is
    still a batch). Each check is O(1), however many inputs a request has.
    """

    def __init__(self, max_batch: int) -> None:
        self.max_batch = max_batch
        self._first: tuple[Path, int] | None = None

    @property
    def size(self) -> int | None:
        """The common N, or None while every input seen is a single."""
        return None if self._first is None else self._first[1]

    def check_length(self, path: Path, length: int) -> None:
        if length > self.max_batch:
            raise ProblemError(
                413,
                f"{_where(path)} has {length} items, more than the limit of {self.max_batch}",
            )

    def record(self, path: Path, n: int | None) -> None:
        if n is None:
            return
        self.check_length(path, n)
        if self._first is None:
            self._first = (path, n)
            return
        try:
            core.common_batch([self._first, (path, n)])
        except InvalidValueError as error:
            raise problem_from_core(error) from None

    def array(self, path: Path, value: Any, item_shape: tuple[int, ...]) -> FloatArray:
        try:
            array = core.checked_array(_packed(value, item_shape), item_shape, path_name(path))
        except InvalidValueError as error:
            raise problem_from_core(error.within(*path)) from None
        self.record(path, batch_size(array, len(item_shape)))
        return array


def _packed(value: Any, item_shape: tuple[int, ...]) -> Any:
    """A batch of validated fixed-size tuples as one float64 array, in one pass.

    ``np.fromiter`` over the flattened tuples is about twice as fast as
    ``np.asarray`` on a list of a million tuples. Anything else (singles, and
    Euler angle lists, which may be ragged) is left to ``checked_array``.
    """
    if not (isinstance(value, list) and value and isinstance(value[0], tuple)):
        return value
    flat: Any = value
    for _ in item_shape:
        flat = chain.from_iterable(flat)
    count = len(value) * math.prod(item_shape)
    return np.fromiter(flat, dtype=np.float64, count=count).reshape(len(value), *item_shape)


def _where(path: Path) -> str:
    return "/" + "/".join(str(p) for p in path)


def path_name(path: Path) -> str:
    return str(path[-1]) if path else "body"


# --- rotation input ------------------------------------------------------------------

RotationModel = (
    rs.QuaternionRotation
    | rs.MatrixRotation
    | rs.EulerRotation
    | rs.AxisAngleRotation
    | rs.RotationVectorRotation
)


def _fields(rotation: RotationModel) -> dict[str, Any]:
    """The array-valued fields of a rotation, by wire name."""
    if isinstance(rotation, rs.QuaternionRotation):
        return {"wxyz": rotation.wxyz} if rotation.wxyz is not None else {"xyzw": rotation.xyzw}
    if isinstance(rotation, rs.MatrixRotation):
        return {"matrix": rotation.matrix}
    if isinstance(rotation, rs.EulerRotation):
        return {"angles": rotation.angles}
    if isinstance(rotation, rs.AxisAngleRotation):
        return {"axis": rotation.axis, "angle": rotation.angle}
    return {"vector": rotation.vector}


def _kind(rotation: RotationModel) -> tuple[Any, ...]:
    """Rotations of one kind convert together: same type, fields and options."""
    options = rotation.model_dump(exclude=set(_fields(rotation)))
    if isinstance(rotation, rs.EulerRotation):
        options["sequence"] = rotation.sequence.lower()
    return (tuple(_fields(rotation)), tuple(sorted(options.items())))


def _item_shape(rotation: RotationModel, name: str) -> tuple[int, ...]:
    if name == "angles":
        assert isinstance(rotation, rs.EulerRotation)
        return (len(rotation.sequence),)
    return _ITEM_SHAPES[name]


def _check_sequence(rotation: RotationModel, path: Path) -> None:
    if isinstance(rotation, rs.EulerRotation):
        try:
            core.parse_sequence(rotation.sequence)
        except InvalidValueError as error:
            raise problem_from_core(error.within(*path, "sequence")) from None


def _to_quaternion(
    rotation: RotationModel, arrays: dict[str, FloatArray], passive: bool, n: int | None
) -> FloatArray:
    """Unit quaternions of one rotation (or a stack of singles of one kind).

    Core errors come out located within the field they concern.
    """
    arrays = {
        name: core.broadcast_to_batch(a, len(_item_shape(rotation, name)), n)
        for name, a in arrays.items()
    }
    field = next(iter(arrays))
    try:
        if isinstance(rotation, rs.QuaternionRotation):
            if field == "wxyz":
                return core.quaternion_from_wxyz(arrays["wxyz"])
            return core.quaternion_from_xyzw(arrays["xyzw"])
        if isinstance(rotation, rs.MatrixRotation):
            return core.quaternion_from_matrix(
                arrays["matrix"], orthonormalize=rotation.orthonormalize, passive=passive
            )
        if isinstance(rotation, rs.EulerRotation):
            return core.quaternion_from_euler(
                rotation.sequence,
                arrays["angles"],
                intrinsic=rotation.intrinsic,
                degrees=rotation.degrees,
            )
        if isinstance(rotation, rs.AxisAngleRotation):
            return core.quaternion_from_axis_angle(
                arrays["axis"], arrays["angle"], degrees=rotation.degrees
            )
        return core.quaternion_from_rotation_vector(arrays["vector"], degrees=rotation.degrees)
    except InvalidValueError as error:
        raise error.within(field) from None


def _rotation_arrays(
    rotation: RotationModel, path: Path, batches: Batches
) -> tuple[dict[str, FloatArray], int | None]:
    """The checked arrays of one rotation object at ``path``, and its own N."""
    _check_sequence(rotation, path)
    arrays = {
        name: batches.array((*path, name), value, _item_shape(rotation, name))
        for name, value in _fields(rotation).items()
    }
    sizes = [batch_size(a, len(_item_shape(rotation, name))) for name, a in arrays.items()]
    return arrays, next((size for size in sizes if size is not None), None)


def rotation_quaternion(
    rotation: RotationModel, path: Path, passive: bool, batches: Batches
) -> FloatArray:
    """The unit quaternion(s) of one rotation object found at ``path``."""
    arrays, n = _rotation_arrays(rotation, path, batches)
    try:
        return _to_quaternion(rotation, arrays, passive, n)
    except InvalidValueError as error:
        raise problem_from_core(error.within(*path)) from None


def rotation_quaternions(
    rotations: Sequence[RotationModel], path: Path, passive: bool, batches: Batches
) -> FloatArray:
    """Unit quaternions ``(n, 4)`` or ``(n, N, 4)`` of a list of rotations.

    Items of one kind (type, options and N) are stacked and converted by one
    core call; singles broadcast over N.
    """
    batches.check_length(path, len(rotations))
    Member = tuple[int, dict[str, FloatArray] | None]
    groups: dict[tuple[Any, ...], list[Member]] = {}
    for index, rotation in enumerate(rotations):
        if _is_batched(rotation):
            arrays, n = _rotation_arrays(rotation, (*path, index), batches)
            broadcast = {
                name: core.broadcast_to_batch(a, len(_item_shape(rotation, name)), n)
                for name, a in arrays.items()
            }
            groups.setdefault((_kind(rotation), n), []).append((index, broadcast))
        else:
            if isinstance(rotation, rs.EulerRotation):
                _check_single_angles(rotation, (*path, index))
            groups.setdefault((_kind(rotation), None), []).append((index, None))
    n = batches.size
    result = np.empty((len(rotations), 4) if n is None else (len(rotations), n, 4))
    for (_, rows), members in groups.items():
        first_index = members[0][0]
        first = rotations[first_index]
        _check_sequence(first, (*path, first_index))
        if rows is None:
            stacked = {
                name: np.array([_fields(rotations[i])[name] for i, _ in members], dtype=np.float64)
                for name in _fields(first)
            }
        else:
            stacked = {
                name: np.concatenate([arrays[name] for _, arrays in members if arrays is not None])
                for name in _fields(first)
            }
        try:
            q = _to_quaternion(first, stacked, passive, None)
        except InvalidValueError as error:
            raise _located_in_group(error, path, members, rows) from None
        indices = np.array([index for index, _ in members])
        if rows is None:
            result[indices] = q if n is None else q[:, None, :]
        else:
            result[indices] = q.reshape(len(members), rows, 4)
    return result


def _check_single_angles(rotation: rs.EulerRotation, path: Path) -> None:
    try:
        core.checked_array(rotation.angles, (len(rotation.sequence),), "angles")
    except InvalidValueError as error:
        raise problem_from_core(error.within(*path, "angles")) from None


def _located_in_group(
    error: InvalidValueError, path: Path, members: Sequence[tuple[int, Any]], rows: int | None
) -> ProblemError:
    """A core error on a stacked group, pointed back at the list item it came from."""
    position = error.path[1] if len(error.path) >= 2 else None
    if not isinstance(position, int):
        return problem_from_core(error.within(*path, members[0][0]))
    field, _, *rest = error.path
    per_item = rows or 1
    member = members[position // per_item][0]
    inner: Path = () if rows is None else (position % per_item,)
    return problem_from_core(InvalidValueError(error.reason, (*path, member, field, *inner, *rest)))


def _is_batched(rotation: RotationModel) -> bool:
    """Whether any array field carries the leading batch dimension."""
    for name, value in _fields(rotation).items():
        depth = len(_item_shape(rotation, name))
        node = value
        for _ in range(depth):
            node = node[0]
        if isinstance(node, list | tuple):
            return True
    return False


# --- rotation output -------------------------------------------------------------------


def rotation_result(q: FloatArray, output: rs.OutputSpec, passive: bool) -> dict[str, Any]:
    """The ``rotation`` response object of unit quaternion(s) ``q``."""
    q = core.canonical(q)
    include = set(output.include)
    euler = output.euler
    if euler is not None:
        include.add("euler")
    scale = 180.0 / math.pi if output.degrees else 1.0
    result: dict[str, Any] = {}
    if "quaternion" in include:
        if output.quaternion_order == "wxyz":
            result["quaternion"] = {"wxyz": q}
        else:
            result["quaternion"] = {"xyzw": core.wxyz_to_xyzw(q)}
    if "matrix" in include:
        result["matrix"] = non_negative_zero(core.matrix_from_quaternion(q, passive=passive))
    if "axis_angle" in include or "rotation_vector" in include:
        axis, angle = core.axis_angle_from_quaternion(q)
        if "axis_angle" in include:
            result["axis_angle"] = {"axis": axis, "angle": _wire(angle * scale)}
        if "rotation_vector" in include:
            result["rotation_vector"] = non_negative_zero(axis * (angle * scale)[..., None])
    if "euler" in include:
        spec = euler or rs.EulerOutputSpec(sequence="zyx", intrinsic=True)
        try:
            sequence = core.parse_sequence(spec.sequence, for_output=True)
        except InvalidValueError as error:
            raise problem_from_core(error.within("output", "euler", "sequence")) from None
        angles, lock = core.euler_from_quaternion(q, sequence, intrinsic=spec.intrinsic)
        result["euler"] = {
            "sequence": sequence,
            "intrinsic": spec.intrinsic,
            "angles": non_negative_zero(angles * scale),
            "gimbal_lock": _wire(lock),
        }
    result["degrees"] = output.degrees
    return {"rotation": result}


def _single_quaternion(rotation: RotationModel, passive: bool) -> single.Quaternion | None:
    """The unit quaternion of an unbatched rotation by the scalar path, or None to take the
    array path (a batch, or an input the scalar path declines)."""
    if isinstance(rotation, rs.MatrixRotation):
        if isinstance(rotation.matrix, tuple):
            return single.quaternion_from_matrix(
                rotation.matrix, orthonormalize=rotation.orthonormalize, passive=passive
            )
    elif isinstance(rotation, rs.AxisAngleRotation):
        if isinstance(rotation.axis, tuple) and isinstance(rotation.angle, float):
            return single.quaternion_from_axis_angle(
                rotation.axis, rotation.angle, degrees=rotation.degrees
            )
    elif isinstance(rotation, rs.QuaternionRotation):
        if isinstance(rotation.wxyz, tuple):
            return single.quaternion_from_wxyz(rotation.wxyz)
        if isinstance(rotation.xyzw, tuple):
            return single.quaternion_from_xyzw(rotation.xyzw)
    elif isinstance(rotation, rs.RotationVectorRotation):
        if isinstance(rotation.vector, tuple):
            return single.quaternion_from_rotation_vector(rotation.vector, degrees=rotation.degrees)
    elif isinstance(rotation, rs.EulerRotation):
        angles = rotation.angles
        if angles and all(isinstance(angle, float) for angle in angles):
            return single.quaternion_from_euler(
                rotation.sequence,
                angles,  # type: ignore[arg-type]  # checked: a list of floats, not of lists
                intrinsic=rotation.intrinsic,
                degrees=rotation.degrees,
            )
    return None


def _single_rotation_result(
    q: single.Quaternion, output: rs.OutputSpec, passive: bool
) -> dict[str, Any]:
    """:func:`rotation_result` of one unit quaternion, by the scalar path: the same keys
    and the same bits, as plain lists and floats."""
    q = single.canonical(q)
    include = set(output.include)
    euler = output.euler
    if euler is not None:
        include.add("euler")
    scale = 180.0 / math.pi if output.degrees else 1.0
    result: dict[str, Any] = {}
    if "quaternion" in include:
        if output.quaternion_order == "wxyz":
            result["quaternion"] = {"wxyz": list(q)}
        else:
            result["quaternion"] = {"xyzw": [q[1], q[2], q[3], q[0]]}
    if "matrix" in include:
        matrix = single.matrix_from_quaternion(q)
        if passive:
            matrix = single.transpose(matrix)
        result["matrix"] = [[value + 0.0 for value in row] for row in matrix]
    if "axis_angle" in include or "rotation_vector" in include:
        axis, angle = single.axis_angle_from_quaternion(q)
        scaled = angle * scale
        if "axis_angle" in include:
            result["axis_angle"] = {"axis": list(axis), "angle": scaled}
        if "rotation_vector" in include:
            result["rotation_vector"] = [value * scaled + 0.0 for value in axis]
    if "euler" in include:
        spec = euler or rs.EulerOutputSpec(sequence="zyx", intrinsic=True)
        try:
            sequence = core.parse_sequence(spec.sequence, for_output=True)
        except InvalidValueError as error:
            raise problem_from_core(error.within("output", "euler", "sequence")) from None
        angles, lock = single.euler_from_quaternion(q, sequence, intrinsic=spec.intrinsic)
        result["euler"] = {
            "sequence": sequence,
            "intrinsic": spec.intrinsic,
            "angles": [value * scale + 0.0 for value in angles],
            "gimbal_lock": lock,
        }
    result["degrees"] = output.degrees
    return {"rotation": result}


def _wire(value: Any) -> Any:
    """numpy 0-d results as plain Python scalars; arrays pass through to orjson."""
    array = np.asarray(value)
    return array.item() if array.ndim == 0 else array


def _validate_output(output: rs.OutputSpec) -> None:
    """Reject a bad output sequence before any work is done."""
    if output.euler is not None:
        try:
            core.parse_sequence(output.euler.sequence, for_output=True)
        except InvalidValueError as error:
            raise problem_from_core(error.within("output", "euler", "sequence")) from None


# --- /v1/rotations ---------------------------------------------------------------------


def convert(request: rs.ConvertRequest, max_batch: int) -> dict[str, Any]:
    _validate_output(request.output)
    passive = request.convention == "passive"
    one = _single_quaternion(request.rotation, passive)
    if one is not None:
        return _single_rotation_result(one, request.output, passive)
    q = rotation_quaternion(request.rotation, ("rotation",), passive, Batches(max_batch))
    return rotation_result(q, request.output, passive)


def compose(request: rs.ComposeRequest, max_batch: int) -> dict[str, Any]:
    _validate_output(request.output)
    passive = request.convention == "passive"
    stack = rotation_quaternions(request.rotations, ("rotations",), passive, Batches(max_batch))
    return rotation_result(
        core.compose(stack, intrinsic=request.intrinsic), request.output, passive
    )


def inverse(request: rs.InverseRequest, max_batch: int) -> dict[str, Any]:
    _validate_output(request.output)
    passive = request.convention == "passive"
    one = _single_quaternion(request.rotation, passive)
    if one is not None:
        return _single_rotation_result(single.inverse(one), request.output, passive)
    q = rotation_quaternion(request.rotation, ("rotation",), passive, Batches(max_batch))
    return rotation_result(core.inverse(q), request.output, passive)


def power(request: rs.PowerRequest, max_batch: int) -> dict[str, Any]:
    _validate_output(request.output)
    passive = request.convention == "passive"
    one = _single_quaternion(request.rotation, passive)
    raised = None if one is None else single.power(one, request.exponent)
    if raised is not None:
        return _single_rotation_result(raised, request.output, passive)
    q = rotation_quaternion(request.rotation, ("rotation",), passive, Batches(max_batch))
    result = core.power(q, request.exponent)
    _require_finite(result, ("exponent",), "exponent × angle is not finite in float64")
    return rotation_result(result, request.output, passive)


def apply(request: rs.ApplyRequest, max_batch: int) -> dict[str, Any]:
    passive = request.convention == "passive"
    if isinstance(request.vectors, tuple):
        one = _single_quaternion(request.rotation, passive)
        rotated_one = None if one is None else single.apply(one, request.vectors, passive=passive)
        if rotated_one is not None and all(map(math.isfinite, rotated_one)):
            return {"vectors": [value + 0.0 for value in rotated_one]}
    batches = Batches(max_batch)
    q = rotation_quaternion(request.rotation, ("rotation",), passive, batches)
    vectors = batches.array(("vectors",), request.vectors, (3,))
    rotated = core.apply(q, vectors, passive=passive)
    _require_finite(rotated, ("vectors",), "the rotated vectors overflow float64")
    # In place (-0.0 + 0.0 is 0.0): rotated is the core's own new array, and a copy
    # of a million vectors would be one more array's worth of peak memory.
    return {"vectors": np.add(rotated, 0.0, out=rotated)}


# --- /v1/quaternions -------------------------------------------------------------------


def _quaternion_value(value: qs.QuaternionValue, path: Path, batches: Batches) -> FloatArray:
    if value.wxyz is not None:
        return batches.array((*path, "wxyz"), value.wxyz, (4,))
    return np.roll(batches.array((*path, "xyzw"), value.xyzw, (4,)), 1, axis=-1)


def _quaternion_values(
    values: Sequence[qs.QuaternionValue], path: Path, batches: Batches
) -> FloatArray:
    """A stack ``(n, 4)`` or ``(n, N, 4)`` of the listed quaternions, singles grouped."""
    batches.check_length(path, len(values))
    singles = [i for i, v in enumerate(values) if not _is_batched_value(v)]
    stack: list[FloatArray | None] = [None] * len(values)
    if singles:
        rows = np.array(
            [values[i].wxyz if values[i].wxyz is not None else values[i].xyzw for i in singles],
            dtype=np.float64,
        )
        is_xyzw = np.array([values[i].wxyz is None for i in singles])
        rows[is_xyzw] = np.roll(rows[is_xyzw], 1, axis=-1)
        for position, index in enumerate(singles):
            stack[index] = rows[position]
    for index, value in enumerate(values):
        if stack[index] is None:
            stack[index] = _quaternion_value(value, (*path, index), batches)
    n = batches.size
    return np.stack([core.broadcast_to_batch(q, 1, n) for q in stack if q is not None])


def _is_batched_value(value: qs.QuaternionValue) -> bool:
    data = value.wxyz if value.wxyz is not None else value.xyzw
    return data is not None and isinstance(data[0], list | tuple)


def _quaternion_out(q: FloatArray, order: str, path: Path, operation: str) -> dict[str, Any]:
    _require_finite(q, path, f"the {operation} is not finite in float64 (it overflows)")
    q = non_negative_zero(q)
    return {"quaternion": {"wxyz": q} if order == "wxyz" else {"xyzw": core.wxyz_to_xyzw(q)}}


def _require_finite(array: FloatArray, path: Path, detail: str) -> None:
    finite = np.isfinite(array)
    if not finite.all():
        raise invalid(path, detail)


def _algebra(
    operation: Callable[[FloatArray], FloatArray],
    value: qs.QuaternionValue,
    path: Path,
    max_batch: int,
) -> FloatArray:
    q = _quaternion_value(value, path, Batches(max_batch))
    try:
        return operation(q)
    except InvalidValueError as error:
        raise problem_from_core(
            InvalidValueError(error.reason, (*path, *_field_of(value), *error.path))
        ) from None


def _field_of(value: qs.QuaternionValue) -> Path:
    return ("wxyz",) if value.wxyz is not None else ("xyzw",)


def multiply(request: qs.MultiplyRequest, max_batch: int) -> dict[str, Any]:
    stack = _quaternion_values(request.factors, ("factors",), Batches(max_batch))
    product = core.quaternion.product(stack)
    return _quaternion_out(product, request.order, ("factors",), "product")


def add(request: qs.AddRequest, max_batch: int) -> dict[str, Any]:
    stack = _quaternion_values(request.terms, ("terms",), Batches(max_batch))
    total = core.quaternion.total(stack)
    return _quaternion_out(total, request.order, ("terms",), "sum")


def unary(name: str) -> Callable[[qs.UnaryRequest, int], dict[str, Any]]:
    """conjugate, inverse, exp or log of one quaternion (or a batch)."""
    operation: Callable[[FloatArray], FloatArray] = getattr(core.quaternion, name)

    def run(request: qs.UnaryRequest, max_batch: int) -> dict[str, Any]:
        result = _algebra(operation, request.quaternion, ("quaternion",), max_batch)
        return _quaternion_out(result, request.order, ("quaternion",), name)

    return run


def norm(request: qs.NormRequest, max_batch: int) -> dict[str, Any]:
    result = _algebra(core.quaternion.norm, request.quaternion, ("quaternion",), max_batch)
    _require_finite(result, ("quaternion",), "the norm overflows float64")
    return {"norm": _wire(result)}


def quaternion_power(request: qs.QuaternionPowerRequest, max_batch: int) -> dict[str, Any]:
    def raise_to(q: FloatArray) -> FloatArray:
        return core.quaternion.power(q, request.exponent)

    result = _algebra(raise_to, request.quaternion, ("quaternion",), max_batch)
    return _quaternion_out(result, request.order, ("quaternion",), "power")
