"""JPL quaternions through the real app, checked against the formulas of Breckenridge
(1979) as written by Trawny and Roumeliotis (2005, "Indirect Kalman Filter for 3D
Attitude Estimation"), typed in here from the report, not taken from our code:

- q = [q1 q2 q3 q4] = [k sin(θ/2), cos(θ/2)], scalar last (their eq. 1);
- the product (eq. 8): q ⊗ p = [q4 p + p4 q − q × p ; q4 p4 − q · p] (vector; scalar);
- the matrix (eq. 12): C(q) = (2 q4² − 1) I − 2 q4 ⌊q ×⌋ + 2 q qᵀ, which maps a vector's
  global coordinates to its local ones, and C(q ⊗ p) = C(q) C(p) (eq. 13).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from tests.strategies import unit_vectors

CONVERT = "/v1/rotations/convert"


def jpl_product(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Trawny and Roumeliotis eq. 8, scalar last."""
    qv, q4, pv, p4 = q[:3], q[3], p[:3], p[3]
    return np.concatenate([q4 * pv + p4 * qv - np.cross(qv, pv), [q4 * p4 - qv @ pv]])


def skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def attitude_matrix(q: np.ndarray) -> np.ndarray:
    """Trawny and Roumeliotis eq. 12: C(q), global coordinates to local."""
    qv, q4 = q[:3], q[3]
    return (2 * q4**2 - 1) * np.eye(3) - 2 * q4 * skew(qv) + 2 * np.outer(qv, qv)


def _jpl(q: np.ndarray) -> dict[str, Any]:
    return {"type": "quaternion", "xyzw": q.tolist(), "algebra": "jpl"}


def _matrix(client: Any, rotation: dict[str, Any], convention: str) -> np.ndarray:
    body = {"rotation": rotation, "output": {"include": ["matrix"]}, "convention": convention}
    answer = client.post(CONVERT, json=body)
    assert answer.status_code == 200, answer.text
    return np.array(answer.json()["rotation"]["matrix"])


@given(unit_vectors(4))
def test_a_jpl_quaternions_matrix_is_our_passive_matrix(client: Any, q: np.ndarray) -> None:
    c = attitude_matrix(q)
    assert np.abs(_matrix(client, _jpl(q), "passive") - c).max() <= 1e-15
    assert np.abs(_matrix(client, _jpl(q), "active") - c.T).max() <= 1e-15


@given(unit_vectors(4), unit_vectors(4))
def test_the_product_is_jpls_and_its_matrix_the_product_of_theirs(
    client: Any, q: np.ndarray, p: np.ndarray
) -> None:
    body = {
        "factors": [{"xyzw": q.tolist(), "algebra": "jpl"}, {"xyzw": p.tolist(), "algebra": "jpl"}]
    }
    answer = client.post("/v1/quaternions/multiply", json={**body, "order": "xyzw"})
    assert answer.status_code == 200, answer.text
    result = answer.json()["quaternion"]
    assert result["algebra"] == "jpl"
    product = np.array(result["xyzw"])
    assert np.abs(product - jpl_product(q, p)).max() <= 4e-16
    # eq. 13: C(q ⊗ p) = C(q) C(p), through our passive matrices.
    composed = _matrix(client, _jpl(product), "passive")
    assert np.abs(composed - attitude_matrix(q) @ attitude_matrix(p)).max() <= 2e-15


def test_the_worked_example_of_the_conventions_page(client: Any) -> None:
    """docs/conventions.md: a frame turned 90° about z, as a JPL quaternion."""
    half = np.sqrt(0.5)
    q = np.array([0.0, 0.0, half, half])
    c = attitude_matrix(q)
    assert np.abs(c - [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]).max() <= 1e-15
    body = {"rotation": _jpl(q), "output": {"include": ["axis_angle", "quaternion"]}}
    body["output"] |= {"degrees": True, "quaternion_algebra": "jpl", "quaternion_order": "xyzw"}
    out = client.post(CONVERT, json=body).json()["rotation"]
    assert out["axis_angle"]["axis"] == [0.0, 0.0, 1.0]
    assert abs(out["axis_angle"]["angle"] - 90.0) <= 2e-14  # √½ twice, normalised
    assert out["quaternion"]["algebra"] == "jpl"
    assert np.abs(np.array(out["quaternion"]["xyzw"]) - q).max() <= 1.2e-16
    # i ⊗ j = −k in JPL's algebra, +k in Hamilton's.
    for algebra, k in (("jpl", -1.0), ("hamilton", 1.0)):
        factors = [{"xyzw": [1, 0, 0, 0], "algebra": algebra}, {"xyzw": [0, 1, 0, 0]}]
        factors[1]["algebra"] = algebra
        answer = client.post("/v1/quaternions/multiply", json={"factors": factors, "order": "xyzw"})
        assert answer.json()["quaternion"]["xyzw"] == [0.0, 0.0, k, 0.0]


@given(unit_vectors(4), st.sampled_from(["conjugate", "inverse", "exp", "log"]))
def test_the_other_operations_are_the_same_in_both(client: Any, q: np.ndarray, name: str) -> None:
    path = f"/v1/quaternions/{name}"
    hamilton = client.post(path, json={"quaternion": {"xyzw": q.tolist()}, "order": "xyzw"})
    jpl = client.post(
        path, json={"quaternion": {"xyzw": q.tolist(), "algebra": "jpl"}, "order": "xyzw"}
    )
    assert jpl.json()["quaternion"] == {**hamilton.json()["quaternion"], "algebra": "jpl"}


def test_mixed_algebras_are_422_naming_the_first_that_differs(client: Any) -> None:
    factors = [{"wxyz": [1, 0, 0, 0], "algebra": "jpl"}] * 2 + [{"wxyz": [0, 1, 0, 0]}]
    answer = client.post("/v1/quaternions/multiply", json={"factors": factors})
    assert answer.status_code == 422
    assert answer.json()["errors"][0]["pointer"] == "/factors/2/algebra"
    bad = {"rotation": {"type": "quaternion", "wxyz": [1, 0, 0, 0], "algebra": "JPL"}}
    answer = client.post(CONVERT, json=bad)
    assert answer.status_code == 422
    assert answer.json()["errors"][0]["pointer"] == "/rotation/algebra"


@given(unit_vectors(4), unit_vectors(4))
def test_compose_of_jpl_rotations_is_their_jpl_product(
    client: Any, q: np.ndarray, p: np.ndarray
) -> None:
    """R1 then R2 about the fixed axes (compose's default): passive C(q) C(p) = C(q ⊗ p)."""
    body = {
        "rotations": [_jpl(q), _jpl(p)],
        "output": {"include": ["quaternion"], "quaternion_order": "xyzw"},
    }
    body["output"]["quaternion_algebra"] = "jpl"
    got = np.array(
        client.post("/v1/rotations/compose", json=body).json()["rotation"]["quaternion"]["xyzw"]
    )
    expected = jpl_product(q, p)
    expected = expected if expected[3] >= 0 else -expected
    assert np.abs(got - expected).max() <= 1e-15
