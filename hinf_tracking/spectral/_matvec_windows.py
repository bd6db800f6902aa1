"""Eigenvalues of one sparse block in a window from products with D̆ only (private module).

``SparseBlock.window`` of :mod:`hinf_tracking.spectral._blocks` calls
:func:`matvec_window` on the matvec route: Lanczos from an end of the spectrum
when the window reaches it, Chebyshev-filtered Lanczos inside (a
Chebyshev-Jackson approximation p of the window's indicator, so that p(D̆) has
its largest eigenvalues on the window), and a delta filter
(:func:`delta_ritz`) for a window too narrow for that.  Every Ritz value gets
Kahan's bound; without a factorisation no count proves the window complete.
"""

import numpy as np
import scipy.sparse.linalg as spla

from .._progress import progress_bar
from ._lanczos import SEED, kahan_bound, rayleigh_ritz, start_vector

__all__ = []  # private module

#: most Chebyshev degree of the window filter
MAX_DEGREE = 1000
#: Rademacher probes of the Hutchinson estimate of the window's count
PROBES = 16
#: most Chebyshev degree of the delta filter of a window too narrow for
#: MAX_DEGREE (products with D̆ per vector; 0.1-0.2 s per 100 at 10⁵ rows)
MAX_DELTA_DEGREE = 8000
#: random vectors the delta filter is applied to at once
DELTA_VECTORS = 4


def grown(k, max_count, n):
    """The next number of Ritz pairs: twice k, capped by `max_count` and ``n - 2``."""
    return min(2 * k, max_count, n - 2)


def jackson(deg):
    """Jackson's damping factors ``g_0 .. g_deg`` of a Chebyshev series of degree
    `deg` (they keep the truncated series free of Gibbs oscillations)."""
    jj = np.arange(deg + 1)
    alpha = np.pi / (deg + 2)
    return ((1 - jj / (deg + 2)) * np.sin(alpha) * np.cos(jj * alpha)
            + np.cos(alpha) * np.sin(jj * alpha) / (deg + 2)) / np.sin(alpha)


def window_polynomial(a, b, lo, hi):
    """A Chebyshev-Jackson approximation of the indicator of ``[a, b]`` on ``[lo, hi]``.

    Parameters
    ----------
    a, b : float
        The window.
    lo, hi : float
        Bounds on the spectrum.

    Returns
    -------
    centre, half : float
        The affine map ``t = (x - centre) / half`` of ``[lo, hi]`` onto ``[-1, 1]``.
    coef : ndarray
        Chebyshev coefficients in t, Jackson-damped.
    p_min : float
        The smallest value of the polynomial on the window (400 points).
    """
    centre, half = 0.5 * (hi + lo), 0.5 * (hi - lo)
    ta, tb = (max(a, lo) - centre) / half, (min(b, hi) - centre) / half
    ta, tb = np.clip([ta, tb], -1.0, 1.0)
    width = np.arccos(ta) - np.arccos(tb)
    deg = int(min(MAX_DEGREE, max(20, np.ceil(6.0 * np.pi / max(width, 1e-12)))))
    j = np.arange(1, deg + 1)
    coef = np.empty(deg + 1)
    coef[0] = width / np.pi
    coef[1:] = 2.0 * (np.sin(j * np.arccos(ta)) - np.sin(j * np.arccos(tb))) / (j * np.pi)
    coef *= jackson(deg)
    grid = np.cos(np.linspace(np.arccos(tb), np.arccos(ta), 400))
    p_min = float(np.min(np.polynomial.chebyshev.chebval(grid, coef)))
    return centre, half, coef, p_min


def delta_ritz(block, sigma, radius):
    """Eigenvalues of D̆ near sigma, each proven to within its own residual.

    A Jackson-damped Chebyshev expansion of the delta function at sigma (the
    kernel polynomial method's; about ``π/deg`` wide in ``θ = arccos t``) of
    the degree that resolves `radius`, at most :data:`MAX_DELTA_DEGREE`,
    applied to :data:`DELTA_VECTORS` random vectors, then Rayleigh-Ritz on
    their span.  For a unit vector x, ``‖D̆x - θx‖`` bounds the distance from
    θ to the nearest eigenvalue: each Ritz value gets its own residual (plus
    the rounding allowance of :func:`rayleigh_ritz`).  Nothing says the
    eigenvalues near sigma are all found; what is found is proven.

    Returns
    -------
    values, errors : ndarray
    degree : int
    """
    n = block.size
    lam_min, lam_max, _ = block.extremes()
    lo, hi = lam_min.lo, lam_max.hi
    centre, half = 0.5 * (hi + lo), 0.5 * (hi - lo)
    t0 = float(np.clip((sigma - centre) / half, -1.0, 1.0))
    theta = np.arccos(t0)
    width = radius / (half * max(np.sin(theta), 1e-3))      # in θ
    deg = int(min(MAX_DELTA_DEGREE, max(50, np.ceil(2.0 * np.pi / max(width, 1e-12)))))
    coef = jackson(deg) * np.cos(np.arange(deg + 1) * theta)
    coef[0] *= 0.5
    D = block.D
    X = np.random.default_rng(SEED).standard_normal((n, DELTA_VECTORS))
    with progress_bar(block.progress, desc="delta filter", unit="matvec", total=deg) as bar:
        t_prev, t_cur = X, (D @ X - centre * X) / half
        Y = coef[0] * t_prev + coef[1] * t_cur
        for c in coef[2:]:
            t_prev, t_cur = t_cur, 2.0 * (D @ t_cur - centre * t_cur) / half - t_prev
            Y += c * t_cur
            bar.update(1)
    vals, _, R, slack = rayleigh_ritz(D, Y, block.norm_d)
    errs = np.linalg.norm(R, axis=0) + slack
    return vals, errs, deg


