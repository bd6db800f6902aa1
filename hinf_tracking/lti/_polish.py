"""The polish of AB13DD's peak near the stability boundary (private; its one user
is :func:`hinf_tracking.lti.norms.hinfnorm_abcd`)."""

import numpy as np

__all__ = []  # private module

#: poles closer than this to the boundary get AB13DD's peak polished (measured
#: on the paper's leader and printed F, before AB13DD saw a balanced realisation:
#: AB13DD's peak was up to 3.1e-3 below σ_max's local maximum for 1 - ρ in
#: [1e-5, 3e-5] and up to 4.3e-6 in [1e-4, 1e-3]; beyond 1e-3 at most 4.4e-9,
#: within the 1e-8 allowed for it)
POLISH_DISTANCE = 1e-3
#: frequencies per window on each level of the polish's grid refinement
POLISH_GRID = 33
#: the polish refines each window's grid step down to this fraction of its width
POLISH_XTOL = 1e-6


def _sigma_grid(A, B, C, D, discrete):
    """Vectorised ``ω -> σ_max(G)`` for the polish's grids: the same LU solves
    as :func:`~hinf_tracking.lti.level_set.sigma_max_function`, stacked over the frequencies.

    The Schur form ``(zI - T)⁻¹`` and the modal form ``C V diag(1/(z - λ_k)) V⁻¹ B``
    were tried and rejected: on the paper's leader with poles 1e-6 to 1e-8
    inside the circle they were off by 1e-7 to 1e-4 relative, where the
    plain LU solve agreed with a 40-digit evaluation to about 1e-11.
    """
    n, m = B.shape
    eye = np.eye(n)
    Bc = B.astype(complex)
    vector = min(D.shape) == 1

    def sigma(w):
        z = np.exp(1j * w) if discrete else 1j * w
        X = np.linalg.solve(z[:, None, None] * eye - A, np.broadcast_to(Bc, (w.size, n, m)))
        G = C @ X + D
        if vector:
            return np.sqrt(np.sum(np.abs(G) ** 2, axis=(1, 2)))
        return np.linalg.svd(G, compute_uv=False)[:, 0]

    return sigma


def polish_peak(A, B, C, D, discrete, gpeak, fpeak):
    """Refine AB13DD's peak for lightly damped systems (poles within
    :data:`POLISH_DISTANCE` of the boundary).

    There AB13DD (tol 1e-10) was measured to return a peak up to 1e-3 too low
    (a mode with 1 - ρ = 1.1e-5: 7.9215 where σ_max reaches 7.9317), and to
    vary by that much between matrices equal to 1e-16.  Every evaluation of
    σ_max(G(e^{jω})) is a true lower bound of the norm, so the larger of AB13DD's
    value and a local maximisation around its peak and around the frequencies of
    the poles nearest the boundary is returned.

    Each window (half-width 20 times the pole's distance to the boundary; the
    same around AB13DD's peak; windows that coincide are merged) gets a grid
    of :data:`POLISH_GRID` frequencies, all windows at once, refined around
    each window's best point until the grid step is :data:`POLISH_XTOL` of
    the window's width; a parabola through the best point and its neighbours
    gives the last frequency.  The value is σ_max there (:func:`_sigma_grid`).
    """
    ev = np.linalg.eigvals(A)
    dist = 1.0 - np.abs(ev) if discrete else -ev.real
    near = np.flatnonzero(dist < POLISH_DISTANCE)
    if near.size == 0:
        return gpeak, fpeak
    top = np.pi if discrete else np.inf
    order = near[np.argsort(dist[near])][:2]
    wins = [(float(abs(np.angle(ev[k])) if discrete else abs(ev[k].imag)),
             max(20.0 * float(dist[k]), 1e-12)) for k in order]
    if np.isfinite(fpeak) and all(abs(fpeak - w0) > 0.25 * half for w0, half in wins):
        wins.append((float(fpeak), wins[0][1]))
    merged = []
    for w0, half in wins:
        if all(abs(w0 - w1) > 0.25 * min(half, h1) for w1, h1 in merged):
            merged.append((w0, half))
    lo0 = np.array([max(0.0, w0 - half) for w0, half in merged])
    hi0 = np.array([min(top, w0 + half) for w0, half in merged])
    keep = hi0 > lo0
    lo0, hi0 = lo0[keep], hi0[keep]
    if lo0.size == 0:
        return gpeak, fpeak
    sigma = _sigma_grid(A, B, C, D, discrete)
    t = np.linspace(0.0, 1.0, POLISH_GRID)
    lo, hi = lo0.copy(), hi0.copy()
    rows = np.arange(lo.size)
    best_g, best_w = gpeak, fpeak
    while True:
        grid = lo[:, None] + (hi - lo)[:, None] * t[None, :]
        try:
            vals = sigma(grid.ravel()).reshape(grid.shape)
        except np.linalg.LinAlgError:       # a grid point exactly on a pole
            break
        vals[~np.isfinite(vals)] = -np.inf
        k = np.argmax(vals, axis=1)
        top_k = int(np.argmax(vals[rows, k]))
        if vals[top_k, k[top_k]] > best_g:
            best_g, best_w = float(vals[top_k, k[top_k]]), float(grid[top_k, k[top_k]])
        step = (hi - lo) / (POLISH_GRID - 1)
        if np.all(step <= POLISH_XTOL * (hi0 - lo0)):
            break
        where = grid[rows, k]
        lo, hi = np.maximum(lo0, where - step), np.minimum(hi0, where + step)
    # the vertex of the parabola through the best grid point and its neighbours
    inner = (k > 0) & (k < POLISH_GRID - 1)
    if np.any(inner):
        r = rows[inner]
        y0, y1, y2 = vals[r, k[inner] - 1], vals[r, k[inner]], vals[r, k[inner] + 1]
        curv = y0 - 2.0 * y1 + y2
        ok = np.isfinite(curv) & (curv < 0)
        if np.any(ok):
            shift = 0.5 * (y0[ok] - y2[ok]) / curv[ok]
            w = grid[r[ok], k[inner][ok]] + np.clip(shift, -1.0, 1.0) * step[r[ok]]
            v = sigma(w)
            j = int(np.argmax(v))
            if v[j] > best_g:
                best_g, best_w = float(v[j]), float(w[j])
    return best_g, best_w
