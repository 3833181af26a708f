"""/v1/conventions/identify through the real app: every reading a stand-in tool prints
(tests/printing.py) is found, its rotation object means the known pose when sent back,
ties and misses are said, and bad input is a 422 naming the field."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from service.api.interpretations import interpretation
from service.core.readings import Reading
from tests.api import ok, problem, quaternion_out
from tests.geometry import geodesic_angle
from tests.printing import all_readings, printed, significant

PATH = "/v1/conventions/identify"
POSE = Rotation.from_euler("ZYX", [30, -50, 110], degrees=True)
KNOWN = {
    "type": "euler",
    "sequence": "zyx",
    "angles": [30, -50, 110],
    "intrinsic": True,
    "degrees": True,
}
READINGS = [r for count in (3, 4, 9) for r in all_readings(count)]


def _identify(client: Any, body: dict[str, Any]) -> Any:
    return ok(client.post(PATH, json=body))


def _names(match: dict[str, Any]) -> list[dict[str, Any]]:
    return [match["interpretation"], *match["equivalent"]]


@pytest.mark.parametrize("truth", READINGS, ids=lambda r: " ".join(map(str, vars(r).values())))
def test_a_printed_reading_is_found_and_its_rotation_means_the_pose(
    client: Any, truth: Reading
) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # scipy's gimbal-lock warning
        numbers = significant(printed(truth, POSE), 6)
    shown: Any = numbers.tolist()
    if truth.kind == "matrix":
        shown = numbers.reshape(3, 3).tolist()  # as printed: 3 rows of 3
    answer = _identify(client, {"numbers": shown, "known": KNOWN})
    found = [m for m in answer["matches"] if interpretation(truth) in _names(m)]
    assert len(found) == 1, [m["description"] for m in answer["matches"]]
    match = found[0]
    assert match is answer["matches"][0] or answer["tied"]
    assert match["residual"] <= match["tolerance"] and answer["tried"] >= len(answer["matches"])
    assert match["description"][0].isupper() and "\n" not in match["description"]
    sent = ok(client.post("/v1/rotations/convert", json={"rotation": match["rotation"]}))
    miss = geodesic_angle(quaternion_out(sent["rotation"]), POSE.as_quat(scalar_first=True))
    assert miss <= match["tolerance"]


def test_well_known_tools_are_named_where_they_print_so(client: Any) -> None:
    scipy_quaternion = POSE.as_quat().tolist()
    answer = _identify(client, {"numbers": scipy_quaternion, "known": KNOWN})
    assert answer["tied"] is False and len(answer["matches"]) == 1
    line = answer["matches"][0]["description"]
    assert "scalar last" in line and "scipy's Rotation.as_quat()" in line and "Eigen" in line
    dcm = POSE.inv().as_matrix().tolist()  # MATLAB's quat2dcm prints the frame transformation
    passive = _identify(client, {"numbers": dcm, "known": KNOWN})["matches"][0]
    assert passive["interpretation"] == {"kind": "matrix", "convention": "passive", "order": "rows"}
    assert "quat2dcm" in passive["description"]


def test_the_identity_is_a_tie_with_advice_and_a_second_pose(client: Any) -> None:
    answer = _identify(
        client, {"numbers": [1, 0, 0, 0], "known": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}}
    )
    assert answer["tied"] is True and len(answer["matches"]) == 6
    assert "second_pose" in answer["advice"] and answer["nearest"] == answer["hints"] == []
    pose = ok(client.post("/v1/rotations/convert", json={"rotation": answer["second_pose"]}))
    assert geodesic_angle(quaternion_out(pose["rotation"]), [1, 0, 0, 0]) > 0.5


def test_rotated_vectors_identify_without_a_known_pose(client: Any) -> None:
    before = [[1, 0, 0], [0, 1, 0]]
    after = significant(POSE.apply(before), 6).reshape(2, 3).tolist()
    numbers = significant(POSE.as_euler("ZYX", degrees=True), 6).tolist()
    answer = _identify(client, {"numbers": numbers, "vectors": {"before": before, "after": after}})
    assert [m["interpretation"] for m in answer["matches"]] == [
        {
            "kind": "euler",
            "convention": "active",
            "sequence": "zyx",
            "intrinsic": True,
            "degrees": True,
        }
    ]
    one = _identify(
        client, {"numbers": [0, 0, 90], "vectors": {"before": [1, 0, 0], "after": [0, 1, 0]}}
    )
    assert one["tied"] is True and "not parallel" in one["advice"] and "second_pose" not in one


def test_numbers_that_fit_nothing_get_the_nearest_and_hints(client: Any) -> None:
    answer = _identify(client, {"numbers": [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "known": KNOWN})
    assert answer["matches"] == [] and answer["tied"] is False and answer["nearest"] == []
    assert "determinant -1" in answer["hints"][0]
    scaled = _identify(client, {"numbers": [2, 0, 0, 0, 2, 0, 0, 0, 2], "known": KNOWN})
    assert len(scaled["nearest"]) == 2 and "not an orthogonal matrix" in scaled["hints"][0]
    assert scaled["nearest"][0]["residual"] > scaled["nearest"][0]["tolerance"]


@pytest.mark.parametrize(
    ("body", "pointer", "words"),
    [
        (
            {"numbers": [1, 2, 3, 4, 5], "known": KNOWN},
            "/numbers",
            "expected 3, 4 or 9 numbers, got 5",
        ),
        ({"numbers": [], "known": KNOWN}, "/numbers", "got none"),
        (
            {"numbers": [[[1]]], "known": KNOWN},
            "/numbers",
            "flat or as 3 rows of 3, got a 1 × 1 × 1",
        ),
        ({"numbers": [[1, 2], [3, 4]], "known": KNOWN}, "/numbers", "got 2 × 2"),
        ({"numbers": [[0, 0, 0, 1]], "known": KNOWN}, "/numbers", "got 1 × 4"),
        ({"numbers": [1, 2, 3], "kind": "quaternion", "known": KNOWN}, "/numbers", "takes 4"),
        ({"numbers": [1, 2, 3], "kind": "euler"}, "/known", "exactly one of known and vectors"),
        (
            {
                "numbers": [1, 2, 3],
                "known": KNOWN,
                "vectors": {"before": [1, 0, 0], "after": [1, 0, 0]},
            },
            "/vectors",
            "not both",
        ),
        (
            {"numbers": [1, 2, 3], "known": {"type": "quaternion", "wxyz": [[1, 0, 0, 0]]}},
            "/known",
            "one rotation",
        ),
        (
            {
                "numbers": [1, 2, 3],
                "vectors": {"before": [[1, 0, 0]], "after": [[1, 0, 0], [0, 1, 0]]},
            },
            "/vectors/after",
            "does not match batch size 1",
        ),
        (
            {"numbers": [1, 2, 3], "vectors": {"before": [0, 0, 0], "after": [1, 0, 0]}},
            "/vectors/before",
            "zero",
        ),
        (
            {
                "numbers": [1, 2, 3],
                "vectors": {"before": [[1, 0, 0], [0, 0, 0]], "after": [[1, 0, 0], [0, 1, 0]]},
            },
            "/vectors/before/1",
            "zero",
        ),
        (
            {
                "numbers": [1, 2, 3],
                "vectors": {"before": [[1, 0, 0]] * 1001, "after": [[1, 0, 0]] * 1001},
            },
            "/vectors/before",
            "at most 1000 vectors, got 1001",
        ),
        ({"numbers": [1, 2, 3], "known": KNOWN, "tolerance": 0}, "/tolerance", "greater than 0"),
        ({"numbers": [1, 2, 3], "known": KNOWN, "kind": "davenport"}, "/kind", ""),
        ({"numbers": [1, "2", 3], "known": KNOWN}, "/numbers/1", ""),
        (
            {"numbers": [1e308, 1e308, 1e308], "known": KNOWN, "kind": "matrix"},
            "/numbers",
            "takes 9",
        ),
    ],
)
def test_bad_input_is_a_422_that_names_the_field(
    client: Any, body: dict[str, Any], pointer: str, words: str
) -> None:
    found = problem(client.post(PATH, json=body), 422, body)
    assert found["errors"][0]["pointer"] == pointer
    assert words in found["errors"][0]["detail"]


@pytest.mark.parametrize(
    "numbers",
    [
        [1e308, -1e308, 1e308, 1e308],
        [1e308, 1e308, 1e308],
        [1e300, 0, 0],
        np.diag([1e300] * 3).tolist(),
    ],
)
def test_huge_numbers_answer_finite_residuals_and_say_they_are_coarse(
    client: Any, numbers: Any
) -> None:
    answer = _identify(client, {"numbers": numbers, "known": KNOWN})
    found = answer["matches"] + answer["nearest"]
    assert np.isfinite([m["residual"] for m in found]).all()
    assert all(m["tolerance"] <= np.pi for m in found)
    if answer["tied"]:
        assert "too coarse" in answer["advice"] and "second_pose" not in answer


def test_vectors_of_any_scale_are_compared_by_direction(client: Any) -> None:
    def quarter_turn_z(scale: float) -> dict[str, Any]:  # 7 digits, exact under the turn
        before = [[1.234567 * scale, 2.345678 * scale, 0], [0, 0, 3.456789 * scale]]
        return {"before": before, "after": [[-y, x, z] for x, y, z in before]}

    tiny, huge = quarter_turn_z(1e-300), quarter_turn_z(1e307)
    for vectors in (tiny, huge):
        answer = _identify(
            client, {"numbers": [0, 0, 90], "kind": "rotation_vector", "vectors": vectors}
        )
        assert [m["interpretation"]["degrees"] for m in answer["matches"]] == [True], answer


def test_a_symmetric_rotation_of_vectors_is_a_tie_with_a_second_pose(client: Any) -> None:
    vectors = {"before": [[1, 0, 0], [0, 1, 0]], "after": [[1, 0, 0], [0, 1, 0]]}
    answer = _identify(client, {"numbers": [1, 0, 0, 0], "vectors": vectors})
    assert answer["tied"] is True and "rotate the vectors by a second pose" in answer["advice"]
    assert answer["second_pose"]["angles"] == [30, 20, 10]


def test_a_short_print_is_identified_with_its_margin(client: Any) -> None:
    # tf2_echo prints 3 decimals: [0.000, 0.000, 0.707, 0.707] arrives as below
    known = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90, "degrees": True}
    answer = _identify(client, {"numbers": [0, 0, 0.707, 0.707], "known": known})
    assert [m["interpretation"]["order"] for m in answer["matches"]] == ["xyzw"]
    assert answer["tied"] is False and answer["margin"] > 100
    tie = _identify(
        client, {"numbers": [1, 0, 0, 0], "known": {"type": "quaternion", "wxyz": [1, 0, 0, 0]}}
    )
    assert tie["tied"] is True and tie["margin"] == 0
    miss = _identify(client, {"numbers": [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "known": KNOWN})
    assert "margin" not in miss


def test_a_quaternion_printed_by_unity_is_read_in_unitys_axes(client: Any) -> None:
    from tests.printing import written_in

    in_unity = written_in(POSE, "ros", "unity")
    numbers = [round(float(x), 4) for x in in_unity.as_quat()]  # Unity prints x, y, z, w
    answer = _identify(client, {"numbers": numbers, "known": {**KNOWN, "axes": "ros"}})
    best = answer["matches"][0]
    assert best["interpretation"]["axes"] == "unity" and best["rotation"]["axes"] == "unity"
    assert "Unity's Quaternion" in best["description"] and answer["tried"] == 8 * 16
    sent = ok(
        client.post(
            "/v1/rotations/convert", json={"rotation": best["rotation"], "output": {"axes": "ros"}}
        )
    )
    miss = geodesic_angle(quaternion_out(sent["rotation"]), POSE.as_quat(scalar_first=True))
    assert miss <= best["tolerance"]
    plain = _identify(client, {"numbers": numbers, "known": KNOWN})  # no axes: none read
    assert "axes" not in (plain["matches"] + plain["nearest"])[0]["interpretation"]


def test_unreals_rotator_is_read_as_such_and_a_yaw_ties_two_systems(client: Any) -> None:
    rotator = [10.0, 30.0, -20.0]  # pitch, yaw, roll, degrees
    known = {
        "type": "euler",
        "sequence": "xyz",
        "angles": [20, -10, 30],  # -roll, -pitch, yaw: Unreal's own formula
        "intrinsic": False,
        "degrees": True,
        "axes": "unreal",
    }
    answer = _identify(client, {"numbers": rotator, "known": known})
    best = answer["matches"][0]
    assert best["interpretation"]["order"] == "pitch, yaw, roll"
    assert (
        best["rotation"]["angles"] == [20.0, -10.0, 30.0] and best["rotation"]["axes"] == "unreal"
    )
    yaw = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 40, "degrees": True, "axes": "ros"}
    numbers = Rotation.from_euler("z", 40, degrees=True).as_quat().round(6).tolist()
    tie = _identify(client, {"numbers": numbers, "known": yaw})
    assert tie["tied"] is True and tie["margin"] <= 1 and "second_pose" in tie
    assert {"ros", "blender"} <= {m["interpretation"]["axes"] for m in tie["matches"]}
