"""The convention finder on short prints: hit rate and false-match rate by print precision.

    PYTHONPATH=. .venv/bin/python benchmarks/finder_precision.py [--poses 8] [--samples 300]
        [--axes ros] [--precisions "2 decimals" "3 significant"]

For each print precision (2 to 7 decimals, 3 to 7 significant digits), with no
``tolerance`` given (the finder's default):

- hit rate: over every reading of 3, 4 and 9 numbers (tests/printing.py) and
  ``--poses`` seeded random poses, the share of prints the finder matches with
  the true reading first;
- false-match rate: over ``--samples`` seeded inputs of each family, the share
  that match anything although they are no reading of the known pose. "other
  pose": a random reading of another random pose, printed at that precision;
  "uniform": plain random numbers (3 in [-π, π], 4 or 9 in [-1, 1]).

With ``--axes ros`` the known pose is written in ROS's axes and the numbers are
read in every body system too (8 times the candidates): the false-match rate of
that larger set, and the hit rate of the readings in ROS's axes.

Also the median and the least margin of the hits (docs/conventions.md, "Which convention is
it?"), where the finder gives one. Deterministic: the same seeds every run.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from service.core.identify import identify  # noqa: E402
from tests.finder_samples import (  # noqa: E402
    COUNTS,
    PRECISIONS,
    other_pose_prints,
    quietly_printed,
    random_poses,
    uniform_numbers,
)
from tests.printing import all_readings  # noqa: E402

READINGS = [r for count in COUNTS for r in all_readings(count)]


AXES: dict[str, str] = {}  # --axes: the known pose's system, given to the finder


def hits(precision: str, poses: int) -> tuple[float, list[float]]:
    """(share of prints matched with the true reading first, the margins of those)."""
    found, margins, total = 0, [], 0
    for pose in random_poses(25, poses):
        known = pose.as_quat(scalar_first=True)
        for plain in READINGS:
            numbers = PRECISIONS[precision](quietly_printed(plain, pose))
            reading = replace(plain, axes=AXES["axes"]) if AXES else plain  # named so
            answer = identify(numbers, known=known, **AXES)
            total += 1
            if answer.matches and reading in answer.matches[0].readings:
                found += 1
                margin = getattr(answer, "margin", None)  # None: a finder without margins
                if margin is not None:
                    margins.append(margin)
    return (found / total if total else float("nan")), margins


def false_matches(precision: str, samples: int) -> tuple[float, float]:
    """The share of each family's inputs that match anything."""
    rates = []
    for family in (other_pose_prints, uniform_numbers):
        matched = sum(
            bool(identify(numbers, known=known.as_quat(scalar_first=True), **AXES).matches)
            for numbers, known in family(52, samples, precision)
        )
        rates.append(matched / samples if samples else float("nan"))
    return rates[0], rates[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--poses", type=int, default=8)
    parser.add_argument("--samples", type=int, default=300)
    parser.add_argument(
        "--precisions",
        nargs="*",
        default=list(PRECISIONS),
        metavar="PRINT",
        help='e.g. "2 decimals" "3 significant" (default: all)',
    )
    parser.add_argument("--axes", help="the known pose's system: read every system too")
    args = parser.parse_args()
    if args.axes:
        AXES["axes"] = args.axes
    print(
        f"{len(READINGS)} readings × {args.poses} poses per precision; "
        f"{args.samples} inputs per family for false matches (3, 4, 9 numbers in turn)"
    )
    print(
        f"{'print':14} {'hit rate':>9} {'margin: median':>15} {'least':>7} "
        f"{'false: other pose':>18} {'false: uniform':>15}"
    )
    for precision in args.precisions:
        rate, margins = hits(precision, args.poses)
        other, uniform = false_matches(precision, args.samples)
        median, least = (
            (f"{statistics.median(margins):.3g}", f"{min(margins):.3g}") if margins else ("-", "-")
        )
        print(f"{precision:14} {rate:9.1%} {median:>15} {least:>7} {other:18.2%} {uniform:15.2%}")


if __name__ == "__main__":
    main()