def filtered_ritz_vectors(block, a, b, max_count):
    """Ritz vectors of p(D̆), p from :func:`window_polynomial`, for the window ``[a, b]``.

    Parameters
    ----------
    block : SparseBlock
    a, b : float
        The window.
    max_count : int
        Most Ritz vectors.

    Returns
    -------
    X : ndarray
        The Ritz vectors of the largest eigenvalues of p(D̆).
    done : bool
        Whether the smallest of them is below ``0.9 min p`` on the window (so
        that the window's eigenvalues are probably all among them).
    """
    n = block.size
    lam_min, lam_max, _ = block.extremes()
    centre, half, coef, p_min = window_polynomial(a, b, lam_min.lo, lam_max.hi)
    D, deg = block.D, coef.size - 1

    with progress_bar(block.progress, desc="Chebyshev filter", unit="matvec") as bar:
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
        rng = np.random.default_rng(SEED)
        Z = rng.choice([-1.0, 1.0], size=(n, PROBES))
        est = float(np.mean(np.sum(Z * apply(Z), axis=0)))
        k = int(min(max_count, n - 2, max(8, np.ceil(1.5 * est) + 8)))
        while True:
            vals, X = spla.eigsh(op, k=k, which="LA", v0=start_vector(n),
                                 ncv=min(n - 1, 2 * k + 1), tol=1e-8)
            done = np.min(vals) < 0.9 * p_min
            if done or k >= min(max_count, n - 2):
                return X, done
            k = grown(k, max_count, n)


def matvec_window(block, a, b, max_count):
    """Ritz values of one block in ``[a, b]`` with their Kahan bounds (matvec route).

    Parameters
    ----------
    block : SparseBlock
    a, b : float
        The window.
    max_count : int
        Most Ritz values computed.

    Returns
    -------
    values, errors : ndarray
    count : None
        No count without a factorisation.
    complete : bool
        Always False.
    how : str
    """
    lam_min, lam_max, _ = block.extremes()
    n = block.size
    if b >= lam_max.lo or a <= lam_min.hi:
        which = "LA" if b >= lam_max.lo else "SA"
        k = 8
        while True:
            lam, X = block.lanczos(k, which)
            far = np.min(lam) < a if which == "LA" else np.max(lam) > b
            if far or k >= min(max_count, n - 2):
                break
            k = grown(k, max_count, n)
        how = ("Lanczos from the " + ("top" if which == "LA" else "bottom")
               + " of the spectrum; Kahan bound; completeness not proven "
               "(no factorisation)")
        complete_hint = far
    elif (window_polynomial(a, b, lam_min.lo, lam_max.hi)[2].size - 1 >= MAX_DEGREE
          or n * (b - a) > max_count * (lam_max.hi - lam_min.lo)):
        # too narrow for the window filter (at its capped degree it would pass
        # far more eigenvalues than the window holds), or holding more than
        # max_count eigenvalues at the mean density: ARPACK on the filter
        # would crawl; eigenvalues near the centre, each proven by its residual
        vals, errs, deg = delta_ritz(block, 0.5 * (a + b), 0.5 * (b - a))
        return vals, errs, None, False, (
            f"delta filter of degree {deg} at the window's centre; each value proven to "
            "within its residual; completeness not proven (no factorisation)")
    else:
        X, complete_hint = filtered_ritz_vectors(block, a, b, max_count)
        how = ("Chebyshev-filtered Lanczos; Kahan bound; completeness not "
               "proven (no factorisation)")
    theta, V, R, slack = rayleigh_ritz(block.D, X, block.norm_d)
    inside = np.flatnonzero((theta >= a) & (theta <= b))
    err = kahan_bound(R, inside, slack)
    lam = theta[inside]
    if not complete_hint:
        how += f"; stopped at max_count={max_count} Ritz values"
    return lam, np.full(lam.size, err), None, False, how
