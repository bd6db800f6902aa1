"""A spectrum oracle for the symmetric matrix D̆ of large sparse follower graphs.

:class:`BreveSpectrum` answers three questions about the eigenvalues λ_i of
``D̆ = I - M / κ`` (``M = L_f + diag(c)``, see :mod:`hinf_tracking.topology`)
without ever forming D̆ densely when it is large:

* where the extreme eigenvalues are (:meth:`BreveSpectrum.extremes`, with an
  interval that contains each, and :meth:`BreveSpectrum.gap` for
  ``1 - λ_max`` to high *relative* accuracy),
* how many eigenvalues lie below a point or in an interval
  (:meth:`BreveSpectrum.count_below`, :meth:`BreveSpectrum.count_in`,
  :meth:`BreveSpectrum.inertia`), and
* every eigenvalue in a window (:meth:`BreveSpectrum.eigenvalues_in`).

D̆ is block diagonal up to a permutation, one block per follower component.
Each block gets a *route*:

``"dense"``
    At most ``dense_max`` rows (or dense input): LAPACK ``eigvalsh``.  All
    eigenvalues are known; counts are read off them.
``"banded"`` / ``"factor"``
    The block's LDLᵀ factor L in a fill-reducing (AMD) order holds at most
    ``fill_budget`` entries and costs at most ``flop_budget`` (``Σ c_k²``,
    c_k the column counts), both known from CHOLMOD's symbolic analysis
    *before* any numeric factorisation is attempted (when the counts cannot
    be read, the reverse Cuthill-McKee envelope, which bounds the fill in RCM
    order, is compared with ``fill_budget`` instead).  Graphs whose RCM
    bandwidth already says that a separator would fill more than
    ``fill_budget`` skip the symbolic analysis.  ``"banded"`` when, moreover,
    the RCM bandwidth is at most
    :data:`~hinf_tracking.topology.BANDED_EIG_MAX_BANDWIDTH`.  Counts are
    Sylvester inertias of LDLᵀ factorisations without pivoting (CHOLMOD's
    simplicial LDLᵀ through cvxopt, one ordering and one symbolic analysis for
    all shifts); eigenvalues come from shift-invert Lanczos (ARPACK) and
    block shift-invert subspace iteration on the same factorisations,
    checked against the counts.  On 2-D geometric graphs L has O(N log N)
    entries (RCM's envelope grows as N^1.5).
``"matvec"``
    Everything else (expander-like graphs: Erdős–Rényi...), where a
    factorisation fills in.  Only products with D̆ are used: Lanczos at the
    ends of the spectrum, Chebyshev-filtered Lanczos inside.  Counting is not
    available (:meth:`~BreveSpectrum.count_below` raises).

What is proven, and how it is labelled
--------------------------------------
Every interval comes with a ``how`` text and a ``rigorous`` flag.

* A Ritz pair (θ, x), ``‖x‖ = 1``, ``r = ‖Ax - θx‖`` proves an eigenvalue in
  ``[θ - r, θ + r]``.  For k orthonormal Ritz vectors X with
  ``R = AX - XΘ``, Kahan's theorem gives k eigenvalues, *counted with
  multiplicity*, within ``‖R‖₂`` of the k Ritz values.  The residuals are
  computed in floating point; a rounding allowance of a few ``eps ‖A‖`` is
  added.  These bounds are labelled "residual".
* That a Ritz value is the *extreme* eigenvalue needs more: an inertia count
  (routes dense/banded/factor; for λ_max also the Collatz-Wielandt bounds
  ``min_i (My)_i / y_i <= μ_min(M) <= max_i (My)_i / y_i`` for y > 0, M being
  an M-matrix when D̆ >= 0, which need no count), or, on the matvec route, the Collatz-Wielandt
  bound ``λ_max = ρ(D̆) <= max_i (D̆ y)_i / y_i`` for any positive y (D̆ is
  entrywise nonnegative) and, for λ_min, the bound
  ``μ_max(M) <= ρ(|M|)`` (again Collatz-Wielandt) together with Gershgorin's
  theorem.  The λ_min bound from ``ρ(|M|)`` is tight only for bipartite
  follower graphs.
* An inertia count from computed factors ``P A Pᵀ + E = L D Lᵀ`` without
  pivoting (P a symmetric permutation; E symmetric, since it is defined by
  the computed factors) is the exact count of the perturbed matrix
  ``A + PᵀEP``, with ``‖E‖₂ <= γ_{k+2} ‖|L| |D| |Lᵀ|‖₂`` (Higham, *Accuracy
  and Stability of Numerical Algorithms*, Thm. 9.3; k = longest row of L).
  That bound is evaluated a posteriori with two sparse products and reported as the
  ``margin`` of :class:`Inertia`: the count is exact for every point farther
  than ``margin`` from all eigenvalues (Weyl).  The margin is small near the
  ends of the spectrum (the shifted matrix is nearly definite) and can grow
  for shifts deep inside a large spectrum (small pivots); it is always
  reported, never hidden.
* Dense ``eigvalsh`` is backward stable: the computed eigenvalues are exact
  for ``A + E``, ``‖E‖₂ <= p(n) eps ‖A‖``; ``p(n) = n`` is used (LAPACK's
  bound is a modest polynomial; this is the standard, not a proof).

Examples
--------
>>> import hinf_tracking.topology as top
>>> from hinf_tracking.graphs import ring_adjacency
>>> from hinf_tracking.spectrum import BreveSpectrum
>>> adj = ring_adjacency(3000, pin_weight=0.01)
>>> spec = BreveSpectrum.from_adjacency(adj, h=0.2, progress=False)
>>> spec.route
'banded'
>>> lo, hi = spec.extremes()
>>> hi.rigorous, hi.lo <= hi.value <= hi.hi < 1.0
(True, True)
>>> spec.count_in(-1.0, 1.0) == spec.n
True
"""

import ctypes
import dataclasses
import sys

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
import scipy.sparse.linalg as spla

from ._threads import single_threaded_blas
from ._validation import (as_choice, as_positive_float, as_positive_int, as_square,
                          check_finite)
from .exceptions import DimensionError, InputTypeError, ParameterError
from .topology import BANDED_EIG_MAX_BANDWIDTH, d_breve, kappa0

__all__ = [
    "BreveSpectrum",
    "Enclosure",
    "Inertia",
    "WindowEigenvalues",
    "BlockInfo",
    "ROUTES",
    "DENSE_MAX",
    "FILL_BUDGET",
    "FLOP_BUDGET",
]

#: the routes, cheapest first
ROUTES = ("dense", "banded", "factor", "matvec")
#: blocks with at most this many rows are solved densely
DENSE_MAX = 2000
#: most entries of L (fill-reducing order, symbolic analysis) a factorisation may hold
FILL_BUDGET = 20_000_000
#: most work Σ c_k² (column counts c_k of L) of one factorisation
FLOP_BUDGET = 1e9

_EPS = np.finfo(float).eps
_MAX_WINDOW = 2000          # eigenvalues one Lanczos window may return
_WINDOW_TOL = 1e-10         # ARPACK tolerance in windows (refined and bounded afterwards)
_NCV_FACTOR = 2            # ARPACK subspace: ncv = factor * k + 1
#: (ARPACK tolerance, restarts) tried in turn at the ends of the spectrum
_EXTREME_TRIES = ((1e-12, 12), (1e-4, 80))
_SEED = 20130101            # fixed starting vectors: reproducible answers
_MIN_SPARSE = 64            # smaller blocks are always dense, whatever the route


