"""Coordinate systems and the change of basis between them (service/core/axes.py).

Oracle: explicit signed-permutation matrices P built here from the letters, and
scipy's Rotation for R_B = P R_A Pᵀ.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from service.core import InvalidValueError, axes

#: Each direction as a vector of the family's reference system (FLU, ENU), written out
#: again here rather than taken from the module.
DIRECTIONS = {
    "F": (1, 0, 0), "B": (-1, 0, 0), "L": (0, 1, 0), "R": (0, -1, 0), "U": (0, 0, 1),
    "D": (0, 0, -1), "E": (1, 0, 0), "W": (-1, 0, 0), "N": (0, 1, 0), "S": (0, -1, 0),
}  # fmt: skip


def spellings(pairs: tuple[str, str, str]) -> list[str]:
    """Every spelling of a family: one letter of each pair, in every order (48)."""
    found = []
    for order in itertools.permutations(pairs):
        for letters in itertools.product(*order):
            found.append("".join(letters))
    return found


BODY = spellings(("FB", "LR", "UD"))
WORLD = spellings(("EW", "NS", "UD"))


def explicit_p(source: str, target: str) -> np.ndarray:
    """v_target = P v_source, from the letters: P = S_target S_sourceᵀ."""
    s_a = np.array([DIRECTIONS[c] for c in source], dtype=float)
    s_b = np.array([DIRECTIONS[c] for c in target], dtype=float)
    return s_b @ s_a.T


def test_every_spelling_is_a_system_with_its_handedness() -> None:
    assert len(set(BODY)) == len(set(WORLD)) == 48
    for letters in BODY + WORLD:
        system = axes.axis_system(letters.lower())
        handed = np.linalg.det(np.array([DIRECTIONS[c] for c in letters], dtype=float))
        assert system.right_handed == (handed > 0), letters
    assert sum(axes.axis_system(s).right_handed for s in BODY) == 24


@pytest.mark.parametrize(
    ("name", "letters", "right_handed"),
    [
        ("ros", "FLU", True),
        ("frd", "FRD", True),
        ("enu", "ENU", True),
        ("ned", "NED", True),
        ("opencv", "RDF", True),
        ("opengl", "RUB", True),
        ("unity", "RUF", False),
        ("unreal", "FRU", False),
        ("blender", "LBU", True),
        ("gltf", "LUF", True),
    ],
)
def test_named_systems(name: str, letters: str, right_handed: bool) -> None:
    system = axes.axis_system(name.upper())
    assert (system.letters, system.right_handed) == (letters, right_handed)


def test_each_axis_has_its_words() -> None:
    assert axes.axis_system("unity").words == ("right", "up", "forward")
    assert axes.axis_system("WSD").words == ("west", "south", "down")
    assert axes.axis_system("opencv").describe() == (
        "opencv (x right, y down, z forward; right-handed)"
    )


@pytest.mark.parametrize(
    ("spelling", "reason"),
    [
        ("FFU", "a direction twice"),
        ("FBU", "a direction twice"),
        ("UUU", "a direction twice"),
        ("ENF", "mix a body's directions"),
        ("xyz", "unknown axes"),
        ("FLUR", "unknown axes"),
        ("", "unknown axes"),
    ],
)
def test_bad_spellings_say_why(spelling: str, reason: str) -> None:
    with pytest.raises(InvalidValueError, match=reason):
        axes.axis_system(spelling)


def test_a_body_and_the_world_are_not_related_by_a_change_of_basis() -> None:
    with pytest.raises(InvalidValueError, match="no change of basis relates them"):
        axes.change_of_basis("enu", "frd")


unit_quaternions = st.lists(st.floats(-1, 1, allow_subnormal=True), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 1e-3
)


@given(st.sampled_from(BODY), st.sampled_from(BODY), unit_quaternions)
def test_the_change_of_basis_is_p_r_p_transposed(source: str, target: str, q: list) -> None:
    """Against scipy and the explicit P: the matrix, the quaternion (w, det P · P v)
    and vectors; the rotation stays proper between handednesses."""
    q = np.array(q) / np.linalg.norm(q)
    change = axes.change_of_basis(source, target)
    p = explicit_p(source, target)
    np.testing.assert_array_equal(change.matrix, p)
    r_a = Rotation.from_quat(q, scalar_first=True).as_matrix()
    expected = p @ r_a @ p.T
    got = change.matrices(r_a)
    np.testing.assert_array_equal(got, expected)  # signed permutations: exact
    assert np.linalg.det(got) > 0
    q_b = change.quaternions(q)
    assert np.allclose(Rotation.from_quat(q_b, scalar_first=True).as_matrix(), expected, atol=1e-15)
    v = np.array([0.3, -1.7, 2.5])
    np.testing.assert_array_equal(change.vectors(v), p @ v)


@given(st.sampled_from(WORLD), st.sampled_from(WORLD), unit_quaternions)
def test_there_and_back_is_the_identity_bit_for_bit(source: str, target: str, q: list) -> None:
    q = np.array(q)
    there = axes.change_of_basis(source, target)
    back = there.inverse()
    assert back.quaternions(there.quaternions(q)).tobytes() == q.tobytes()
    m = Rotation.from_quat(q, scalar_first=True).as_matrix()
    assert back.matrices(there.matrices(m)).tobytes() == m.tobytes()
    precise = np.stack([q, q * 2.0**-60], axis=-1)  # (4, 2): each part alike
    assert back.quaternions(there.quaternions(precise)).tobytes() == precise.tobytes()


@given(st.sampled_from(BODY), st.sampled_from(BODY), unit_quaternions)
def test_rotating_then_changing_basis_is_changing_then_rotating(
    source: str, target: str, q: list
) -> None:
    q = np.array(q) / np.linalg.norm(q)
    change = axes.change_of_basis(source, target)
    v = np.array([[1.0, 2.0, 3.0], [-0.5, 0.25, 4.0]])
    r_a = Rotation.from_quat(q, scalar_first=True)
    r_b = Rotation.from_quat(change.quaternions(q), scalar_first=True)
    assert np.allclose(change.vectors(r_a.apply(v)), r_b.apply(change.vectors(v)), atol=1e-14)


def test_golden_cases() -> None:
    """A yaw of +90° about ENU's up is a turn of −90° about NED's down, and NED's x
    (north) goes to −east = west, as it should: east to north turns north to west. An
    OpenCV camera's pose is OpenGL's with y and z negated (P = diag(1, −1, −1))."""
    half = np.sqrt(0.5)
    yaw_enu = np.array([half, 0.0, 0.0, half])  # +90° about z = up
    ned = axes.change_of_basis("enu", "ned")
    q_ned = ned.quaternions(yaw_enu)
    np.testing.assert_array_equal(q_ned, [half, 0.0, 0.0, -half])  # −90° about down
    north_in_ned = np.array([1.0, 0.0, 0.0])
    turned = Rotation.from_quat(q_ned, scalar_first=True).apply(north_in_ned)
    assert np.allclose(turned, [0.0, -1.0, 0.0])  # west, in NED
    cv_gl = axes.change_of_basis("opencv", "opengl")
    np.testing.assert_array_equal(cv_gl.matrix, np.diag([1.0, -1.0, -1.0]))


def test_a_batch_is_its_items() -> None:
    rng = np.random.default_rng(1)
    q = rng.normal(size=(1000, 4))
    change = axes.change_of_basis("unity", "ros")
    batch = change.quaternions(q)
    for i in range(0, 1000, 97):
        assert change.quaternions(q[i]).tobytes() == batch[i].tobytes()


def test_blender_to_gltf_is_the_exporters_swizzle() -> None:
    """KhronosGroup/glTF-Blender-IO writes a Blender location (x, y, z) as (x, z, −y)."""
    v = np.array([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(axes.change_of_basis("blender", "gltf").vectors(v), [1, 3, -2])


def unreal_rotation_matrix(pitch: float, yaw: float, roll: float) -> np.ndarray:
    """FRotationMatrix of Unreal's source (degrees in, row-vector convention v' = v M),
    written out from its published formula, as the oracle."""
    sp, cp = np.sin(np.radians(pitch)), np.cos(np.radians(pitch))
    sy, cy = np.sin(np.radians(yaw)), np.cos(np.radians(yaw))
    sr, cr = np.sin(np.radians(roll)), np.cos(np.radians(roll))
    return np.array(
        [
            [cp * cy, cp * sy, sp],
            [sr * sp * cy - cr * sy, sr * sp * sy + cr * cy, -sr * cp],
            [-(cr * sp * cy + sr * sy), cy * sr - cr * sp * sy, cr * cp],
        ]
    )


@given(st.floats(-180, 180), st.floats(-89, 89), st.floats(-180, 180))
def test_unreals_rotator_is_extrinsic_xyz_with_pitch_and_roll_negated(
    yaw: float, pitch: float, roll: float
) -> None:
    """In Unreal's own axes (FRU), FRotator(pitch, yaw, roll) turns about the fixed x by
    −roll, then y by −pitch, then z by yaw, in the right-hand formulas this service uses:
    positive pitch lifts the nose (+x to +z), positive roll drops the right wing (+y to
    −z), positive yaw turns +x to +y."""
    ours = Rotation.from_euler("xyz", [-roll, -pitch, yaw], degrees=True).as_matrix()
    assert np.allclose(ours, unreal_rotation_matrix(pitch, yaw, roll).T, atol=1e-14)


def test_unreal_golden_turns() -> None:
    forward, right = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    assert np.allclose(forward @ unreal_rotation_matrix(90, 0, 0), [0, 0, 1])  # nose up
    assert np.allclose(forward @ unreal_rotation_matrix(0, 90, 0), [0, 1, 0])  # to the right
    assert np.allclose(right @ unreal_rotation_matrix(0, 0, 90), [0, 0, -1])  # right wing down


def test_unitys_euler_is_extrinsic_zxy_in_its_own_axes() -> None:
    """Unity documents Quaternion.Euler(x, y, z) as z about z, then x about x, then y about
    y: extrinsic zxy in Unity's axes (RUF), same formulas. Euler(0, 90, 0) turns forward
    (+z) to right (+x); read in ROS's axes that is forward to −y, a yaw of −90°."""
    unity = Rotation.from_euler("zxy", [0, 0, 90], degrees=True)
    assert np.allclose(unity.apply([0, 0, 1.0]), [1, 0, 0])
    q_ros = axes.change_of_basis("unity", "ros").quaternions(unity.as_quat(scalar_first=True))
    ros = Rotation.from_quat(q_ros, scalar_first=True)
    assert np.allclose(ros.apply([1.0, 0, 0]), [0, -1, 0])
    assert np.allclose(ros.as_euler("ZYX", degrees=True), [-90, 0, 0])


def test_a_change_in_place_is_the_change_and_leaves_read_only_input_alone() -> None:
    rng = np.random.default_rng(4)
    q = rng.normal(size=(50, 4, 2))
    for source, target in (("opencv", "opengl"), ("ros", "unity")):
        change = axes.change_of_basis(source, target)
        expected = change.quaternions(q)
        owned = q.copy()
        assert change.quaternions(owned, in_place=True).tobytes() == expected.tobytes()
        frozen = q.copy()
        frozen.flags.writeable = False
        assert change.quaternions(frozen, in_place=True).tobytes() == expected.tobytes()
        assert frozen.tobytes() == q.tobytes()
