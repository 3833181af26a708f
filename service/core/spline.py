"""A C² rotation spline: cubic rotation vectors per segment, scipy's RotationSpline.

**The spline.** In segment k the rotation is R(t) = R_k exp(p_k(τ)), τ = t − t_k,
with p_k a cubic in τ, p_k(0) = 0 and p_k(Δt_k) = r_k, the rotation vector of
R_k⁻¹ R_(k+1) (the short way). The body-frame angular rate is ω = B(p) p′ and
the angular acceleration B(p) p″ + q(p, p′), q quadratic in p′, where B(p)
maps rotation-vector derivatives to body rates and A(p) = B(p)⁻¹. The rates at
the two ends are r_0 / Δt_0 and r_(N−2) / Δt_(N−2); those at the interior knots
make the acceleration continuous. With ω_k the rate at knot k, B_k = B(r_k) and
A_k = A(r_k), the condition at knot k is

    2 B_(k−1) ω_(k−1) / Δt_(k−1) + 4 (1/Δt_(k−1) + 1/Δt_k) ω_k + 2 A_k ω_(k+1) / Δt_k
        + q(r_(k−1), A_(k−1) ω_k)  =  6 r_(k−1) / Δt_(k−1)² + 6 r_k / Δt_k²,

block tridiagonal in the ω but for q, which ties ω_k to itself alone (the
equations of the note "Smooth Attitude Interpolation" that scipy's
RotationSpline cites).

**The solve.** scipy iterates on q (the linear system solved with q of the last
rates; it stops at 1e-9 or after 10 iterations), which crawls for turns near π
(0.92 per iteration) and diverges for uneven steps (keyframes 0.5 rad apart at
times 0, 1, 1.001, 2.001, 3.001). Here the conditions are solved by Newton's
method: its Jacobian is the same block-tridiagonal matrix (3 × 3 blocks) with
q's derivative added to the diagonal blocks, solved by block cyclic reduction
(log₂ N vectorised levels). Newton's method is continued from the linear
spline: the conditions with s q, s raised from 0 (a linear system, solved once)
to 1, each stage started from the last one's solution extrapolated along the
secant, and taken only while the Newton corrections shrink by CONTRACTION or
more each; s's step is doubled after a stage taken and quartered after one
refused. The first stage is s = 1 itself. Solves per fit (benchmarks/spline.py,
200 random trajectories a family): 40 random rotations (turns up to π) with
steps 0.1 to 2, median 6 and at most 8; one step 10⁻³ to 1 of the others,
median 6 and at most 62. Where scipy's iteration converges the rates are the
same (tested): where its map contracts, so does each s q one, and the solution
continued to each s is that map's one fixed point.

**No unit of time.** The fit runs in the time unit 2^e at or below the median
step (the steps over it are exact, the median one in [1, 2)), and every test
compares a correction with the largest rate in that unit, never with 1: no
number the iteration sees depends on the unit of the times. (The old test,
|Δω| ≤ 4 ε (1 + |ω|), was absolute for slow rates and below the rounding of
fast ones: steps of 1 ms were refused where steps of 1 s fitted.) Times scaled
by a power of two give the same fit bit for bit; by any c, the same rotations
at the times scaled by c, the rates scaled by 1/c and the accelerations by 1/c²,
to the rounding of the scaled times and of the fit (1e-14 where the scaled
times are exact, tests/core/test_spline.py).

**Convergence.** A stage ends when a correction is at most CONVERGED times the
largest rate (STAGE_TOLERANCE short of s = 1), or by the stall rule: a
correction at most STALLED times it that shrinks by less than CONTRACTION is at
the rounding floor (measured: at most 4e-16 in the benchmark's families but one,
2.5e-15 with one step 10⁻⁵ to 10⁻³ of its neighbours). Keyframes not fitted in
MAX_ITERATIONS solves in all are refused, the message naming the most uneven
neighbouring steps and the largest turn: in practice a step 10⁻⁵ to 10⁻³ of
its neighbours with turns of radians (35 of 200 such trajectories): the large
rates at its ends make q, at the linear spline, orders of magnitude above the
linear terms at the knot beyond (4e4 times in the refused case of
tests/core/test_spline.py). Steps so uneven that the conditions overflow
float64 are refused naming the step.

B, A, q, their coefficients and those coefficients' accuracy: :mod:`.rotation_vector_rates`;
the block-tridiagonal solve: :mod:`.block_tridiagonal`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NoReturn

import numpy as np

from .arrays import FloatArray
from .axis_angle import fast_rotation_vector_from_quaternion
from .block_tridiagonal import solve_block_tridiagonal
from .deadline import Deadline, check
from .errors import InvalidValueError
from .motion import at_keyframes, relative, segments
from .quaternion import multiply
from .rotation_vector import fast_quaternion_from_rotation_vector
from .rotation_vector_rates import (
    K2,
    K4,
    K5,
    matrices_a,
    matrices_b,
    matvec,
    quadratic_jacobian,
    quadratic_term,
    quadratic_with,
    rates_of,
)
from .unit import canonical

#: A correction at most this, relative to the largest rate, is convergence...
CONVERGED = 4 * float(np.finfo(np.float64).eps)
#: ... and one at most this that shrinks by less than CONTRACTION, the rounding floor.
STALLED = 1e-14
#: Newton's corrections shrink by this factor or more, or the stage is retried shorter.
CONTRACTION = 0.5
#: A stage short of s = 1 is solved to this, relative to the largest rate.
STAGE_TOLERANCE = 1e-9
#: The block-tridiagonal solves allowed, over all stages.
MAX_ITERATIONS = 100
#: The shortest continuation stage, in s.
SHORTEST_STAGE = 2.0**-20
#: Rates (rad per time unit) below this are subnormal to within a factor of 1/ε: the
#: corrections are measured relative to it at least (keyframes that hardly turn).
_SMALLEST_RATE = float(np.finfo(np.float64).tiny / np.finfo(np.float64).eps)


@dataclass(frozen=True)
class _Conditions:
    """The C² conditions at knots 1 … N − 2 in the normalised time (steps u), the unknown
    x_j the rate at knot j + 1: lower_j x_(j−1) + diagonal_j x_j + upper_j x_(j+1)
    + s q(r_j, A_j x_j) = rhs_j."""

    lower: FloatArray
    diagonal: FloatArray
    upper: FloatArray
    rhs: FloatArray
    turn: FloatArray  # r_j, the turn of the segment that ends at knot j + 1
    a: FloatArray  # A(r_j)
    ks: tuple[FloatArray, ...]  # k₂, k₄, k₅ of |r_j|

    @classmethod
    def of(cls, turn: FloatArray, u: FloatArray, start: FloatArray, end: FloatArray) -> _Conditions:
        a, b = matrices_a(turn), matrices_b(turn)
        inner = u[1:-1, None, None]
        rhs = 6 * (turn[:-1] / u[:-1, None] ** 2 + turn[1:] / u[1:, None] ** 2)
        rhs[0] -= 2 / u[0] * b[0] @ start
        rhs[-1] -= 2 / u[-1] * a[-1] @ end
        theta = np.linalg.norm(turn[:-1], axis=-1)
        return cls(
            lower=np.concatenate([np.zeros((1, 3, 3)), 2 * b[1:-1] / inner]),
            diagonal=(4 * (1 / u[:-1] + 1 / u[1:]))[:, None, None] * np.eye(3),
            upper=np.concatenate([2 * a[1:-1] / inner, np.zeros((1, 3, 3))]),
            rhs=rhs,
            turn=turn[:-1],
            a=a[:-1],
            ks=(K2(theta), K4(theta), K5(theta)),
        )

    def linear(self) -> FloatArray:
        """The solution at s = 0."""
        return solve_block_tridiagonal(self.lower, self.diagonal, self.upper, self.rhs)

    def newton_step(self, x: FloatArray, s: float) -> FloatArray:
        """The Newton correction of x for the conditions with s q."""
        end_derivative = matvec(self.a, x)  # p′ at the end of segment j
        residual = matvec(self.diagonal, x) - self.rhs
        residual[1:] += matvec(self.lower[1:], x[:-1])
        residual[:-1] += matvec(self.upper[:-1], x[1:])
        residual += s * quadratic_with(self.ks, self.turn, end_derivative)
        jacobian = (
            self.diagonal + s * quadratic_jacobian(self.ks, self.turn, end_derivative) @ self.a
        )
        return solve_block_tridiagonal(self.lower, jacobian, self.upper, -residual)


class _NotSolvedError(Exception):
    """The continuation ran out of solves, or of stage length, at s = ``reached``."""

    def __init__(self, reached: float) -> None:
        self.reached = reached


def _newton(
    conditions: _Conditions,
    x: FloatArray,
    s: float,
    scale: float,
    budget: int,
    deadline: Deadline | None = None,
) -> tuple[FloatArray, int, bool]:
    """(x, solves used, solved) of Newton's method at s from x, corrections measured
    relative to the largest rate (and ``scale``, the end rates')."""
    tolerance = CONVERGED if s == 1.0 else STAGE_TOLERANCE
    last = np.inf
    for used in range(1, budget + 1):
        check(deadline)  # a solve is a pass over all the knots: the natural step
        try:
            step = conditions.newton_step(x, s)
        except np.linalg.LinAlgError:
            return x, used, False
        x = x + step
        # Relative to the largest rate, in the normalised unit: a ratio of two rates, the
        # same for any unit of time (an absolute term, as scipy's 1 + |ω|, is not).
        largest = max(float(np.abs(x).max()), scale, _SMALLEST_RATE)
        size = float(np.abs(step).max()) / largest
        if not np.isfinite(size):
            return x, used, False
        if size <= tolerance:
            return x, used, True
        if size > CONTRACTION * last:  # the stall rule: not shrinking, and at the floor
            return x, used, size <= STALLED
        last = size
    return x, budget, False


def _continued(
    conditions: _Conditions, scale: float, deadline: Deadline | None = None
) -> tuple[FloatArray, int]:
    """(x, solves) at s = 1, continued from s = 0; :class:`_NotSolvedError` with the s reached."""
    x = conditions.linear()
    solves = 1
    s, ds = 0.0, 1.0
    previous: tuple[float, FloatArray] | None = None
    while True:
        target = min(1.0, s + ds)
        guess = x
        if previous is not None:  # along the secant through the last two solutions
            guess = x + (target - s) / (s - previous[0]) * (x - previous[1])
        y, used, solved = _newton(
            conditions, guess, target, scale, MAX_ITERATIONS - solves, deadline
        )
        solves += used
        if solved and target == 1.0:
            return y, solves
        if solved:
            previous, x, s, ds = (s, x), y, target, 2 * ds
        elif solves >= MAX_ITERATIONS or ds <= SHORTEST_STAGE:
            raise _NotSolvedError(s)
        else:
            ds /= 4


def time_unit(times: FloatArray) -> float:
    """2^e at or below the median step: steps over it are exact, the median in [1, 2).

    The fit sees steps of order 1 whatever the unit of the times, and a power of two
    keeps times scaled by powers of two bit for bit the same fit."""
    _, exponent = np.frexp(_median(np.diff(times)))
    return float(np.ldexp(1.0, int(exponent) - 1))


def _median(values: FloatArray) -> float:
    """np.median, without overflow where it averages two values near float64's largest
    (halving and doubling are exact there)."""
    if np.abs(values).max() <= 2.0**1022:
        return float(np.median(values))
    return float(np.median(values * 0.5)) * 2.0


def _uneven(u: FloatArray, turn: FloatArray) -> str:
    """What makes the conditions hard: the most uneven neighbouring steps, the largest turn."""
    largest = float(np.linalg.norm(turn, axis=1).max())
    ratio = u[1:] / u[:-1]
    ratio = np.maximum(ratio, 1 / ratio)
    j = int(np.argmax(ratio))
    return (
        f"neighbouring time steps differ up to {float(ratio[j]):.3g}-fold (times[{j}] to "
        f"times[{j + 2}]) and keyframes turn up to {largest:.3g} rad apart"
    )


@dataclass(frozen=True)
class Spline:
    """The spline's keyframes and, per segment, the cubic p(σ) = ((c₃ σ + c₂) σ + c₁) σ in the
    normalised time σ = (t − t_k) / unit."""

    keyframes: FloatArray
    times: FloatArray
    unit: float  # a power of two
    cubic: FloatArray  # (N − 1, 3, 3): c₁, c₂, c₃ of each segment, normalised time
    iterations: int  # the block-tridiagonal solves of the fit

    def evaluate(self, at: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """(rotations, p, p′, p″) at the query times, each segment's cubic extended; the
        derivatives per unit of the times."""
        k = segments(self.times, at)
        sigma = ((at - self.times[k]) / self.unit)[:, None]
        c1, c2, c3 = self.cubic[k, 0], self.cubic[k, 1], self.cubic[k, 2]
        p = ((c3 * sigma + c2) * sigma + c1) * sigma
        # Divisions by a power of two: exact, but for overflow.
        dp = ((3 * c3 * sigma + 2 * c2) * sigma + c1) / self.unit
        ddp = (6 * c3 * sigma + 2 * c2) / self.unit / self.unit
        q = np.asarray(multiply(self.keyframes[k], fast_quaternion_from_rotation_vector(p)))
        return at_keyframes(q, self.keyframes, self.times, at), p, dp, ddp

    def body_rates(self, p: FloatArray, dp: FloatArray, ddp: FloatArray) -> tuple[FloatArray, ...]:
        """(angular rate, angular acceleration) in the body frame, as scipy returns them."""
        return rates_of(p, dp), rates_of(p, ddp) + quadratic_term(p, dp)


def fit(keyframes: FloatArray, times: FloatArray, deadline: Deadline | None = None) -> Spline:
    """The C² spline through unit quaternions ``keyframes`` at ``times`` (checked).

    :class:`InvalidValueError` where it cannot be fitted, its path starting with the
    argument to blame: ``("times", i)`` for a step float64 cannot hold, else
    ``("keyframes",)``; :class:`~.deadline.DeadlineExceededError` past ``deadline``
    (checked each solve)."""
    turn = fast_rotation_vector_from_quaternion(canonical(relative(keyframes, frame="body")))
    unit = time_unit(times)
    with np.errstate(all="ignore"):  # steps beyond float64 over the unit: refused below
        u = np.diff(times) / unit
        segment_rates = turn / u[:, None]
        conditions = (
            _Conditions.of(turn, u, segment_rates[0], segment_rates[-1]) if len(u) > 1 else None
        )
    arrays = [u, segment_rates]
    if conditions is not None:
        arrays += [conditions.lower, conditions.diagonal, conditions.upper, conditions.rhs]
    if not all(np.isfinite(v).all() for v in arrays):
        _refuse_steps(u)
    # ω_k at each segment's start and ω_(k+1) at its end (the first and last: the ends').
    start, end = segment_rates, segment_rates
    iterations = 0
    if conditions is not None:
        scale = float(np.abs(segment_rates[[0, -1]]).max())
        try:
            with np.errstate(all="ignore"):  # a correction that overflows fails its stage
                knots, iterations = _continued(conditions, scale, deadline)
        except _NotSolvedError as unsolved:
            raise InvalidValueError(
                f"the cubic spline's C² conditions were not solved in {MAX_ITERATIONS} Newton "
                f"steps ({100 * unsolved.reached:.2g}% of the way from the linear spline): "
                f"{_uneven(u, turn)}; make the steps more even, add keyframes between, or use "
                "slerp",
                ("keyframes",),
            ) from None
        start = np.concatenate([segment_rates[:1], knots])
        end = np.concatenate([knots, segment_rates[-1:]])
    # p(0) = 0, p′(0) = ω_k (B(0) = I), p(u) = r_k, p′(u) = A(r_k) ω_(k+1).
    end_derivative = matvec(matrices_a(turn), end)
    h = u[:, None]
    with np.errstate(all="ignore"):
        c3 = (-2 * turn + h * start + h * end_derivative) / h**3
        c2 = (3 * turn - 2 * h * start - h * end_derivative) / h**2
    if not (np.isfinite(c3).all() and np.isfinite(c2).all()):
        _refuse_steps(u)
    return Spline(keyframes, times, unit, np.stack([start, c2, c3], axis=1), iterations)


def _refuse_steps(u: FloatArray) -> NoReturn:
    """Refuse the step farthest from the median one, in the words of the ratio."""
    with np.errstate(all="ignore"):  # steps of 0 or inf over the unit: the farthest
        ratio = u / _median(u)
        distance = np.abs(np.log2(ratio))
        i = int(np.argmax(np.where(np.isnan(distance), np.inf, distance)))
    value = float(ratio[i])
    times = (
        f"{value:.3g} times"
        if 0 < value < math.inf
        else ("below 1e-308 times" if value == 0 else "beyond 1e308 times")
    )
    raise InvalidValueError(
        f"the step to this time is {times} the median step: the cubic spline's equations "
        "overflow float64 for steps this uneven (use slerp)",
        ("times", i + 1),
    )
