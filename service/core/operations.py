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

from . import doubledouble as dd
from .angles import sincos
from .arrays import FloatArray
from .axis_angle import precise_axis_and_angle
from .deadline import Deadline, check
from .doubledouble import DD
from .errors import InvalidValueError
from .kernels import ARRAYS, kernel
from .matrix import fast_matrix_from_quaternion, matrix_from_precise
from .unit import precise_from_unit, precise_inverse, precise_multiply, precise_unit, rounded

__all__ = [
    "apply",
    "apply_one",
    "compose",
    "inverse",
    "power",
    "precise_compose",
    "precise_inverse",
    "precise_power",
    "rotate",
]


@kernel((4, 2), out=(4, 2))
def _renormalised(xp: Any, q: tuple[DD, ...]) -> tuple[DD, ...]:
    return precise_unit(xp, q)


def precise_compose(
    rotations: FloatArray, *, intrinsic: bool = False, deadline: Deadline | None = None
) -> FloatArray:
    """Precise unit quaternion of R1 then R2 … then Rn; ``rotations`` is precise,
    ``(n, ..., 4, 2)``. Reduced pairwise in double-double (O(log n) vectorised steps,
    rounding growth logarithmic in n, ``deadline`` checked at each), normalised again
    at the end."""
    stack = np.asarray(rotations)
    if not intrinsic:
        stack = stack[::-1]
    while stack.shape[0] > 1:
        check(deadline)
        odd = stack.shape[0] % 2
        even = stack.shape[0] - odd
        paired = precise_multiply(stack[0:even:2], stack[1::2])
        stack = np.concatenate((paired, stack[even:]), axis=0) if odd else paired
    result: FloatArray = _renormalised(stack[0])
    return result


@kernel((4, 2), (), out=(4, 2))
def precise_power(xp: Any, q: tuple[DD, ...], exponent: Any) -> tuple[DD, ...]:
    """The rotation about the same axis by ``exponent`` times the angle in [0, π], of a
    precise unit quaternion, in double-double (the axis and angle of
    :func:`.axis_angle.precise_axis_and_angle`, the new half angle reduced exactly).

    The result is infinite where exponent × angle is beyond float64 (the caller checks).
    """
    axis, angle = precise_axis_and_angle(xp, q)
    # exponent = m · 2**k, |m| in [0.5, 1): the product never overflows the split.
    k = xp.frexp_exponent(xp.where(exponent != 0, exponent, 1.0))
    mantissa = xp.ldexp(exponent, -k)
    scaled = dd.mul_float(angle, mantissa)
    finite = xp.abs(xp.ldexp(scaled[0], k)) < math.inf
    k = xp.where(finite, k - 1, 0)  # half the angle
    half = (
        xp.ldexp(xp.where(finite, scaled[0], 0.0), k),
        xp.ldexp(xp.where(finite, scaled[1], 0.0), k),
    )
    sine, cosine = sincos(xp, half)
    result = (cosine, dd.mul(sine, axis[0]), dd.mul(sine, axis[1]), dd.mul(sine, axis[2]))
    return tuple(
        (xp.where(finite, part[0], math.inf), xp.where(finite, part[1], 0.0)) for part in result
    )


def compose(rotations: FloatArray, *, intrinsic: bool = False) -> FloatArray:
    """:func:`precise_compose` of float64 unit quaternions ``(n, ..., 4)``, rounded."""
    result: FloatArray = rounded(
        precise_compose(precise_from_unit(np.asarray(rotations)), intrinsic=intrinsic)
    )
    return result


def inverse(q: FloatArray) -> FloatArray:
    """The inverse rotation of float64 unit quaternion(s): the conjugate."""
    return np.asarray(q, dtype=np.float64) * np.array([1.0, -1.0, -1.0, -1.0])  # type: ignore[no-any-return]


def power(q: FloatArray, exponent: Any) -> FloatArray:
    """:func:`precise_power` of float64 unit quaternion(s), rounded (canonical)."""
    result: FloatArray = rounded(precise_power(precise_from_unit(q), exponent))
    return result


