"""Coordinate systems on the wire: ``axes`` on rotation objects, ``output.axes``, and the
vectors and rates that follow them (docs/conventions.md, "Coordinate systems of other
tools").

The oracle is an explicit signed permutation matrix P per pair of systems, built here
from the letters' directions (not from the service's tables), with scipy for the
rotations: R_B = P R_A Pᵀ, and for an attitude of two systems R' = P_t R P_sᵀ.
"""

from __future__ import annotations

import io
import json
from typing import Any

import mpmath
import numpy as np
import pytest
from fastapi.testclient import TestClient
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from service.app import create_app
from service.core.axes import NAMED
from service.runtime.settings import Settings
from tests.api import npy_bytes, ok, operation_answer, operation_error, problem
from tests.strategies import unit_quaternions, vectors

#: Directions by letter, in the reference systems (FLU for a body, ENU for the world).
DIRECTION = {
    "F": (1, 0, 0), "B": (-1, 0, 0), "L": (0, 1, 0), "R": (0, -1, 0),
    "E": (1, 0, 0), "W": (-1, 0, 0), "N": (0, 1, 0), "S": (0, -1, 0),
    "U": (0, 0, 1), "D": (0, 0, -1),
}  # fmt: skip
BODIES = sorted(name for name, letters in NAMED.items() if letters[0] not in "ENWS")
WORLDS = sorted(name for name, letters in NAMED.items() if letters[0] in "ENWS")


def p_matrix(source: str, target: str) -> np.ndarray:
    """Coordinates in ``source`` (a name or letters) to coordinates in ``target``."""

    def rows(name: str) -> np.ndarray:
        return np.array([DIRECTION[c] for c in NAMED.get(name, name.upper())], dtype=float)

    return rows(target) @ rows(source).T


def wxyz(r: Rotation) -> np.ndarray:
    x, y, z, w = r.as_quat()
    return np.array([w, x, y, z])


def quaternion_answer(answer: dict[str, Any]) -> np.ndarray:
    return np.array(answer["rotation"]["quaternion"]["wxyz"])


def same_rotation(a: Any, b: Any, tol: float = 4e-16) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return bool(min(np.max(np.abs(a - b)), np.max(np.abs(a + b))) <= tol)


def convert(client: Any, rotation: dict[str, Any], **output: Any) -> dict[str, Any]:
    body = {"rotation": rotation, "output": {"include": ["quaternion"], **output}}
    answer: dict[str, Any] = operation_answer(client, "convert", body)
    return answer


pairs_of_bodies = st.tuples(st.sampled_from(BODIES), st.sampled_from(BODIES))


@settings(max_examples=150, deadline=None)
@given(q=unit_quaternions(), systems=pairs_of_bodies)
def test_a_quaternion_in_a_is_p_r_p_transposed_in_b(client: Any, q: Any, systems: Any) -> None:
    a, b = systems
    answer = convert(client, {"type": "quaternion", "wxyz": list(q), "axes": a}, axes=b)
    p = p_matrix(a, b)
    expected = p @ Rotation.from_quat([*q[1:], q[0]]).as_matrix() @ p.T
    assert np.linalg.det(expected) == pytest.approx(1)  # proper, even between hands
    assert same_rotation(quaternion_answer(answer), wxyz(Rotation.from_matrix(expected)), 1e-15)
    assert answer["rotation"]["axes"] == b


@settings(max_examples=150, deadline=None)
@given(q=unit_quaternions(), systems=pairs_of_bodies)
def test_a_change_of_basis_adds_no_rounding(client: Any, q: Any, systems: Any) -> None:
    """The answer in B is the answer without axes with its vector part moved by
    det P · P, bit for bit: the change is made before the one rounding, and commutes
    with it (a sign or a place changes, never a digit)."""
    a, b = systems
    plain = quaternion_answer(convert(client, {"type": "quaternion", "wxyz": list(q)}))
    there = quaternion_answer(
        convert(client, {"type": "quaternion", "wxyz": list(q), "axes": a}, axes=b)
    )
    p = p_matrix(a, b)
    expected = np.array([plain[0], *(np.linalg.det(p) * p @ plain[1:])]) + 0.0
    assert (there + 0.0).tobytes() == expected.tobytes() or (
        plain[0] == 0 and same_rotation(there, expected, 0)
    )


