"""Where :func:`~hinf_tracking.spectral.spectral_norm.network_norm` gets its eigenvalues.

Two sources with one interface (``route``, ``can_count``, ``enclosure()``,
``count(a, b)``, ``window(a, b, max_count)``): every eigenvalue of D̆ (the
dense route) or the spectrum oracle
:class:`~hinf_tracking.spectral.spectrum.BreveSpectrum` (sparse routes), with the
quadratic (Kato-Temple) sharpening of the error bounds of complete windows.
"""

import numpy as np
import scipy.sparse as sp

from .._constants import EPS as _EPS
from .spectrum import BreveSpectrum

__all__ = []  # private module

#: the dense route hands over to the factorisation route when LAPACK's error bound
#: ``N eps ‖D̆‖∞`` on the eigenvalues exceeds this share of ``1 - λ_max`` (g moves
#: by up to about that share of ``g`` over the error)
KNOWN_ERROR_SHARE = 1e-8


class _KnownSpectrum:
    """Every eigenvalue is known (dense route)."""

    route = "dense"
    can_count = True

    def __init__(self, eigenvalues):
        self.ev = np.sort(np.real(np.asarray(eigenvalues)))

    def enclosure(self):
        return float(self.ev[0]), float(self.ev[-1]), float(self.ev[0]), float(self.ev[-1]), \
            0.0, 0.0

    def count(self, a, b):
        return int(np.searchsorted(self.ev, b, "right") - np.searchsorted(self.ev, a, "left"))

    estimate = count

    def window(self, a, b, max_count=None):
        lo, hi = np.searchsorted(self.ev, a, "left"), np.searchsorted(self.ev, b, "right")
        vals = self.ev[lo:hi]
        return vals, np.zeros(vals.size), True


class _OracleSpectrum:
    """A :class:`~hinf_tracking.spectral.spectrum.BreveSpectrum` (sparse routes)."""

    def __init__(self, spectrum):
        self.spec = spectrum
        self.route = spectrum.route
        self.can_count = bool(spectrum.is_affordable)
        self._below = {}

    def enclosure(self):
        lo, hi = self.spec.extremes()
        gap = self.spec.gap()          # 1 - λ_max to high relative accuracy
        lam_max = 1.0 - gap.value
        self.lo, self.hi = float(lo.lo), float(min(hi.hi, 1.0 - gap.lo))
        # windows that reach an end of the enclosure are padded (no eigenvalue
        # lies in the pads) so that no window ends at an eigenvalue and its
        # completeness is provable by counts
        self.pad_top = 0.5 * gap.lo
        self.pad_low = 0.5 * max(lo.width, 1e-9 * max(1.0, abs(lo.value)))
        # (the differences are rounded: one eps of the value more)
        err_lo = max(lo.hi - lo.value, lo.value - lo.lo) + _EPS * max(1.0, abs(lo.value))
        # without counts λ_max is taken at the middle of its enclosure, with
        # half its width as the error (the Ritz value can sit near one end:
        # the Rayleigh bound below is much tighter than Collatz-Wielandt above)
        bottom = max(float(hi.lo), 1.0 - float(gap.hi))
        if not self.can_count and bottom <= self.hi:
            # (with counts the Ritz value is kept: the top window's exact
            # eigenvalues then settle it, and a midpoint would enter `best`
            # unchecked)
            mid = 0.5 * (bottom + self.hi)
            err_mid = max(self.hi - mid, mid - bottom) + _EPS
            if err_mid < max(gap.hi - gap.value, gap.value - gap.lo):
                return self.lo, self.hi, float(lo.value), mid, float(err_lo), err_mid
        err_hi = max(gap.hi - gap.value, gap.value - gap.lo) + _EPS
        return self.lo, self.hi, float(lo.value), float(lam_max), float(err_lo), float(err_hi)

    def _inertia(self, x):
        # neighbouring intervals share their ends: one factorisation per point
        if x not in self._below:
            self._below[x] = self.spec.inertia(x)
        return self._below[x]

    def estimate(self, a, b):
        """Expected count in [a, b] from the counts already known (no new
        factorisation): the count between the nearest counted points around
        it, times its share of their distance.  The enclosure's ends count as
        counted (none of the N eigenvalues lies below ``lo`` or above ``hi``)."""
        pts = sorted(self._below)
        left = [x for x in pts if x <= a]
        right = [x for x in pts if x >= b]
        x0, n0 = (left[-1], self._below[left[-1]].negative) if left else (self.lo, 0)
        if right:
            x1 = right[0]
            n1 = self._below[x1].negative + self._below[x1].zero
        else:
            x1, n1 = self.hi, self.spec.n
        width = max(x1 - x0, b - a)
        return (n1 - n0) * (b - a) / width if width > 0 else float(n1 - n0)

    def count(self, a, b):
        """Eigenvalues in [a, b] (as BreveSpectrum.count_in, each end factorised once)."""
        if not self.can_count:
            return None
        at_b = self._inertia(b)
        return int(at_b.negative + at_b.zero - self._inertia(a).negative)

    def window(self, a, b, max_count=None):
        a = a - self.pad_low if a <= self.lo else a
        b = b + self.pad_top if b >= self.hi else b
        w = self.spec.eigenvalues_in(a, b) if max_count is None else \
            self.spec.eigenvalues_in(a, b, max_count=max_count)
        values, errors = np.asarray(w.values, float), np.asarray(w.errors, float)
        if w.complete:
            errors = _quadratic_errors(values, errors, a, b)
        return values, errors, bool(w.complete)


