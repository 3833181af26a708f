"""HTTP bytes in and out, below the API: bodies, JSON rules, fast arrays, .npy, answers.

Imports :mod:`service.core` (for its error type and arrays) and nothing of
the API above it: what a request means is :mod:`service.api`'s business.
"""