#: Vectors whose largest component lies outside [2**-900, 2**1000] are scaled
#: by a power of two (exact) before the matrix product, so that neither the
#: partial sums overflow nor the products fall into subnormals.
_SAFE_LOW, _SAFE_HIGH = 2.0**-900, 2.0**1000


def apply(q: FloatArray, vectors: FloatArray, *, passive: bool = False) -> FloatArray:
    """Rotated vectors of float64 unit quaternion(s): q v q* (active), or q* v q (passive,
    the frame transformation): :func:`rotate` by :func:`.matrix.fast_matrix_from_quaternion`."""
    return rotate(fast_matrix_from_quaternion(q, passive=passive), vectors)


def rotate(r: FloatArray, vectors: FloatArray) -> FloatArray:
    """Vectors rotated by the rotation matrix (or matrices) ``r``: r v.

    Each component is (r_i1 v1 + r_i2 v2) + r_i3 v3, in that order, with IEEE
    products and sums (no BLAS, no fused multiply-add), so that a vector rounds
    the same alone or in a batch of any size, on any machine (:func:`apply_one`
    is the same arithmetic on Python floats); an exact matrix (a quarter turn's)
    maps axes exactly to axes. ``r`` is ``(3, 3)`` or ``(N, 3, 3)``; ``vectors``
    is ``(3,)`` or ``(N, 3)``. A vector that is not finite raises
    :class:`InvalidValueError` at its place (found by the range check, at no cost
    where every vector is in range).
    """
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
    block = min(len(v), _BLOCK_ROWS)
    largest, other = np.empty(block), np.empty(block)
    scratch = np.empty((7, block))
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
            _product_into(r, rows, rotated[start : start + n], scratch)
    return rotated, None if in_range else _extreme_rows(v)


def _product_into(r: FloatArray, rows: FloatArray, out: FloatArray, scratch: FloatArray) -> None:
    """out = rows Rᵀ for one matrix, component by component as :func:`_product`, into
    ``out``; ``scratch`` a (7, n) buffer, so that the arithmetic runs on contiguous
    columns (strided ones cost three times as much) with no allocation per block."""
    n = len(rows)
    columns, result, term = scratch[:3, :n], scratch[3:6, :n], scratch[6, :n]
    np.copyto(columns, rows.T)
    for i in range(3):
        component = result[i]
        np.multiply(columns[0], r[i, 0], out=component)
        np.multiply(columns[1], r[i, 1], out=term)
        component += term
        np.multiply(columns[2], r[i, 2], out=term)
        component += term
    np.copyto(out, result.T)


def _product(r: FloatArray, v: FloatArray) -> FloatArray:
    """r v, each component (r_i1 v1 + r_i2 v2) + r_i3 v3 (broadcast over items), on
    contiguous components."""
    v = np.asarray(v)
    rt = np.ascontiguousarray(np.moveaxis(r, (-2, -1), (0, 1)))
    vt = np.ascontiguousarray(np.moveaxis(v, -1, 0))
    rows = [(rt[i, 0] * vt[0] + rt[i, 1] * vt[1]) + rt[i, 2] * vt[2] for i in range(3)]
    return np.stack(rows, axis=-1)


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


def apply_one(q: Any, vector: tuple[float, float, float], *, passive: bool) -> list[float]:
    """The vector rotated by one precise unit quaternion (nested tuples), the matrix
    built without numpy (:func:`.matrix.matrix_from_precise`, rounded once), and the
    product in :func:`rotate`'s order on Python floats: the same bits as in a batch.
    Vectors at extreme scales go through :func:`rotate` (its scaling)."""
    r = matrix_from_precise.one(q, passive=passive)
    v0, v1, v2 = vector
    largest = max(abs(v0), abs(v1), abs(v2))
    if largest > _SAFE_HIGH or 0 < largest < _SAFE_LOW:
        return rotate(np.array(r), np.array(vector, dtype=np.float64)).tolist()  # type: ignore[no-any-return]
    return [(row[0] * v0 + row[1] * v1) + row[2] * v2 for row in r]
