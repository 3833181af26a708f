"""Gibbs vectors (classical Rodrigues parameters): to and from unit quaternions.

g = u tan(θ/2) for a rotation by θ about the unit axis u, that is g = v / w
for the unit quaternion q = (w, v) (the same for q and −q). A half turn
(w = 0) has none: asking for one is :class:`InvalidValueError`, naming the
item. Near a half turn g grows as 1/w, and so does its error: the unit
quaternion's w carries an absolute error of about one ulp of 1 (1.1e-16),
so g's relative error is about 1.1e-16 / |w| (bounded in docs/conventions.md
and tested), while the rotation it stands for stays within 1e-15 rad.

In: q = (1, g) / √(1 + |g|²); for |g| > 1 computed as (1/|g|, g/|g|) /
√(1 + 1/|g|²), so |g|² cannot overflow.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import InvalidValueError
from .kernels import kernel
from .unit import canonical, norm_of


def _from_gibbs(xp: Any, g: tuple[Any, ...]) -> tuple[Any, ...]:
    size = norm_of(xp, g)
    long = size > 1
    safe = xp.where(long, size, 1.0)
    inverse = xp.where(long, 1.0 / safe, size)  # the smaller of |g| and 1/|g|
    scale = 1.0 / xp.sqrt(1.0 + inverse * inverse)
    w = xp.where(long, inverse * scale, scale)
    v = tuple(xp.where(long, part / safe * scale, part * scale) for part in g)
    return (w, *v)


HALF_TURN = "a half turn (180°) has no finite Gibbs vector: ask for another representation"
BEYOND = (
    "a rotation this close to a half turn has a Gibbs vector beyond float64: ask for "
    "another representation"
)
_LARGEST = float(np.finfo(np.float64).max)


def check_gibbs_exists(q: Any) -> None:
    """:class:`InvalidValueError` at the first of the unit quaternion(s) ``q`` (a 4-tuple,
    or ``(N, 4)``) that has no finite float64 Gibbs vector: a half turn (w = 0), or one
    within about 1e-308 of it (v / w beyond float64). Checked before any answer is
    written."""
    array = np.asarray(q, dtype=np.float64)
    w = np.abs(array[..., 0])
    beyond = (np.abs(array[..., 1:]) > w[..., None] * _LARGEST).any(axis=-1)
    refused = (w == 0) | beyond
    if array.ndim == 1:
        if refused:
            raise InvalidValueError(HALF_TURN if w == 0 else BEYOND)
        return
    found = np.flatnonzero(refused)
    if found.size:
        index = int(found[0])
        raise InvalidValueError(HALF_TURN if w[index] == 0 else BEYOND, (index,))


def _to_gibbs(xp: Any, q: tuple[Any, ...]) -> tuple[Any, ...]:
    w, x, y, z = canonical.function(xp, q)
    safe = xp.where(w == 0, 1.0, w)  # what has none is refused before (check_gibbs_exists)
    return (x / safe + 0.0, y / safe + 0.0, z / safe + 0.0)


#: Unit quaternion of a Gibbs vector (classical Rodrigues parameters).
quaternion_from_gibbs = kernel((3,), out=(4,), names=("gibbs",))(_from_gibbs)
#: The Gibbs vector of a unit quaternion; InvalidValueError for a half turn.
gibbs_from_quaternion = kernel((4,), out=(3,))(_to_gibbs)
