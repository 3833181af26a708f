"""Modified Rodrigues parameters (MRPs): to and from unit quaternions.

p = u tan(θ/4) for a rotation by θ about the unit axis u, that is
p = v / (1 + w) for the unit quaternion q = (w, v). Every rotation has two
sets, p and its shadow −p / |p|² (of q and −q); the one read out is the short
set, of the canonical quaternion (w ≥ 0), so |p| ≤ 1 and the angle is at
most π. At exactly π (w = 0) both sets have norm 1: the canonical
quaternion's (:func:`.unit.canonical`) is the one read out.

In: q = ((1 − |p|²), 2p) / (1 + |p|²), which is a unit quaternion for
any p. A long set (|p| > 1) is first replaced by its shadow, the same
rotation with |p| < 1, so |p|² can neither overflow nor cancel.
"""

from __future__ import annotations

from typing import Any

from .kernels import kernel
from .unit import canonical, norm_of


def _from_mrp(xp: Any, p: tuple[Any, ...]) -> tuple[Any, ...]:
    size = norm_of(xp, p)
    long = size > 1
    # The shadow set −p/|p|², divided by |p| twice: |p|² might overflow.
    safe = xp.where(long, size, 1.0)
    short = tuple(xp.where(long, -(part / safe) / safe, part) for part in p)
    short_size = xp.where(long, 1.0 / safe, size)
    square = short_size * short_size
    k = 2.0 / (1.0 + square)
    w = (1.0 - square) / (1.0 + square)
    return (w, k * short[0], k * short[1], k * short[2])


def _to_mrp(xp: Any, q: tuple[Any, ...]) -> tuple[Any, ...]:
    w, x, y, z = canonical.function(xp, q)
    k = 1.0 / (1.0 + w)  # w >= 0: no cancellation, |p| <= 1
    return (x * k + 0.0, y * k + 0.0, z * k + 0.0)


#: Unit quaternion of modified Rodrigues parameters (any set, short or long).
quaternion_from_mrp = kernel((3,), out=(4,), names=("mrp",))(_from_mrp)
#: The short set of modified Rodrigues parameters of a unit quaternion.
mrp_from_quaternion = kernel((4,), out=(3,))(_to_mrp)
