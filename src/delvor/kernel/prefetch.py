"""A software prefetch for the kernels: ``prefetch_row(a, i)`` asks the CPU to bring the cache line of
``a[i, 0]`` (``a[i]`` for a 1-D array) in, and does nothing else (``llvm.prefetch``: a hint, which never
faults; the callers pass indices within the array).

The refinement sweep pops its next element from a ring of element numbers that were queued long before,
in slots spread over the whole workspace: the element's corners (KLM), its neighbours and the corners'
coordinates miss the cache on most pops. Asking for them some pops ahead overlaps those misses with the
work on the elements in between (the 300k and 1M plates refined on one thread in about a tenth less time;
the same meshes, to the bit).

The intrinsic's name carries the pointer type (``p0``, an opaque pointer, from LLVM 15 on); with an LLVM
older than the one it was measured with (20 and later) the hint is left out.
"""

from __future__ import annotations

import llvmlite.binding
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["prefetch_row"]

_INTRINSIC = "llvm.prefetch.p0" if llvmlite.binding.llvm_version_info >= (20,) else None


@intrinsic
def prefetch_row(typingctx, arr, i):
    sig = types.void(arr, i)

    def codegen(context, builder, signature, args):
        if _INTRINSIC is None:
            return context.get_dummy_value()
        aryty, idxty = signature.args
        ary = context.make_array(aryty)(context, builder, args[0])
        first = context.cast(builder, args[1], idxty, types.intp)
        zero = context.get_constant(types.intp, 0)
        ptr = cgutils.get_item_pointer2(
            context, builder, data=ary.data, shape=cgutils.unpack_tuple(builder, ary.shape),
            strides=cgutils.unpack_tuple(builder, ary.strides), layout=aryty.layout,
            inds=[first] + [zero] * (aryty.ndim - 1), wraparound=False,
        )
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, _INTRINSIC)
        # read (0), high temporal locality (3), data cache (1)
        builder.call(fn, [builder.bitcast(ptr, i8p), ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return sig, codegen