@settings(max_examples=100, deadline=None)
@given(q=unit_quaternions(), v=vectors(), systems=pairs_of_bodies, passive=st.booleans())
def test_apply_in_a_then_change_equals_change_then_apply_in_b(
    client: Any, q: Any, v: Any, systems: Any, passive: bool
) -> None:
    a, b = systems
    convention = "passive" if passive else "active"
    rotation = {"type": "quaternion", "wxyz": list(q)}
    in_a = operation_answer(
        client,
        "apply",
        {"rotation": {**rotation, "axes": a}, "vectors": list(v), "convention": convention},
    )
    in_b = operation_answer(
        client,
        "apply",
        {
            "rotation": {**rotation, "axes": a},
            "vectors": list(v),
            "output": {"axes": b},
            "convention": convention,
        },
    )
    p = p_matrix(a, b)
    # Exact but for the order of a dot product's sums: within a unit of |v|'s rounding.
    assert np.max(np.abs(np.array(in_b["vectors"]) - p @ in_a["vectors"])) <= 4e-16 * np.max(
        np.abs(v)
    )
    assert (in_a["axes"], in_b["axes"]) == (a, b)


@pytest.mark.parametrize("representation", ["matrix", "euler", "rotation_vector", "mrp"])
def test_every_representation_changes_alike(client: Any, representation: str) -> None:
    r = Rotation.from_rotvec([0.3, -1.1, 0.7])
    rotations = {
        "matrix": {"type": "matrix", "matrix": r.as_matrix().tolist()},
        "euler": {"type": "euler", "sequence": "zyx", "intrinsic": True,
                  "angles": r.as_euler("ZYX").tolist()},
        "rotation_vector": {"type": "rotation_vector", "vector": r.as_rotvec().tolist()},
        "mrp": {"type": "mrp", "mrp": r.as_mrp().tolist()},
    }  # fmt: skip
    answer = convert(client, {**rotations[representation], "axes": "unreal"}, axes="opencv")
    p = p_matrix("unreal", "opencv")
    expected = Rotation.from_matrix(p @ r.as_matrix() @ p.T)
    assert same_rotation(quaternion_answer(answer), wxyz(expected), 1e-15)


def test_a_davenport_rotation_names_its_system_as_system(client: Any) -> None:
    rotation = {
        "type": "davenport",
        "axes": [[0, 0, 1], [0, 1, 0], [1, 0, 0]],
        "angles": [0.4, -0.2, 1.0],
        "intrinsic": True,
    }
    answer = convert(client, {**rotation, "system": "unity"}, axes="ros")
    p = p_matrix("unity", "ros")
    r = Rotation.from_euler("ZYX", [0.4, -0.2, 1.0])
    assert same_rotation(
        quaternion_answer(answer), wxyz(Rotation.from_matrix(p @ r.as_matrix() @ p.T)), 1e-15
    )


def test_a_batch_is_its_items(client: Any) -> None:
    qs = Rotation.from_rotvec(np.random.default_rng(5).normal(size=(20, 3)))
    batch = [list(q) for q in (wxyz(r) for r in qs)]
    whole = convert(client, {"type": "quaternion", "wxyz": batch, "axes": "opengl"}, axes="unity")
    for k, q in enumerate(batch):
        one = convert(client, {"type": "quaternion", "wxyz": q, "axes": "opengl"}, axes="unity")
        assert whole["rotation"]["quaternion"]["wxyz"][k] == one["rotation"]["quaternion"]["wxyz"]