def _quadratic_errors(values, errors, a, b):
    """Sharper error bounds for a *complete* window (every eigenvalue of [a, b] found).

    Ritz values whose residual intervals overlap form clusters.  A cluster C
    with residual bound ``r_C = sqrt(Σ r_i²)`` lies at a distance ``δ_C`` from
    every other eigenvalue (the other clusters' intervals, and the window's
    ends, beyond which no eigenvalue of the window lies); when ``δ_C > r_C`` the
    quadratic residual bound of the symmetric eigenproblem gives
    ``|θ_i - λ_i| <= r_C² / δ_C`` (Kato-Temple; Mathias, SIMAX 19, 1998), much
    smaller than ``r_C`` near the boundary where g is sensitive to λ.
    """
    if values.size == 0:
        return errors
    order = np.argsort(values)
    v, e = values[order], errors[order]
    clusters, start = [], 0
    for k in range(1, v.size + 1):
        if k == v.size or v[k] - e[k] > v[k - 1] + e[k - 1]:
            clusters.append((start, k))
            start = k
    out = e.copy()
    for idx, (i, j) in enumerate(clusters):
        lo_c, hi_c = v[i] - e[i], v[j - 1] + e[j - 1]
        left = v[clusters[idx - 1][1] - 1] + e[clusters[idx - 1][1] - 1] if idx else a
        right = v[clusters[idx + 1][0]] - e[clusters[idx + 1][0]] \
            if idx + 1 < len(clusters) else b
        delta = min(lo_c - left, right - hi_c)
        r_c = float(np.sqrt(np.sum(e[i:j] ** 2)))
        if delta > r_c > 0:
            out[i:j] = np.minimum(e[i:j], r_c ** 2 / delta)
    result = np.empty_like(out)
    result[order] = out
    return result


def spectrum_source(problem, spectrum):
    """The spectrum the network norm walks through: `spectrum` (a
    :class:`~hinf_tracking.spectral.spectrum.BreveSpectrum`) behind the oracle
    interface, or every eigenvalue of the problem when it is None — unless
    their error bound is more than :data:`KNOWN_ERROR_SHARE` of ``1 - λ_max``
    (a review found an "exact" value 3.7e-7 low on a star with
    ``1 - λ_max = 2.2e-8``): then the factorisation route's spectrum."""
    if spectrum is not None:
        return _OracleSpectrum(spectrum)
    ev = np.real(np.asarray(problem.eigenvalues))
    D = problem.D_breve
    if ev.size and D.shape[0] * _EPS * float(abs(D).sum(axis=1).max()) \
            > KNOWN_ERROR_SHARE * (1.0 - float(ev[-1])):
        # LAPACK's λ_max is not accurate enough relative to 1 - λ_max (a barely
        # pinned graph, where g is steep): the factorisation route computes the
        # gap to high relative accuracy (shift-invert on κ(I - D̆))
        return _OracleSpectrum(BreveSpectrum(
            D if sp.issparse(D) else sp.csr_matrix(D), problem.kappa, problem.components,
            route="factor", progress=False))
    return _KnownSpectrum(ev)
