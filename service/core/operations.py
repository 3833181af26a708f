"""Operations on rotations held as unit quaternions (see :mod:`.rotation`).

Composition follows the contract: rotations R1, R2, …, Rn applied in that
order about the fixed axes give q = qn ⋯ q2 q1; each about the axes moved by
the ones before (intrinsic) gives q = q1 q2 ⋯ qn. Long products are reduced
pairwise (:func:`.quaternion.product`), which is vectorised over the list
and keeps rounding growth logarithmic in n.
"""

from __future__ import annotations

import numpy as np

from .arrays import FloatArray

__all__ = ["apply", "compose", "inverse", "power", "product"]
from .quaternion import conjugate, product, vector_norm
from .rotation import canonical, matrix_from_quaternion


def compose(rotations: FloatArray, *, intrinsic: bool = False) -> FloatArray:
    """Unit quaternion of R1 then R2 … then Rn; ``rotations`` is ``(n, ..., 4)``."""
    stack = np.asarray(rotations)
    q = product(stack if intrinsic else stack[::-1])
    # Renormalise: n products of unit quaternions drift from unit length by ~n ulps.
    return np.asarray(q / vector_norm(q)[..., None])


def inverse(q: FloatArray) -> FloatArray:
    """The inverse rotation: the conjugate of a unit quaternion."""
    return conjugate(q)


def power(q: FloatArray, exponent: FloatArray | float) -> FloatArray:
    """The rotation about the same axis by ``exponent`` times the angle in [0, π].

    The angle is that of the canonical quaternion (w >= 0), so the path is the
    shortest; at exactly π (w = 0) the axis is the canonical quaternion's.
    """
    q = canonical(q)
    v = q[..., 1:]
    v_size = vector_norm(v)
    half_angle = np.arctan2(v_size, q[..., 0])
    rho = np.asarray(exponent, dtype=np.float64)
    scaled = rho * half_angle
    safe = np.where(v_size > 0, v_size, 1.0)
    axis = np.where((v_size > 0)[..., None], v / safe[..., None], 0.0)
    return np.concatenate((np.cos(scaled)[..., None], np.sin(scaled)[..., None] * axis), axis=-1)


#: Vectors whose largest component lies outside [2**-900, 2**1000] are scaled
#: by a power of two (exact) before the matrix product, so that neither the
#: partial sums overflow nor the products fall into subnormals.
_SAFE_LOW, _SAFE_HIGH = 2.0**-900, 2.0**1000


def apply(q: FloatArray, vectors: FloatArray, *, passive: bool = False) -> FloatArray:
    """Rotated vectors: q v q* (active), or q* v q (passive, the frame transformation).

    Done as a product with the rotation matrix: a 3×3 product per vector is the
    cheapest exact form for large batches (BLAS for a single rotation).
    ``q`` is ``(4,)`` or ``(N, 4)``; ``vectors`` is ``(3,)`` or ``(N, 3)``.
    """
    r = matrix_from_quaternion(q, passive=passive)
    v = np.asarray(vectors, dtype=np.float64)
    # max |v_k| per vector; column by column, as a reduction over an axis of 3 is slow
    # (43 ms for 1e6 vectors, against 6).
    largest = np.maximum(np.maximum(np.abs(v[..., 0]), np.abs(v[..., 1])), np.abs(v[..., 2]))
    exponent = None
    # Two reductions settle the usual case (every vector in range); the mask only if not.
    if not (np.min(largest) >= _SAFE_LOW and np.max(largest) <= _SAFE_HIGH):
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
