"""Sparse LDLᵀ without pivoting whose trailing block is dense (BLAS 3), private module.

On expander-like graphs almost every entry of the fill-reducing factor lies in
a dense trailing block: on an Erdős–Rényi graph of 10⁴ followers (mean degree
6, 1 % pinned) AMD's L has 6.2 M entries, 6.0 M of them in the last 3,467
columns, and CHOLMOD's simplicial LDLᵀ (:class:`~hinf_tracking.spectral._ldl.Ldl`)
spends 13-15 s there at about 1 GFlop/s.  :class:`TailLdl` keeps CHOLMOD's
ordering and symbolic analysis and computes the same factor in two parts:

* the **head** (the columns before the tail, :func:`dense_tail`) by levels:
  a level is the set of head columns not yet eliminated that come before
  every neighbour they have in the current Schur complement (their rows hold
  nothing left of the diagonal).  They are pairwise non-adjacent, so they are
  eliminated together (a diagonal pivot block, sparse products), and a
  column never touches one that comes before it: the factor is the one of
  the ordering itself (same fill), only the order of the floating-point
  operations differs;
* the **tail** by a recursive blocked LDLᵀ without pivoting (TRSM and GEMM).

Every entry is still an inner product ``a_ij - Σ_k l_ik d_k l_jk`` evaluated
in some order, with the products formed as ``l_ik w_kj`` where ``w_kj`` is
the value ``d_k l_jk`` before its division by ``d_k``: one rounding more per
term than in the simplicial code, which :meth:`TailLdl.factors` adds to the
row lengths for the a-posteriori bound of ``_blocks.SparseBlock.inertia_mu``
(Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., Thm 9.3:
the bound holds for any order of the inner products).
"""

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.linalg.blas import dgemm, dtrsm

from .._threads import large_dense

__all__ = []  # private module

#: the dense tail: the trailing run of columns of L whose counts are at
#: least this share of the entries they could hold
TAIL_DENSITY = 0.5
#: a tail shorter than this, or with a smaller share of the flops ``Σ c_k²``,
#: is left to CHOLMOD's simplicial code (a 2-D mesh of 10⁵ followers: a
#: tail of 835 columns with 20 % of the flops, and a head of 1,385 levels)
TAIL_MIN = 800
TAIL_SHARE = 0.9
#: a head that needs more levels than this is left to CHOLMOD (each level
#: costs a few sparse products; a path-like head would need one per column)
LEVELS_MAX = 300
#: head rows of W (the values of L's entries in tail rows before division)
#: with more entries than this go into the tail's update by GEMM
HEAVY_ROW = 256
#: columns of the base case of the recursive dense LDLᵀ
_BASE = 96


def tail_factor(M, symbolic):
    """A :class:`TailLdl` on CHOLMOD's analysis `symbolic` of M when its dense
    tail has at least :data:`TAIL_MIN` columns and :data:`TAIL_SHARE` of the
    flops, and its head at most :data:`LEVELS_MAX` levels, else None."""
    if symbolic.counts is None:
        return None
    k = dense_tail(symbolic.counts)
    sq = symbolic.counts.astype(float) ** 2
    if symbolic.n - k < TAIL_MIN or np.sum(sq[k:]) < TAIL_SHARE * np.sum(sq):
        return None
    tail = TailLdl(M, symbolic, k)
    if count_levels(tail.shifted(0.0), k, LEVELS_MAX) > LEVELS_MAX:
        return None
    return tail


def dense_tail(counts):
    """First column of the dense tail of L: the longest trailing run of
    columns j whose count is at least :data:`TAIL_DENSITY` of ``n - j``."""
    n = counts.size
    bad = np.flatnonzero(counts < TAIL_DENSITY * (n - np.arange(n)))
    return int(bad[-1] + 1) if bad.size else 0


def _base_ldl(A, d, j0, j1):
    """Unblocked LDLᵀ of ``A[j0:j1, j0:j1]`` in place (lower part read); False
    after an exactly zero pivot."""
    for j in range(j0, j1):
        dj = A[j, j]
        if dj == 0.0 or not np.isfinite(dj):
            return False
        d[j] = dj
        w = A[j + 1:j1, j].copy()
        col = w / dj
        A[j + 1:j1, j + 1:j1] -= np.outer(col, w)
        A[j + 1:j1, j] = col
    return True


def dense_ldl(A, d, j0=0, j1=None):
    """Recursive LDLᵀ without pivoting of ``A[j0:j1, j0:j1]`` in place.

    A is Fortran-ordered; its lower part is read and becomes the unit lower
    factor (strictly below the diagonal), d the pivots.  Each half: the
    leading half recursively, ``W = A21 L11⁻ᵀ`` (TRSM), ``L21 = W / d1``,
    ``A22 -= L21 Wᵀ`` (GEMM), the trailing half recursively.  False after an
    exactly zero pivot.
    """
    j1 = A.shape[0] if j1 is None else j1
    if j1 - j0 <= _BASE:
        return _base_ldl(A, d, j0, j1)
    m = j0 + (j1 - j0) // 2
    if not dense_ldl(A, d, j0, m):
        return False
    W = dtrsm(1.0, A[j0:m, j0:m], A[m:j1, j0:m], side=1, lower=1, trans_a=1, diag=1)
    L21 = W / d[j0:m]
    A[m:j1, j0:m] = L21
    A[m:j1, m:j1] -= L21 @ W.T
    return dense_ldl(A, d, m, j1)


