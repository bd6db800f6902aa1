"""Sparse LDLᵀ without pivoting (CHOLMOD through cvxopt), private module.

``Ldl`` factorises ``P (M - sI) Pᵀ = L D Lᵀ`` for many shifts s of one
matrix M of :mod:`hinf_tracking.spectral.spectrum` (one ordering and one symbolic
analysis, then a numeric factorisation per shift); ``_symbolic_arrays`` reads
the column counts of L and the ordering from CHOLMOD's symbolic factor, before
any numeric work; ``_CholmodOptions`` selects the simplicial LDLᵀ for a call.
``Ldl.factors`` gives what the a-posteriori bound of
``_blocks.SparseBlock.inertia_mu`` needs; ``_ldl_tail.TailLdl`` has the same
interface for factors whose entries lie mostly in a dense trailing block.
"""

import ctypes

import numpy as np
import scipy.sparse as sp

__all__ = []  # private module


class _CholmodOptions:
    """cvxopt.cholmod.options['supernodal'] = 0 (simplicial LDLᵀ, D of any
    sign) for the duration of a call; the caller's options are restored."""

    def __enter__(self):
        from cvxopt import cholmod
        self.opts = cholmod.options
        self.had = "supernodal" in self.opts
        self.old = self.opts.get("supernodal")
        self.opts["supernodal"] = 0
        return cholmod

    def __exit__(self, *exc):
        if self.had:
            self.opts["supernodal"] = self.old
        else:
            self.opts.pop("supernodal", None)


class _FactorHeader(ctypes.Structure):
    # the leading fields of CHOLMOD's cholmod_factor (unchanged since CHOLMOD 1.0)
    _fields_ = [("n", ctypes.c_size_t), ("minor", ctypes.c_size_t),
                ("Perm", ctypes.c_void_p), ("ColCount", ctypes.c_void_p)]


def _symbolic_arrays(F, n):
    """``(column counts of L, permutation)`` from CHOLMOD's symbolic analysis,
    read from the factor object; None when the object does not look like a
    symbolic CHOLMOD factor of order n with 64-bit counts whose column k
    holds at most n - k entries and a permutation of 0..n-1 (then the caller
    falls back to the envelope rule)."""
    try:
        api = ctypes.pythonapi
        api.PyCapsule_GetName.restype = ctypes.c_char_p
        api.PyCapsule_GetName.argtypes = [ctypes.py_object]
        api.PyCapsule_GetPointer.restype = ctypes.c_void_p
        api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
        name = api.PyCapsule_GetName(F)
        if not name or not name.startswith(b"CHOLMOD FACTOR"):
            return None
        head = _FactorHeader.from_address(api.PyCapsule_GetPointer(F, name))
        if head.n != n or not head.ColCount or not head.Perm:
            return None
        counts = np.ctypeslib.as_array((ctypes.c_int64 * n).from_address(head.ColCount))
        counts = np.array(counts, dtype=np.int64)
        perm = np.ctypeslib.as_array((ctypes.c_int64 * n).from_address(head.Perm))
        perm = np.array(perm, dtype=np.int64)
    except (AttributeError, TypeError, ValueError):       # pragma: no cover
        return None
    if np.any(counts < 1) or np.any(counts > n - np.arange(n)):
        return None
    if not np.array_equal(np.sort(perm), np.arange(n)):    # pragma: no cover
        return None
    return counts, perm


class Ldl:
    """``P (M - sI) Pᵀ = L D Lᵀ`` without pivoting, for many shifts s.

    CHOLMOD's simplicial LDLᵀ (through cvxopt, a dependency of the package):
    one fill-reducing AMD ordering P and one symbolic analysis for every
    shift (the pattern of ``M - sI`` does not depend on s), then a numeric
    factorisation per shift.  ``nnz``/``flops`` are the entries of L and
    ``Σ_k c_k²`` (c_k: column counts) known from the symbolic analysis,
    before any numeric work; None when they could not be read.
    """

    def __init__(self, M, natural=False):
        from cvxopt import matrix
        n = M.shape[0]
        self.order = "natural" if natural else "AMD"
        self.how = "CHOLMOD"
        low = sp.tril(M, k=-1, format="coo")
        self.n = n
        self._diag = np.asarray(M.diagonal(), dtype=float).ravel()
        self._low = np.asarray(low.data, dtype=float)
        self._I = matrix(np.concatenate([np.arange(n), low.row]).astype(np.int64))
        self._J = matrix(np.concatenate([np.arange(n), low.col]).astype(np.int64))
        with _CholmodOptions() as cholmod:
            if natural:
                self._F = cholmod.symbolic(self._matrix(0.0),
                                           p=matrix(np.arange(n, dtype=np.int64)))
            else:
                self._F = cholmod.symbolic(self._matrix(0.0))
        arrays = _symbolic_arrays(self._F, n)
        #: column counts of L and the fill-reducing permutation (None: unreadable)
        self.counts, self.perm = (None, None) if arrays is None else arrays
        counts = self.counts
        self.nnz = None if counts is None else int(np.sum(counts))
        self.flops = None if counts is None else float(np.sum(counts.astype(float) ** 2))
        self.shift = None           # the shift of the current numeric factorisation

    def _matrix(self, s):
        from cvxopt import matrix, spmatrix
        vals = np.concatenate([self._diag - s, self._low])     # explicit zeros kept
        return spmatrix(matrix(vals), self._I, self._J, (self.n, self.n))

    def factor(self, s):
        """Numeric factorisation at shift s; False after an exactly zero pivot."""
        if self.shift == s:
            return True
        self.shift = None
        with _CholmodOptions() as cholmod:
            try:
                cholmod.numeric(self._matrix(s), self._F)
            except ArithmeticError:
                return False
        self.shift = s
        return True

    def solve(self, X):
        """``(M - sI)⁻¹ X`` with the factorisation at ``self.shift``."""
        from cvxopt import cholmod, matrix
        X = np.asarray(X, dtype=float)
        B = matrix(np.asfortranarray(X.reshape(self.n, -1)))
        cholmod.solve(self._F, B)
        return np.array(B).reshape(X.shape)

    def factors(self):
        """(|L| as CSC with L's unit diagonal, d, the entries of each row of L)
        of the current factorisation.

        cvxopt's ``getfactor`` moves the numeric values out of the factor
        object, so the factorisation must be recomputed before another solve.
        """
        from cvxopt import cholmod
        Lc = cholmod.getfactor(self._F)
        self.shift = None
        colptr, rowind, vals = Lc.CCS
        n = self.n
        indptr = np.frombuffer(colptr, dtype=np.int64) if colptr.typecode == "i" \
            else np.array(colptr, dtype=np.int64).ravel()
        indices = np.frombuffer(rowind, dtype=np.int64) if rowind.typecode == "i" \
            else np.array(rowind, dtype=np.int64).ravel()
        data = np.abs(np.frombuffer(vals, dtype=float))
        first = indptr[:-1]
        if not np.array_equal(indices[first], np.arange(n)):   # pragma: no cover
            raise RuntimeError("CHOLMOD's L does not start each column at the diagonal")
        # simplicial LDLᵀ keeps D on L's diagonal
        d = np.frombuffer(vals, dtype=float)[first].copy()
        data[first] = 1.0
        absL = sp.csc_matrix((data, indices, indptr), shape=(n, n))
        return absL, d, np.bincount(indices, minlength=n)
