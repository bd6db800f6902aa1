"""Enclosures of the ends of the spectrum of one sparse block of D̆ (private module).

``SparseBlock.extremes`` of :mod:`hinf_tracking.spectral._blocks` calls
:func:`factor_extremes` on the factorisation routes (shift-invert Lanczos at
the ends of the spectrum of ``M = κ (I - D̆)``, checked by LDLᵀ inertia counts
or Collatz-Wielandt bounds) and :func:`matvec_extremes` on the matvec route
(Lanczos on D̆, Collatz-Wielandt and Rayleigh bounds above and below λ_max,
``ρ(|M|)`` and Gershgorin below λ_min).  The arguments are in the docstring of
:mod:`hinf_tracking.spectral.spectrum`; the block supplies its matrices, norms,
Ritz pairs (``extreme_pair``, ``lanczos``) and counts (``inertia_mu``).
"""

import numpy as np
import scipy.sparse.linalg as spla

from .._constants import EPS
from ._lanczos import higham_gamma, kahan_bound, rayleigh_lower, rayleigh_ritz, start_vector
from ._spectrum_types import Enclosure

__all__ = []  # private module

#: products with D̆ + I that refine the Perron vector for the λ_max enclosure
PERRON_STEPS = 3
#: relative shifts that make a nonnegative vector positive (each gives a valid bound)
POSITIVE_SHIFTS = (0.0, 1e-12, 1e-9, 1e-6, 1e-3)


def positive_copies(x):
    """The copies ``x + shift max(x)``, for each of :data:`POSITIVE_SHIFTS`, that are > 0."""
    for shift in POSITIVE_SHIFTS:
        y = x + shift * np.max(x)
        if np.all(y > 0):
            yield y


def first_ritz(mat, X, norm):
    """The first Ritz value and vector of `mat` on range(X) and its residual bound.

    Parameters
    ----------
    mat : sparse matrix
        Symmetric.
    X : ndarray
        Columns spanning the trial subspace.
    norm : float
        ``‖mat‖∞``, for the rounding allowance.

    Returns
    -------
    theta : float
    v : ndarray
        The Ritz vector.
    r : float
        Kahan's residual bound plus the rounding allowance.
    """
    theta, V, R, slack = rayleigh_ritz(mat, X, norm)
    return float(theta[0]), V[:, 0], kahan_bound(R, [0], slack)


def collatz_wielandt_m(block, x):
    """Bounds ``lo <= μ_min(M) <= hi`` from positive vectors near |x|, or None.

    M = sI - B with B >= 0 (D̆ entrywise nonnegative), so for every y > 0
    ``min_i (My)_i / y_i <= μ_min(M) = s - ρ(B) <= max_i (My)_i / y_i``
    (Collatz-Wielandt for B).  (My)_i is computed with an absolute error at
    most ``γ_row (|M| y)_i``, which is allowed for, as are the division and the
    forming of M from D̆ (``2 eps ‖M‖``, as for the counts).

    Parameters
    ----------
    block : SparseBlock
    x : ndarray
        An approximate eigenvector of μ_min(M).

    Returns
    -------
    (float, float) or None
        None when D̆ has a negative entry or no copy of |x| is positive.
    """
    if not block.nonneg:
        return None
    x = np.abs(np.asarray(x, float).ravel())
    M = block.M
    absM = abs(M)
    g = higham_gamma(block.max_row + 2)
    lo, hi = -np.inf, np.inf
    for y in positive_copies(x):
        ratio = (M @ y) / y
        # rounding of (My)_i, of the division, and of forming M from D̆
        err = g * (absM @ y) / y + 4.0 * EPS * np.abs(ratio) + 2.0 * EPS * block.norm_m
        lo = max(lo, float(np.min(ratio - err)))
        hi = min(hi, float(np.max(ratio + err)))
    return None if not np.isfinite(lo) else (lo, hi)


def _lam_enclosure(mu0, lo_mu, hi_mu, how, ok, kappa):
    """The enclosure of ``λ = 1 - μ/κ`` from one of μ."""
    return Enclosure(1.0 - hi_mu / kappa, 1.0 - lo_mu / kappa, 1.0 - mu0 / kappa, how, ok)