class _Level:
    """One level of the head: pivots I (positions), and the columns of L below
    them, on the head rows `rows` (``Lh``) and on the tail rows `trows`
    (``Lt``, tail positions), both CSR."""

    def __init__(self, I, rows, Lh, trows, Lt):
        self.I, self.rows, self.Lh, self.trows, self.Lt = I, rows, Lh, trows, Lt


def _compact(mat):
    """``(rows with an entry, mat restricted to them)`` of a CSR matrix."""
    rows = np.flatnonzero(np.diff(mat.indptr))
    return rows, mat[rows]


def _divide_columns(mat, d):
    """``mat diag(d)⁻¹`` for CSR `mat`, each entry one division."""
    out = mat.copy()
    out.data = out.data / d[out.indices]
    return out


def _level(H):
    """``(I, R)``: the columns of the current head H whose rows hold nothing
    left of the diagonal (eliminated now) and the others."""
    H.sort_indices()
    low = sp.tril(H, k=-1, format="csr")
    mask = np.diff(low.indptr) == 0
    return np.flatnonzero(mask), np.flatnonzero(~mask)


def eliminate_head(A, k):
    """The head of ``A = P (M - sI) Pᵀ`` (CSR) by levels (module docstring).

    Returns
    -------
    levels : list of _Level, or None after an exactly zero pivot
    d : ndarray
        The head's pivots, by position.
    T : ndarray
        The tail's Schur complement (Fortran order).
    """
    H, X = A[:k, :k].tocsr(), A[:k, k:].tocsr()
    alive = np.arange(k)
    d_head = np.empty(k)
    levels, lts, ws = [], [], []
    while alive.size:
        I, R = _level(H)
        d = H.diagonal()[I]
        if not np.all(d != 0.0) or not np.all(np.isfinite(d)):
            return None, d_head, None
        H_R = H[R]
        H_RI, X_I = H_R[:, I], X[I]
        Lh = _divide_columns(H_RI.tocsr(), d)
        Lt = _divide_columns(X_I.T.tocsr(), d)
        H = (H_R[:, R] - Lh @ H_RI.T).tocsr()
        X = (X[R] - Lh @ X_I).tocsr()
        lts.append(Lt)
        ws.append(X_I)
        rows, Lh_c = _compact(Lh)
        trows, Lt_c = _compact(Lt)
        levels.append(_Level(alive[I], alive[R][rows], Lh_c, trows, Lt_c))
        d_head[alive[I]] = d
        alive = alive[R]
    return levels, d_head, _tail_block(A[k:, k:], lts, ws)


def _tail_block(A22, lts, ws):
    """``A22 - Σ Lt W`` dense (Fortran order): the tail is only written by the
    head, so its updates are summed once, the columns with more than
    :data:`HEAVY_ROW` tail entries by one GEMM, the others by a sparse product."""
    n_t = A22.shape[0]
    T = np.zeros((n_t, n_t), order="F")
    a22 = A22.tocoo()
    T[a22.row, a22.col] = a22.data
    if not lts:
        return T
    L, W = sp.hstack(lts, format="csc"), sp.vstack(ws, format="csr")
    heavy = np.diff(W.indptr) > HEAVY_ROW
    if np.any(heavy):
        T = dgemm(-1.0, L[:, heavy].toarray(), W[heavy].toarray(), beta=1.0, c=T,
                  overwrite_c=True)
    light = (L[:, ~heavy] @ W[~heavy]).tocoo()
    T[light.row, light.col] -= light.data
    return T


def count_levels(A, k, limit):
    """Levels the head of A needs (structure only: no cancellation), or
    ``limit + 1`` once there are more than `limit`."""
    H = sp.csr_matrix(A[:k, :k], dtype=float, copy=True)
    H.data = np.ones_like(H.data)
    levels = 0
    while H.shape[0]:
        levels += 1
        if levels > limit:
            break
        I, R = _level(H)
        H_R = H[R]
        H_RI = H_R[:, I]
        H = (H_R[:, R] + H_RI @ H_RI.T).tocsr()
        H.data = np.ones_like(H.data)
    return levels