# --------------------------------------------------------------------------
# result types
# --------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Enclosure:
    """An interval ``[lo, hi]`` that contains one quantity, and how we know.

    Attributes
    ----------
    lo, hi : float
        The bounds.  When ``rigorous`` is True the quantity certainly lies in
        ``[lo, hi]`` (up to the stated rounding allowances); otherwise one of
        the two bounds is an estimate, as ``how`` says.
    value : float
        Best estimate of the quantity.
    how : str
        Which argument gives each bound.
    rigorous : bool
    """

    lo: float
    hi: float
    value: float
    how: str
    rigorous: bool

    @property
    def width(self):
        """``hi - lo``."""
        return self.hi - self.lo

    def __contains__(self, x):
        return self.lo <= x <= self.hi


@dataclasses.dataclass(frozen=True)
class Inertia:
    """Sylvester inertia of ``D̆ - x I``: eigenvalues below, at and above x.

    Attributes
    ----------
    negative, zero, positive : int
        Numbers of eigenvalues ``< x``, ``== x`` and ``> x`` of a matrix
        within ``margin`` (2-norm) of D̆.
    margin : float
        The counts are exact for D̆ itself whenever no eigenvalue of D̆ lies
        within ``margin`` of x (Weyl's theorem).
    how : str
    """

    negative: int
    zero: int
    positive: int
    margin: float
    how: str


@dataclasses.dataclass(frozen=True, eq=False)
class WindowEigenvalues:
    """Eigenvalues of D̆ found in a window ``[a, b]``, with multiplicity.

    Attributes
    ----------
    values : ndarray
        Ascending.
    errors : ndarray
        ``errors[k]`` bounds ``|values[k] - λ|`` for distinct eigenvalues λ
        (Kahan's theorem; dense route: the backward-error bound).
    count : int or None
        Exact number of eigenvalues in ``[a, b]`` from inertia counts (None on
        the matvec route).
    complete : bool
        True when ``len(values) == count`` and every value is farther from the
        window's ends than its error plus the count margin, which proves that
        no eigenvalue was missed or counted twice.
    how : str
    """

    values: np.ndarray
    errors: np.ndarray
    count: object
    complete: bool
    how: str

    def __len__(self):
        return len(self.values)


@dataclasses.dataclass(frozen=True)
class BlockInfo:
    """One diagonal block of D̆ (a union of follower components).

    Attributes
    ----------
    size : int
        Rows of the block (for the dense route: all dense components together).
    components : int
        Follower components in the block.
    route : str
        One of :data:`ROUTES`.
    reason : str
    bandwidth, envelope : int or None
        Reverse Cuthill-McKee bandwidth and envelope (sparse blocks only).
    fill : int or None
        Entries of the LDLᵀ factor L in the fill-reducing order (blocks whose
        symbolic analysis was done).
    """

    size: int
    components: int
    route: str
    reason: str
    bandwidth: object = None
    envelope: object = None
    fill: object = None


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------

def _want_progress(progress):
    if progress is None:
        return bool(getattr(sys.stderr, "isatty", lambda: False)())
    if not isinstance(progress, bool):
        raise InputTypeError(f"progress must be None, True or False, got {progress!r}")
    return progress


class _Bar:
    """A tqdm bar, or nothing."""

    def __init__(self, enabled, **kw):
        self.bar = None
        if enabled:
            from tqdm.auto import tqdm
            self.bar = tqdm(file=sys.stderr, leave=False, **kw)

    def update(self, k=1):
        if self.bar is not None:
            self.bar.update(k)

    def close(self):
        if self.bar is not None:
            self.bar.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _operator(mat, bar):
    """A LinearOperator for ``mat`` that ticks `bar` on every product."""
    def mv(x):
        bar.update(1 if x.ndim == 1 else x.shape[1])
        return mat @ x
    return spla.LinearOperator(mat.shape, matvec=mv, matmat=mv, dtype=float)


def _start_vector(n, positive=False):
    rng = np.random.default_rng(_SEED)
    v = rng.random(n) + 0.5 if positive else rng.standard_normal(n)
    return v / np.linalg.norm(v)


def _rayleigh_ritz(mat, X, norm_a):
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


def _kahan(R, cols, slack):
    if len(cols) == 0:
        return 0.0
    sub = R[:, cols]
    return float(np.linalg.norm(sub, 2)) + slack


def _inf_norm(mat):
    if sp.issparse(mat):
        return float(np.max(np.asarray(abs(mat).sum(axis=1)).ravel()))
    return float(np.max(np.sum(np.abs(mat), axis=1)))


def _gershgorin(mat):
    """(min_i a_ii - r_i, max_i a_ii + r_i) of a symmetric block."""
    diag = np.asarray(mat.diagonal()).ravel()
    if sp.issparse(mat):
        radius = np.asarray(abs(mat).sum(axis=1)).ravel() - np.abs(diag)
    else:
        radius = np.sum(np.abs(mat), axis=1) - np.abs(diag)
    return float(np.min(diag - radius)), float(np.max(diag + radius))


def _envelope(mat):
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


def _rows(M):
    """Rows of a square matrix (the diagonal entries of its factor L)."""
    return M.shape[0]


def _m_matrix(D, kappa):
    """``M = κ (I - D)`` (CSR, sorted indices)."""
    M = (kappa * (sp.identity(D.shape[0], format="csr") - D)).tocsr()
    M.sort_indices()
    return M


# --------------------------------------------------------------------------
# sparse LDLᵀ without pivoting (CHOLMOD through cvxopt)
# --------------------------------------------------------------------------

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


def _column_counts(F, n):
    """Column counts of L (diagonal included) from CHOLMOD's symbolic
    analysis, read from the factor object; None when the object does not
    look like a symbolic CHOLMOD factor of order n with 64-bit counts whose
    column k holds at most n - k entries (then the caller falls back to the
    envelope rule)."""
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
        if head.n != n or not head.ColCount:
            return None
        counts = np.ctypeslib.as_array((ctypes.c_int64 * n).from_address(head.ColCount))
        counts = np.array(counts, dtype=np.int64)
    except (AttributeError, TypeError, ValueError):       # pragma: no cover
        return None
    if np.any(counts < 1) or np.any(counts > n - np.arange(n)):
        return None
    return counts