def test_a_long_list_of_two_systems_composes_as_a_short_one(client: Any) -> None:
    """A list beyond LARGE_BODY_BYTES is read as columns, kind by kind: each kind's axes."""
    rng = np.random.default_rng(7)
    items = [
        {"type": "quaternion", "wxyz": list(wxyz(Rotation.from_rotvec(0.01 * rng.normal(size=3)))),
         "axes": ("unity", "ros", None)[k % 3]}
        for k in range(3000)
    ]  # fmt: skip
    items = [{k: v for k, v in item.items() if v is not None} for item in items]
    long = operation_answer(
        client,
        "compose",
        {"rotations": items, "output": {"include": ["quaternion"], "axes": "ros"}},
    )
    assert len(json.dumps(items)) > 64 * 1024
    expected = Rotation.identity()
    for item in items:
        p = p_matrix(item.get("axes", "unity"), "ros")  # unnamed: the first one named
        w, x, y, z = item["wxyz"]
        expected = (
            Rotation.from_matrix(p @ Rotation.from_quat([x, y, z, w]).as_matrix() @ p.T) * expected
        )
    assert same_rotation(quaternion_answer(long), wxyz(expected), 1e-12)


def test_unitys_euler_0_90_0_turns_forward_to_right_in_ros_too(client: Any) -> None:
    # Unity's Quaternion.Euler(x, y, z) is extrinsic zxy (z, x, y) in its own axes.
    unity = {"type": "euler", "sequence": "zxy", "intrinsic": False, "angles": [0, 0, 90],
             "degrees": True, "axes": "unity"}  # fmt: skip
    forward = operation_answer(client, "apply", {"rotation": unity, "vectors": [0, 0, 1]})
    assert forward == {"vectors": [1.0, 0.0, 0.0], "axes": "unity"}  # Unity's right
    in_ros = operation_answer(
        client, "apply", {"rotation": unity, "vectors": [0, 0, 1], "output": {"axes": "ros"}}
    )
    assert in_ros == {"vectors": [0.0, -1.0, 0.0], "axes": "ros"}  # ROS's right is −y


@pytest.mark.parametrize("heading", range(-179, 181))
def test_a_px4_heading_is_rosss_yaw_90_minus_it_exactly(client: Any, heading: int) -> None:
    """NED/FRD (PX4) to ENU/FLU (ROS): a heading ψ clockwise from north is a yaw of
    90° − ψ counter-clockwise from east, whole degrees back bit for bit."""
    rotation = {"type": "euler", "sequence": "zyx", "intrinsic": True, "angles": [heading, 0, 0],
                "degrees": True, "axes": "ned/frd"}  # fmt: skip
    body = {
        "rotation": rotation,
        "output": {"include": ["euler"], "degrees": True, "axes": "enu/flu"},
    }
    answer = operation_answer(client, "convert", body)
    yaw = (90 - heading + 180) % 360 - 180
    assert answer["rotation"]["euler"]["angles"] == [yaw if yaw != -180 else 180, 0.0, 0.0]
    assert answer["rotation"]["axes"] == "enu/flu"


@settings(max_examples=200, deadline=None)
@given(q=unit_quaternions())
@example(q=np.array([0.5, -0.5, 0.5, -0.5]))  # a half turn whose w and x are 0
def test_an_attitude_of_two_systems_is_rounded_once(client: Any, q: Any) -> None:
    """ned/frd to enu/flu: R' = P_t R P_sᵀ, against mpmath at 40 digits, from the input
    numbers (normalised there too), within half a unit of each component and 2⁻¹⁰⁴ (the
    precise quaternion's accuracy, felt where components cancel)."""
    answer = convert(
        client, {"type": "quaternion", "wxyz": list(q), "axes": "ned/frd"}, axes="enu/flu"
    )
    with mpmath.workdps(40):
        m = [mpmath.mpf(float(x)) for x in q]
        norm = mpmath.sqrt(sum(x * x for x in m))
        w, x, y, z = (x / norm for x in m)
        # P_s (FRD to FLU) = diag(1, −1, −1): q_s = (w, x, −y, −z); then c = a quarter turn
        # about z, (√½, 0, 0, √½), multiplied on the left.
        ws, xs, ys, zs = w, x, -y, -z
        h = mpmath.sqrt(mpmath.mpf(1) / 2)
        exact = [h * (ws - zs), h * (xs - ys), h * (ys + xs), h * (zs + ws)]
    got = quaternion_answer(answer)
    # The canonical sign (w >= 0) is the service's to choose where w rounds to 0.
    if sum(abs(mpmath.mpf(float(g)) + e) for g, e in zip(got, exact, strict=True)) < sum(
        abs(mpmath.mpf(float(g)) - e) for g, e in zip(got, exact, strict=True)
    ):
        exact = [-e for e in exact]
    assert got[0] >= 0
    for component, e in zip(got, exact, strict=True):
        bound = 0.5 * np.spacing(abs(float(e))) + 2.0**-104
        assert abs(mpmath.mpf(float(component)) - e) <= bound


