"""A software prefetch of one weight row, callable from compiled code.

Why: the gather and the update read ~1 100 scattered 20-byte rows of a 200 MB table per state; the
out-of-order core overlaps only a few cache misses, so asking for rows a few dozen neighbours ahead
roughly halves the gather time. numba has no prefetch of its own, hence this LLVM intrinsic.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

if TYPE_CHECKING:
    from numba.core.typing.templates import Signature

AHEAD = 64  # neighbours between a row's prefetch and its use (measured: 32 too few, 512 too many)


@intrinsic
def prefetch_row(typingctx, array, row) -> tuple[Signature, Callable[..., ir.Constant]]:  # noqa: ANN001, ARG001 - numba intrinsic signature
    """Hint the cache to fetch array[row, 0] (2-D C array); no effect on results."""
    sig = types.void(array, row)

    def codegen(context, builder, signature, args) -> ir.Constant:  # noqa: ANN001, ARG001
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        zero = context.get_constant(types.intp, 0)
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1], zero])
        i8p, i32 = ir.IntType(8).as_pointer(), ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
        builder.call(fn, [builder.bitcast(ptr, i8p), i32(0), i32(3), i32(1)])
        return context.get_dummy_value()

    return sig, codegen
