"""LAPACK's ``dgeev`` (eigenvalues of a real square matrix) callable inside kernels, from numpy's own LAPACK.

The reach quartic's roots are the eigenvalues of its companion matrix. numpy computes them with the
``dgeev`` of the LAPACK it links; the kernels call that same function, registered with LLVM under a
symbol of its own (as `jit.libm_pow` does for ``pow``), so the compiled and the interpreted path get
the same roots to the last bit. `eigenvalues` is numpy's ``eigvals`` interpreted and that ``dgeev``
in kernels: the matrix in column-major order (16 floats for a 4 x 4), the real and imaginary parts
out; it returns LAPACK's ``info`` (0: converged).
"""

from __future__ import annotations

import ctypes
from typing import Any

import llvmlite.binding as llvm
import numba
import numpy as np
from llvmlite import ir
from numba.core import cgutils
from numba.extending import intrinsic, overload
from numpy.linalg import _umath_linalg

_SYMBOL = "tdsim_lapack_dgeev"
_NAMES = (("scipy_dgeev_64_", np.int64), ("dgeev_64_", np.int64), ("scipy_dgeev_", np.int32), ("dgeev_", np.int32))
"""The names numpy's LAPACK builds give ``dgeev`` (ILP64 with 64-bit integers, or LP64)."""


def _register() -> type[np.integer[Any]]:
    library = ctypes.CDLL(_umath_linalg.__file__)  # its symbol lookup searches the LAPACK it links
    for name, integer in _NAMES:
        function = getattr(library, name, None)
        if function is not None:
            llvm.add_symbol(_SYMBOL, ctypes.cast(function, ctypes.c_void_p).value)
            return integer
    raise ImportError(f"numpy's LAPACK has no dgeev under any of {[n for n, _ in _NAMES]}")


LAPACK_INT = _register()
"""The integer type of numpy's LAPACK (np.int64 for ILP64 builds)."""
WORK = 16 * 4
"""Workspace (floats) for a 4 x 4 matrix: more than dgeev's optimum; for n = 4 dgeev runs its
unblocked paths whatever the workspace, so the roots do not depend on it."""


@intrinsic
def _dgeev(typingctx: Any, matrix: Any, wr: Any, wi: Any, work: Any, ints: Any, flags: Any) -> Any:
    """dgeev('N', 'N', n, matrix, lda, wr, wi, work, ldvl, work, ldvr, work, lwork, info): ints holds
    (n, lda, ldvl, ldvr, lwork, info), flags the two job characters."""
    sig = numba.types.void(matrix, wr, wi, work, ints, flags)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        data = [context.make_array(t)(context, builder, v).data for t, v in zip(signature.args, args, strict=True)]
        a, w_re, w_im, w, i, f = data
        char_p, double_p, int_p = f.type, a.type, i.type
        fnty = ir.FunctionType(ir.VoidType(), [char_p, char_p, int_p, double_p, int_p, double_p, double_p,
                                               double_p, int_p, double_p, int_p, double_p, int_p, int_p])  # fmt: skip
        fn = cgutils.get_or_insert_function(builder.module, fnty, _SYMBOL)
        at = [builder.gep(i, [ir.Constant(ir.IntType(64), k)]) for k in range(6)]
        f1 = builder.gep(f, [ir.Constant(ir.IntType(64), 1)])
        builder.call(fn, [f, f1, at[0], a, at[1], w_re, w_im, w, at[2], w, at[3], w, at[4], at[5]])
        return context.get_dummy_value()

    return sig, codegen


def eigenvalues(matrix: np.ndarray, n: int, wr: np.ndarray, wi: np.ndarray) -> int:
    """Eigenvalues of the n x n matrix stored column-major in ``matrix`` (overwritten in kernels) into
    wr + i wi; returns LAPACK's info (0: converged). Interpreted: numpy's eigvals (the same dgeev)."""
    square = np.array(matrix[: n * n]).reshape((n, n), order="F")
    with np.errstate(invalid="ignore"):
        roots = _umath_linalg.eigvals(square, signature="d->D")
    if np.isnan(roots).any():
        return 1  # numpy reports a failed dgeev as NaN
    for k in range(n):
        wr[k], wi[k] = roots[k].real, roots[k].imag
    return 0


@overload(eigenvalues)
def _eigenvalues_in_kernels(matrix: Any, n: Any, wr: Any, wi: Any) -> Any:
    def impl(matrix: Any, n: Any, wr: Any, wi: Any) -> Any:  # the overload's own annotations (numba compares them)
        work = np.empty(WORK)
        ints = np.empty(6, dtype=LAPACK_INT)
        ints[0], ints[1], ints[2], ints[3], ints[4], ints[5] = n, n, 1, 1, WORK, 0
        flags = np.empty(2, dtype=np.uint8)
        flags[0], flags[1] = 78, 78  # 'N', 'N': no eigenvectors
        _dgeev(matrix, wr, wi, work, ints, flags)  # type: ignore[call-arg]
        return int(ints[5])

    return impl