def test_an_attitudes_inverse_swaps_its_systems(client: Any) -> None:
    rotation = {"type": "euler", "sequence": "zyx", "intrinsic": True, "angles": [30, 0, 0],
                "degrees": True, "axes": "ned/frd"}  # fmt: skip
    output = {"include": ["euler"], "degrees": True}
    plain = operation_answer(client, "inverse", {"rotation": rotation, "output": output})
    assert plain["rotation"]["axes"] == "frd/ned"
    assert plain["rotation"]["euler"]["angles"] == [-30.0, 0.0, 0.0]
    ros = operation_answer(
        client, "inverse", {"rotation": rotation, "output": {**output, "axes": "flu/enu"}}
    )
    assert ros["rotation"]["axes"] == "flu/enu"
    assert ros["rotation"]["euler"]["angles"] == [-60.0, 0.0, 0.0]


def test_apply_with_an_attitude_takes_body_vectors_to_the_world(client: Any) -> None:
    rotation = {"type": "euler", "sequence": "zyx", "intrinsic": True, "angles": [30, 0, 0],
                "degrees": True, "axes": "ned/frd"}  # fmt: skip
    active = operation_answer(
        client, "apply", {"rotation": rotation, "vectors": [1, 0, 0], "output": {"axes": "enu/flu"}}
    )
    assert active["axes"] == "enu"  # the body's forward, in the world, 60° from east
    assert np.allclose(active["vectors"], [0.5, np.sqrt(3) / 2, 0], rtol=0, atol=2e-16)
    passive = operation_answer(
        client,
        "apply",
        {"rotation": rotation, "vectors": [1, 0, 0], "output": {"axes": "enu/flu"},
         "convention": "passive"},
    )  # fmt: skip
    assert passive["axes"] == "flu"  # north, in the body: 30° left of forward
    assert np.allclose(passive["vectors"], [np.sqrt(3) / 2, 0.5, 0], rtol=0, atol=2e-16)


def test_align_reads_its_vectors_on_their_sides(client: Any) -> None:
    # A body (FRD) whose forward points east and whose down points up, in NED.
    body = {"target": [[0, 1, 0], [0, 0, -1]], "source": [[1, 0, 0], [0, 0, 1]], "axes": "ned/frd",
            "output": {"include": ["quaternion"], "axes": "enu/flu"}}  # fmt: skip
    answer = operation_answer(client, "align", body)
    # In ENU/FLU: forward east (yaw 0) and upside down: a half turn about forward (x).
    assert same_rotation(quaternion_answer(answer), [0, 1, 0, 0], 1e-15)