def _factor_end(block, end, sigma):
    """``(μ0, lo, hi, how, ok)`` for μ_min (``end="max"``, λ_max) or μ_max of M."""
    _, X = block.extreme_pair(sigma)
    mu0, v, r = first_ritz(block.M, X, block.norm_m)
    if end == "max":
        cw = collatz_wielandt_m(block, v)
        if cw is not None and cw[0] >= mu0 - r:
            # no count needed: Collatz-Wielandt proves μ_min >= cw[0]
            return (mu0, cw[0], min(mu0 + r, cw[1]),
                    "shift-invert Lanczos; residual bound for the Ritz value; "
                    "Collatz-Wielandt bounds for μ_min(M) of the M-matrix κ(I - D̆)", True)
        below, zero, _, margin = block.inertia_mu(mu0 - r) or (None, 0, 0, 0)
        ok = below == 0 and zero == 0
        lo_mu, hi_mu = mu0 - r - margin, mu0 + r
        if cw is not None:
            lo_mu, hi_mu = max(lo_mu, cw[0]), min(hi_mu, cw[1])
    else:
        _, zero, above, margin = block.inertia_mu(mu0 + r) or (0, 0, None, 0)
        ok = above == 0 and zero == 0
        lo_mu, hi_mu = mu0 - r, mu0 + r + margin
    if ok:
        how = ("shift-invert Lanczos; residual bound for the Ritz value; "
               "LDLᵀ inertia count proves no eigenvalue beyond it")
    else:       # should not happen: fall back to the residual bound only
        lo_mu, hi_mu = mu0 - r, mu0 + r
        how = ("shift-invert Lanczos; residual bound only (the inertia "
               "count did not confirm that this is the extreme eigenvalue)")
    return mu0, lo_mu, hi_mu, how, ok


def factor_extremes(block):
    """``(λ_min, λ_max, 1 - λ_max)`` enclosures of a block on a factorisation route.

    λ_max <-> μ_min (shift 0, M is positive definite); λ_min <-> μ_max (shift
    above Gershgorin's bound for M).  A loose ARPACK tolerance: the enclosure
    comes from the residual bound and the counts (or the Collatz-Wielandt
    bounds), not from ARPACK's convergence test, and clustered ends (rings)
    make tol=0 very slow.

    Parameters
    ----------
    block : SparseBlock

    Returns
    -------
    lam_min, lam_max, gap : Enclosure
    """
    kappa = block.kappa
    sig_top = block.norm_m * (1.0 + 1e-3) + 1e-12
    top = _factor_end(block, "max", 0.0)
    bottom = _factor_end(block, "min", sig_top)
    mu0, lo_mu, hi_mu, how, ok = top
    gap = Enclosure(lo_mu / kappa, hi_mu / kappa, mu0 / kappa, how, ok)
    return _lam_enclosure(*bottom, kappa), _lam_enclosure(*top, kappa), gap


def _perron_bounds(D, v):
    """``(lower, how_lower, upper, how_upper)`` on ρ(D) of a nonnegative D
    (CSR) from a vector v near its Perron vector.

    Positive vectors near the Perron vector: v itself (tight, when it is
    positive), shifted copies (always positive) and :data:`PERRON_STEPS`
    products with D + I >= 0, which damp the error components that spread
    the ratios (Dy)_i / y_i (on an Erdős–Rényi graph of 10^6 followers:
    3.7e-14 -> 2.4e-14 above the Ritz value); every one gives a valid
    bound, the best is kept.
    """
    x = np.abs(v)
    candidates = [x]
    for _ in range(PERRON_STEPS):
        x = D @ x + x
        x = x / np.max(x)
        candidates.append(x)
    cw, t_low, how_lo = np.inf, -np.inf, "residual bound"
    # (Dy)_i is computed with a relative error at most γ_row (D >= 0, y > 0),
    # the division adds eps: the ratios are widened by both (the factors below
    # carry γ once more than needed: conservative)
    row = int(np.max(np.diff(D.indptr)))
    gam = higham_gamma(row + 2)
    up = (1.0 + gam) * (1.0 + 4.0 * EPS) / (1.0 - gam)
    down = (1.0 - gam) * (1.0 - 4.0 * EPS) / (1.0 + gam)
    for x in candidates:
        for y in positive_copies(x):
            ratio = (D @ y) / y
            cw = min(cw, float(np.max(ratio)) * up + 8 * EPS)
            t_low = max(t_low, float(np.min(ratio)) * down)
    rq = max(rayleigh_lower(D, c, row) for c in candidates)
    if rq > t_low:
        t_low, how_lo = rq, "Rayleigh quotient (rounding bounded)"
    return t_low, how_lo, cw, "Collatz-Wielandt ρ(D̆) <= max (D̆y)_i / y_i"


