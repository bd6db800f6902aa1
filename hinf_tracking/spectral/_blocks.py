"""The diagonal blocks of D̆ behind :class:`~hinf_tracking.spectral.spectrum.BreveSpectrum`.

:class:`DenseBlocks` holds every small component together (eigenvalues from
LAPACK ``eigvalsh``, computed once); :class:`SparseBlock` is one large
component, on the factorisation routes (``"banded"``/``"factor"``: LDLᵀ
inertia counts and shift-invert Lanczos, see ``_ldl``) or on the ``"matvec"``
route (Lanczos, Chebyshev-filtered Lanczos and Collatz-Wielandt bounds, from
products with D̆ only).  The ends of the spectrum are enclosed in
``_block_extremes`` and the matvec windows found in ``_matvec_windows``.
Private module; the arguments are in the docstring of
:mod:`hinf_tracking.spectral.spectrum`.
"""

import contextlib

import numpy as np
import scipy.sparse.linalg as spla

from .._constants import EPS
from .._progress import progress_bar
from .._threads import single_threaded_blas
from ..exceptions import ParameterError
from ._block_extremes import factor_extremes, matvec_extremes
from ._lanczos import (SEED, counting_operator, gershgorin, higham_gamma, inf_norm, kahan_bound,
                       m_matrix, rayleigh_ritz, start_vector)
from ._ldl import Ldl
from ._matvec_windows import matvec_window
from ._spectrum_types import BlockInfo, Enclosure

__all__ = []  # private module

_WINDOW_TOL = 1e-10         # ARPACK tolerance in windows (refined and bounded afterwards)
_NCV_FACTOR = 2            # ARPACK subspace: ncv = factor * k + 1
#: (ARPACK tolerance, restarts) tried in turn at the ends of the spectrum
_EXTREME_TRIES = ((1e-12, 12), (1e-4, 80))
#: shifts tried after an exactly zero pivot (each 8 times farther than the last)
NUDGES = 8
#: a window that counts cannot prove complete because an eigenvalue sits on
#: an end, or the count there has a wide margin, has that end moved out by
#: this share of its width (doubling each time, at most WIDEN_TRIES times)
WIDEN_SHARE = 1e-3
WIDEN_TRIES = 3
#: a window this narrow (relative) that holds more eigenvalues than a Lanczos
#: window may find, or almost the whole block, is answered from its count alone
CLUSTER_WIDTH = 1e-10


class DenseBlocks:
    """All small components of D̆ together: their eigenvalues, computed once.

    Parameters
    ----------
    eigs, errs : ndarray
        The eigenvalues of every dense component and their backward-error
        bounds, in any order.
    components : int
        The number of components.
    """

    route = "dense"

    def __init__(self, eigs, errs, components):
        order = np.argsort(eigs, kind="stable")
        self.eigs = eigs[order]
        self.errs = errs[order]
        self.size = eigs.size
        self.components = components

    def info(self):
        """The :class:`BlockInfo` of the dense components."""
        return BlockInfo(self.size, self.components, "dense",
                         f"{self.components} component(s) of at most "
                         "dense_max rows: LAPACK eigvalsh")

    def extremes(self):
        """Enclosures ``(λ_min, λ_max)`` from the backward-error bounds."""
        how = "dense eigvalsh (backward-error bound n eps ‖A‖)"
        lam, err = self.eigs, self.errs
        return tuple(Enclosure(lam[k] - err[k], lam[k] + err[k], lam[k], how, True)
                     for k in (0, self.size - 1))

    def gap(self):
        """Enclosure of ``1 - λ_max``."""
        e = self.extremes()[1]
        return Enclosure(1.0 - e.hi, 1.0 - e.lo, 1.0 - e.value, e.how, True)

    def inertia(self, x):
        """``(below, at, above, margin, how)`` counts of the eigenvalues at x."""
        neg = int(np.searchsorted(self.eigs, x, side="left"))
        le = int(np.searchsorted(self.eigs, x, side="right"))
        return neg, le - neg, self.size - le, float(np.max(self.errs)), "dense eigvalsh"

    def window(self, a, b, max_count=None):
        """``(values, errors, count, complete, how)`` in ``[a, b]`` (`max_count` unused)."""
        lo = np.searchsorted(self.eigs, a, side="left")
        hi = np.searchsorted(self.eigs, b, side="right")
        vals, errs = self.eigs[lo:hi], self.errs[lo:hi]
        complete = bool(np.all((vals - errs >= a) & (vals + errs <= b)))
        return vals, errs, int(vals.size), complete, "dense eigvalsh"