def test_rates_are_axial_vectors(client: Any) -> None:
    """A turn's rate keeps its sense in each system's own hand: det P · P ω."""
    keyframes = {"type": "rotation_vector", "vector": [[0, 0, 0], [0.1, 0.2, 0.3]], "axes": "ros"}
    for frame in ("fixed", "body"):
        rates = [
            operation_answer(
                client,
                "angular-velocity",
                {"rotation": keyframes, "times": [0, 1], "frame": frame, "output": {"axes": axes}},
            )["angular_velocity"]
            for axes in ("ros", "unity")
        ]
        p = p_matrix("ros", "unity")
        assert np.allclose(rates[1], np.linalg.det(p) * (p @ np.array(rates[0]).T).T, atol=1e-16)
    integrated = operation_answer(
        client,
        "integrate",
        {"initial": {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": "unity"},
         "angular_velocity": [[0, 90, 0]], "dt": 1, "degrees": True,
         "output": {"include": ["axis_angle"], "degrees": True, "axes": "ros"}},
    )  # fmt: skip
    # Unity's +90° about up turns forward to right: in ROS, −90° about z.
    final = {key: value[-1] for key, value in integrated["rotation"]["axis_angle"].items()}
    assert final == {"axis": [0.0, 0.0, -1.0], "angle": 90.0}


def test_distance_across_systems_is_the_physical_angle(client: Any) -> None:
    r = Rotation.from_rotvec([0.2, 0.5, -0.4])
    p = p_matrix("ros", "unreal")
    in_unreal = wxyz(Rotation.from_matrix(p @ r.as_matrix() @ p.T))
    answer = operation_answer(
        client,
        "distance",
        {"rotation": {"type": "quaternion", "wxyz": list(wxyz(r)), "axes": "ros"},
         "other": {"type": "quaternion", "wxyz": list(in_unreal), "axes": "unreal"}},
    )  # fmt: skip
    assert answer["angle"] <= 1e-15


def test_the_binary_form_reads_and_answers_in_axes() -> None:
    # A plain TestClient: the checking one takes JSON answers only.
    binary = TestClient(create_app(Settings()))
    rng = np.random.default_rng(3)
    q = np.array([wxyz(r) for r in Rotation.from_rotvec(rng.normal(size=(5, 3)))])
    header = {"rotation": {"type": "quaternion", "axes": "opencv"},
              "output": {"include": ["quaternion"], "axes": "opengl"}}  # fmt: skip
    response = binary.post(
        "/v1/rotations/convert/npy",
        content=npy_bytes(q),
        headers={"Content-Type": "application/x-npy", "Rotation-Request": json.dumps(header),
                 "Accept": "application/x-npy"},
    )  # fmt: skip
    assert response.status_code == 200, response.text
    got = np.load(io.BytesIO(response.content))
    body = {
        "rotation": {"type": "quaternion", "wxyz": q.tolist()},
        "output": {"include": ["quaternion"]},
    }
    plain = np.array(
        binary.post("/v1/rotations/convert", json=body).json()["rotation"]["quaternion"]["wxyz"]
    )
    # RDF to RUB: y and z flip (det +1), after the same rounding.
    assert (got + 0.0).tobytes() == (plain * [1, 1, -1, -1] + 0.0).tobytes()


@pytest.mark.parametrize(
    ("body", "pointer", "says"),
    [
        ({"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": "xyz"}},
         "/rotation/axes", "unknown axes"),
        ({"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": "FNU"}},
         "/rotation/axes", "mix a body"),
        ({"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": "FFU"}},
         "/rotation/axes", "twice"),
        ({"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": "unity/ros"}},
         "/rotation/axes", "handedness"),
        ({"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": "a/b/c"}},
         "/rotation/axes", "target/source"),
        ({"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": "ros"},
          "output": {"axes": "ned"}}, "/output/axes", "body's system"),
        ({"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}, "output": {"axes": "ned"}},
         "/output/axes", "no input names"),
        ({"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": 3}},
         "/rotation/axes", ""),
    ],
)  # fmt: skip
def test_bad_axes_are_422s_at_the_field(
    client: Any, body: dict[str, Any], pointer: str, says: str
) -> None:
    error = operation_error(client, "convert", body)
    assert error["pointer"] == pointer
    assert says in error["detail"]


def test_compose_takes_one_system_per_rotation(client: Any) -> None:
    ros = {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": "ros"}
    body = {"rotations": [ros, {**ros, "axes": "enu/flu"}]}
    error = operation_error(client, "compose", body)
    assert error["pointer"] == "/rotations/1/axes"
    mixed = {"rotations": [ros, {**ros, "axes": "enu"}]}
    assert operation_error(client, "compose", mixed)["pointer"] == "/rotations/1/axes"


def test_random_has_no_axes_to_change_from(client: Any) -> None:
    body = {"n": 2, "seed": 1, "output": {"axes": "ros"}}
    found = problem(client.post("/v1/rotations/random", json=body), 422, body)
    assert found["errors"][0]["pointer"] == "/output/axes"


def test_without_axes_nothing_changes_and_nothing_is_said(client: Any) -> None:
    answer = convert(client, {"type": "quaternion", "wxyz": [0.5, 0.5, 0.5, 0.5]})
    assert "axes" not in answer["rotation"]
    identity = {"type": "quaternion", "wxyz": [1, 0, 0, 0]}
    body = {"rotation": identity, "vectors": [1, 2, 3]}
    assert "axes" not in ok(client.post("/v1/rotations/apply", json=body))
