"""Turning caller input into checked float64 arrays, and batch bookkeeping.

Every array the core accepts is either a single item (shape ``item_shape``)
or a batch of them (shape ``(N, *item_shape)``, N >= 0): one leading batch
axis at most. A batch of one is still a batch: it does not broadcast against
a batch of another size; an empty batch (N = 0) gives empty results, as
numpy does.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidValueError, PathPart

FloatArray = NDArray[np.float64]


def _index_path(flat_index: int, shape: tuple[int, ...]) -> tuple[int, ...]:
    return tuple(int(i) for i in np.unravel_index(flat_index, shape))


def checked_array(value: ArrayLike, item_shape: tuple[int, ...], what: str) -> FloatArray:
    """``value`` as float64, shaped ``item_shape`` or ``(N, *item_shape)``, all finite.

    Raises :class:`InvalidValueError` naming the expected and actual shape, or the
    index of the first non-finite element.
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (ValueError, TypeError, OverflowError) as exc:
        raise InvalidValueError(f"{what} must be numbers shaped {_shape_text(item_shape)}") from exc
    k = len(item_shape)
    if array.shape == (0,) and k > 0:
        array = array.reshape(0, *item_shape)  # [] is an empty batch of any item shape
    if not (array.shape == item_shape or (array.ndim == k + 1 and array.shape[1:] == item_shape)):
        raise InvalidValueError(
            f"{what} must have shape {_shape_text(item_shape)} or N×{_shape_text(item_shape)}, "
            f"got {_shape_text(array.shape)}"
        )
    finite = np.isfinite(array)
    if not finite.all():
        bad = int(np.argmin(finite.ravel()))
        raise InvalidValueError(f"{what} must be finite numbers", _index_path(bad, array.shape))
    return array


def _shape_text(shape: tuple[int, ...]) -> str:
    return "×".join(str(n) for n in shape) if shape else "a scalar"


def batch_size(array: FloatArray, item_ndim: int) -> int | None:
    """N for a batch, None for a single item."""
    return array.shape[0] if array.ndim > item_ndim else None


def common_batch(sizes: Sequence[tuple[tuple[PathPart, ...], int | None]]) -> int | None:
    """The one batch size shared by every batched input, or None if none is batched.

    ``sizes`` pairs each input's path with its batch size (None for a single).
    """
    first: tuple[tuple[PathPart, ...], int] | None = None
    for path, size in sizes:
        if size is None:
            continue
        if first is None:
            first = (path, size)
        elif size != first[1]:
            where = "/" + "/".join(str(p) for p in first[0])
            raise InvalidValueError(
                f"batch size {size} does not match batch size {first[1]} of {where}", path
            )
    return None if first is None else first[1]


def broadcast_to_batch(array: FloatArray, item_ndim: int, n: int | None) -> FloatArray:
    """A single item repeated (as a view) to a batch of ``n``; batches pass through."""
    if n is None or array.ndim > item_ndim:
        return array
    return np.broadcast_to(array, (n, *array.shape))


def non_negative_zero(array: Any) -> Any:
    """Turn -0.0 into 0.0 (IEEE: -0.0 + 0.0 == +0.0), so outputs never print "-0.0"."""
    return array + 0.0


def checked_weights(weights: ArrayLike | None, n: int) -> tuple[FloatArray, int]:
    """(w, e): weights ``(n,)`` from ``weights`` (one number broadcasts; None is all 1),
    each finite and >= 0, not all 0, as w · 2**e with the largest w in [0.5, 1) (the
    scaling is exact but for weights below 2**-1074 of the largest, which become the
    smallest positive float): sums of a million of them cannot overflow.

    Raises :class:`InvalidValueError` at the first offending weight (its index when a
    list), or for a list of another length than ``n``.
    """
    if weights is None:
        return np.full(n, 0.5), 1
    array = np.asarray(weights, dtype=np.float64)
    listed = array.ndim == 1
    if listed and len(array) != n:
        raise InvalidValueError(f"expected one weight or {n}, one per item, got {len(array)}")
    bad = ~(np.isfinite(array) & (array >= 0))
    if bad.any():
        where = (int(np.argmax(bad)),) if listed else ()
        raise InvalidValueError("a weight must be a finite number >= 0", where)
    largest = float(np.max(array, initial=0.0))
    if largest == 0 and n > 0:
        raise InvalidValueError("the weights must not all be 0")
    exponent = np.frexp(largest)[1] if largest > 0 else 0
    with np.errstate(under="ignore"):
        scaled = np.ldexp(np.broadcast_to(array, (n,)), -exponent)
    # A weight below 2**-1074 of the largest adds nothing to a sum, but stays positive
    # (the rotation it weighs still counts, in a dispersion's max).
    return np.where((scaled == 0) & (array > 0), 5e-324, scaled), int(exponent)
