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
from .kernels import kernel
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
    ``(3,)`` or ``(N, 3)``.
    """
    r = matrix_from_quaternion(q, passive=passive)
    v = np.asarray(vectors, dtype=np.float64)
    # max |v_k| per vector; column by column, as a reduction over an axis of 3 is slow
    # (43 ms for 1e6 vectors, against 6).
    largest = np.maximum(np.maximum(np.abs(v[..., 0]), np.abs(v[..., 1])), np.abs(v[..., 2]))
    exponent = None
    # Two reductions settle the usual case (every vector in range); the mask only if not.
    if largest.size and not (np.min(largest) >= _SAFE_LOW and np.max(largest) <= _SAFE_HIGH):
        risky = (largest > _SAFE_HIGH) | ((largest < _SAFE_LOW) & (largest > 0))
        if np.any(risky):
            exponent = np.where(risky, np.frexp(largest)[1], 0)
            v = np.ldexp(v, -exponent[..., None])
    del largest  # an array's worth less at the peak, for large batches
    if r.ndim == 2:
        rotated = v @ r.T
    elif v.ndim == 1:
        rotated = r @ v
    else:
        rotated = np.einsum("nij,nj->ni", r, v)
    if exponent is not None:
        rotated = np.ldexp(rotated, exponent[..., None])
    return np.asarray(rotated)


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
