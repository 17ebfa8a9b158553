"""The fixed arguments of a compiled call in one numba structure (railexu._packed): the kernel
sees the arrays themselves (writes go both ways, against numpy), nested tuples and scalars
keep their values, and the structure keeps its arrays alive."""
from __future__ import annotations

import gc

import numba
import numpy as np

from railexu._packed import Packed, pack_args


@numba.njit(cache=False)
def _axpy_packed(x, packed):
    """y += a x over the packed ``(a, (y, log))``; log[0] counts the calls."""
    a, (y, log) = packed.args
    for i in range(y.shape[0]):
        y[i] += a * x[i]
    log[0] += 1.0
    return y.sum()


def test_packed_arrays_are_the_owners_arrays():
    rng = np.random.default_rng(3)
    y = rng.normal(size=7)
    log = np.zeros(1)
    p = pack_args((2.5, (y, log)))
    assert isinstance(p, Packed)
    x = rng.normal(size=7)
    y0 = y.copy()
    s = _axpy_packed(x, p)
    np.testing.assert_array_equal(y, y0 + 2.5 * x)          # the kernel's write, seen by numpy
    assert s == y.sum() and log[0] == 1.0
    y[:] = 0.0                                              # the owner's write, seen by the kernel
    assert _axpy_packed(x, p) == (2.5 * x).sum()
    assert log[0] == 2.0


def test_packed_keeps_its_arrays_alive():
    x = np.arange(5.0)
    p = pack_args((1.0, (np.zeros(5), np.zeros(1))))   # no other reference to the arrays
    gc.collect()
    for _ in range(3):
        big = [np.full(5, 9.0) for _ in range(100)]   # reuse of freed memory would show
        del big
    assert _axpy_packed(x, p) == x.sum()
    assert _axpy_packed(x, p) == 2 * x.sum()
