"""A stand-in for other tools: a rotation printed under any reading, written with scipy
(the oracle, independent of service.core), and rounded as a tool would print it.

``printed(reading, rotation)`` gives the numbers a tool following ``reading``
prints for ``rotation`` (a scipy Rotation, the pose): a passive tool prints the
frame transformation, the inverse rotation. A reading with ``axes`` prints the
pose written in those axes (the pose itself written in ``known_axes``): R_S = P R Pᵀ,
P from the systems' letters, spelled out here apart from service.core.axes.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from service.core.readings import Reading

#: Where each named system's +x, +y, +z point (docs/conventions.md's table).
LETTERS = {
    "ros": "FLU",
    "frd": "FRD",
    "opencv": "RDF",
    "opengl": "RUB",
    "unity": "RUF",
    "unreal": "FRU",
    "blender": "LBU",
    "gltf": "LUF",
    "enu": "ENU",
    "ned": "NED",
}
BODY_SYSTEMS = [name for name, letters in LETTERS.items() if "F" in letters or "B" in letters]
WORLD_SYSTEMS = ["enu", "ned"]
_DIRECTIONS = {
    **{"F": (1, 0, 0), "B": (-1, 0, 0), "L": (0, 1, 0), "R": (0, -1, 0)},
    **{"E": (1, 0, 0), "W": (-1, 0, 0), "N": (0, 1, 0), "S": (0, -1, 0)},
    **{"U": (0, 0, 1), "D": (0, 0, -1)},
}
#: The engines' own Euler angles, Unity's x, y, z and Unreal's pitch, yaw, roll.
ENGINE_READINGS = [
    Reading("euler", passive, order, sequence=sequence, intrinsic=False, degrees=True, axes=axes)
    for passive in (False, True)
    for order, sequence, axes in (
        ("x, y, z", "zxy", "unity"),
        ("pitch, yaw, roll", "xyz", "unreal"),
    )
]


def written_in(pose: Rotation, source: str, target: str) -> Rotation:
    """``pose``, written in the ``source`` system, written in ``target``: P R Pᵀ."""
    rows = {
        name: np.array([_DIRECTIONS[c] for c in LETTERS[name]], float) for name in (source, target)
    }
    p = rows[target] @ rows[source].T
    return Rotation.from_matrix(p @ pose.as_matrix() @ p.T)


SEQUENCES = [a + b + c for a in "xyz" for b in "xyz" for c in "xyz" if a != b and b != c]


def all_readings(count: int) -> list[Reading]:
    """Every reading of ``count`` numbers (3, 4 or 9), listed independently of
    service.core.readings, so that a reading it forgets is caught."""
    found: list[Reading] = []
    for passive in (False, True):
        if count == 4:
            for order in ("wxyz", "xyzw"):
                for algebra in ("hamilton", "jpl"):
                    found.append(Reading("quaternion", passive, order, algebra))
            for order in ("axis, angle", "angle, axis"):
                for degrees in (False, True):
                    found.append(Reading("axis_angle", passive, order, degrees=degrees))
        elif count == 9:
            found += [Reading("matrix", passive, order) for order in ("rows", "columns")]
        else:
            for sequence in SEQUENCES:
                for intrinsic in (True, False):
                    for degrees in (False, True):
                        found.append(
                            Reading(
                                "euler",
                                passive,
                                sequence=sequence,
                                intrinsic=intrinsic,
                                degrees=degrees,
                            )
                        )
            for degrees in (False, True):
                found.append(Reading("rotation_vector", passive, degrees=degrees))
            found += [Reading("mrp", passive), Reading("gibbs", passive)]
    return found


def printed(reading: Reading, pose: Rotation, known_axes: str = "ros") -> np.ndarray:
    """The numbers ``reading`` prints for ``pose`` (written in ``known_axes``), at full
    precision (flat)."""
    if reading.axes is not None:
        pose = written_in(pose, known_axes, reading.axes)
    r = pose.inv() if reading.passive else pose
    kind = reading.kind
    if reading.order == "x, y, z":  # Unity: turned z about z, x about x, y about y
        z, x, y = r.as_euler("zxy", degrees=True)
        return np.array([x, y, z])
    if reading.order == "pitch, yaw, roll":  # Unreal: extrinsic xyz by -roll, -pitch, yaw
        minus_roll, minus_pitch, yaw = r.as_euler("xyz", degrees=True)
        return np.array([-minus_pitch, yaw, -minus_roll])
    if kind == "quaternion":
        # A JPL quaternion has the components of the Hamilton one (docs/conventions.md):
        # Trawny and Roumeliotis's q of a frame rotation C is scipy's quaternion of C^T.
        return r.as_quat(scalar_first=reading.order == "wxyz")
    if kind == "matrix":
        m = r.as_matrix()
        return (m.T if reading.order == "columns" else m).ravel()
    if kind == "euler":
        letters = str(reading.sequence).upper() if reading.intrinsic else str(reading.sequence)
        return r.as_euler(letters, degrees=bool(reading.degrees))
    if kind == "rotation_vector":
        return r.as_rotvec(degrees=bool(reading.degrees))
    if kind == "mrp":
        return r.as_mrp()
    if kind == "gibbs":
        x, y, z, w = r.as_quat(canonical=True)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # none at π
            return np.array([x, y, z]) / w
    angle = r.magnitude()
    axis = r.as_rotvec() / angle if angle > 0 else np.array([0.0, 0.0, 1.0])
    shown = np.degrees(angle) if reading.degrees else angle
    return np.r_[axis, shown] if reading.order == "axis, angle" else np.r_[shown, axis]


def significant(numbers: np.ndarray, digits: int) -> np.ndarray:
    """``numbers`` printed with ``digits`` significant digits (%g style) and read back."""
    return np.array([float(f"{x:.{digits - 1}e}") for x in np.ravel(numbers)])


def decimals(numbers: np.ndarray, places: int) -> np.ndarray:
    """``numbers`` printed with ``places`` decimals (%f style) and read back."""
    return np.array([float(f"{x:.{places}f}") for x in np.ravel(numbers)])
