"""A compiled kernel that runs in a background thread without Python's global interpreter lock.

:class:`BackgroundWorker` runs a numba kernel compiled with ``nogil=True`` in a
``threading.Thread``. The kernel loops on its own: it waits for a job number that the
caller posts (:meth:`BackgroundWorker.post`), does the job, and publishes the number it
finished; the caller waits for it (:meth:`BackgroundWorker.wait`, which releases the GIL while it
polls, so that a worker thread that has to take it, to start or to wake up, can). Neither
side takes the GIL per job, so a job costs its compute time plus about 1.5 us of hand-off (measured on a
2-core x86-64 machine: a round trip of an empty job, post to finished, 1.4 us median).

The two threads share a small ``int64`` control array, read and written with atomic
acquire loads and release stores (:func:`load_acquire`, :func:`store_release`, numba
intrinsics that emit LLVM's atomic instructions, so they are correct on weakly ordered
CPUs too): everything the caller wrote before posting a job is visible to the job, and
everything the job wrote is visible to the caller once :meth:`~BackgroundWorker.wait`
returned.

Control array ``ctl`` (:data:`CTL_SIZE` entries):

* ``ctl[POSTED]``: the last job number posted by the caller;
* ``ctl[DONE]``: the last job number finished by the worker;
* ``ctl[EXIT]``: nonzero asks the kernel to return (the thread ends);
* ``ctl[ARG]``: a job's integer argument, written by the caller before it posts.

The worker's kernel has the signature ``loop(ctl, max_idle, *args) -> int`` and follows
the pattern of :func:`idle_or_exit`: it returns 0 when asked to exit and 1 after
``max_idle`` empty polls; the thread then blocks on an event until the next post, so an
idle worker does not keep a core busy.
"""
from __future__ import annotations

import platform
import threading

import numba
import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

__all__ = ["load_acquire", "store_release", "fetch_add", "compare_exchange", "cpu_relax",
           "wait_at_least", "idle_or_exit", "BackgroundWorker", "CTL_SIZE",
           "POSTED", "DONE", "EXIT", "ARG", "MAX_IDLE"]

#: indices into the control array
POSTED, DONE, EXIT, ARG = 0, 1, 2, 3
#: entries of the control array
CTL_SIZE = 4
#: empty polls before an idle worker's kernel returns and the thread blocks (a few tens of
#: ms on this machine: long against the gap between the track steps of a run)
MAX_IDLE = 1_000_000


def _int64_slot(arr, idx, *values) -> bool:
    """True for the types of an int64 array, an integer index and integer values (the
    operands of the atomic intrinsics below)."""
    return (isinstance(arr, types.Array) and arr.dtype == types.int64
            and all(isinstance(x, types.Integer) for x in (idx, *values)))


def _item_pointer(context, builder, aryty, ary, idx):
    a = context.make_array(aryty)(context, builder, value=ary)
    return cgutils.get_item_pointer(context, builder, aryty, a, [idx], wraparound=False)


@intrinsic
def load_acquire(typingctx, arr, idx):
    """``arr[idx]`` as an atomic load with acquire ordering (``arr``: int64 array)."""
    if not _int64_slot(arr, idx):
        return None
    sig = types.int64(arr, idx)

    def codegen(context, builder, signature, args):
        ptr = _item_pointer(context, builder, signature.args[0], args[0], args[1])
        return builder.load_atomic(ptr, "acquire", 8)

    return sig, codegen


@intrinsic
def store_release(typingctx, arr, idx, val):
    """``arr[idx] = val`` as an atomic store with release ordering (``arr``: int64 array)."""
    if not _int64_slot(arr, idx, val):
        return None
    sig = types.void(arr, idx, val)

    def codegen(context, builder, signature, args):
        ptr = _item_pointer(context, builder, signature.args[0], args[0], args[1])
        v = context.cast(builder, args[2], signature.args[2], types.int64)
        builder.store_atomic(v, ptr, "release", 8)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def fetch_add(typingctx, arr, idx, val):
    """``arr[idx] += val`` as one atomic read-modify-write with acquire-release ordering
    (``arr``: int64 array); returns the value before the addition."""
    if not _int64_slot(arr, idx, val):
        return None
    sig = types.int64(arr, idx, val)

    def codegen(context, builder, signature, args):
        ptr = _item_pointer(context, builder, signature.args[0], args[0], args[1])
        v = context.cast(builder, args[2], signature.args[2], types.int64)
        return builder.atomic_rmw("add", ptr, v, "acq_rel")

    return sig, codegen


