"""/v1/quaternions/*: general quaternion algebra, never normalised; hand-computed golden values."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from tests.api import as_list, ok, problem, random_quaternions

ONE = [1, 0, 0, 0]
QI, QJ, QK = [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]


def neg(q: list[float]) -> list[float]:
    return [-c for c in q]


def hamilton(p: Any, q: Any) -> np.ndarray:
    """p q written out component by component (independent of the service)."""
    p = np.asarray(p, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    a1, b1, c1, d1 = np.moveaxis(p, -1, 0)
    a2, b2, c2, d2 = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            a1 * a2 - b1 * b2 - c1 * c2 - d1 * d2,
            a1 * b2 + b1 * a2 + c1 * d2 - d1 * c2,
            a1 * c2 - b1 * d2 + c1 * a2 + d1 * b2,
            a1 * d2 + b1 * c2 - c1 * b2 + d1 * a2,
        ],
        axis=-1,
    )


def polar_power(q: Any, rho: float) -> np.ndarray:
    """|q|^ρ (cos ρθ + u sin ρθ), θ = atan2(|v|, w) = arccos(w/|q|), u = v/|v| or (1, 0, 0)."""
    q = np.asarray(q, dtype=np.float64)
    size = np.linalg.norm(q)
    v = q[1:]
    length = np.linalg.norm(v)
    u = v / length if length > 0 else np.array([1.0, 0.0, 0.0])
    theta = math.atan2(length, q[0])
    return size**rho * np.concatenate(([math.cos(rho * theta)], math.sin(rho * theta) * u))


def call(client: Any, operation: str, body: dict[str, Any]) -> Any:
    return client.post(f"/v1/quaternions/{operation}", json=body)


def result(client: Any, operation: str, body: dict[str, Any], order: str = "wxyz") -> Any:
    answer = ok(call(client, operation, body))
    assert set(answer) == {"quaternion"}
    assert set(answer["quaternion"]) == {order}
    return answer["quaternion"][order]


def unary(client: Any, operation: str, wxyz: Any, **extra: Any) -> Any:
    return result(client, operation, {"quaternion": {"wxyz": as_list(wxyz)}, **extra})


def close(got: Any, expected: Any, atol: float = 1e-15, rtol: float = 0.0) -> None:
    np.testing.assert_allclose(got, expected, rtol=rtol, atol=atol)


# --- multiply ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("factors", "product"),
    [
        ([QI, QJ], QK),
        ([QJ, QK], QI),
        ([QK, QI], QJ),
        ([QJ, QI], neg(QK)),
        ([QK, QJ], neg(QI)),
        ([QI, QK], neg(QJ)),
        ([QI, QI], neg(ONE)),
        ([QJ, QJ], neg(ONE)),
        ([QK, QK], neg(ONE)),
        ([QI, QJ, QK], neg(ONE)),
        ([[1, 2, 3, 4], [5, 6, 7, 8]], [-60, 12, 30, 24]),
        ([[5, 6, 7, 8], [1, 2, 3, 4]], [-60, 20, 14, 32]),
        ([[2, 0, 0, 0], [3, 0, 0, 0]], [6, 0, 0, 0]),  # no normalisation
        ([[1, 2, 3, 4]], [1, 2, 3, 4]),
        ([[-1, 0, 0, 0]], [-1, 0, 0, 0]),  # not made canonical either
    ],
)
def test_multiply_golden(client: Any, factors: list[list[float]], product: list[float]) -> None:
    body = {"factors": [{"wxyz": f} for f in factors]}
    assert result(client, "multiply", body) == product


def test_multiply_orders(client: Any) -> None:
    body = {"factors": [{"xyzw": [1, 0, 0, 0]}, {"wxyz": QJ}], "order": "xyzw"}  # i j
    assert result(client, "multiply", body, order="xyzw") == [0, 0, 1, 0]
    body["order"] = "wxyz"
    assert result(client, "multiply", body) == QK


def test_multiply_random_and_associative(client: Any) -> None:
    p, q, r = random_quaternions(200, 3)
    got = result(client, "multiply", {"factors": [{"wxyz": as_list(x)} for x in (p, q, r)]})
    close(got, hamilton(hamilton(p, q), r), atol=1e-13)


def test_multiply_batches(client: Any) -> None:
    ps = random_quaternions(201, 3)
    q = random_quaternions(202, 1)[0]
    body = {"factors": [{"wxyz": as_list(ps)}, {"xyzw": as_list(np.roll(q, -1))}]}
    got = result(client, "multiply", body)
    assert np.shape(got) == (3, 4)
    close(got, hamilton(ps, q), atol=1e-13)
    for i in range(3):
        single = {"factors": [{"wxyz": as_list(ps[i])}, {"wxyz": as_list(q)}]}
        close(got[i], result(client, "multiply", single))
    one = result(client, "multiply", {"factors": [{"wxyz": [as_list(q)]}, {"wxyz": QI}]})
    assert np.shape(one) == (1, 4)


@pytest.mark.parametrize(("n", "m"), [(2, 3), (1, 3), (3, 1)])
def test_multiply_batch_mismatch(client: Any, n: int, m: int) -> None:
    body = {"factors": [{"wxyz": [[1, 2, 3, 4]] * n}, {"wxyz": [[5, 6, 7, 8]] * m}]}
    problem(call(client, "multiply", body), 422, body)


# --- add -----------------------------------------------------------------------------------------


def test_add(client: Any) -> None:
    body = {"terms": [{"wxyz": [1, 2, 3, 4]}, {"wxyz": [5, 6, 7, 8]}]}
    assert result(client, "add", body) == [6, 8, 10, 12]
    body = {"terms": [{"wxyz": [1, 2, 3, 4]}, {"xyzw": [1, 1, 1, 1]}, {"wxyz": [0, 0, 0, -9]}]}
    assert result(client, "add", body) == [2, 3, 4, -4]
    assert result(client, "add", {"terms": [{"wxyz": [3, 0, 0, 0]}]}) == [3, 0, 0, 0]
    body = {"terms": [{"wxyz": [1, 2, 3, 4]}], "order": "xyzw"}
    assert result(client, "add", body, order="xyzw") == [2, 3, 4, 1]


def test_add_batches(client: Any) -> None:
    body = {"terms": [{"wxyz": [[1, 0, 0, 0], [0, 1, 0, 0]]}, {"wxyz": [1, 1, 1, 1]}]}
    assert result(client, "add", body) == [[2, 1, 1, 1], [1, 2, 1, 1]]
    body = {"terms": [{"wxyz": [[1, 0, 0, 0]]}, {"wxyz": [[1, 1, 1, 1], [0, 0, 0, 0]]}]}
    problem(call(client, "add", body), 422, body)


# --- conjugate, inverse --------------------------------------------------------------------------


def test_conjugate(client: Any) -> None:
    assert unary(client, "conjugate", [1, 2, 3, 4]) == [1, -2, -3, -4]
    body = {"quaternion": {"xyzw": [2, 3, 4, 1]}, "order": "xyzw"}
    assert result(client, "conjugate", body, order="xyzw") == [-2, -3, -4, 1]
    assert unary(client, "conjugate", [[1, 2, 3, 4], [5, 0, 0, 0]]) == [
        [1, -2, -3, -4],
        [5, 0, 0, 0],
    ]


@pytest.mark.parametrize(
    ("q", "inverse"),
    [
        ([1, 2, 3, 4], [1 / 30, -2 / 30, -3 / 30, -4 / 30]),
        ([0, 0, 2, 0], [0, 0, -0.5, 0]),
        ([2, 0, 0, 0], [0.5, 0, 0, 0]),
        ([-1, 0, 0, 0], [-1, 0, 0, 0]),
        ([3e-200, 4e-200, 0, 0], [1.2e199, -1.6e199, 0, 0]),  # |q|² underflows naively
        ([3e200, 0, 0, -4e200], [1.2e-201, 0, 0, 1.6e-201]),  # |q|² overflows naively
        ([1e-200, 1e-200, 1e-200, 1e-200], [2.5e199, -2.5e199, -2.5e199, -2.5e199]),
        ([1e200, 1e200, 1e200, 1e200], [2.5e-201, -2.5e-201, -2.5e-201, -2.5e-201]),
    ],
)
def test_inverse(client: Any, q: list[float], inverse: list[float]) -> None:
    got = unary(client, "inverse", q)
    close(got, inverse, atol=0, rtol=1e-15)


def test_inverse_times_q_is_one(client: Any) -> None:
    q = random_quaternions(210, 1)[0]
    inv = unary(client, "inverse", q)
    close(hamilton(q, inv), ONE, atol=1e-15)
    close(hamilton(inv, q), ONE, atol=1e-15)


# --- exp, log ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("q", "expected"),
    [
        ([0, 0, 0, 0], ONE),
        ([1, 0, 0, 0], [math.e, 0, 0, 0]),
        ([-1, 0, 0, 0], [1 / math.e, 0, 0, 0]),
        ([0, math.pi / 2, 0, 0], [0, 1, 0, 0]),
        ([0, 0, math.pi, 0], [-1, 0, 0, 0]),  # e^(iπ)-style: −1
        ([0, 0, 0, 1e-200], [1, 0, 0, 1e-200]),
        ([1, 0, 3, 4], [math.e * math.cos(5), 0, math.e * 0.6 * math.sin(5),
                        math.e * 0.8 * math.sin(5)]),
        ([math.log(2), 0, 0, 0], [2, 0, 0, 0]),
    ],
)  # fmt: skip
def test_exp(client: Any, q: list[float], expected: list[float]) -> None:
    close(unary(client, "exp", q), expected, atol=1e-15, rtol=1e-15)


@pytest.mark.parametrize(
    ("q", "expected"),
    [
        ([1, 0, 0, 0], [0, 0, 0, 0]),
        ([math.e, 0, 0, 0], [1, 0, 0, 0]),
        ([-1, 0, 0, 0], [0, math.pi, 0, 0]),  # u = (1, 0, 0)
        ([-2, 0, 0, 0], [math.log(2), math.pi, 0, 0]),
        ([0, 0, 2, 0], [math.log(2), 0, math.pi / 2, 0]),
        ([1, 1, 0, 0], [0.5 * math.log(2), math.pi / 4, 0, 0]),
        ([1, 2, 3, 4], [0.5 * math.log(30), *(math.acos(1 / math.sqrt(30)) *
                        np.divide([2, 3, 4], math.sqrt(29)))]),
        ([1e200, 0, 0, 0], [math.log(1e200), 0, 0, 0]),
        ([-1e-300, 0, 0, 0], [math.log(1e-300), math.pi, 0, 0]),
        ([3e200, 4e200, 0, 0], [math.log(5e200), math.atan2(4, 3), 0, 0]),
        ([3e-200, 0, -4e-200, 0], [math.log(5e-200), 0, -math.atan2(4, 3), 0]),
        ([1e-200, 1e-200, 0, 0], [math.log(1e-200) + 0.5 * math.log(2), math.pi / 4, 0, 0]),
    ],
)  # fmt: skip
def test_log(client: Any, q: list[float], expected: list[float]) -> None:
    close(unary(client, "log", q), expected, atol=1e-15, rtol=1e-15)


def test_exp_of_log_round_trip_batched(client: Any) -> None:
    qs = random_quaternions(220, 4)
    logs = unary(client, "log", qs)
    assert np.shape(logs) == (4, 4)
    close(unary(client, "exp", logs), qs, atol=1e-14, rtol=1e-14)


# --- norm ----------------------------------------------------------------------------------------


def norm(client: Any, quaternion: dict[str, Any]) -> Any:
    answer = ok(call(client, "norm", {"quaternion": quaternion}))
    assert set(answer) == {"norm"}
    return answer["norm"]


@pytest.mark.parametrize(
    ("q", "expected"),
    [
        ([1, 2, 3, 4], math.sqrt(30)),
        ([0, 0, 0, 0], 0.0),
        ([0, -3, 0, 4], 5.0),
        ([3e200, 4e200, 0, 0], 5e200),
        ([3e-200, 0, 0, 4e-200], 5e-200),
        ([1e200, 1e200, 1e200, 1e200], 2e200),
        ([1e-200, 1e-200, 1e-200, 1e-200], 2e-200),
        ([5e-324, 0, 0, 0], 5e-324),
        ([1e308, 0, 0, 1e308], math.sqrt(2) * 1e308),
    ],
)
def test_norm(client: Any, q: list[float], expected: float) -> None:
    got = norm(client, {"wxyz": q})
    assert isinstance(got, float)
    assert got == pytest.approx(expected, rel=1e-15, abs=0)


def test_norm_orders_and_batches(client: Any) -> None:
    assert norm(client, {"xyzw": [2, 3, 4, 1]}) == pytest.approx(math.sqrt(30), rel=1e-15)
    got = norm(client, {"wxyz": [[1, 2, 3, 4], [0, 0, 0, 0], [0, 0, 0, 2]]})
    assert got == pytest.approx([math.sqrt(30), 0, 2], rel=1e-15)
    assert norm(client, {"wxyz": [[0, 0, 3, 4]]}) == [5]


# --- power ---------------------------------------------------------------------------------------


def power(client: Any, q: Any, exponent: Any, **extra: Any) -> Any:
    body = {"quaternion": {"wxyz": as_list(q)}, "exponent": exponent, **extra}
    return result(client, "power", body, order=extra.get("order", "wxyz"))


@pytest.mark.parametrize(
    ("q", "exponent", "expected"),
    [
        ([0, 1, 0, 0], 2, [-1, 0, 0, 0]),  # i² = −1
        ([1, 1, 0, 0], 2, [0, 2, 0, 0]),  # (1 + i)² = 2i
        ([2, 0, 0, 0], 0.5, [math.sqrt(2), 0, 0, 0]),
        ([-4, 0, 0, 0], 0.5, [0, 2, 0, 0]),  # θ = π, u = (1, 0, 0)
        ([-1, 0, 0, 0], 1, [-1, 0, 0, 0]),
        ([1, 2, 3, 4], 1, [1, 2, 3, 4]),
        ([1, 2, 3, 4], -1, [1 / 30, -2 / 30, -3 / 30, -4 / 30]),
        ([1, 2, 3, 4], 0, ONE),
        ([0, 0, 0, 0], 0, ONE),  # 0⁰ = 1
        ([0, 0, 0, 0], 2, [0, 0, 0, 0]),
        ([0, 0, 0, 0], 0.5, [0, 0, 0, 0]),
        ([1e200, 0, 0, 0], 0.5, [1e100, 0, 0, 0]),
        ([1e-200, 0, 1e-200, 0], -1, [5e199, 0, -5e199, 0]),
        ([0, 0, 9, 0], 0.5, [1.5 * math.sqrt(2), 0, 1.5 * math.sqrt(2), 0]),
    ],
)
def test_power_golden(client: Any, q: list[float], exponent: float, expected: list[float]) -> None:
    close(
        power(client, q, exponent),
        expected,
        atol=5e-16 * max(1.0, np.max(np.abs(expected))),
        rtol=1e-15,
    )


@pytest.mark.parametrize("exponent", [0.5, 1.5, -0.7, 3.0, -2.0, 1 / 3])
def test_power_matches_polar_form(client: Any, exponent: float) -> None:
    q = random_quaternions(230, 1)[0]
    close(power(client, q, exponent), polar_power(q, exponent), atol=1e-14, rtol=1e-13)


def test_power_consistent_with_multiply(client: Any) -> None:
    q = random_quaternions(231, 1)[0]
    close(power(client, q, 2), hamilton(q, q), atol=1e-14, rtol=1e-14)
    root = power(client, q, 0.5)
    close(hamilton(root, root), q, atol=1e-14, rtol=1e-14)


@pytest.mark.parametrize("q", [[0, 0, 0, 0], [2, -1, 3, 5]])
@pytest.mark.parametrize("exponent", ["0", "0.0", "-0.0", "-0", "0e5", "-0E-3"])
def test_zero_exponent_gives_one(client: Any, q: list[float], exponent: str) -> None:
    """Any spelling of zero, −0.0 included, gives 1, also for the zero quaternion."""
    body = f'{{"quaternion": {{"wxyz": {q}}}, "exponent": {exponent}}}'.encode()
    response = client.post(
        "/v1/quaternions/power", content=body, headers={"content-type": "application/json"}
    )
    assert ok(response) == {"quaternion": {"wxyz": [1, 0, 0, 0]}}


def test_power_orders_and_batches(client: Any) -> None:
    qs = random_quaternions(232, 3)
    got = power(client, qs, 0.5)
    assert np.shape(got) == (3, 4)
    for i in range(3):
        close(got[i], power(client, qs[i], 0.5))
        close(got[i], polar_power(qs[i], 0.5), atol=1e-14, rtol=1e-13)
    body = {"quaternion": {"xyzw": [0, 1, 0, 0]}, "exponent": 2, "order": "xyzw"}  # j² = −1
    close(result(client, "power", body, order="xyzw"), [0, 0, 0, -1])


# --- never normalised, order key everywhere ------------------------------------------------------


@pytest.mark.parametrize("operation", ["conjugate", "inverse", "exp", "log", "power"])
def test_unary_order_picks_the_key(client: Any, operation: str) -> None:
    q = [2.0, 0.5, -1.0, 0.25]
    extra: dict[str, Any] = {"exponent": 1.5} if operation == "power" else {}
    wxyz = result(client, operation, {"quaternion": {"wxyz": q}, **extra})
    xyzw = result(
        client,
        operation,
        {"quaternion": {"xyzw": np.roll(q, -1).tolist()}, "order": "xyzw", **extra},
        order="xyzw",
    )
    assert xyzw == np.roll(wxyz, -1).tolist()


# --- finite inputs near the top of the float64 range ---------------------------------------------
# |q| itself overflows here, the results do not: "inputs whose values are finite must not
# fail through intermediate overflow or underflow".


def test_log_where_the_norm_overflows(client: Any) -> None:
    """|q| = 2e308 is not a float64, ln|q| = ln 2 + ln 1e308 ≈ 709.9 is; θ = π/3, u = (1,1,1)/√3."""
    got = unary(client, "log", [1e308, 1e308, 1e308, 1e308])
    part = (math.pi / 3) / math.sqrt(3)
    close(got, [math.log(2) + math.log(1e308), part, part, part], atol=0, rtol=1e-15)


def test_power_where_the_norm_overflows(client: Any) -> None:
    """|q|^0.5 = √2·1e154; θ = π/3, so ρθ = π/6."""
    got = power(client, [1e308, 1e308, 1e308, 1e308], 0.5)
    size = math.sqrt(2) * 1e154
    part = size * math.sin(math.pi / 6) / math.sqrt(3)
    close(got, [size * math.cos(math.pi / 6), part, part, part], atol=0, rtol=1e-14)


def test_inverse_where_the_norm_overflows(client: Any) -> None:
    """q*/|q|² = (1, −1, −1, −1)·1e308/4e616 = ±2.5e-309 (subnormal, but not 0)."""
    got = unary(client, "inverse", [1e308, 1e308, 1e308, 1e308])
    close(got, [2.5e-309, -2.5e-309, -2.5e-309, -2.5e-309], atol=0, rtol=1e-12)
    close(unary(client, "inverse", [1.7e308, 0, 0, 0]), [1 / 1.7e308, 0, 0, 0], atol=0, rtol=1e-12)