class _Ldl:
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
        counts = _column_counts(self._F, n)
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
        """(|L| as CSC with L's unit diagonal, d, longest row of L) of the
        current factorisation.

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
        row = int(np.max(np.bincount(indices, minlength=n)))
        return absL, d, row


# --------------------------------------------------------------------------
# blocks
# --------------------------------------------------------------------------

class _DenseBlocks:
    """All small components together: their eigenvalues, computed once."""

    route = "dense"

    def __init__(self, eigs, errs, components):
        order = np.argsort(eigs, kind="stable")
        self.eigs = eigs[order]
        self.errs = errs[order]
        self.size = eigs.size
        self.components = components

    def info(self):
        return BlockInfo(self.size, self.components, "dense",
                         f"{self.components} component(s) of at most "
                         "dense_max rows: LAPACK eigvalsh")

    def extremes(self):
        k_lo, k_hi = 0, self.size - 1
        how = "dense eigvalsh (backward-error bound n eps ‖A‖)"
        lam = self.eigs
        return (Enclosure(lam[k_lo] - self.errs[k_lo], lam[k_lo] + self.errs[k_lo],
                          lam[k_lo], how, True),
                Enclosure(lam[k_hi] - self.errs[k_hi], lam[k_hi] + self.errs[k_hi],
                          lam[k_hi], how, True))

    def gap(self, kappa):
        e = self.extremes()[1]
        return Enclosure(1.0 - e.hi, 1.0 - e.lo, 1.0 - e.value, e.how, True)

    def inertia(self, x):
        neg = int(np.searchsorted(self.eigs, x, side="left"))
        le = int(np.searchsorted(self.eigs, x, side="right"))
        return neg, le - neg, self.size - le, float(np.max(self.errs)), "dense eigvalsh"

    def window(self, a, b):
        lo = np.searchsorted(self.eigs, a, side="left")
        hi = np.searchsorted(self.eigs, b, side="right")
        vals, errs = self.eigs[lo:hi], self.errs[lo:hi]
        complete = bool(np.all((vals - errs >= a) & (vals + errs <= b)))
        return vals, errs, int(vals.size), complete, "dense eigvalsh"


class _SparseBlock:
    """One large component: ``D`` (CSR, RCM-permuted) and ``M = κ (I - D)``."""

    def __init__(self, dmat, kappa, route, reason, bw, env, progress, M=None, ldl=None):
        self.D = dmat.tocsr()
        self.kappa = kappa
        self.size = dmat.shape[0]
        self.route = route
        self.reason = reason
        self.bw, self.env = bw, env
        self.progress = progress
        n = self.size
        self.M = _m_matrix(self.D, kappa) if M is None else M
        self.norm_d = _inf_norm(self.D)
        self.norm_m = _inf_norm(self.M)
        self.gersh = _gershgorin(self.D)
        self.nonneg = bool(np.all(self.D.data >= 0))
        self._extremes = None
        self._ldl = ldl
        self._counts = {}           # shift s of M -> counts and margin at s
        self._row = int(np.max(np.diff(self.M.indptr))) if n else 0

    def info(self):
        fill = self._ldl.nnz if self._ldl is not None else None
        return BlockInfo(self.size, 1, self.route, self.reason, self.bw, self.env, fill)

    # --- factorisations -------------------------------------------------
    @property
    def can_count(self):
        return self.route != "matvec"

    @property
    def ldl(self):
        if self._ldl is None:
            self._ldl = _Ldl(self.M)
        return self._ldl

    def _inertia_mu(self, s):
        """Counts of eigenvalues of M below, at and above s, and the margin
        (in M's units) from the a-posteriori backward-error bound; None after
        an exactly zero pivot.

        ``P (M - sI) Pᵀ + E = L̂ D̂ L̂ᵀ`` with the computed factors: L̂ D̂ L̂ᵀ is
        congruent to D̂ (Sylvester), E is symmetric by construction and
        ``|E_ij| <= γ_{m_ij+2} (|L̂| |D̂| |L̂ᵀ|)_ij`` (m_ij <= min(k_i, k_j)
        products, k_i the length of row i of L̂; no pivoting; Higham, Thm. 9.3),
        so ``‖E‖₂ <= ‖E‖∞`` (E symmetric) is at most the largest row sum of
        that bound; forming ``M - sI`` adds ``2 eps (‖M‖ + |s|)``.
        """
        if s in self._counts:
            return self._counts[s]
        ldl = self.ldl
        if not ldl.factor(s):
            return None
        absL, d, row = ldl.factors()
        # entry (i, j) of L D Lᵀ sums at most min(k_i, k_j) products (k_i: the
        # length of row i of L), so row i of |E| sums to at most
        # Σ_j γ_{k_j+2} (|L||D||Lᵀ|)_ij, and also to γ_{k_i+2} (|L||D||Lᵀ| 1)_i
        k = np.bincount(absL.indices, minlength=self.size).astype(float) + 2.0
        gam = k * _EPS / (1.0 - k * _EPS)
        absD = np.abs(d)
        by_col = absL @ (absD * (absL.T @ gam))
        by_row = gam * (absL @ (absD * (absL.T @ np.ones(self.size))))
        kmax = float(np.max(k))
        margin = (float(np.max(np.minimum(by_col, by_row))) * (1.0 + 2.0 * kmax * _EPS)
                  + 2.0 * _EPS * (self.norm_m + abs(s)))
        res = (int(np.sum(d < 0)), int(np.sum(d == 0)), int(np.sum(d > 0)), margin)
        self._counts[s] = res
        return res

    def inertia(self, x):
        kappa = self.kappa
        s = kappa * (1.0 - x)
        res = self._inertia_mu(s)
        how = (f"LDLᵀ without pivoting in {'RCM' if self.ldl.order == 'natural' else 'a fill-reducing (AMD)'}"
               " order, CHOLMOD (Sylvester inertia)")
        tries, s0 = 0, s
        while res is None and tries < 8:  # an exactly zero pivot: nudge the shift
            tries += 1
            s = s0 + (8.0 ** tries) * _EPS * max(self.norm_m, abs(s0))
            res = self._inertia_mu(s)
        if tries and res is not None:
            how += f"; shift nudged to x = {1.0 - s / kappa!r} after a zero pivot"
        if res is None:
            raise ParameterError(
                f"count at x = {x!r}: the LDLᵀ factorisation of D̆ - xI needed "
                "pivoting at every nearby shift; pass a point x farther from the "
                "eigenvalues")
        mu_below, mu_zero, mu_above, margin = res
        # λ < x  <=>  μ > s; a nudge moves the point by |s - s0| / κ
        margin_lam = (margin + abs(s - s0)) / kappa + 4.0 * _EPS * (1.0 + abs(x))
        return mu_above, mu_zero, mu_below, margin_lam, how

    # --- Lanczos ----------------------------------------------------------
    def _factor_near(self, sigma):
        """Factorise M - sI at sigma (nudged after an exactly zero pivot); s."""
        ldl, s = self.ldl, sigma
        for tries in range(9):
            if ldl.factor(s):
                return s
            s = sigma + (8.0 ** (tries + 1)) * _EPS * max(self.norm_m, abs(sigma))
        raise ParameterError(
            f"shift-invert at {sigma!r}: the LDLᵀ factorisation of M - sI met a zero "
            "pivot at every nearby shift")

    def _solve_at(self, s, X):
        if self.ldl.shift != s:
            self._factor_near(s)
        return self.ldl.solve(X)

    def _inverse_operator(self, s, bar):
        """``(M - sI)⁻¹`` as a LinearOperator on the factorisation at s; every
        solve is counted on the progress bar."""
        n = self.size

        def solve(x):
            bar.update(1 if x.ndim == 1 else x.shape[1])
            return self._solve_at(s, x)
        return spla.LinearOperator((n, n), matvec=solve, matmat=solve, dtype=float)

    def _shift_invert(self, k, sigma, v0=None, tol=0.0):
        """k eigenpairs of M nearest sigma (shift-invert Lanczos on the LDLᵀ
        factorisation); an unconverged run returns the Ritz pairs it has
        (their residuals are checked by the caller, so nothing is assumed)."""
        n = self.size
        k = min(k, n - 2)
        with _Bar(self.progress, desc="shift-invert Lanczos", unit="solve") as bar:
            s = self._factor_near(sigma)
            op = self._inverse_operator(s, bar)
            ncv = min(n - 1, max(_NCV_FACTOR * k + 1, 20))
            try:
                mu, X = spla.eigsh(self.M, k=k, sigma=s, which="LM", OPinv=op,
                                   v0=_start_vector(n) if v0 is None else v0,
                                   ncv=ncv, tol=tol, maxiter=max(300, 20 * k))
            except spla.ArpackNoConvergence as exc:
                mu, X = exc.eigenvalues, exc.eigenvectors
                if X is None or X.shape[1] < k:
                    # block shift-invert iteration from what ARPACK returned
                    rng = np.random.default_rng(_SEED)
                    Y = rng.standard_normal((n, k + 4))
                    for _ in range(8):
                        Y, _ = np.linalg.qr(op.matmat(Y))
                    theta, V, _, _ = _rayleigh_ritz(self.M, Y, self.norm_m)
                    near = np.argsort(np.abs(theta - s))[:k]
                    mu, X = theta[near], V[:, near]
        return mu, X, s

    def _extreme_pair(self, sigma):
        """A Ritz pair at an end of the spectrum of M (shift-invert at sigma).

        Tolerances from tight to loose, each with a small restart budget:
        clustered ends (rings: relative spacing 1e-9 at 10^5 followers) are
        not resolved by shift-invert at a distant shift, and the enclosure
        comes from the residual bound and counts anyway (a looser Ritz pair
        only widens it).
        """
        n = self.size
        for tol, restarts in _EXTREME_TRIES:
            with _Bar(self.progress, desc="shift-invert Lanczos (end)", unit="solve") as bar:
                s = self._factor_near(sigma)
                op = self._inverse_operator(s, bar)
                try:
                    mu, X = spla.eigsh(self.M, k=1, sigma=s, which="LM", OPinv=op,
                                       v0=_start_vector(n), ncv=min(n - 1, 20), tol=tol,
                                       maxiter=restarts)
                    return mu, X
                except spla.ArpackNoConvergence:
                    continue
        mu, X, _ = self._shift_invert(1, sigma, tol=_EXTREME_TRIES[-1][0])
        return mu, X

    def _lanczos(self, k, which):
        n = self.size
        k = min(k, n - 2)
        with _Bar(self.progress, desc=f"Lanczos ({which})", unit="matvec") as bar:
            lam, X = spla.eigsh(_operator(self.D, bar), k=k, which=which,
                                v0=_start_vector(n, positive=(which == "LA")),
                                ncv=min(n - 1, max(2 * k + 1, 40)), tol=0.0,
                                maxiter=100 * n)
        return lam, X

    def _collatz_wielandt_m(self, x):
        """Bounds ``lo <= μ_min(M) <= hi`` from positive vectors near |x|, or None.

        M = sI - B with B >= 0 (D̆ entrywise nonnegative), so for every y > 0
        ``min_i (My)_i / y_i <= μ_min(M) = s - ρ(B) <= max_i (My)_i / y_i``
        (Collatz-Wielandt for B).  (My)_i is computed with an absolute error
        at most ``γ_row (|M| y)_i``, which is allowed for, as are the division
        and the forming of M from D̆ (``2 eps ‖M‖``, as for the counts).
        """
        if not self.nonneg:
            return None
        x = np.abs(np.asarray(x, float).ravel())
        absM = abs(self.M)
        g = (self._row + 2) * _EPS / (1.0 - (self._row + 2) * _EPS)
        lo, hi = -np.inf, np.inf
        for shift in (0.0, 1e-12, 1e-9, 1e-6, 1e-3):
            y = x + shift * np.max(x)
            if not np.all(y > 0):
                continue
            ratio = (self.M @ y) / y
            # rounding of (My)_i, of the division, and of forming M from D̆
            err = g * (absM @ y) / y + 4.0 * _EPS * np.abs(ratio) + 2.0 * _EPS * self.norm_m
            lo = max(lo, float(np.min(ratio - err)))
            hi = min(hi, float(np.max(ratio + err)))
        return None if not np.isfinite(lo) else (lo, hi)

    # --- extremes ---------------------------------------------------------
    # tall-skinny dense kernels (QR, Rayleigh-Ritz, ARPACK's orthogonalisation)
    # run single-threaded: on a shared two-core machine two OpenBLAS threads
    # were measured 6x slower on a 10^5 x 24 QR
    @single_threaded_blas
    def extremes(self):
        if self._extremes is None:
            self._extremes = (self._extremes_factor() if self.can_count
                              else self._extremes_matvec())
        return self._extremes

    def _extremes_factor(self):
        kappa = self.kappa
        out = {}
        # λ_max <-> μ_min (shift 0, M is positive definite); λ_min <-> μ_max
        # (shift above Gershgorin's bound for M).  A loose ARPACK tolerance:
        # the enclosure comes from the residual bound and the counts (or the
        # Collatz-Wielandt bounds), not from ARPACK's convergence test, and
        # clustered ends (rings) make tol=0 very slow
        sig_top = self.norm_m * (1.0 + 1e-3) + 1e-12
        for end, sigma in (("max", 0.0), ("min", sig_top)):
            mu, X = self._extreme_pair(sigma)
            theta, V, R, slack = _rayleigh_ritz(self.M, X, self.norm_m)
            mu0, r = float(theta[0]), _kahan(R, [0], slack)
            if end == "max":
                cw = self._collatz_wielandt_m(V[:, 0])
                if cw is not None and cw[0] >= mu0 - r:
                    # no count needed: Collatz-Wielandt proves μ_min >= cw[0]
                    lo_mu, hi_mu = cw[0], min(mu0 + r, cw[1])
                    out[end] = (mu0, lo_mu, hi_mu,
                                "shift-invert Lanczos; residual bound for the Ritz "
                                "value; Collatz-Wielandt bounds for μ_min(M) of the "
                                "M-matrix κ(I - D̆)", True)
                    continue
                below, zero, _, margin = self._inertia_mu(mu0 - r) or (None, 0, 0, 0)
                ok = below == 0 and zero == 0
                lo_mu, hi_mu = mu0 - r - margin, mu0 + r
                if cw is not None:
                    lo_mu, hi_mu = max(lo_mu, cw[0]), min(hi_mu, cw[1])
            else:
                _, zero, above, margin = self._inertia_mu(mu0 + r) or (0, 0, None, 0)
                ok = above == 0 and zero == 0
                lo_mu, hi_mu = mu0 - r, mu0 + r + margin
            if ok:
                how = ("shift-invert Lanczos; residual bound for the Ritz value; "
                       "LDLᵀ inertia count proves no eigenvalue beyond it")
            else:       # should not happen: fall back to the residual bound only
                lo_mu, hi_mu = mu0 - r, mu0 + r
                how = ("shift-invert Lanczos; residual bound only (the inertia "
                       "count did not confirm that this is the extreme eigenvalue)")
            out[end] = (mu0, lo_mu, hi_mu, how, ok)
        mu0, lo_mu, hi_mu, how, ok = out["max"]
        lam_max = Enclosure(1.0 - hi_mu / kappa, 1.0 - lo_mu / kappa, 1.0 - mu0 / kappa,
                            how, ok)
        gap = Enclosure(lo_mu / kappa, hi_mu / kappa, mu0 / kappa, how, ok)
        mu0, lo_mu, hi_mu, how, ok = out["min"]
        lam_min = Enclosure(1.0 - hi_mu / kappa, 1.0 - lo_mu / kappa, 1.0 - mu0 / kappa,
                            how, ok)
        return lam_min, lam_max, gap

    def _extremes_matvec(self):
        kappa = self.kappa
        g_lo, g_hi = self.gersh
        # top end: Lanczos, residual bound from below; Collatz-Wielandt above
        lam, X = self._lanczos(1, "LA")
        theta, V, R, slack = _rayleigh_ritz(self.D, X, self.norm_d)
        t_max, r_max = float(theta[0]), _kahan(R, [0], slack)
        hi, how_hi, rig = g_hi, "Gershgorin", True
        if self.nonneg:
            # positive vectors near the Perron vector: the Ritz vector itself
            # (tight, when it is positive) and shifted copies (always positive);
            # every one gives a valid bound, the smallest is kept
            x = np.abs(V[:, 0])
            cw, t_low = np.inf, -np.inf
            for shift in (0.0, 1e-12, 1e-9, 1e-6, 1e-3):
                y = x + shift * np.max(x)
                if not np.all(y > 0):
                    continue
                ratio = (self.D @ y) / y
                cw = min(cw, float(np.max(ratio)) * (1.0 + 8.0 * _EPS) + 8 * _EPS)
                t_low = max(t_low, float(np.min(ratio)) * (1.0 - 8.0 * _EPS))
            if cw < hi:
                hi, how_hi = cw, "Collatz-Wielandt ρ(D̆) <= max (D̆y)_i / y_i"
        else:
            t_low = -np.inf
        lo = max(t_max - r_max, t_low)
        lam_max = Enclosure(lo, max(hi, lo), t_max,
                            f"Lanczos on D̆; residual bound below; {how_hi} above", rig)
        gap = Enclosure(1.0 - lam_max.hi, 1.0 - lam_max.lo, 1.0 - t_max,
                        lam_max.how, rig)
        # bottom end: Lanczos, residual bound from above; ρ(|M|) / Gershgorin below
        lam, X = self._lanczos(1, "SA")
        theta, V, R, slack = _rayleigh_ritz(self.D, X, self.norm_d)
        t_min, r_min = float(theta[0]), _kahan(R, [0], slack)
        lo, how_lo = g_lo, "Gershgorin"
        y = np.abs(V[:, 0])
        y = y + 1e-3 * np.max(y)
        absM = abs(self.M)
        rho = float(np.max((absM @ y) / y)) * (1.0 + 8.0 * _EPS) + 8 * _EPS
        if 1.0 - rho / kappa > lo:
            lo, how_lo = 1.0 - rho / kappa, "μ_max(M) <= ρ(|M|) (Collatz-Wielandt)"
        hi = t_min + r_min
        lam_min = Enclosure(min(lo, hi), hi, t_min,
                            f"Lanczos on D̆; residual bound above; {how_lo} below", True)
        return lam_min, lam_max, gap

    # --- windows ------------------------------------------------------------
    @single_threaded_blas
    def window(self, a, b, max_count):
        if self.can_count:
            return self._window_factor(a, b, max_count)
        return self._window_matvec(a, b, max_count)

    def _count_closed(self, a, b):
        neg_b, zero_b, _, m_b, _ = self.inertia(b)
        neg_a, _, _, m_a, _ = self.inertia(a)
        return neg_b + zero_b - neg_a, max(m_a, m_b)

    def _window_factor(self, a, b, max_count):
        kappa, n = self.kappa, self.size
        count, margin = self._count_closed(a, b)
        how = "inertia count; shift-invert Lanczos + subspace iteration; Kahan bound"
        if count <= 0:
            return np.empty(0), np.empty(0), 0, True, how
        if count > max_count:
            raise ParameterError(
                f"eigenvalues_in(a={a!r}, b={b!r}): the window holds {count} "
                f"eigenvalues of a block of {n} rows, more than max_count="
                f"{max_count}; narrow the window or raise max_count")
        # the count eigenvalues nearest the window's centre are those in it
        centre = kappa * (1.0 - 0.5 * (a + b))
        half = 0.5 * kappa * (b - a)
        extra = min(n - 2 - count, max(4, count // 4)) if n - 2 > count else 0
        p = count + max(extra, 0)
        if p >= n - 1:      # the whole block: nothing to gain from Lanczos
            raise ParameterError(
                f"eigenvalues_in(a={a!r}, b={b!r}): the window holds almost all "
                f"{n} eigenvalues of a block; use a dense solver for such windows")
        mu, X, sigma = self._shift_invert(p, centre, tol=_WINDOW_TOL)
        best = np.inf
        for _ in range(30):
            theta, V, R, slack = _rayleigh_ritz(self.M, X, self.norm_m)
            inside = np.flatnonzero(np.abs(theta - centre) <= half)
            err = _kahan(R, inside, slack)
            if inside.size >= count and (err <= 1e-11 * max(1.0, self.norm_m)
                                         or err >= 0.5 * best):
                break
            best = min(best, err) if inside.size >= count else np.inf
            # block shift-invert subspace iteration: resolves multiplicities
            # that a single Krylov sequence cannot see
            Y = self._solve_at(sigma, V)
            rng = np.random.default_rng(_SEED)
            X = np.column_stack([Y, rng.standard_normal((n, 2))])
            X = X[:, :p + 2]
        lam = 1.0 - theta[inside] / kappa
        errs = np.full(lam.size, err / kappa + 4.0 * _EPS)
        keep = (lam >= a) & (lam <= b)
        lam, errs = lam[keep], errs[keep]
        order = np.argsort(lam)
        lam, errs = lam[order], errs[order]
        complete = bool(lam.size == count
                        and np.all(lam - errs - margin >= a)
                        and np.all(lam + errs + margin <= b))
        return lam, errs, count, complete, how

    def _window_matvec(self, a, b, max_count):
        lam_min, lam_max, _ = self.extremes()
        n = self.size
        if b >= lam_max.lo or a <= lam_min.hi:
            which = "LA" if b >= lam_max.lo else "SA"
            k = 8
            while True:
                lam, X = self._lanczos(k, which)
                far = np.min(lam) < a if which == "LA" else np.max(lam) > b
                if far or k >= min(max_count, n - 2):
                    break
                k = min(2 * k, max_count, n - 2)
            how = ("Lanczos from the " + ("top" if which == "LA" else "bottom")
                   + " of the spectrum; Kahan bound; completeness not proven "
                   "(no factorisation)")
            complete_hint = far
        else:
            X, complete_hint = self._filtered(a, b, max_count)
            how = ("Chebyshev-filtered Lanczos; Kahan bound; completeness not "
                   "proven (no factorisation)")
        theta, V, R, slack = _rayleigh_ritz(self.D, X, self.norm_d)
        inside = np.flatnonzero((theta >= a) & (theta <= b))
        err = _kahan(R, inside, slack)
        lam = theta[inside]
        if not complete_hint:
            how += f"; stopped at max_count={max_count} Ritz values"
        return lam, np.full(lam.size, err), None, False, how

    def _filtered(self, a, b, max_count):
        """Ritz vectors of a Chebyshev-Jackson approximation p of the window's
        indicator: p(D̆) has its largest eigenvalues on the window."""
        n = self.size
        lam_min, lam_max, _ = self.extremes()
        lo, hi = lam_min.lo, lam_max.hi
        centre, half = 0.5 * (hi + lo), 0.5 * (hi - lo)
        ta, tb = (max(a, lo) - centre) / half, (min(b, hi) - centre) / half
        ta, tb = np.clip([ta, tb], -1.0, 1.0)
        width = np.arccos(ta) - np.arccos(tb)
        deg = int(min(1000, max(20, np.ceil(6.0 * np.pi / max(width, 1e-12)))))
        j = np.arange(1, deg + 1)
        coef = np.empty(deg + 1)
        coef[0] = width / np.pi
        coef[1:] = 2.0 * (np.sin(j * np.arccos(ta)) - np.sin(j * np.arccos(tb))) / (j * np.pi)
        alpha = np.pi / (deg + 2)                          # Jackson damping
        jj = np.arange(deg + 1)
        coef *= ((1 - jj / (deg + 2)) * np.sin(alpha) * np.cos(jj * alpha)
                 + np.cos(alpha) * np.sin(jj * alpha) / (deg + 2)) / np.sin(alpha)
        grid = np.cos(np.linspace(np.arccos(tb), np.arccos(ta), 400))
        p_min = float(np.min(np.polynomial.chebyshev.chebval(grid, coef)))
        D = self.D

        with _Bar(self.progress, desc="Chebyshev filter", unit="matvec") as bar:
            def apply(x):
                t_prev = x
                t_cur = (D @ x - centre * x) / half
                y = coef[0] * t_prev + coef[1] * t_cur
                for c in coef[2:]:
                    t_prev, t_cur = t_cur, 2.0 * (D @ t_cur - centre * t_cur) / half - t_prev
                    y = y + c * t_cur
                bar.update(deg if x.ndim == 1 else deg * x.shape[1])
                return y
            op = spla.LinearOperator((n, n), matvec=apply, matmat=apply, dtype=float)
            # estimated count: Hutchinson trace of p(D̆) (kernel polynomial method)
            rng = np.random.default_rng(_SEED)
            Z = rng.choice([-1.0, 1.0], size=(n, 16))
            est = float(np.mean(np.sum(Z * apply(Z), axis=0)))
            k = int(min(max_count, n - 2, max(8, np.ceil(1.5 * est) + 8)))
            while True:
                vals, X = spla.eigsh(op, k=k, which="LA", v0=_start_vector(n),
                                     ncv=min(n - 1, 2 * k + 1), tol=1e-8)
                done = np.min(vals) < 0.9 * p_min
                if done or k >= min(max_count, n - 2):
                    return X, done
                k = min(2 * k, max_count, n - 2)


# --------------------------------------------------------------------------
# the oracle
# --------------------------------------------------------------------------

class BreveSpectrum:
    """Spectrum oracle for a symmetric D̆ = I - M/κ (see the module docstring).

    Parameters
    ----------
    D_breve : ndarray or scipy.sparse matrix
        Symmetric (N-1)x(N-1) matrix D̆, e.g. from
        :func:`hinf_tracking.topology.d_breve`.
    kappa : float
        The κ used to build D̆ (``M = κ (I - D̆)``).
    components : list of array_like, optional
        Follower components (0-based row indices of D̆), e.g. from
        :func:`hinf_tracking.topology.follower_components`; found from the
        sparsity pattern when omitted.
    dense_max : int
        Components with at most this many rows (and always those with fewer
        than 65) use dense ``eigvalsh``.
    fill_budget : int
        Largest number of entries of the LDLᵀ factor L (AMD order, from the
        symbolic analysis) of a block that may be factorised; larger blocks
        use the matvec route.  (When CHOLMOD's counts cannot be read, the
        reverse Cuthill-McKee envelope is compared with it instead.)
    flop_budget : float
        Largest ``Σ_k c_k²`` (c_k: column counts of L, the work of one
        factorisation) of a block that may be factorised.
    route : {None, "dense", "factor", "matvec"}
        Force a route for every block larger than `dense_max` (mostly for
        testing and comparison); None chooses per block as described in the
        module docstring.  Forcing "dense" on huge blocks is refused.
    progress : bool or None
        tqdm progress bars on the long phases; None shows them only when
        stderr is a terminal.

    Attributes
    ----------
    n : int
        Rows of D̆.
    route : str
        The costliest route among the blocks (one of :data:`ROUTES`).
    reason : str
        Why (one line per non-dense block).
    blocks : tuple of BlockInfo
    is_affordable : bool
        Whether exact counting is available (no block on the matvec route).

    Raises
    ------
    InputTypeError, DimensionError, NonFiniteError
        D̆ is not a finite real square matrix.
    ParameterError
        D̆ not symmetric, κ not positive, or `components` not a partition of
        the rows compatible with the sparsity of D̆.

    Examples
    --------
    >>> import numpy as np
    >>> from hinf_tracking.spectrum import BreveSpectrum
    >>> D = np.array([[0.5, 0.25], [0.25, 0.5]])
    >>> spec = BreveSpectrum(D, kappa=4.0, progress=False)
    >>> spec.route, spec.count_below(0.5), spec.count_in(0.2, 0.8)
    ('dense', 1, 2)
    >>> [round(float(v), 12) for v in spec.eigenvalues_in(0.0, 1.0).values]
    [0.25, 0.75]
    """

    def __init__(self, D_breve, kappa, components=None, *, dense_max=DENSE_MAX,
                 fill_budget=FILL_BUDGET, flop_budget=FLOP_BUDGET, route=None,
                 progress=None):
        self.kappa = as_positive_float(kappa, "kappa")
        dense_max = as_positive_int(dense_max, "dense_max")
        fill_budget = as_positive_int(fill_budget, "fill_budget")
        flop_budget = as_positive_float(flop_budget, "flop_budget")
        if route is not None:
            as_choice(route, "route", ("dense", "factor", "matvec"))
        self._progress = _want_progress(progress)
        mat = self._check_matrix(D_breve)
        self.n = mat.shape[0]
        is_dense = not sp.issparse(mat)
        if is_dense and components is None:
            mat_csr = None
            labels, ncomp = np.zeros(self.n, dtype=np.int64), 1
        else:
            mat_csr = sp.csr_matrix(mat)
            labels, ncomp = self._labels(mat_csr, components)
        order = np.argsort(labels, kind="stable")
        sizes = np.bincount(labels, minlength=ncomp)
        # components in label order, contiguous after permuting by `order`
        starts = np.concatenate([[0], np.cumsum(sizes)])
        if mat_csr is not None:
            pm = mat_csr[order][:, order].tocsr()
        self._blocks = []
        dense_eigs, dense_errs, dense_count = [], [], 0
        if route == "dense" and self.n > 20 * DENSE_MAX:
            raise ParameterError(
                f"route='dense' needs a dense {self.n}x{self.n} matrix; expected "
                f"at most {20 * DENSE_MAX} rows for a forced dense route")
        if mat_csr is None:          # dense input, one block
            dense_eigs.append(sla.eigvalsh(mat, check_finite=False))
            dense_errs.append(np.full(self.n, self.n * _EPS * _inf_norm(mat)))
            dense_count = 1
        else:
            diag = pm.diagonal()
            single = np.flatnonzero(sizes == 1)
            if single.size:          # isolated followers: the diagonal entries
                dense_eigs.append(diag[starts[single]])
                dense_errs.append(np.full(single.size, 0.0))
                dense_count += single.size
            multi = np.flatnonzero(sizes > 1)
            with _Bar(self._progress and multi.size > 50, total=int(multi.size),
                      desc="components", unit="block") as bar:
                for k in multi:
                    s0, s1 = starts[k], starts[k + 1]
                    block = pm[s0:s1, s0:s1]
                    size = s1 - s0
                    if size <= max(dense_max, _MIN_SPARSE) or route == "dense":
                        arr = block.toarray()
                        dense_eigs.append(sla.eigvalsh(arr, check_finite=False))
                        dense_errs.append(np.full(size, size * _EPS * _inf_norm(arr)))
                        dense_count += 1
                    else:
                        self._blocks.append(self._sparse_block(block, route, fill_budget,
                                                                flop_budget))
                    bar.update()
        if dense_count:
            self._blocks.insert(0, _DenseBlocks(np.concatenate(dense_eigs),
                                                np.concatenate(dense_errs), dense_count))
        self.blocks = tuple(b.info() for b in self._blocks)
        self.route = max((b.route for b in self._blocks), key=ROUTES.index)
        self.reason = "; ".join(
            f"{b.size} rows: {b.reason}" for b in self.blocks) or "empty"
        self.is_affordable = all(b.route != "matvec" for b in self._blocks)

    # --- construction helpers -------------------------------------------
    @classmethod
    def from_adjacency(cls, adjacency, h, **kw):
        """Build D̆, κ and the follower components from an adjacency matrix.

        Parameters
        ----------
        adjacency : array_like or scipy.sparse matrix
            Checked adjacency in the package convention (see
            :func:`hinf_tracking.topology.as_adjacency`); follower block
            symmetric.
        h : float
            The paper's constant h > 0; ``κ = κ0 + h``.
        **kw
            Passed to :class:`BreveSpectrum`.

        Returns
        -------
        BreveSpectrum

        Raises
        ------
        GraphError, DimensionError, ...
            From :func:`hinf_tracking.topology.as_adjacency`.

        Examples
        --------
        >>> from hinf_tracking.graphs import ring_adjacency
        >>> from hinf_tracking.spectrum import BreveSpectrum
        >>> spec = BreveSpectrum.from_adjacency(ring_adjacency(5), 0.5, progress=False)
        >>> spec.n, spec.kappa
        (5, 3.5)
        """
        from .topology import as_adjacency
        adj = as_adjacency(adjacency)
        h = as_positive_float(h, "h")
        return cls(d_breve(adj, h), kappa0(adj) + h, **kw)

    @staticmethod
    def _check_matrix(D):
        if sp.issparse(D):
            mat = sp.csr_matrix(D, dtype=float) if np.isrealobj(D.data) else None
            if mat is None:
                raise InputTypeError(f"D_breve must be real, got dtype {D.dtype}")
            if mat.ndim != 2 or mat.shape[0] != mat.shape[1] or mat.shape[0] == 0:
                raise DimensionError(
                    f"D_breve must be a non-empty square matrix, got shape {mat.shape}")
            check_finite(mat, "D_breve")
            asym = abs(mat - mat.T)
            scale = max(_inf_norm(mat), 1.0)
            bad = asym.max() if asym.nnz else 0.0
        else:
            mat = as_square(D, "D_breve")
            scale = max(_inf_norm(mat), 1.0)
            bad = float(np.max(np.abs(mat - mat.T)))
        if bad > 1e-12 * scale:
            raise ParameterError(
                "D_breve must be symmetric (BreveSpectrum needs an undirected follower "
                "graph: Theorem 1 decouples the network through an orthogonal "
                "diagonalisation of D̆, which exists only when D̆ is symmetric); got "
                f"max |D - Dᵀ| = {bad:.3g}: directed follower links")
        return mat

    def _labels(self, mat, components):
        n = self.n
        if components is None:
            ncomp, labels = csgraph.connected_components(mat, directed=False)
            return labels.astype(np.int64), int(ncomp)
        try:
            parts = [np.asarray(c, dtype=np.int64).ravel() for c in components]
        except (TypeError, ValueError):
            raise InputTypeError(
                "components must be a list of integer index arrays, got "
                f"{type(components).__name__}") from None
        allidx = np.concatenate(parts) if parts else np.empty(0, np.int64)
        if (allidx.size != n or np.any(allidx < 0) or np.any(allidx >= n)
                or np.unique(allidx).size != n):
            raise ParameterError(
                f"components must partition the {n} rows of D_breve (each index "
                f"0..{n - 1} exactly once), got {allidx.size} indices, "
                f"{np.unique(allidx).size} distinct")
        labels = np.empty(n, dtype=np.int64)
        for k, c in enumerate(parts):
            labels[c] = k
        coo = mat.tocoo()
        cross = labels[coo.row] != labels[coo.col]
        if np.any(cross):
            i = int(coo.row[np.argmax(cross)])
            j = int(coo.col[np.argmax(cross)])
            raise ParameterError(
                "components must be the blocks of D_breve: got D_breve"
                f"[{i}, {j}] != 0 between components {labels[i]} and {labels[j]}")
        return labels, len(parts)

    def _sparse_block(self, block, route, fill_budget, flop_budget):
        perm, pm, bw, env = _envelope(block)
        M = _m_matrix(pm, self.kappa)
        ldl = None
        if route == "matvec":
            r, why = "matvec", "route='matvec' forced"
        elif route == "factor":
            r, why = "factor", "route='factor' forced"
        elif bw * (bw + 1) // 2 > fill_budget and env > fill_budget:
            # RCM's widest level set (~ bw rows) is a separator; a fill-reducing
            # order of a graph without smaller ones ends with a dense clique of
            # about that size (a screen, not a bound: it saves the symbolic
            # analysis of expander-like graphs)
            r = "matvec"
            why = (f"RCM bandwidth {bw}: a separator of ~{bw} rows would fill "
                   f"~{bw * (bw + 1) // 2} > fill_budget={fill_budget} entries of L;"
                   " matrix-vector products only")
        else:
            ldl = _Ldl(M)
            if ldl.nnz is None:     # counts unreadable: the envelope rule
                ok = env <= fill_budget
                fill = (f"RCM envelope {env} {'<=' if ok else '>'} fill_budget="
                        f"{fill_budget} (bounds the fill of LDLᵀ in RCM order)")
            else:
                ok = ldl.nnz <= fill_budget and ldl.flops <= flop_budget
                fill = (f"AMD-ordered LDLᵀ: {ldl.nnz} entries of L "
                        f"({'<=' if ldl.nnz <= fill_budget else '>'} fill_budget="
                        f"{fill_budget}), {ldl.flops:.3g} flops "
                        f"({'<=' if ldl.flops <= flop_budget else '>'} flop_budget="
                        f"{flop_budget:.3g}) from the symbolic analysis")
            if ok and ldl.nnz is not None and env + _rows(M) <= 2 * ldl.nnz:
                # banded: the RCM order fills little more and keeps every row of
                # L short (a ring's AMD order ends with a dense row, whose
                # rounding bound would widen the count margins)
                ldl = _Ldl(M, natural=True)
                fill += f"; RCM order kept (envelope {env})"
            if ok:
                r = "banded" if bw <= BANDED_EIG_MAX_BANDWIDTH else "factor"
                why = f"RCM bandwidth {bw}; {fill}"
            else:
                r, ldl = "matvec", None
                why = (f"RCM bandwidth {bw}; {fill}: a factorisation would fill in; "
                       "matrix-vector products only")
        return _SparseBlock(pm, self.kappa, r, why, bw, env, self._progress, M=M, ldl=ldl)

    # --- queries --------------------------------------------------------
    def __repr__(self):
        return (f"BreveSpectrum(n={self.n}, kappa={self.kappa}, route={self.route!r}, "
                f"blocks={len(self.blocks)})")

    def extremes(self):
        """Enclosures of λ_min and λ_max.

        Returns
        -------
        (Enclosure, Enclosure)
            For λ_min and λ_max.  ``rigorous`` is True on every route (see the
            module docstring for the arguments); ``how`` names them.

        Examples
        --------
        >>> from hinf_tracking.graphs import ring_adjacency
        >>> from hinf_tracking.spectrum import BreveSpectrum
        >>> spec = BreveSpectrum.from_adjacency(ring_adjacency(8), 0.5, progress=False)
        >>> lo, hi = spec.extremes()
        >>> bool(-1 < lo.value < hi.value < 1), hi.rigorous
        (True, True)
        """
        parts = [b.extremes() for b in self._blocks]
        lows = [p[0] for p in parts]
        highs = [p[1] for p in parts]
        lam_min = _combine(lows, np.argmin([e.value for e in lows]), min)
        lam_max = _combine(highs, np.argmax([e.value for e in highs]), max)
        return lam_min, lam_max

    def gap(self):
        """Enclosure of ``1 - λ_max = μ_min / κ``, to high relative accuracy.

        On the factorisation routes ``μ_min`` of ``M = κ (I - D̆)`` is computed
        directly (shift-invert at 0), so tiny gaps such as 1e-8 keep their
        relative accuracy.

        Returns
        -------
        Enclosure

        Examples
        --------
        >>> from hinf_tracking.graphs import ring_adjacency
        >>> from hinf_tracking.spectrum import BreveSpectrum
        >>> adj = ring_adjacency(3000, pin_weight=1e-5)
        >>> g = BreveSpectrum.from_adjacency(adj, 0.2, progress=False).gap()
        >>> bool(1e-10 < g.lo <= g.value <= g.hi < 1e-8), g.width < 1e-13
        (True, True)
        """
        parts = []
        for b in self._blocks:
            parts.append(b.gap(self.kappa) if isinstance(b, _DenseBlocks)
                         else b.extremes()[2])
        return _combine(parts, np.argmin([e.value for e in parts]), min)

    def _need_counts(self, what):
        if not self.is_affordable:
            big = [b for b in self.blocks if b.route == "matvec"]
            raise ParameterError(
                f"{what} needs an LDLᵀ factorisation, but {len(big)} block(s) are on "
                f"the matvec route (largest: {big[0].size} rows; {big[0].reason}); "
                "expected a factor L within fill_budget and flop_budget. Raise "
                "fill_budget= (memory ~ 16 bytes x entries of L) / flop_budget= or "
                "use eigenvalues_in / extremes, which need only matrix-vector "
                "products")

    def inertia(self, x):
        """Sylvester inertia of ``D̆ - x I`` (numbers of eigenvalues <, =, > x).

        Parameters
        ----------
        x : float

        Returns
        -------
        Inertia

        Raises
        ------
        ParameterError
            Some block is on the matvec route (no affordable factorisation).

        Examples
        --------
        >>> import numpy as np
        >>> from hinf_tracking.spectrum import BreveSpectrum
        >>> spec = BreveSpectrum(np.diag([0.1, 0.5, 0.5]), 2.0, progress=False)
        >>> i = spec.inertia(0.5)
        >>> (i.negative, i.zero, i.positive)
        (1, 2, 0)
        """
        x = _as_real(x, "x")
        self._need_counts("inertia")
        neg = zero = pos = 0
        margin, hows = 0.0, []
        for b in self._blocks:
            n_, z_, p_, m_, how = b.inertia(x)
            neg, zero, pos = neg + n_, zero + z_, pos + p_
            margin = max(margin, m_)
            if how not in hows:
                hows.append(how)
        return Inertia(neg, zero, pos, margin, "; ".join(hows))

    def count_below(self, x):
        """Number of eigenvalues of D̆ strictly below x, with multiplicity.

        Exact for D̆ whenever no eigenvalue lies within ``inertia(x).margin``
        of x.

        Parameters
        ----------
        x : float

        Returns
        -------
        int

        Raises
        ------
        ParameterError
            Some block is on the matvec route (no affordable factorisation).

        Examples
        --------
        >>> import numpy as np
        >>> from hinf_tracking.spectrum import BreveSpectrum
        >>> BreveSpectrum(np.diag([0.1, 0.5, 0.5]), 2.0, progress=False).count_below(0.6)
        3
        """
        return self.inertia(x).negative

    def count_in(self, a, b):
        """Number of eigenvalues of D̆ in the closed interval ``[a, b]``.

        Parameters
        ----------
        a, b : float
            ``a <= b``.

        Returns
        -------
        int

        Raises
        ------
        ParameterError
            ``a > b``, or some block is on the matvec route.

        Examples
        --------
        >>> import numpy as np
        >>> from hinf_tracking.spectrum import BreveSpectrum
        >>> BreveSpectrum(np.diag([0.1, 0.5, 0.5]), 2.0, progress=False).count_in(0.5, 0.5)
        2
        """
        a, b = _window(a, b)
        self._need_counts("count_in")
        at_b = self.inertia(b)
        return at_b.negative + at_b.zero - self.inertia(a).negative

    def eigenvalues_in(self, a, b, max_count=_MAX_WINDOW):
        """Every eigenvalue of D̆ in ``[a, b]``, with multiplicity.

        Parameters
        ----------
        a, b : float
            The window, ``a <= b``.
        max_count : int
            Most eigenvalues one sparse block may return (Lanczos cost grows
            with it); a larger exact count raises.

        Returns
        -------
        WindowEigenvalues
            ``complete`` is True only where inertia counts prove that nothing
            was missed (see :class:`WindowEigenvalues`); on the matvec route it
            is False and ``how`` says which Lanczos variant was used.

        Raises
        ------
        ParameterError
            ``a > b``, or the window holds more than `max_count` eigenvalues
            of a block.

        Examples
        --------
        >>> import numpy as np
        >>> from hinf_tracking.spectrum import BreveSpectrum
        >>> w = BreveSpectrum(np.diag([0.1, 0.5, 0.5]), 2.0, progress=False).eigenvalues_in(0.2, 1)
        >>> w.values.tolist(), w.count, w.complete
        ([0.5, 0.5], 2, True)
        """
        a, b = _window(a, b)
        max_count = as_positive_int(max_count, "max_count")
        vals, errs, hows = [], [], []
        count, complete = 0, True
        for blk in self._blocks:
            if isinstance(blk, _DenseBlocks):
                v, e, c, ok, how = blk.window(a, b)
            else:
                v, e, c, ok, how = blk.window(a, b, max_count)
            vals.append(v)
            errs.append(e)
            count = None if (count is None or c is None) else count + c
            complete = complete and ok
            if how not in hows:
                hows.append(how)
        v = np.concatenate(vals) if vals else np.empty(0)
        e = np.concatenate(errs) if errs else np.empty(0)
        order = np.argsort(v, kind="stable")
        return WindowEigenvalues(v[order], e[order], count, complete, "; ".join(hows))


def _combine(encls, k, pick):
    """Enclosure of the min (max) over blocks of quantities with enclosures."""
    lo = pick(e.lo for e in encls)
    hi = pick(e.hi for e in encls)
    hows = []
    for e in encls:
        if e.how not in hows:
            hows.append(e.how)
    return Enclosure(float(lo), float(hi), float(encls[k].value), "; ".join(hows),
                     all(e.rigorous for e in encls))


def _as_real(x, name):
    try:
        value = float(x)
    except (TypeError, ValueError):
        raise InputTypeError(f"{name} must be a real number, got {x!r}") from None
    if not np.isfinite(value):
        raise ParameterError(f"{name} must be finite, got {value}")
    return value


def _window(a, b):
    a, b = _as_real(a, "a"), _as_real(b, "b")
    if a > b:
        raise ParameterError(f"the window [a, b] must have a <= b, got a={a}, b={b}")
    return a, b