@intrinsic
def compare_exchange(typingctx, arr, idx, expected, new):
    """Atomically: if ``arr[idx] == expected``, set it to ``new`` and return True, else
    return False (acquire-release ordering on success, acquire on failure; ``arr``: int64
    array). A thread that claims work items by advancing a shared counter with it never
    claims an item twice."""
    if not _int64_slot(arr, idx, expected, new):
        return None
    sig = types.boolean(arr, idx, expected, new)

    def codegen(context, builder, signature, args):
        ptr = _item_pointer(context, builder, signature.args[0], args[0], args[1])
        e = context.cast(builder, args[2], signature.args[2], types.int64)
        n = context.cast(builder, args[3], signature.args[3], types.int64)
        res = builder.cmpxchg(ptr, e, n, "acq_rel", "acquire")
        return builder.extract_value(res, 1)

    return sig, codegen


_X86 = platform.machine().lower() in ("x86_64", "amd64", "i386", "i686")


@intrinsic
def cpu_relax(typingctx):
    """The CPU's spin-wait hint (x86 ``pause``; nothing on other CPUs): a polling loop then
    leaves the core's resources to a sibling hardware thread and saves power."""
    sig = types.void()

    def codegen(context, builder, signature, args):
        if _X86:
            fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.VoidType(), []),
                                                "llvm.x86.sse2.pause")
            builder.call(fn, [])
        return context.get_dummy_value()

    return sig, codegen


@numba.njit(cache=True, inline="always")
def idle_or_exit(ctl, idle, max_idle):  # pragma: no cover - compiled
    """One empty poll of a worker's loop: 0 to return (exit asked), 1 to return (idle for
    ``max_idle`` polls), -1 to go on polling (after the CPU's spin-wait hint). For the worker
    kernels' loops."""
    cpu_relax()
    if load_acquire(ctl, EXIT) != 0:
        return 0
    if idle > max_idle:
        return 1
    return -1


@numba.njit(cache=True)
def _post(ctl, seq):  # pragma: no cover - compiled
    store_release(ctl, POSTED, seq)


@numba.njit(cache=True)
def _done(ctl):  # pragma: no cover - compiled
    return load_acquire(ctl, DONE)


@numba.njit(cache=True, nogil=True)
def wait_at_least(arr, idx, value, max_spin):  # pragma: no cover - compiled
    """Poll ``arr[idx]`` (acquire loads, the CPU's spin-wait hint between them) until it is at
    least ``value``: True, or False after ``max_spin`` polls. Compiled without the GIL, so a
    thread that has to take it meanwhile can (``arr``: int64 array)."""
    k = 0
    while load_acquire(arr, idx) < value:
        cpu_relax()
        k += 1
        if k > max_spin:
            return False
    return True


class BackgroundWorker:
    """A ``nogil`` numba kernel looping in a daemon thread (module docstring).

    Parameters
    ----------
    kernel : numba dispatcher, ``kernel(ctl, max_idle, *args) -> int`` (0: exit, 1: idle)
    args : tuple, the kernel's further arguments (arrays it shares with the caller)
    name : str, the thread's name

    Attributes
    ----------
    ctl : ndarray (CTL_SIZE,) int64, the control array
    posted : int, the last job number posted
    """

    _SPIN = 20_000_000   # polls between checks that the thread is alive (about 0.5 s)

    def __init__(self, kernel, args: tuple, name: str = "railexu-worker"):
        self.ctl = np.zeros(CTL_SIZE, np.int64)
        self.posted = 0
        self._kernel = kernel
        self._args = args
        self._wake = threading.Event()
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            while self._kernel(self.ctl, MAX_IDLE, *self._args) == 1:
                self._wake.wait()
                self._wake.clear()
        except BaseException as exc:  # pragma: no cover - reported by wait()
            self._error = exc

    @property
    def busy(self) -> bool:
        """True while a posted job has not finished (an acquire load: once False, the job's
        writes are visible to the caller)."""
        return _done(self.ctl) < self.posted

    @property
    def alive(self) -> bool:
        """True while the worker's thread runs (False once it ended, closed or failed)."""
        return self._thread.is_alive()

    def post(self) -> None:
        """Post the next job (the caller has written its inputs)."""
        if self.busy:
            raise RuntimeError("BackgroundWorker.post: the last job has not finished (call wait())")
        self.posted += 1
        _post(self.ctl, self.posted)
        self._wake.set()

    def wait(self) -> None:
        """Return once the last posted job has finished.

        Raises
        ------
        RuntimeError
            if the worker thread ended without finishing it.
        """
        while not wait_at_least(self.ctl, DONE, self.posted, self._SPIN):
            if not self._thread.is_alive():
                raise RuntimeError(f"the background thread {self._thread.name} ended without "
                                   f"finishing job {self.posted}: {self._error!r}")

    def close(self) -> None:
        """Finish the last job, stop the kernel and join the thread."""
        if self._thread.is_alive():
            self.wait()
            self.ctl[EXIT] = 1
            self._wake.set()
            self._thread.join()
