"""Review of coordinate systems on the wire (branch ``axes``): each test is a finding, a
documented claim or a physical fact the service does not meet, marked xfail(strict).

The oracle is independent of the service's tables: explicit signed permutation matrices
built from the letters' directions, scipy for rotations, mpmath for roundings.
"""

from __future__ import annotations

import json
from typing import Any

import mpmath
import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from service.app import app

DIRECTION = {
    "F": (1, 0, 0), "B": (-1, 0, 0), "L": (0, 1, 0), "R": (0, -1, 0),
    "E": (1, 0, 0), "W": (-1, 0, 0), "N": (0, 1, 0), "S": (0, -1, 0),
    "U": (0, 0, 1), "D": (0, 0, -1),
}  # fmt: skip
LETTERS = {"ros": "FLU", "flu": "FLU", "frd": "FRD", "enu": "ENU", "ned": "NED",
           "opencv": "RDF", "opengl": "RUB", "unity": "RUF", "unreal": "FRU"}  # fmt: skip


def p_matrix(source: str, target: str) -> np.ndarray:
    """Coordinates in ``source`` to coordinates in ``target``."""

    def rows(name: str) -> np.ndarray:
        return np.array([DIRECTION[c] for c in LETTERS.get(name, name.upper())], dtype=float)

    return rows(target) @ rows(source).T


@pytest.fixture(scope="module")
def client() -> TestClient:
    return TestClient(app, raise_server_exceptions=False)


def post(client: TestClient, path: str, body: dict[str, Any]) -> Any:
    response = client.post(f"/v1/rotations/{path}", json=body)
    assert response.status_code < 500, response.text
    return response


def answer(client: TestClient, path: str, body: dict[str, Any]) -> Any:
    response = post(client, path, body)
    assert response.status_code == 200, response.text
    return response.json()


def matrix_of(wxyz: Any) -> np.ndarray:
    w, x, y, z = wxyz
    return Rotation.from_quat([x, y, z, w]).as_matrix()


# --- power of an attitude -------------------------------------------------------------