def _perron_vector(mat, fallback):
    """The Perron vector of the nonnegative `mat` from Lanczos (the Ritz vector
    so far when ARPACK stops early; `fallback` when it has none)."""
    n = mat.shape[0]
    try:
        return spla.eigsh(mat, k=1, which="LA", v0=start_vector(n, positive=True),
                          ncv=min(n - 1, 40), tol=1e-8, maxiter=50 * n)[1][:, 0]
    except spla.ArpackNoConvergence as exc:          # pragma: no cover
        vecs = exc.eigenvectors
        return vecs[:, 0] if vecs is not None and vecs.shape[1] else fallback


def _matvec_top(block):
    """Enclosures of λ_max and ``1 - λ_max``: Lanczos, residual bound from below;
    Collatz-Wielandt (D̆ >= 0) or Gershgorin above."""
    _, X = block.lanczos(1, "LA")
    t_max, v, r_max = first_ritz(block.D, X, block.norm_d)
    hi, how_hi, rig = block.gersh[1], "Gershgorin", True
    t_low, how_lo = -np.inf, "residual bound"
    if block.nonneg:
        t_low, how_lo, cw, how_cw = _perron_bounds(block.D, v)
        if cw < hi:
            hi, how_hi = cw, how_cw
    lo = max(t_max - r_max, t_low)
    if hi < lo:         # contradictory bounds: should not happen; say so
        rig, how_hi = False, how_hi + " (below the lower bound: not rigorous)"
    lam_max = Enclosure(lo, max(hi, lo), t_max,
                        f"Lanczos on D̆; {how_lo} below; {how_hi} above", rig)
    gap = Enclosure(1.0 - lam_max.hi, 1.0 - lam_max.lo, 1.0 - t_max, lam_max.how, rig)
    return lam_max, gap


def _matvec_bottom(block):
    """Enclosure of λ_min: Lanczos, residual bound from above; ρ(|M|) or Gershgorin below."""
    _, X = block.lanczos(1, "SA")
    t_min, v, r_min = first_ritz(block.D, X, block.norm_d)
    lo, how_lo = block.gersh[0], "Gershgorin"
    # μ_max(M) <= ρ(|M|) <= max (|M|y)_i / y_i for y > 0, tight at the Perron
    # vector of |M| (a Ritz vector of D̆ there gave ρ(|M|) 1.7x too large on
    # an Erdős–Rényi graph of 10⁵ followers)
    absM = abs(block.M).tocsr()
    rho = _perron_bounds(absM, _perron_vector(absM, np.abs(v) + 1e-3 * np.max(np.abs(v))))[2]
    if 1.0 - rho / block.kappa > lo:
        lo, how_lo = 1.0 - rho / block.kappa, "μ_max(M) <= ρ(|M|) (Collatz-Wielandt)"
    hi = t_min + r_min
    return Enclosure(min(lo, hi), hi, t_min,
                     f"Lanczos on D̆; residual bound above; {how_lo} below", True)


def matvec_extremes(block):
    """``(λ_min, λ_max, 1 - λ_max)`` enclosures of a block on the matvec route.

    Parameters
    ----------
    block : SparseBlock

    Returns
    -------
    lam_min, lam_max, gap : Enclosure
    """
    lam_max, gap = _matvec_top(block)
    return _matvec_bottom(block), lam_max, gap
