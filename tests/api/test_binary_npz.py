"""Several arrays in one binary body: an uncompressed .npz (numpy.savez), each member
standing for the field its name points to; what numpy.savez does not write is a 400."""

from __future__ import annotations

import io
import json
import zipfile
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from service.app import app
from service.wire import npz
from tests.api import operation_answer, problem

NPY = {"content-type": "application/x-npy"}


def _savez(**arrays: Any) -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def _post(operation: str, body: bytes, **headers: str) -> Any:
    return TestClient(app).post(f"/v1/rotations/{operation}", content=body, headers=NPY | headers)


def test_align_takes_its_pairs_as_one_npz(client: Any) -> None:
    rng = np.random.default_rng(4)
    source = rng.normal(size=(50, 3))
    target = source @ np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]]).T + 1e-3 * rng.normal(
        size=(50, 3)
    )
    weights = rng.uniform(0.5, 2, 50)
    answer = _post("align", _savez(target=target, source=source, weights=weights))
    assert answer.status_code == 200, answer.text
    body = {"target": target.tolist(), "source": source.tolist(), "weights": weights.tolist()}
    assert answer.json() == operation_answer(client, "align", body)
    # One array as .npy (the default member, target), the other in the header.
    one = _post(
        "align",
        _npy(target),
        **{"Rotation-Request": json.dumps({"source": source.tolist()})},
    )
    assert one.status_code == 200, one.text
    assert (
        one.json()["rotation"]
        == operation_answer(
            client, "align", {"target": target.tolist(), "source": source.tolist()}
        )["rotation"]
    )


def _npy(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()


def test_apply_takes_rotations_and_vectors_as_one_npz(client: Any) -> None:
    q = np.array([[1.0, 0, 0, 0], [0, 0, 0, 1]])
    vectors = np.eye(3)[:2]
    answer = _post(
        "apply",
        _savez(**{"rotation/wxyz": q, "vectors": vectors}),
        **{"Rotation-Request": json.dumps({"rotation": {"type": "quaternion"}})},
    )
    assert answer.status_code == 200, answer.text
    expected = operation_answer(
        client,
        "apply",
        {"rotation": {"type": "quaternion", "wxyz": q.tolist()}, "vectors": vectors.tolist()},
    )
    assert answer.json() == expected


def _stored(members: dict[str, bytes], compression: int = zipfile.ZIP_STORED) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=compression) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return buffer.getvalue()


THREE = _npy(np.eye(3))


@pytest.mark.parametrize(
    ("body", "says"),
    [
        (_stored({"target.npy": THREE, "source.npy": THREE}, zipfile.ZIP_DEFLATED), "compressed"),
        (_stored({f"m{i}.npy": THREE for i in range(npz.MAX_MEMBERS + 1)}), "more than"),
        (_stored({"target.npy": THREE, "source": THREE}), "<name>.npy"),
        (_stored({"target.npy": THREE})[:-10], "end-of-directory"),
        (npz.ZIP_MAGIC + b"\0" * 100, "end-of-directory"),
        (_stored({"target.npy": b"not npy", "source.npy": THREE}), "not a .npy file"),
    ],
)
def test_what_savez_does_not_write_is_a_400(body: bytes, says: str) -> None:
    found = problem(_post("align", body), 400)
    assert says in found["detail"]


def test_a_member_of_no_field_or_a_wrong_dtype_is_a_422_naming_it() -> None:
    unknown = problem(_post("align", _savez(target=np.eye(3), other=np.eye(3))), 422)
    assert "other" in unknown["detail"]
    wrong = problem(_post("align", _savez(target=np.eye(3), source=np.eye(3, dtype=int))), 422)
    assert [e["pointer"] for e in wrong["errors"]] == ["/source"]
    shape = problem(_post("align", _savez(target=np.eye(3), source=np.ones((3, 2)))), 422)
    assert [e["pointer"] for e in shape["errors"]] == ["/source"]
    twice = _post(
        "align",
        _savez(target=np.eye(3), source=np.eye(3)),
        **{"Rotation-Request": json.dumps({"source": np.eye(3).tolist()})},
    )
    assert [e["pointer"] for e in problem(twice, 422)["errors"]] == ["/source"]
    named = _post(
        "align", _savez(target=np.eye(3), source=np.eye(3)), **{"Rotation-Body": "/target"}
    )
    assert "leave out Rotation-Body" in problem(named, 400)["detail"]
