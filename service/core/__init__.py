"""The numpy core: quaternion algebra and rotation math. Imports no web framework.

The conventions (component order, active and passive, intrinsic and
extrinsic, output ranges, units) are stated once, in ``docs/conventions.md``;
each module's docstring says how it implements its part of them.

Layout: one module per representation (:mod:`.unit` for quaternions as
rotations, :mod:`.matrix`, :mod:`.euler` and :mod:`.davenport`, :mod:`.axis_angle`,
:mod:`.rotation_vector`), :mod:`.operations` on rotations, :mod:`.quaternion`
for the general quaternion algebra; underneath, :mod:`.kernels` (one formula
for one item and for a batch), :mod:`.angles` and :mod:`.exact` (exact
degrees, double-double arithmetic), :mod:`.arrays` (checked input, batches)
and :mod:`.errors`.

Every function raises :class:`InvalidValueError` (and nothing else) for input
values it cannot accept; work given a :class:`Deadline` raises
:class:`DeadlineExceededError` past it (:mod:`.deadline`).
"""

from . import axes, quaternion
from .angles import degrees_from_radians
from .arrays import broadcast_to_batch, checked_array, common_batch
from .axis_angle import (
    axis_angle_and_vector_from_precise,
    axis_angle_from_precise,
    precise_from_axis_angle,
    rotation_vector_from_precise,
)
from .conversions import (
    axis_angle_from_quaternion,
    gibbs_from_quaternion,
    matrix_from_quaternion,
    mrp_from_quaternion,
    quaternion_from_axis_angle,
    quaternion_from_gibbs,
    quaternion_from_matrix,
    quaternion_from_mrp,
    quaternion_from_rotation_vector,
    quaternion_from_wxyz,
    quaternion_from_xyzw,
    rotation_vector_from_quaternion,
)
from .davenport import (
    FROM_DAVENPORT,
    TO_DAVENPORT,
    davenport_from_precise,
    davenport_from_quaternion,
    output_axes,
    precise_from_davenport,
    quaternion_from_davenport,
)
from .deadline import Deadline, DeadlineExceededError
from .errors import InvalidValueError
from .euler import (
    FROM_EULER,
    TO_EULER,
    euler_from_precise,
    euler_from_quaternion,
    parse_sequence,
    precise_from_euler,
    quaternion_from_euler,
)
from .gibbs import check_gibbs_exists, gibbs_from_precise, precise_from_gibbs
from .matrix import matrix_from_precise, precise_from_matrix
from .motion import continuous_signs, sign_flips
from .mrp import mrp_from_precise, precise_from_mrp
from .operations import (
    apply,
    apply_one,
    compose,
    inverse,
    power,
    precise_compose,
    precise_inverse,
    precise_power,
    rotate,
)
from .quaternion import product
from .rotation_vector import precise_from_rotation_vector
from .unit import (
    canonical,
    precise_canonical_kernel,
    precise_from_unit,
    precise_from_wxyz,
    precise_from_xyzw,
    rounded,
    wxyz_to_xyzw,
)

__all__ = [
    "FROM_DAVENPORT",
    "FROM_EULER",
    "TO_DAVENPORT",
    "TO_EULER",
    "Deadline",
    "DeadlineExceededError",
    "InvalidValueError",
    "apply",
    "apply_one",
    "axes",
    "axis_angle_and_vector_from_precise",
    "axis_angle_from_precise",
    "axis_angle_from_quaternion",
    "broadcast_to_batch",
    "canonical",
    "check_gibbs_exists",
    "checked_array",
    "common_batch",
    "compose",
    "continuous_signs",
    "davenport_from_precise",
    "davenport_from_quaternion",
    "degrees_from_radians",
    "euler_from_precise",
    "euler_from_quaternion",
    "gibbs_from_precise",
    "gibbs_from_quaternion",
    "inverse",
    "matrix_from_precise",
    "matrix_from_quaternion",
    "mrp_from_precise",
    "mrp_from_quaternion",
    "output_axes",
    "parse_sequence",
    "power",
    "precise_canonical_kernel",
    "precise_compose",
    "precise_from_axis_angle",
    "precise_from_davenport",
    "precise_from_euler",
    "precise_from_gibbs",
    "precise_from_matrix",
    "precise_from_mrp",
    "precise_from_rotation_vector",
    "precise_from_unit",
    "precise_from_wxyz",
    "precise_from_xyzw",
    "precise_inverse",
    "precise_power",
    "product",
    "quaternion",
    "quaternion_from_axis_angle",
    "quaternion_from_davenport",
    "quaternion_from_euler",
    "quaternion_from_gibbs",
    "quaternion_from_matrix",
    "quaternion_from_mrp",
    "quaternion_from_rotation_vector",
    "quaternion_from_wxyz",
    "quaternion_from_xyzw",
    "rotate",
    "rotation_vector_from_precise",
    "rotation_vector_from_quaternion",
    "rounded",
    "sign_flips",
    "wxyz_to_xyzw",
]