class TailLdl:
    """``P (M - sI) Pᵀ = L D Lᵀ`` without pivoting, head by levels and a dense
    tail (module docstring), for many shifts s.

    Parameters
    ----------
    M : scipy.sparse matrix
        Symmetric.
    symbolic : Ldl
        CHOLMOD's analysis of M (its ``perm`` and ``counts`` are used).
    k : int
        First column of the dense tail (:func:`dense_tail`).

    Attributes ``n``, ``order``, ``nnz``, ``flops`` and ``shift`` and the methods
    ``factor``, ``solve`` and ``factors`` are those of ``Ldl``; ``tail_flops`` is
    the share of ``flops`` from column k on.
    """

    def __init__(self, M, symbolic, k):
        self.n, self.k = symbolic.n, int(k)
        self.order = "AMD"
        self.how = "the head by levels, the dense tail by BLAS-3 LDLᵀ"
        self.nnz, self.flops = symbolic.nnz, symbolic.flops
        self.tail_flops = float(np.sum(symbolic.counts[k:].astype(float) ** 2))
        self.perm = symbolic.perm
        # the lower triangle of M, as CHOLMOD reads it, mirrored (D̆ may be
        # symmetric only to rounding), with every diagonal entry stored (an
        # exactly zero one is dropped by sparse arithmetic)
        low = sp.tril(sp.csr_matrix(M)[self.perm][:, self.perm], k=-1, format="coo")
        n = self.n
        rows = np.concatenate([low.row, low.col, np.arange(n)])
        cols = np.concatenate([low.col, low.row, np.arange(n)])
        vals = np.concatenate([low.data, low.data, M.diagonal()[self.perm]])
        self._Mp = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
        self._Mp.sort_indices()
        pos = np.repeat(np.arange(n), np.diff(self._Mp.indptr))
        self._diag = np.flatnonzero(pos == self._Mp.indices)
        self.shift = None
        self._levels = self._d = self._LT = None

    def shifted(self, s):
        """``P (M - sI) Pᵀ`` (CSR)."""
        A = self._Mp.copy()
        A.data[self._diag] -= s
        return A

    def factor(self, s):
        """Numeric factorisation at shift s; False after an exactly zero pivot."""
        if self.shift == s:
            return True
        self.shift = None
        self._levels = self._d = self._LT = None
        with large_dense():          # the GEMMs of the tail, even inside a window
            levels, d_head, T = eliminate_head(self.shifted(s), self.k)
            if levels is None:
                return False
            d_tail = np.empty(self.n - self.k)
            if not dense_ldl(T, d_tail):
                return False
        self._levels = levels
        self._d = np.concatenate([d_head, d_tail])
        self._LT = np.tril(T, -1)
        np.fill_diagonal(self._LT, 1.0)
        self.shift = s
        return True

    def _current(self):
        if self.shift is None:
            raise RuntimeError("no factorisation: the last factor() failed or none was made")

    def solve(self, X):
        """``(M - sI)⁻¹ X`` with the factorisation at ``self.shift``."""
        self._current()
        X = np.asarray(X, dtype=float)
        Y = X.reshape(self.n, -1)[self.perm].copy()
        k = self.k
        for lv in self._levels:                    # L z = b
            zI = Y[lv.I]
            Y[lv.rows] -= lv.Lh @ zI
            Y[k + lv.trows] -= lv.Lt @ zI
        Y[k:] = sla.solve_triangular(self._LT, Y[k:], lower=True, unit_diagonal=True,
                                     check_finite=False)
        Y /= self._d[:, None]                       # D w = z
        Y[k:] = sla.solve_triangular(self._LT, Y[k:], lower=True, trans="T",
                                     unit_diagonal=True, check_finite=False)
        for lv in reversed(self._levels):          # Lᵀ x = w
            Y[lv.I] -= lv.Lh.T @ Y[lv.rows] + lv.Lt.T @ Y[k + lv.trows]
        out = np.empty_like(Y)
        out[self.perm] = Y
        return out.reshape(X.shape)

    def factors(self):
        """(|L| as a LinearOperator, d, the entries of each row of L plus 2)
        of the current factorisation; the 2 pay the extra rounding per term
        (module docstring)."""
        self._current()
        n, k, levels = self.n, self.k, self._levels
        absT = np.abs(self._LT)

        def mv(v):
            v = np.asarray(v, dtype=float).ravel()
            out = v.copy()
            out[k:] = absT @ v[k:]
            for lv in levels:
                vI = v[lv.I]
                out[lv.rows] += abs(lv.Lh) @ vI
                out[k + lv.trows] += abs(lv.Lt) @ vI
            return out

        def rmv(w):
            w = np.asarray(w, dtype=float).ravel()
            out = w.copy()
            out[k:] = absT.T @ w[k:]
            for lv in levels:
                out[lv.I] += abs(lv.Lh).T @ w[lv.rows] + abs(lv.Lt).T @ w[k + lv.trows]
            return out

        rows = np.ones(n, dtype=np.int64)
        rows[k:] = np.arange(1, n - k + 1)
        for lv in levels:
            np.add.at(rows, lv.rows, np.diff(lv.Lh.indptr))
            np.add.at(rows, k + lv.trows, np.diff(lv.Lt.indptr))
        op = spla.LinearOperator((n, n), matvec=mv, rmatvec=rmv, dtype=float)
        return op, self._d, rows + 2
