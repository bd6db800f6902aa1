"""Numeric helpers of :mod:`hinf_tracking.spectral.spectrum` (private module).

Lanczos starting vectors, Rayleigh-Ritz with Kahan's residual bound and a
rounding allowance, ∞-norms, Gershgorin bounds, the reverse Cuthill-McKee
envelope of a block and ``M = κ (I - D̆)`` (the progress bars are
``_progress``'s).  The seed :data:`SEED` of every starting vector is defined
here once.  The names are the internal API of the private modules of
:mod:`hinf_tracking.spectral` (``_assembly``, ``_blocks``, ``_block_extremes``,
``_matvec_windows``), hence without a leading underscore.
"""

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
import scipy.sparse.linalg as spla

from .._constants import EPS as _EPS

__all__ = []  # private module

#: seed of every random starting vector: reproducible answers
SEED = 20130101


def higham_gamma(k):
    """Higham's ``γ_k = k eps / (1 - k eps)``: the relative error bound of a
    sum or inner product of k terms (*Accuracy and Stability*, §3.1)."""
    return k * _EPS / (1.0 - k * _EPS)


def counting_operator(mat, bar):
    """A LinearOperator for ``mat`` that ticks `bar` on every product."""
    def mv(x):
        bar.update(1 if x.ndim == 1 else x.shape[1])
        return mat @ x
    return spla.LinearOperator(mat.shape, matvec=mv, matmat=mv, dtype=float)


def start_vector(n, positive=False):
    """A unit starting vector of length n from :data:`SEED` (entrywise positive on request)."""
    rng = np.random.default_rng(SEED)
    v = rng.random(n) + 0.5 if positive else rng.standard_normal(n)
    return v / np.linalg.norm(v)


def rayleigh_ritz(mat, X, norm_a):
    """Ritz values and vectors of symmetric `mat` on range(X), with the
    residual norm ``‖R‖₂`` (Kahan) plus a rounding allowance."""
    Q, _ = np.linalg.qr(X)
    AQ = mat @ Q
    H = Q.T @ AQ
    theta, W = np.linalg.eigh((H + H.T) / 2.0)
    V = Q @ W
    R = AQ @ W - V * theta
    row = int(np.max(np.diff(mat.indptr))) if sp.issparse(mat) else mat.shape[0]
    slack = 4.0 * (row + Q.shape[1]) * _EPS * norm_a
    return theta, V, R, slack


def rayleigh_lower(mat, y, row):
    """A rigorous lower bound on λ_max of the symmetric `mat` with nonnegative
    entries: ``λ_max >= yᵀ A y / yᵀ y`` for every y ≠ 0, evaluated with its
    rounding bounded.

    ``A y`` is computed with ``|fl(Ay) - Ay| <= γ_{row} |A| |y|`` (``|A| = A``
    here); the products ``y_i (Ay)_i`` and ``y_i²`` each carry a relative
    error of eps, and both sums are correctly rounded (:func:`math.fsum`).
    """
    import math

    y = np.asarray(y, float)
    Ay = mat @ y
    g = higham_gamma(row + 2)
    prod = y * Ay
    num = math.fsum(prod)
    err = (g * math.fsum(np.abs(y) * np.abs(Ay)) * (1.0 + g) + _EPS * math.fsum(np.abs(prod))
           + _EPS * abs(num))
    den = math.fsum(y * y) * (1.0 + 2.0 * _EPS)
    low = num - err
    if not (den > 0 and np.isfinite(low) and low > 0):
        return -np.inf          # (only positive bounds are needed: λ_max near 1)
    return low / den * (1.0 - 2.0 * _EPS)



def kahan_bound(R, cols, slack):
    """``‖R[:, cols]‖₂ + slack``: Kahan's bound for the Ritz values of `cols` (0 for none)."""
    if len(cols) == 0:
        return 0.0
    sub = R[:, cols]
    return float(np.linalg.norm(sub, 2)) + slack


def inf_norm(mat):
    """``‖mat‖∞`` (largest absolute row sum) of a dense or sparse matrix."""
    if sp.issparse(mat):
        return float(np.max(np.asarray(abs(mat).sum(axis=1)).ravel()))
    return float(np.max(np.sum(np.abs(mat), axis=1)))


def gershgorin(mat):
    """(min_i a_ii - r_i, max_i a_ii + r_i) of a symmetric block, widened by
    the rounding of the row sums and of the subtraction (``γ_{row+3} (|a_ii| +
    r_i)``: on a regular graph the bound is attained)."""
    diag = np.asarray(mat.diagonal()).ravel()
    if sp.issparse(mat):
        radius = np.asarray(abs(mat).sum(axis=1)).ravel() - np.abs(diag)
        row = int(np.max(np.diff(sp.csr_matrix(mat).indptr))) if mat.shape[0] else 0
    else:
        radius = np.sum(np.abs(mat), axis=1) - np.abs(diag)
        row = mat.shape[1]
    slack = higham_gamma(row + 3) * (np.abs(diag) + np.abs(radius))
    return float(np.min(diag - radius - slack)), float(np.max(diag + radius + slack))


def rcm_envelope(mat):
    """Reverse Cuthill-McKee permutation, bandwidth and envelope size (strictly
    lower profile entries) of a sparse symmetric matrix."""
    csr = mat.tocsr()
    perm = csgraph.reverse_cuthill_mckee(csr, symmetric_mode=True)
    pm = csr[perm][:, perm].tocsr()
    counts = np.diff(pm.indptr)
    rows = np.flatnonzero(counts)
    first = np.minimum.reduceat(pm.indices, pm.indptr[:-1][rows])
    env = int(np.sum(np.maximum(rows - first, 0)))
    coo = pm.tocoo()
    bw = int(np.max(np.abs(coo.row - coo.col))) if coo.nnz else 0
    return perm, pm, bw, env


def factor_rows(M):
    """Rows of a square matrix (the diagonal entries of its factor L)."""
    return M.shape[0]


def m_matrix(D, kappa):
    """``M = κ (I - D)`` (CSR, sorted indices)."""
    M = (kappa * (sp.identity(D.shape[0], format="csr") - D)).tocsr()
    M.sort_indices()
    return M