@pytest.mark.xfail(
    strict=True,
    reason="power of an attitude (target/source of two systems) is computed in the "
    "working systems, so its physical answer depends on output.axes; R^t is not defined "
    "for a map between two frames (compose refuses attitudes, power does not)",
)
def test_power_of_an_attitude_does_not_depend_on_output_axes(client: TestClient) -> None:
    # The identity in ned/frd: the body's forward points north. Its square root, whatever
    # it is, must be the same physical attitude however the answer is written.
    rotation = {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": "ned/frd"}
    output = {"include": ["quaternion"]}
    in_ned = answer(client, "power", {"rotation": rotation, "exponent": 0.5, "output": output})
    in_enu = answer(
        client,
        "power",
        {"rotation": rotation, "exponent": 0.5, "output": {**output, "axes": "enu/flu"}},
    )
    expected = (
        p_matrix("ned", "enu")
        @ matrix_of(in_ned["rotation"]["quaternion"]["wxyz"])
        @ p_matrix("frd", "flu").T
    )
    # Served: identity in ned/frd, but a yaw of 45° (not 90°) in enu/flu.
    got = matrix_of(in_enu["rotation"]["quaternion"]["wxyz"])
    assert np.abs(got - expected).max() <= 1e-15


@pytest.mark.xfail(
    strict=True,
    reason="power accepts an attitude (two systems) where compose, whose square it is, "
    "answers a 422 at the field",
)
def test_power_of_an_attitude_is_refused_like_compose(client: TestClient) -> None:
    rotation = {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": "ned/frd"}
    composed = post(client, "compose", {"rotations": [rotation, rotation]})
    assert composed.status_code == 422
    powered = post(client, "power", {"rotation": rotation, "exponent": 2})
    assert powered.status_code == 422
    assert powered.json()["errors"][0]["pointer"] == "/rotation/axes"


# --- error pointers -------------------------------------------------------------------


@pytest.mark.xfail(
    strict=True,
    reason="integrate's 'not finite' 422 points at the component of the rate after the "
    "change of basis, not at the one the client wrote",
)
def test_integrates_pointer_names_the_clients_component(client: TestClient) -> None:
    body = {
        "initial": {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": "unity"},
        "angular_velocity": [[0, 0, 0], [0, 0, 1e308]],
        "dt": 1e308,
        "output": {"axes": "ros"},
    }
    response = post(client, "integrate", body)
    assert response.status_code == 422
    # Served: /angular_velocity/1/0 (Unity's z is ROS's x).
    assert response.json()["errors"][0]["pointer"] == "/angular_velocity/1/2"


# --- rounding claims ------------------------------------------------------------------


@pytest.mark.xfail(
    strict=True,
    reason="docs/conventions.md: an attitude change is within half a unit of each "
    "component against mpmath; where components cancel (a small answer component) the "
    "double-double input carries ~1e-32 and the answer is off by about one unit",
)
def test_an_attitude_change_is_within_half_a_unit_where_components_cancel(
    client: TestClient,
) -> None:
    q = [float.fromhex(h) for h in ("0x1.ffffffffffffep-1", "0x1.ffffffffffffcp-1",
                                    "0x1.ffffffffffffcp-1", "0x1.ffffffffffffcp-1")]  # fmt: skip
    got = answer(
        client,
        "convert",
        {"rotation": {"type": "quaternion", "wxyz": q, "axes": "ned/frd"},
         "output": {"include": ["quaternion"], "axes": "enu/flu"}},
    )["rotation"]["quaternion"]["wxyz"]  # fmt: skip
    # The repository's own oracle (test_axes::test_an_attitude_of_two_systems_is_...).
    with mpmath.workdps(60):
        m = [mpmath.mpf(x) for x in q]
        norm = mpmath.sqrt(sum(x * x for x in m))
        w, x, y, z = (x / norm for x in m)
        ws, xs, ys, zs = w, x, -y, -z
        h = mpmath.sqrt(mpmath.mpf(1) / 2)
        exact = [h * (ws - zs), h * (xs - ys), h * (ys + xs), h * (zs + ws)]
        if exact[0] < 0 or (exact[0] == 0 and exact[1] < 0):
            exact = [-e for e in exact]
        # Served: z = 7.850462293418877e-17; correctly rounded: 7.850462293418878e-17.
        for component, e in zip(got, exact, strict=True):
            assert abs(mpmath.mpf(component) - e) <= 0.5 * np.spacing(abs(float(e))) + 1e-300


@pytest.mark.xfail(
    strict=True,
    reason="docs/conventions.md: 'a quaternion answer is the answer without axes with its "
    "vector part moved by det P · P, bit for bit'; a half turn (w = 0) is re-canonicalised "
    "after the move and its sign flips (the repository's test exempts w = 0, the doc "
    "does not)",
)
def test_a_half_turn_is_the_plain_answer_moved_bit_for_bit(client: TestClient) -> None:
    output = {"include": ["quaternion"]}
    q = {"type": "quaternion", "wxyz": [0, 0, 1, 0]}  # a half turn about ROS's left
    plain = answer(client, "convert", {"rotation": q, "output": output})
    there = answer(
        client,
        "convert",
        {"rotation": {**q, "axes": "ros"}, "output": {**output, "axes": "opencv"}},
    )
    p = p_matrix("ros", "opencv")
    w, *v = plain["rotation"]["quaternion"]["wxyz"]
    expected = [w, *(np.linalg.det(p) * p @ v + 0.0)]  # (0, −1, 0, 0): left is −x in RDF
    assert there["rotation"]["quaternion"]["wxyz"] == expected  # served: (0, 1, 0, 0)


# --- spellings ------------------------------------------------------------------------

SPEC_PATTERN = "^[A-Za-z]{3,7}(/[A-Za-z]{3,7})?$"


@pytest.mark.xfail(
    strict=True,
    reason="Axes' published pattern is ASCII letters only, but the validator strips "
    "whitespace and upper-cases Unicode first: 'ﬂu' (a ligature) is FLU, 'eſu' (long s) "
    "is ESU, ' ros ' and 'ros\\n' are ros; the spec and the service disagree",
)
@pytest.mark.parametrize("spelling", ["\ufb02u", "e\u017fu", " ros ", "ros\n", "ros/\tflu"])
def test_spellings_outside_the_published_pattern_are_422s(
    client: TestClient, spelling: str
) -> None:
    assert SPEC_PATTERN in json.dumps(app.openapi())
    body = {"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0], "axes": spelling}}
    response = post(client, "convert", body)
    assert response.status_code == 422
    assert response.json()["errors"][0]["pointer"] == "/rotation/axes"


@pytest.mark.xfail(
    strict=True,
    reason="two names of one system (ros and flu are both FLU) are told apart by name: "
    "'ros/flu' is taken for an attitude of two systems, refused by compose and answered "
    "as 'ros/flu'",
)
def test_two_names_of_one_system_are_one_system(client: TestClient) -> None:
    q = {"type": "quaternion", "wxyz": [1, 0, 0, 0]}
    response = post(client, "compose", {"rotations": [{**q, "axes": "ros/flu"}, q]})
    assert response.status_code == 200, response.text  # served: 422 'names two systems'
    converted = answer(client, "convert", {"rotation": {**q, "axes": "ros/flu"}})
    assert "/" not in converted["rotation"]["axes"]


# --- identify -------------------------------------------------------------------------


@pytest.mark.xfail(
    strict=True,
    reason="identify takes known.axes (validated) and ignores it: its matches' rotations "
    "do not say the system they are written in, as docs/endpoints.md says an answer's "
    "rotation does where a system is named (nor is a 422 given: identify is not among "
    "'what takes none')",
)
def test_identify_says_the_axes_of_its_known_rotation(client: TestClient) -> None:
    body = {
        "numbers": [0.7071067811865476, 0, 0, 0.7071067811865476],
        "known": {"type": "euler", "sequence": "z", "angles": [90], "degrees": True,
                  "intrinsic": True, "axes": "unity"},
    }  # fmt: skip
    response = client.post("/v1/conventions/identify", json=body)
    assert response.status_code in (200, 422), response.text
    if response.status_code == 200:
        (match,) = response.json()["matches"]
        assert match["rotation"].get("axes") == "unity"
