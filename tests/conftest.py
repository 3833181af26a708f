"""Shared test configuration: the hypothesis settings profiles.

The default profile, ``fast``, is deterministic (``derandomize=True``) so a
failure reproduces on every machine and CI run, and small enough that the
whole core suite runs in seconds. Pick another with the environment
variable ``HYPOTHESIS_PROFILE``::

    HYPOTHESIS_PROFILE=thorough .venv/bin/python -m pytest tests/core
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "fast",
    derandomize=True,
    database=None,
    max_examples=40,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
# Still deterministic, ten times the examples: for a pre-release run.
settings.register_profile(
    "deep",
    derandomize=True,
    database=None,
    max_examples=400,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
# Random exploration, many examples; failures are saved in .hypothesis/ for replay.
settings.register_profile(
    "thorough",
    max_examples=5000,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)

settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "fast"))
