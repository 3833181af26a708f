"""Rotation service: 3D rotation computation and quaternion algebra over HTTP.

The math lives in :mod:`service.core` (numpy only); the web layer around it
is :mod:`service.app`.
"""
