"""Operations on rotations held as unit quaternions (see :mod:`.unit`).

Composition follows the contract: rotations R1, R2, …, Rn applied in that
order about the fixed axes give q = qn ⋯ q2 q1; each about the axes moved by
the ones before (intrinsic) gives q = q1 q2 ⋯ qn. Long products are reduced
pairwise (:func:`.quaternion.product`), which is vectorised over the list
and keeps rounding growth logarithmic in n.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .arrays import FloatArray
from .errors import InvalidValueError
from .kernels import ARRAYS, kernel
from .matrix import matrix_from_quaternion
from .quaternion import product, vector_norm
from .unit import canonical, norm_of

__all__ = ["apply", "apply_one", "compose", "inverse", "power"]


def compose(rotations: FloatArray, *, intrinsic: bool = False) -> FloatArray:
    """Unit quaternion of R1 then R2 … then Rn; ``rotations`` is ``(n, ..., 4)``."""
    stack = np.asarray(rotations)
    q = product(stack if intrinsic else stack[::-1])
    # Renormalise: n products of unit quaternions drift from unit length by ~n ulps.
    return np.asarray(q / vector_norm(q)[..., None])


@kernel((4,), out=(4,))
def inverse(xp: Any, q: tuple[Any, ...]) -> tuple[Any, ...]:
    """The inverse rotation: the conjugate of a unit quaternion."""
    w, x, y, z = q
    return (w * 1.0, x * -1.0, y * -1.0, z * -1.0)


@kernel((4,), (), out=(4,))
def power(xp: Any, q: tuple[Any, ...], exponent: Any) -> tuple[Any, ...]:
    """The rotation about the same axis by ``exponent`` times the angle in [0, π].

    The angle is that of the canonical quaternion (w >= 0), so the path is the
    shortest; at exactly π (w = 0) the axis is the canonical quaternion's.
    The result is not finite where exponent × angle is not (the caller checks).
    """
    w, x, y, z = canonical.function(xp, q)
    v_size = norm_of(xp, (x, y, z))
    scaled = exponent * xp.arctan2(v_size, w)
    finite = xp.abs(scaled) < math.inf  # a product beyond float64 has no sine
    safe_angle = xp.where(finite, scaled, 0.0)
    positive = v_size > 0
    safe = xp.where(positive, v_size, 1.0)
    sine = xp.sin(safe_angle)
    result = (
        xp.cos(safe_angle),
        sine * xp.where(positive, x / safe, 0.0),
        sine * xp.where(positive, y / safe, 0.0),
        sine * xp.where(positive, z / safe, 0.0),
    )
    return tuple(xp.where(finite, part, math.inf) for part in result)


#: Vectors whose largest component lies outside [2**-900, 2**1000] are scaled
#: by a power of two (exact) before the matrix product, so that neither the
#: partial sums overflow nor the products fall into subnormals.
_SAFE_LOW, _SAFE_HIGH = 2.0**-900, 2.0**1000


def apply(q: FloatArray, vectors: FloatArray, *, passive: bool = False) -> FloatArray:
    """Rotated vectors: q v q* (active), or q* v q (passive, the frame transformation).

    Done as a product with the rotation matrix (:func:`.matrix.matrix_from_quaternion`,
    exact where its entries are, so a quarter turn maps axes exactly to axes):
    a 3×3 product per vector is the cheapest exact form for large batches (BLAS
    for a single rotation). ``q`` is ``(4,)`` or ``(N, 4)``; ``vectors`` is
    ``(3,)`` or ``(N, 3)``. A vector that is not finite raises :class:`InvalidValueError`
    at its place (found by the range check, at no cost where every vector is in range).
    """
    r = matrix_from_quaternion(q, passive=passive)
    v = np.asarray(vectors, dtype=np.float64)
    rotated: FloatArray | None
    if r.ndim == 2 and v.ndim == 2:
        # One rotation, many vectors: the range check and the product block by block,
        # each block read from memory once for both (the check of a block that sits in
        # the cache costs a third of the check of the whole array).
        rotated, scaled = _checked_product(r, v)
    else:
        scaled = _extreme_rows(v)
        rotated = None if scaled is not None else _product(r, v)
    if scaled is not None:
        risky, exponent = scaled
        # Again, with the vectors beyond [2**-900, 2**1000] scaled by a power of two
        # (exact); only a vector scaled down can come back beyond float64 (|R v| = |v|
        # may exceed the largest float by up to √3).
        with np.errstate(over="ignore"):  # found just below, and said which vector
            again = np.ldexp(_product(r, np.ldexp(v, -exponent[..., None])), exponent[..., None])
        rotated = again if rotated is None else np.where(risky[..., None], again, rotated)
        where = ARRAYS.first(~np.isfinite(rotated).all(axis=-1))
        if where is not None:
            raise InvalidValueError("the rotated vector overflows float64", where)
    return np.asarray(rotated)


#: Vectors per block of :func:`_checked_product`: 1.5 MB of them, a block and its
#: column buffers in the cache.
_BLOCK_ROWS = 1 << 16


def _checked_product(r: FloatArray, v: FloatArray) -> tuple[FloatArray, tuple[Any, Any] | None]:
    """(v Rᵀ, :func:`_extreme_rows` of v), v ``(N, 3)``, computed a block of rows at a time."""
    rotated = np.empty_like(v)
    rt = r.T
    block = min(len(v), _BLOCK_ROWS)
    largest, other = np.empty(block), np.empty(block)
    in_range = True
    with np.errstate(over="ignore", under="ignore"):  # risky rows are done again
        for start in range(0, len(v), _BLOCK_ROWS):
            rows = v[start : start + _BLOCK_ROWS]
            n = len(rows)
            big, small = largest[:n], other[:n]
            np.abs(rows[:, 0], out=big)
            np.abs(rows[:, 1], out=small)
            np.maximum(big, small, out=big)
            np.abs(rows[:, 2], out=small)
            np.maximum(big, small, out=big)
            # (A NaN fails both comparisons, so it is found on the slow path too.)
            in_range = in_range and big.min() >= _SAFE_LOW and big.max() <= _SAFE_HIGH
            np.matmul(rows, rt, out=rotated[start : start + n])
    return rotated, None if in_range else _extreme_rows(v)


def _product(r: FloatArray, v: FloatArray) -> FloatArray:
    if r.ndim == 2:
        return np.asarray(v @ r.T)
    if v.ndim == 1:
        return np.asarray(r @ v)
    return np.asarray(np.einsum("nij,nj->ni", r, v))


def _extreme_rows(v: FloatArray) -> tuple[Any, Any] | None:
    """(risky, exponent) of the vectors whose largest component lies outside
    [2**-900, 2**1000] (0 excepted), or None if there are none;
    :class:`InvalidValueError` at the first number that is not finite.

    The largest |v_k| of each vector is found column by column into one buffer: a
    reduction over an axis of 3 is slow (43 ms for 1e6 vectors, against 6), and so
    is a new array per step; two reductions settle the usual case.
    """
    finite = np.isfinite(v)
    where = ARRAYS.first(~finite)
    if where is not None:
        raise InvalidValueError("must be finite numbers", where)
    del finite
    rows = v.reshape(-1, 3)
    largest = np.abs(rows[:, 0])
    other = np.abs(rows[:, 1])
    np.maximum(largest, other, out=largest)
    np.abs(rows[:, 2], out=other)
    np.maximum(largest, other, out=largest)
    del other
    if not largest.size or (np.min(largest) >= _SAFE_LOW and np.max(largest) <= _SAFE_HIGH):
        return None
    risky = (largest > _SAFE_HIGH) | ((largest < _SAFE_LOW) & (largest > 0))
    if not np.any(risky):
        return None
    exponent = np.where(risky, np.frexp(largest)[1], 0)
    shape = v.shape[:-1]
    return risky.reshape(shape), exponent.reshape(shape)


def apply_one(
    q: tuple[float, float, float, float], vector: tuple[float, float, float], *, passive: bool
) -> list[float]:
    """:func:`apply` of one rotation to one vector, the matrix built without numpy.

    The 3×3 product itself is numpy's, on arrays laid out as :func:`apply` lays
    them out, so that it rounds the same (BLAS may use FMA); so is the scaling
    of vectors at extreme scales.
    """
    r = np.array(matrix_from_quaternion.one(q, passive=passive))
    v = np.array(vector, dtype=np.float64)
    largest = max(abs(vector[0]), abs(vector[1]), abs(vector[2]))
    if largest > _SAFE_HIGH or 0 < largest < _SAFE_LOW:
        return apply(np.array(q), v, passive=passive).tolist()  # type: ignore[no-any-return]
    rotated: list[float] = (v @ r.T).tolist()
    return rotated
