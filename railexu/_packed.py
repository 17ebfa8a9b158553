"""The fixed arguments of a compiled call, held in one numba structure.

A call of a compiled kernel from Python unboxes every argument: for each array numba reads
its data pointer, shape and strides and takes a reference, and a tuple is unboxed element by
element. Measured on the 2-core machine railexu is developed on (numba 0.68), that is about
0.2 us per array, hot: a kernel called with 90 arrays in nested tuples took 10-19 us a call
before its body ran, and the coupler's evaluation of the 8 wheels (about 80 arrays) spent
16 us of its 97 us there in the run. A kernel whose inputs and working arrays stay the same
array objects for the whole run (the contact's buffers, the tables, the outputs) takes them
packed instead: :func:`pack_args` puts a tuple of them into one numba structure
(:class:`Packed`, a ``numba.experimental.structref``) once, and a call then unboxes one
pointer (about 2 us a call, measured the same way).

The structure itself is typed by numba's Python fallback (it is not an array, a number or a
tuple), which costs a few us a call in the run: packing pays back for calls with many arrays
only. Measured in the run: the fused evaluation's 80 arrays, 14 us a call less; calls of
5-20 arrays (a reuse check, a step start's loads, the drive) the same or a little more.

The structure holds references to the arrays themselves, not copies: writes of the kernel
are seen by the arrays' owners and writes of the owners by the kernel, and the arrays live as
long as the structure. A kernel reads the tuple as ``packed.args``.
"""
from __future__ import annotations

import numba
from numba.core import types
from numba.core.extending import overload
from numba.experimental import structref

__all__ = ["Packed", "PackedType", "pack_args"]


@structref.register
class PackedType(types.StructRef):
    """numba type of :class:`Packed`: one field ``args`` of the packed tuple's type."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(t)) for name, t in fields)


class Packed(structref.StructRefProxy):
    """A tuple of arguments in one numba structure (module docstring); built by
    :func:`pack_args`, read by compiled code as ``packed.args``."""


structref.define_boxing(PackedType, Packed)


def _new_packed(args):  # pragma: no cover - replaced in compiled code by the overload
    raise NotImplementedError("compiled code only")


@overload(_new_packed)
def _new_packed_impl(args):
    typ = PackedType(fields=(("args", args),))

    def impl(args):  # pragma: no cover - compiled
        p = structref.new(typ)
        p.args = args
        return p
    return impl


@numba.njit(cache=True)
def pack_args(args):  # pragma: no cover - compiled
    """The tuple ``args`` in one structure (:class:`Packed`; module docstring).

    Parameters
    ----------
    args : tuple of arrays, scalars and tuples of them

    Returns
    -------
    Packed, whose compiled ``.args`` is ``args`` (the same arrays, not copies)
    """
    return _new_packed(args)
