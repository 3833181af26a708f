"""Seeded samples for measuring the convention finder: random poses, prints of every
print precision, and numbers that are no reading of the pose they come with.

Shared by tests/core/test_identify_precision.py and benchmarks/finder_precision.py,
so that the test's fixed sample and the benchmark's measured rate come from one
definition. Built with scipy and tests/printing.py, never with service.core's conversions.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterator

import numpy as np
from scipy.spatial.transform import Rotation

from service.core.readings import Reading
from tests.printing import all_readings, decimals, printed, significant

#: How tools print: (label, rounding), 2 to 7 decimals (%.2f ... %.7f) and 3 to 7
#: significant digits (%.3g ... %.7g).
PRECISIONS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    **{f"{k} decimals": (lambda n, k=k: decimals(n, k)) for k in range(2, 8)},
    **{f"{k} significant": (lambda n, k=k: significant(n, k)) for k in range(3, 8)},
}
COUNTS = (3, 4, 9)


def quietly_printed(reading: Reading, pose: Rotation, known_axes: str = "ros") -> np.ndarray:
    """The numbers ``reading`` prints for ``pose`` (written in ``known_axes``), without
    scipy's gimbal-lock warning (its angles still hold)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return printed(reading, pose, known_axes)


def random_poses(seed: int, count: int) -> list[Rotation]:
    """``count`` rotations drawn uniformly (Haar) from a seeded generator."""
    rng = np.random.default_rng(seed)
    return [Rotation.from_quat(q) for q in rng.normal(size=(count, 4))]


def other_pose_prints(
    seed: int, count: int, precision: str
) -> Iterator[tuple[np.ndarray, Rotation]]:
    """``count`` (numbers, known) pairs where the numbers print, under a random reading
    of 3, 4 or 9 numbers in turn, a pose other than ``known``: both drawn independently,
    so that the numbers are a reading of no rotation near known (but for chance)."""
    rng = np.random.default_rng(seed)
    readings = {n: all_readings(n) for n in COUNTS}
    for k in range(count):
        choices = readings[COUNTS[k % len(COUNTS)]]
        reading = choices[int(rng.integers(len(choices)))]
        shown, known = (Rotation.from_quat(q) for q in rng.normal(size=(2, 4)))
        yield PRECISIONS[precision](quietly_printed(reading, shown)), known


def uniform_numbers(seed: int, count: int, precision: str) -> Iterator[tuple[np.ndarray, Rotation]]:
    """``count`` (numbers, known) pairs of plain random numbers: 3 uniform in [-π, π],
    4 or 9 uniform in [-1, 1], printed at ``precision``, against a random pose."""
    rng = np.random.default_rng(seed)
    for k in range(count):
        size = COUNTS[k % len(COUNTS)]
        scale = np.pi if size == 3 else 1.0
        numbers = rng.uniform(-scale, scale, size)
        yield PRECISIONS[precision](numbers), Rotation.from_quat(rng.normal(size=4))
