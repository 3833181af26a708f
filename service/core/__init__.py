"""The numpy core: quaternion algebra and rotation math. Imports no web framework.

Conventions (stated once, here and in the README):

- A quaternion is ``(..., 4)``, scalar first: ``[w, x, y, z]`` = w + xi + yj + zk,
  Hamilton's product (ij = k). Leading axes are batch axes.
- A rotation is a unit quaternion q; it rotates vectors actively, v' = q v q*,
  by the right-hand rule. Matrices are active (v' = R v) unless ``passive``,
  which means the frame-transformation matrix, Rᵀ.
- Euler sequences: intrinsic = about the moving axes, extrinsic = about the
  fixed axes; see :mod:`.euler`.
- Angles are radians unless a function takes ``degrees=True``.

Every function raises :class:`InvalidValueError` (and nothing else) for input
values it cannot accept.
"""

from . import quaternion
from .arrays import broadcast_to_batch, checked_array, common_batch
from .errors import InvalidValueError
from .euler import euler_from_quaternion, parse_sequence, quaternion_from_euler
from .operations import apply, compose, inverse, power, product
from .rotation import (
    DEGREES_PER_RADIAN,
    RADIANS_PER_DEGREE,
    axis_angle_from_quaternion,
    canonical,
    matrix_from_quaternion,
    quaternion_from_axis_angle,
    quaternion_from_matrix,
    quaternion_from_rotation_vector,
    quaternion_from_wxyz,
    quaternion_from_xyzw,
    rotation_vector_from_quaternion,
    wxyz_to_xyzw,
)

__all__ = [
    "DEGREES_PER_RADIAN",
    "RADIANS_PER_DEGREE",
    "InvalidValueError",
    "apply",
    "axis_angle_from_quaternion",
    "broadcast_to_batch",
    "canonical",
    "checked_array",
    "common_batch",
    "compose",
    "euler_from_quaternion",
    "inverse",
    "matrix_from_quaternion",
    "parse_sequence",
    "power",
    "product",
    "quaternion",
    "quaternion_from_axis_angle",
    "quaternion_from_euler",
    "quaternion_from_matrix",
    "quaternion_from_rotation_vector",
    "quaternion_from_wxyz",
    "quaternion_from_xyzw",
    "rotation_vector_from_quaternion",
    "wxyz_to_xyzw",
]
