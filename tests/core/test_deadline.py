"""The core's deadline: checked at the steps of long work, raising past it, never before."""

from __future__ import annotations

import numpy as np
import pytest

from service import core
from service.core import Deadline, DeadlineExceededError, spline
from service.core.mean import mean
from service.core.unit import precise_from_unit


def _spread(n: int) -> np.ndarray:
    q = np.random.default_rng(3).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _past() -> Deadline:
    deadline = Deadline(0.5)
    deadline._end -= 1  # as if the work had run half a second past it
    return deadline


def test_a_deadline_not_reached_changes_nothing() -> None:
    q = _spread(50)
    weights = np.ones(50)
    bounded = mean(q, weights, method="geodesic", deadline=Deadline(3600))
    assert np.array_equal(bounded.quaternion, mean(q, weights, method="geodesic").quaternion)
    Deadline(3600).check()
    core.deadline.check(None)  # no deadline: unbounded


def test_a_check_past_the_deadline_raises_naming_the_limit() -> None:
    deadline = _past()
    with pytest.raises(DeadlineExceededError, match=r"limit of 0\.5 s") as raised:
        deadline.check()
    assert raised.value.seconds == 0.5
    assert deadline.remaining() == 0.0


def test_the_geodesic_mean_checks_each_iteration() -> None:
    q = _spread(20)
    with pytest.raises(DeadlineExceededError):
        mean(q, np.ones(20), method="geodesic", deadline=_past())
    # The chordal mean is one eigen-decomposition, no loop to check.
    mean(q, np.ones(20), method="chordal", deadline=_past())


def test_a_spline_fit_checks_each_solve() -> None:
    keyframes = _spread(10)
    times = np.arange(10.0)
    with pytest.raises(DeadlineExceededError):
        spline.fit(keyframes, times, _past())
    spline.fit(keyframes, times, Deadline(3600))


def test_compose_checks_each_level_of_its_reduction() -> None:
    stack = precise_from_unit(_spread(8))
    with pytest.raises(DeadlineExceededError):
        core.precise_compose(stack, deadline=_past())
    assert np.array_equal(
        core.precise_compose(stack, deadline=Deadline(3600)), core.precise_compose(stack)
    )
