"""The mean of many rotations, chordal or geodesic, and its dispersion.

Chordal (Markley, Cheng, Crassidis and Oshman 2007, as scipy's
``Rotation.mean``): the unit quaternion m maximising Σ wᵢ (m·qᵢ)², the
eigenvector of the largest eigenvalue of K = Σ wᵢ qᵢ qᵢᵀ (4 × 4, by LAPACK's
symmetric eigensolver). It minimises the weighted sum of squared chordal
(Frobenius) distances between rotation matrices, and ignores the quaternions'
signs. It is determined when that eigenvalue is simple: two rotations a half
turn apart leave a tie, and every unit vector of the tied plane is a mean.

Geodesic (the Karcher or Fréchet mean; Hartley, Trumpf, Dai and Li 2013): the
rotation minimising the weighted sum of squared geodesic distances (rotation
angles, :mod:`.geodesic`), found by the fixed-point iteration
m ← m exp(Σ wᵢ log(m⁻¹ qᵢ) / Σ wᵢ) from the chordal mean (the logarithm the
short way), until the step is below 4 ε rad or stops shrinking at the
rounding floor. It is guaranteed unique when every rotation lies within π/2
of it (the data then lie in a geodesic ball of radius below π/2, which on
SO(3) with this metric is convex: Afsari 2011); beyond, it may not be.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .arrays import FloatArray
from .axis_angle import fast_rotation_vector_from_quaternion
from .deadline import Deadline, check
from .errors import InvalidValueError
from .geodesic import distance
from .quaternion import conjugate, multiply, vector_norm
from .rotation_vector import fast_quaternion_from_rotation_vector
from .unit import canonical

__all__ = ["Mean", "mean"]

#: The largest eigenvalue counts as tied with the next when they are closer than this,
#: relative to it: the eigenvector then moves by more than ε / 2**-40 ≈ 2.4e-4 rad for
#: a rounding of K, so the mean is set by rounding, not by the data.
TIE = 2.0**-40
#: The geodesic iteration has converged when its step is below this (rad).
CONVERGED = 4 * np.finfo(np.float64).eps
#: Below this step, a step that does not shrink is the rounding floor: stop there.
ROUNDING_FLOOR = 1e-12
#: Steps of the geodesic iteration before it gives up.
MAX_ITERATIONS = 100
#: The iteration converges linearly: from this step on, its rate over the last
#: RATE_WINDOW steps predicts how many more it needs, and it gives up early when the
#: prediction is beyond twice the steps left (rotations spread over SO(3) make no
#: progress at all: a million of them would otherwise cost 100 full passes).
PREDICT_FROM = 10
RATE_WINDOW = 5


@dataclass(frozen=True)
class Mean:
    """A mean rotation (unit quaternion, ``(4,)``), whether it is determined, the
    iterations it took (0 for the chordal mean), and the weighted root mean square
    and the largest of the distances to it (rad; the largest over positive weights)."""

    quaternion: FloatArray
    unique: bool
    iterations: int
    rms: float
    max: float


def mean(
    q: FloatArray,
    weights: FloatArray,
    *,
    method: str = "chordal",
    deadline: Deadline | None = None,
) -> Mean:
    """The mean of unit quaternions ``(N, 4)``, N >= 1, with ``weights`` ``(N,)`` >= 0,
    not all 0 (:func:`.arrays.checked_weights`); ``method`` chordal or geodesic.

    :class:`InvalidValueError` when the geodesic iteration does not converge;
    :class:`~.deadline.DeadlineExceededError` past ``deadline`` (checked each iteration).
    """
    positive = np.flatnonzero(weights > 0)
    if len(positive) == 1:  # one rotation counts: it is its mean, bit for bit
        m = np.asarray(canonical(q[positive[0]]))
        return Mean(m, True, 1 if method == "geodesic" else 0, 0.0, 0.0)
    m, tied = _chordal(q, weights)
    iterations = 0
    if method == "geodesic":
        m, iterations = _geodesic(q, weights, m, deadline)
    distances = distance(m, q)
    total = float(np.sum(weights))
    rms = float(np.sqrt(np.dot(weights, distances * distances) / total))
    largest = float(np.max(distances[weights > 0]))
    unique = not tied if method == "chordal" else largest < np.pi / 2
    return Mean(np.asarray(canonical(m)), unique, iterations, rms, largest)


def _chordal(q: FloatArray, weights: FloatArray) -> tuple[FloatArray, bool]:
    """(m, tied): the top eigenvector of Σ wᵢ qᵢ qᵢᵀ, and whether its eigenvalue is tied."""
    k = (q * weights[:, None]).T @ q
    values, vectors = np.linalg.eigh(k)
    tied = bool(values[3] - values[2] <= TIE * values[3])
    return np.asarray(vectors[:, 3]), tied


def _geodesic(
    q: FloatArray, weights: FloatArray, start: FloatArray, deadline: Deadline | None = None
) -> tuple[FloatArray, int]:
    """The Karcher mean by the fixed-point iteration from ``start``, and its step count."""
    m = start
    share = weights / np.sum(weights)
    previous = np.inf
    sizes: list[float] = []
    for iteration in range(1, MAX_ITERATIONS + 1):
        # An iteration is a pass over all N (30 ms for a million): a check costs nothing.
        check(deadline)
        # Each rotation seen from m (body frame), the short way: m⁻¹ qᵢ as a rotation vector.
        logs = fast_rotation_vector_from_quaternion(canonical(multiply(conjugate(m), q)))
        step = share @ logs
        size = float(vector_norm(step))
        m = multiply(m, fast_quaternion_from_rotation_vector(step))
        m = m / vector_norm(m)
        if size <= CONVERGED or (size < ROUNDING_FLOOR and size >= previous):
            return np.asarray(m), iteration
        previous = size
        sizes.append(size)
        if iteration >= PREDICT_FROM and _hopeless(sizes, MAX_ITERATIONS - iteration):
            break
    raise InvalidValueError(
        f"the geodesic mean did not converge in {len(sizes)} iterations (last step "
        f"{previous:.3g} rad, not shrinking fast enough to converge in {MAX_ITERATIONS}): the "
        "rotations are spread too far for one Karcher mean; the chordal mean is defined"
    )


def _hopeless(sizes: list[float], steps_left: int) -> bool:
    """Whether the steps' rate over the last RATE_WINDOW predicts no convergence within
    twice ``steps_left`` (the rounding floor's plateau is never hopeless: it stops)."""
    if sizes[-1] < ROUNDING_FLOOR:
        return False
    rate = (sizes[-1] / sizes[-1 - RATE_WINDOW]) ** (1 / RATE_WINDOW)
    if rate >= 1:
        return True
    needed = np.log(CONVERGED / sizes[-1]) / np.log(rate)
    return bool(needed > 2 * steps_left)
