"""TEMPORARY bridge for service.adapters while the API layer moves to the registry.

Every function is the ``.one`` entry point of the core's kernels (one formula for
both paths); this module holds no math and goes away with service/adapters.py.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from .axis_angle import axis_angle_from_quaternion as _axis_angle
from .axis_angle import quaternion_from_axis_angle as _from_axis_angle
from .errors import InvalidValueError
from .euler import euler_from_quaternion_one, quaternion_from_euler_one
from .matrix import matrix_from_quaternion as _matrix
from .matrix import quaternion_from_matrix as _from_matrix
from .matrix import transpose
from .operations import apply_one
from .operations import inverse as _inverse
from .operations import power as _power
from .rotation_vector import quaternion_from_rotation_vector as _from_vector
from .unit import canonical as _canonical
from .unit import quaternion_from_wxyz as _from_wxyz

Quaternion = tuple[float, float, float, float]


def _finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)


def _or_none(function: Any, *args: Any, **kwargs: Any) -> Any:
    try:
        return function(*args, **kwargs)
    except InvalidValueError:
        return None


def quaternion_from_wxyz(q: Sequence[float]) -> Quaternion | None:
    return _or_none(_from_wxyz.one, tuple(q)) if _finite(q) else None


def quaternion_from_xyzw(q: Sequence[float]) -> Quaternion | None:
    return quaternion_from_wxyz((q[3], q[0], q[1], q[2]))


def quaternion_from_axis_angle(
    axis: Sequence[float], angle: float, *, degrees: bool = False
) -> Quaternion | None:
    if not _finite([*axis, angle]):
        return None
    return _or_none(_from_axis_angle.one, tuple(axis), angle, degrees=degrees)


def quaternion_from_rotation_vector(
    vector: Sequence[float], *, degrees: bool = False
) -> Quaternion | None:
    return _or_none(_from_vector.one, tuple(vector), degrees=degrees) if _finite(vector) else None


def quaternion_from_euler(
    sequence: str, angles: Sequence[float], *, intrinsic: bool, degrees: bool = False
) -> Quaternion | None:
    if not _finite(angles):
        return None
    try:
        return quaternion_from_euler_one(
            sequence, tuple(angles), intrinsic=intrinsic, degrees=degrees
        )  # type: ignore[return-value]
    except (InvalidValueError, ValueError):
        return None


def quaternion_from_matrix(
    m: Any, *, orthonormalize: bool = False, passive: bool = False
) -> Quaternion | None:
    if not _finite([v for row in m for v in row]):
        return None
    return _or_none(_from_matrix.one, m, orthonormalize=orthonormalize, passive=passive)


def canonical(q: Quaternion) -> Quaternion:
    return _canonical.one(q)  # type: ignore[no-any-return]


def matrix_from_quaternion(q: Quaternion) -> Any:
    return _matrix.one(q)


def axis_angle_from_quaternion(q: Quaternion) -> Any:
    return _axis_angle.one(q)


def euler_from_quaternion(q: Quaternion, sequence: str, *, intrinsic: bool) -> Any:
    return euler_from_quaternion_one(q, sequence, intrinsic=intrinsic)


def inverse(q: Quaternion) -> Quaternion:
    return _inverse.one(q)  # type: ignore[no-any-return]


def power(q: Quaternion, exponent: float) -> Quaternion | None:
    result = _power.one(q, exponent)
    return result if _finite(result) else None


def apply(q: Quaternion, vector: Sequence[float], *, passive: bool = False) -> list[float] | None:
    return apply_one(q, tuple(vector), passive=passive) if _finite(vector) else None  # type: ignore[arg-type]


__all__ = ["transpose"]