class SparseBlock:
    """One large component: ``D`` (CSR, RCM-permuted) and ``M = κ (I - D)``.

    Parameters
    ----------
    dmat : sparse matrix
        The block of D̆.
    kappa : float
    route : {"banded", "factor", "matvec"}
    reason : str
        Why this route.
    bw, env : int
        RCM bandwidth and envelope.
    progress : bool
        Progress bars on the long phases.
    M : sparse matrix, optional
        ``κ (I - D)`` when already formed.
    ldl : Ldl, TailLdl or None, optional
        The symbolic LDLᵀ analysis when already done.
    alternative : Ldl, TailLdl or None, optional
        On the matvec route: a factorisation within the fill budget that the
        flop budget turned down (:meth:`on_factor_route` uses it).
    """

    def __init__(self, dmat, kappa, route, reason, bw, env, progress, M=None, ldl=None,
                 alternative=None):
        self.D = dmat.tocsr()
        self.kappa = kappa
        self.size = dmat.shape[0]
        self.route = route
        self.reason = reason
        self.bw, self.env = bw, env
        self.progress = progress
        n = self.size
        self.M = m_matrix(self.D, kappa) if M is None else M
        self.norm_d = inf_norm(self.D)
        self.norm_m = inf_norm(self.M)
        self.gersh = gershgorin(self.D)
        self.nonneg = bool(np.all(self.D.data >= 0))
        self._extremes = None
        self._ldl = ldl
        self.alternative = alternative
        self._counts = {}           # shift s of M -> counts and margin at s
        self.max_row = int(np.max(np.diff(self.M.indptr))) if n else 0

    def info(self):
        """The :class:`BlockInfo` of this block."""
        ldl = self._ldl if self._ldl is not None else self.alternative
        fill = ldl.nnz if ldl is not None else None
        flops = ldl.flops if ldl is not None else None
        tail = getattr(ldl, "tail_flops", None)
        return BlockInfo(self.size, 1, self.route, self.reason, self.bw, self.env, fill, flops,
                         tail, self.alternative is not None)

    def on_factor_route(self):
        """This block on the factor route with its :attr:`alternative` (a new
        block sharing D and M; None without an alternative)."""
        if self.alternative is None:
            return None
        return SparseBlock(self.D, self.kappa, "factor",
                           self.reason + "; factorised all the same (the route planner)",
                           self.bw, self.env, self.progress, M=self.M, ldl=self.alternative)

    # --- factorisations -------------------------------------------------
    @property
    def can_count(self):
        """Whether inertia counts are available (not the matvec route)."""
        return self.route != "matvec"

    @property
    def ldl(self):
        """The LDLᵀ factorisation object of M (symbolic analysis on first use)."""
        if self._ldl is None:
            self._ldl = Ldl(self.M)
        return self._ldl

    def _nudged(self, s0):
        """s0, then the :data:`NUDGES` shifts tried after an exactly zero pivot."""
        yield s0
        for tries in range(1, NUDGES + 1):
            yield s0 + (8.0 ** tries) * EPS * max(self.norm_m, abs(s0))

    def inertia_mu(self, s):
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
        absL, d, rows = ldl.factors()
        # entry (i, j) of L D Lᵀ sums at most min(k_i, k_j) products (k_i: the
        # length of row i of L), so row i of |E| sums to at most
        # Σ_j γ_{k_j+2} (|L||D||Lᵀ|)_ij, and also to γ_{k_i+2} (|L||D||Lᵀ| 1)_i
        k = np.asarray(rows, dtype=float) + 2.0
        gam = higham_gamma(k)
        absD = np.abs(d)
        by_col = absL @ (absD * (absL.T @ gam))
        by_row = gam * (absL @ (absD * (absL.T @ np.ones(self.size))))
        kmax = float(np.max(k))
        margin = (float(np.max(np.minimum(by_col, by_row))) * (1.0 + 2.0 * kmax * EPS)
                  + 2.0 * EPS * (self.norm_m + abs(s)))
        res = (int(np.sum(d < 0)), int(np.sum(d == 0)), int(np.sum(d > 0)), margin)
        self._counts[s] = res
        return res

    def inertia(self, x):
        """``(below, at, above, margin, how)`` counts of the eigenvalues of D at x."""
        kappa = self.kappa
        s0 = kappa * (1.0 - x)
        res = None
        how = (f"LDLᵀ without pivoting in "
               f"{'RCM' if self.ldl.order == 'natural' else 'a fill-reducing (AMD)'}"
               f" order, {self.ldl.how} (Sylvester inertia)")
        for tries, s in enumerate(self._nudged(s0)):   # a zero pivot: nudge the shift
            res = self.inertia_mu(s)
            if res is not None:
                break
        if res is None:
            raise ParameterError(
                f"count at x = {x!r}: the LDLᵀ factorisation of D̆ - xI needed "
                "pivoting at every nearby shift; pass a point x farther from the "
                "eigenvalues")
        if tries:
            how += f"; shift nudged to x = {1.0 - s / kappa!r} after a zero pivot"
        mu_below, mu_zero, mu_above, margin = res
        # λ < x  <=>  μ > s; a nudge moves the point by |s - s0| / κ
        margin_lam = (margin + abs(s - s0)) / kappa + 4.0 * EPS * (1.0 + abs(x))
        return mu_above, mu_zero, mu_below, margin_lam, how

    # --- Lanczos ----------------------------------------------------------
    def _factor_near(self, sigma):
        """Factorise M - sI at sigma (nudged after an exactly zero pivot); s."""
        for s in self._nudged(sigma):
            if self.ldl.factor(s):
                return s
        raise ParameterError(
            f"shift-invert at {sigma!r}: the LDLᵀ factorisation of M - sI met a zero "
            "pivot at every nearby shift")

    def _solve_at(self, s, X):
        if self.ldl.shift != s:
            self._factor_near(s)
        return self.ldl.solve(X)

    @contextlib.contextmanager
    def _inverse_near(self, sigma, desc):
        """``(s, (M - sI)⁻¹)``: the factorisation near sigma as a LinearOperator,
        every solve counted on a progress bar."""
        n = self.size
        with progress_bar(self.progress, desc=desc, unit="solve") as bar:
            s = self._factor_near(sigma)

            def solve(x):
                bar.update(1 if x.ndim == 1 else x.shape[1])
                return self._solve_at(s, x)
            yield s, spla.LinearOperator((n, n), matvec=solve, matmat=solve, dtype=float)

    def _shift_invert(self, k, sigma, v0=None, tol=0.0):
        """k eigenpairs of M nearest sigma (shift-invert Lanczos on the LDLᵀ
        factorisation); an unconverged run returns the Ritz pairs it has
        (their residuals are checked by the caller, so nothing is assumed)."""
        n = self.size
        k = min(k, n - 2)
        with self._inverse_near(sigma, "shift-invert Lanczos") as (s, op):
            ncv = min(n - 1, max(_NCV_FACTOR * k + 1, 20))
            try:
                mu, X = spla.eigsh(self.M, k=k, sigma=s, which="LM", OPinv=op,
                                   v0=start_vector(n) if v0 is None else v0,
                                   ncv=ncv, tol=tol, maxiter=max(300, 20 * k))
            except spla.ArpackNoConvergence as exc:
                mu, X = exc.eigenvalues, exc.eigenvectors
                if X is None or X.shape[1] < k:
                    # block shift-invert iteration from what ARPACK returned
                    rng = np.random.default_rng(SEED)
                    Y = rng.standard_normal((n, k + 4))
                    for _ in range(8):
                        Y, _ = np.linalg.qr(op.matmat(Y))
                    theta, V, _, _ = rayleigh_ritz(self.M, Y, self.norm_m)
                    near = np.argsort(np.abs(theta - s))[:k]
                    mu, X = theta[near], V[:, near]
        return mu, X, s

    def extreme_pair(self, sigma):
        """A Ritz pair at an end of the spectrum of M (shift-invert at sigma).

        Tolerances from tight to loose, each with a small restart budget:
        clustered ends (rings: relative spacing 1e-9 at 10^5 followers) are
        not resolved by shift-invert at a distant shift, and the enclosure
        comes from the residual bound and counts anyway (a looser Ritz pair
        only widens it).
        """
        n = self.size
        for tol, restarts in _EXTREME_TRIES:
            with self._inverse_near(sigma, "shift-invert Lanczos (end)") as (s, op):
                try:
                    return spla.eigsh(self.M, k=1, sigma=s, which="LM", OPinv=op,
                                      v0=start_vector(n), ncv=min(n - 1, 20), tol=tol,
                                      maxiter=restarts)
                except spla.ArpackNoConvergence:
                    continue
        mu, X, _ = self._shift_invert(1, sigma, tol=_EXTREME_TRIES[-1][0])
        return mu, X

    def lanczos(self, k, which):
        """k Ritz pairs of D at the top (``"LA"``) or bottom (``"SA"``) of its spectrum."""
        n = self.size
        k = min(k, n - 2)
        with progress_bar(self.progress, desc=f"Lanczos ({which})", unit="matvec") as bar:
            lam, X = spla.eigsh(counting_operator(self.D, bar), k=k, which=which,
                                v0=start_vector(n, positive=(which == "LA")),
                                ncv=min(n - 1, max(2 * k + 1, 40)), tol=0.0,
                                maxiter=100 * n)
        return lam, X

    # --- extremes ---------------------------------------------------------
    # tall-skinny dense kernels (QR, Rayleigh-Ritz, ARPACK's orthogonalisation)
    # run single-threaded: on a shared two-core machine two OpenBLAS threads
    # were measured 6x slower on a 10^5 x 24 QR
    @single_threaded_blas
    def extremes(self):
        """Enclosures ``(λ_min, λ_max, 1 - λ_max)`` (computed once)."""
        if self._extremes is None:
            self._extremes = (factor_extremes(self) if self.can_count
                              else matvec_extremes(self))
        return self._extremes

    def gap(self):
        """Enclosure of ``1 - λ_max``."""
        return self.extremes()[2]

    # --- windows ------------------------------------------------------------
    @single_threaded_blas
    def window(self, a, b, max_count):
        """``(values, errors, count, complete, how)`` of the eigenvalues in ``[a, b]``."""
        if not self.can_count:
            return matvec_window(self, a, b, max_count)
        step = WIDEN_SHARE * max(b - a, 1e-9 * max(1.0, abs(a)))
        asked = (a, b)
        for tries in range(WIDEN_TRIES + 1):
            try:
                out, moved = self._window_factor(a, b, max_count, step * 2.0 ** tries)
            except ParameterError:
                if tries == 0:
                    raise
                break              # the widened window holds too many: keep the last
            result, used = out, (a, b)
            if moved is None or tries == WIDEN_TRIES:
                break
            a, b = moved
        if used != asked:          # count and values are those of the wider window
            result = result[:4] + (f"{result[4]}; widened to [{used[0]!r}, {used[1]!r}] "
                                   "(an end on an eigenvalue or a wide count margin)",)
        return result

    def _count_closed(self, a, b):
        neg_b, zero_b, _, m_b, _ = self.inertia(b)
        neg_a, _, _, m_a, _ = self.inertia(a)
        return neg_b + zero_b - neg_a, m_a, m_b

    def _window_factor(self, a, b, max_count, step):
        """``((values, errors, count, complete, how), moved)``: the window and,
        when it is not complete, the window with its doubtful ends moved out
        (:func:`_moved_ends`; None when no end is in doubt)."""
        kappa, n = self.kappa, self.size
        count, m_a, m_b = self._count_closed(a, b)
        margin = max(m_a, m_b)
        how = "inertia count; shift-invert Lanczos + subspace iteration; Kahan bound"
        if count <= 0:
            return (np.empty(0), np.empty(0), 0, True, how), None
        if b - a <= CLUSTER_WIDTH * max(1.0, abs(a)) and (count > max_count or count >= n - 2):
            # a cluster (a repeated eigenvalue) in a window narrower than any
            # Ritz error: the count alone places every one of its eigenvalues
            # within the half-width (plus the count margin) of the centre
            mid = 0.5 * (a + b)
            err = 0.5 * (b - a) + margin
            return (np.full(count, mid), np.full(count, err), count, True,
                    "inertia count of a cluster narrower than CLUSTER_WIDTH"), None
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
            theta, V, R, slack = rayleigh_ritz(self.M, X, self.norm_m)
            inside = np.flatnonzero(np.abs(theta - centre) <= half)
            if inside.size > count:
                # more Ritz values than eigenvalues: the count best converged
                # (Kahan's bound holds for any subset of Ritz pairs, and the
                # count says these account for every eigenvalue of [a, b])
                res = np.linalg.norm(R[:, inside], axis=0)
                inside = np.sort(inside[np.argsort(res, kind="stable")[:count]])
            err = kahan_bound(R, inside, slack)
            if inside.size >= count and (err <= 1e-11 * max(1.0, self.norm_m)
                                         or err >= 0.5 * best):
                break
            best = min(best, err) if inside.size >= count else np.inf
            # block shift-invert subspace iteration: resolves multiplicities
            # that a single Krylov sequence cannot see
            Y = self._solve_at(sigma, V)
            rng = np.random.default_rng(SEED)
            X = np.column_stack([Y, rng.standard_normal((n, 2))])
            X = X[:, :p + 2]
        err_lam = err / kappa + 4.0 * EPS
        ritz = 1.0 - theta / kappa
        lam = ritz[inside]
        errs = np.full(lam.size, err_lam)
        keep = (lam >= a) & (lam <= b)
        lam, errs = lam[keep], errs[keep]
        order = np.argsort(lam)
        lam, errs = lam[order], errs[order]
        complete = bool(lam.size == count
                        and np.all(lam - errs - margin >= a)
                        and np.all(lam + errs + margin <= b))
        moved = None if complete else _moved_ends(ritz, err_lam, a, b, m_a, m_b, step)
        return (lam, errs, count, complete, how), moved


def _moved_ends(ritz, err, a, b, m_a, m_b, step):
    """The window [a, b] with each doubtful end moved out, or None.

    An end x is in doubt when the margin of its count exceeds `step` (the
    LDLᵀ without pivoting met growth there) or a Ritz value lies within
    ``err + margin + step`` of it: the count may have put that eigenvalue on
    either side, so no window ending at x is provably complete.  Structured
    graphs (meshes, rings) put eigenvalues on the bisection points of the
    network-norm search (a mesh of 3,600 followers: a double eigenvalue
    1.3e-13 from one).  It moves by ``max(step, 2 margin)``, at least the
    margin: the eigenvalues that the neighbour's count (which shares the end
    x and its inertia) may have put on this side of x lie within the margin
    of x, so inside the wider window, whose own completeness is proven at its
    new ends as for any window.
    """
    out = []
    for x, m, sign in ((a, m_a, -1.0), (b, m_b, 1.0)):
        doubt = m > step or bool(np.any(np.abs(ritz - x) <= err + m + step))
        out.append(x + sign * max(step, 2.0 * m) if doubt else x)
    if out[0] == a and out[1] == b:
        return None
    return out[0], out[1]
