"""A reading of a tool's numbers (:class:`service.core.readings.Reading`) for the wire:
its interpretation object, its rotation object in this service's conventions, and a
line of plain words naming the well-known tools that print so.

The rotation object is made of the numbers as given, so that a user sees how to
send their own numbers: reordered, negated or transposed where the reading says
so (a passive reading is the inverse rotation, and every representation's inverse
is exact on its numbers: a quaternion's conjugate, a matrix's transpose, Euler
angles negated in reverse order about the reversed axes, a vector negated).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from ..core.axes import axis_system, rotation_axes
from ..core.nearest import ORTHOGONALITY_TOLERANCE
from ..core.readings import Reading
from ..core.readings_in_axes import ENGINE_EULER

__all__ = ["description", "interpretation", "rotation_object"]

#: Tools that print a reading, each checked in the tool's own documentation or source
#: (cited in docs/conventions.md, "Which convention is it?"). A reading without axes
#: names tools that have none (scipy's numbers are written in whatever axes yours are);
#: the engines' are readings in their own axes.
PRINTED_BY: dict[Reading, str] = {
    Reading("quaternion", False, "xyzw", "hamilton", axes="unity"): "Unity's Quaternion "
    "(x, y, z, w)",
    Reading("quaternion", False, "xyzw", "hamilton", axes="unreal"): "Unreal's FQuat (X, Y, Z, W)",
    Reading(
        "euler", False, "x, y, z", sequence="zxy", intrinsic=False, degrees=True, axes="unity"
    ): "Unity's Transform.eulerAngles and Quaternion.Euler(x, y, z)",
    Reading(
        "euler",
        False,
        "pitch, yaw, roll",
        sequence="xyz",
        intrinsic=False,
        degrees=True,
        axes="unreal",
    ): "Unreal's FRotator(Pitch, Yaw, Roll)",
    Reading("quaternion", False, "xyzw", "hamilton"): "scipy's Rotation.as_quat(), Eigen's "
    "coeffs(), ROS geometry_msgs/Quaternion, three.js Quaternion.toArray()",
    Reading("quaternion", False, "wxyz", "hamilton"): "scipy's as_quat(scalar_first=True), "
    "Blender's mathutils.Quaternion, MATLAB's rotm2quat, numpy-quaternion, pytransform3d, Ceres",
    Reading("quaternion", False, "xyzw", "jpl"): "JPL's quaternion (Trawny and Roumeliotis "
    "2005: vector part first)",
    Reading("matrix", False, "rows"): "scipy's as_matrix(), Eigen's toRotationMatrix(), "
    "MATLAB's eul2rotm and quat2rotm, each printed row by row",
    Reading("matrix", True, "rows"): "MATLAB's quat2dcm (a direction cosine matrix)",
    Reading("euler", False, sequence="zyx", intrinsic=True, degrees=False): "MATLAB's "
    "eul2rotm default 'ZYX'",
    Reading("euler", False, sequence="xyz", intrinsic=True, degrees=False): "three.js Euler "
    "(default order 'XYZ')",
    Reading("euler", False, sequence="xyz", intrinsic=False, degrees=False): "ROS tf2's getRPY "
    "(roll, pitch, yaw), Blender's Euler in mode 'XYZ'",
    Reading("euler", False, sequence="xyz", intrinsic=False, degrees=True): "Ceres's "
    "EulerAnglesToRotationMatrix (pitch, roll, yaw)",
    Reading("rotation_vector", False, degrees=False): "scipy's as_rotvec()",
    Reading("rotation_vector", False, degrees=True): "scipy's as_rotvec(degrees=True)",
    Reading("mrp", False): "scipy's as_mrp()",
}


#: The orders of the engines' own Euler angles: (system, turns' angles from the numbers).
ENGINES = {order: (system, picks) for system, (order, _, picks) in ENGINE_EULER.items()}


def _tools(reading: Reading) -> list[str]:
    """Who prints numbers so: the verified table, and for Euler angles scipy (any
    sequence: upper case for intrinsic) and Eigen (intrinsic, radians)."""
    if reading in PRINTED_BY:  # a tool of those axes: the one to name
        return [PRINTED_BY[reading]]
    generic = replace(reading, axes=None)  # tools without axes print in anyone's
    tools = [PRINTED_BY[generic]] if generic in PRINTED_BY else []
    if reading.kind == "euler" and not reading.passive and reading.order not in ENGINES:
        sequence = str(reading.sequence)
        letters = sequence.upper() if reading.intrinsic else sequence
        degrees = ", degrees=True" if reading.degrees else ""
        tools.append(f"scipy's as_euler('{letters}'{degrees})")
        if reading.intrinsic and not reading.degrees:
            indices = ", ".join(str("xyz".index(axis)) for axis in sequence)
            tools.append(f"Eigen's eulerAngles({indices})")
    return tools


def interpretation(reading: Reading) -> dict[str, Any]:
    """The Interpretation object (fields that do not apply are left out)."""
    found: dict[str, Any] = {
        "kind": reading.kind,
        "convention": "passive" if reading.passive else "active",
    }
    for name in ("order", "algebra", "sequence", "intrinsic", "degrees", "axes"):
        value = getattr(reading, name)
        if value is not None:
            found[name] = value
    return found


def _negated(values: Any) -> list[float]:
    return [0.0 - float(x) for x in values]  # 0.0 - 0.0 is 0.0, not -0.0


def rotation_object(reading: Reading, numbers: Any) -> dict[str, Any]:
    """The rotation object (active convention) that means what ``reading`` of the flat
    ``numbers`` means, saying the axes they are written in where the reading has them."""
    found = _rotation_object(reading, numbers)
    return found if reading.axes is None else {**found, "axes": reading.axes}


def _rotation_object(reading: Reading, numbers: Any) -> dict[str, Any]:
    n = [float(x) for x in np.asarray(numbers, dtype=np.float64).reshape(-1)]
    inverse = reading.passive
    kind = reading.kind
    if kind == "quaternion":
        vector, scalar = (n[1:], n[0]) if reading.order == "wxyz" else (n[:3], n[3])
        vector = _negated(vector) if inverse else vector
        components = [scalar, *vector] if reading.order == "wxyz" else [*vector, scalar]
        found: dict[str, Any] = {"type": "quaternion", str(reading.order): components}
        if reading.algebra == "jpl":
            found["algebra"] = "jpl"
        return found
    if kind == "matrix":
        m = np.array(n).reshape(3, 3)
        if (reading.order == "columns") != inverse:
            m = m.T
        found = {"type": "matrix", "matrix": [[float(x) for x in row] for row in m]}
        if np.max(np.abs(m.T @ m - np.eye(3))) > ORTHOGONALITY_TOLERANCE:
            found["orthonormalize"] = True
        return found
    if kind == "euler":
        sequence = str(reading.sequence)
        angles = n
        if reading.order in ENGINES:  # the numbers by axis: the turns' angles from them
            angles = [0.0 + sign * n[index] for index, sign in ENGINES[str(reading.order)][1]]
        if inverse:
            sequence, angles = sequence[::-1], _negated(reversed(n))
        return {
            "type": "euler",
            "sequence": sequence,
            "angles": angles,
            "intrinsic": reading.intrinsic,
            "degrees": reading.degrees,
        }
    if kind == "axis_angle":
        axis, angle = (n[:3], n[3]) if reading.order == "axis, angle" else (n[1:], n[0])
        return {
            "type": "axis_angle",
            "axis": axis,
            "angle": 0.0 - angle if inverse else angle,
            "degrees": reading.degrees,
        }
    values = _negated(n) if inverse else n
    if kind == "rotation_vector":
        return {"type": "rotation_vector", "vector": values, "degrees": reading.degrees}
    return {"type": kind, kind: values}  # mrp, gibbs


_ORDER_WORDS = {
    "wxyz": "scalar first (w, x, y, z)",
    "xyzw": "scalar last (x, y, z, w)",
    "axis, angle": "the axis, then the angle",
    "angle, axis": "the angle, then the axis",
    "rows": "row by row",
    "columns": "column by column",
}


def _engine_words(reading: Reading) -> str:
    if reading.order == "x, y, z":
        return (
            "Unity's Euler angles x, y, z (turned z about z, then x about x, then y about y: "
            "extrinsic zxy), in degrees"
        )
    return "Unreal's rotator pitch, yaw, roll (extrinsic xyz by −roll, −pitch, yaw), in degrees"


def _axes_words(reading: Reading) -> str:
    """Where the numbers are written, in words ("" without axes)."""
    if reading.axes is None:
        return ""
    systems = rotation_axes(reading.axes)
    if systems.target == systems.source:
        return f", written in {axis_system(reading.axes).describe()}"
    return f", written in {systems.target.describe()} / {systems.source.describe()}"


def _what(reading: Reading) -> str:
    kind = reading.kind
    units = (
        " in degrees" if reading.degrees else (" in radians" if reading.degrees is False else "")
    )
    if kind == "quaternion":
        algebra = "JPL's" if reading.algebra == "jpl" else "Hamilton's"
        return f"a unit quaternion, {_ORDER_WORDS[str(reading.order)]}, in {algebra} algebra"
    if kind == "matrix":
        return f"a rotation matrix written {_ORDER_WORDS[str(reading.order)]}"
    if kind == "euler" and reading.order in ENGINES:
        return _engine_words(reading)
    if kind == "euler":
        axes = list(str(reading.sequence))
        if reading.intrinsic:
            turns = f"about {axes[0]}, then the new {axes[1]}, then the newer {axes[2]}"
            return f"Euler angles {reading.sequence}, intrinsic ({turns}),{units}"
        turns = f"about the fixed {axes[0]}, then {axes[1]}, then {axes[2]}"
        return f"Euler angles {reading.sequence}, extrinsic ({turns}),{units}"
    if kind == "axis_angle":
        return f"{_ORDER_WORDS[str(reading.order)]}{units}"
    if kind == "rotation_vector":
        return f"a rotation vector (the axis times the angle){units}"
    if kind == "mrp":
        return "modified Rodrigues parameters (the axis times tan(angle/4))"
    return "a Gibbs vector (the axis times tan(angle/2))"


def description(readings: tuple[Reading, ...]) -> str:
    """One line: what the numbers are under the first reading, of what, and who prints so."""
    first = readings[0]
    of_what = (
        "of the frame transformation (the inverse rotation)"
        if first.passive
        else "of the rotation itself"
    )
    line = f"{_what(first)}{_axes_words(first)}, {of_what}"
    tools = [tool for reading in readings for tool in _tools(reading)]
    if tools:
        line += ": as " + "; ".join(tools)
    return line[0].upper() + line[1:]
