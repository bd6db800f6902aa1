"""The exact network norm of a platoon with equal weights, from its Toeplitz structure.

A predecessor-following platoon with equal weights has ``D̆ = λI + μS`` (S the
down-shift: car i hears car i - 1, car 1 the leader; one Jordan block of order
N).  With ``A_c = Â - (1 - λ)FC̃`` (every mode's matrix) and, at ``z = e^{jω}``,
``G = (zI - A_c)⁻¹``, the Neumann series of ``zI - I⊗A_c - μS⊗FC̃`` ends after N
terms; when C̃ has one row and B̂ω one column::

    T(z) = I⊗P + Σ_{k=1}^{N-1} μ u^{k-1} S^k ⊗ q r,
    P = C G B̂ω,  q = C G F,  r = C̃ G B̂ω,  u = μ C̃ G F  (the link transfer).

With ``u = ρ e^{jφ}`` the unitary ``diag(e^{-jkφ})`` removes the phase of u, so
σ_max(T(z)) = ‖T̃‖ for ``T̃ = I⊗P + K_ρ⊗W``, ``W = μ e^{-jφ} q r`` and the real
Toeplitz ``K_ρ = Σ ρ^{k-1} S^k``; and, completing the square in ``T̃ᴴT̃``::

    σ_max(T(z))² = c ‖K_ρ + ζ I‖² + ‖P‖² - |WᴴP|²/c,  c = ‖W‖²,  ζ = WᴴP / c.

Every frequency costs O(N) (a first-order recursion per product with K_ρ):

* **lower end**: a grid, the largest values refined (Brent); every value is a
  Rayleigh quotient ``‖T̃ v‖`` (a lower bound);
* **upper end**: a sweep of [0, π] by arcs ``[a, b]``.  ``t ↦ ‖T̃₀ + t T̃₁‖``
  (T̃ linearised at the arc's centre) is convex, so on the arc
  ``‖T̃(ω)‖ <= max(‖T̃(a)‖, ‖T̃(b)‖) + 2R`` with R the Taylor remainder
  ``(δ²/2) sup ‖T̃''‖`` of :mod:`hinf_tracking.directed._platoon_bounds`.  The
  ends are proven below ``γ - 2R``, ``γ = lower (1 + rtol)``: by
  ``‖K_ρ + ζI‖ <= |ζ| + Σρ^k`` when that is enough, else by the O(N)
  finite-horizon bounded-real test of :mod:`._finite_horizon` (K_ρ + ζI is
  the input-output map of a scalar system over N steps: a backward Riccati
  recursion, each of its N 2 × 2 dissipation inequalities checked with
  rounding allowances).  A second-order bound matters: near the peak a
  first-order (Lipschitz) one needed 10⁴ arcs at 10 cars; this needs 120-165
  at 10 to 1,000 cars and about 300 at 10⁴.

The platoon's norm grows as ρ_max^N (4 % per car with the paper's leader and
printed F); the level-set pencil of the stacked system is too ill-conditioned
for it above about 30 cars (:mod:`hinf_tracking.directed.norm`), this route is
not.  The 3 × 3 local quantities are computed with G refined in long double
(two Newton-Schulz steps; the residual bounds G's error), and that error is
carried into the bounds.
"""

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.optimize import minimize_scalar
from scipy.signal import lfilter

from ._finite_horizon import log_square_sums, toeplitz_bounded
from ._platoon_bounds import k_bound, remainder, rounding
from ._resolvent import LocalResolvent
from ._sweep import sweep

__all__ = ["platoon_structure", "PlatoonTransfer", "platoon_norm"]

#: largest platoon whose σ_max comes from a dense eigensolver of the closed-form
#: Gram matrix (faster than Lanczos there; both give a Rayleigh quotient)
DENSE_SIGMA_MAX = 200
#: sweep steps before the upper end is given up (inf)
MAX_STEPS = 20000
_EPS = np.finfo(float).eps
#: ‖W‖² or ‖P‖² below this (and not exactly zero) proves nothing (:meth:`local`)
_SAFE = 2.0 ** -960
_GRID = 160


def _log_norm(v):
    """log ‖v‖₂ without overflow or underflow (-inf for v = 0)."""
    top = float(np.max(np.abs(v))) if np.size(v) else 0.0
    if not top > 0:
        return -np.inf
    return float(np.log(top) + np.log(np.linalg.norm(np.asarray(v) / top)))


def platoon_structure(D):
    """``(λ, μ)`` when ``D = λI + μS`` exactly (μ > 0, N >= 2), else None.

    Compared as sparse matrices, O(nnz): "auto" asks this of every large graph
    (a dense comparison took 2.4 GB at 10⁴ followers: a review)."""
    D = sp.csr_matrix(D, dtype=float)
    n = D.shape[0]
    if n < 2:
        return None
    lam, mu = float(D[0, 0]), float(D[1, 0])
    expect = sp.diags([np.full(n, lam), np.full(n - 1, mu)], [0, -1], format="csr")
    return (lam, mu) if mu > 0 and (D != expect).nnz == 0 else None


class PlatoonOverflow(OverflowError):
    """σ_max cannot be formed in floating point; ``log_lower`` is log ‖T̃ e_1‖, a
    lower bound of log σ_max (in the transfer's scaled units)."""

    def __init__(self, log_lower, rho, n):
        super().__init__(f"the platoon's transfer matrix exceeds the float range (link "
                         f"gain {rho:.6g} over {n} cars)")
        self.log_lower = float(log_lower)


class PlatoonTransfer:
    """σ_max(T(e^{jω})) of an equal-weight platoon and proven bounds on it (module docstring).

    Its values are those of ``2^-e T`` with ``e = self.model.exponent`` (0 unless
    C or B̂ω has entries beyond 2^±100: :class:`~._resolvent.LocalResolvent`).

    Parameters
    ----------
    problem : TrackingProblem
        ``D̆ = λI + μS``, C̃ with one row, B̂ω with one column.
    F : ndarray, shape (order, 1)
    lam, mu : float
        From :func:`platoon_structure`.
    """

    def __init__(self, problem, F, lam, mu):
        self.n = int(problem.n_followers)
        self.mu = float(mu)
        self.model = LocalResolvent(problem, F, lam, u_scale=mu)
        self.evaluations = 0
        self._v = None
        self._k = np.arange(self.n - 1, dtype=float)

    def local(self, w):
        """The local data at ``e^{jw}`` (:class:`~._resolvent.LocalResolvent`) and the
        phase-free quantities ρ, W, c, ζ and rest (module docstring)."""
        loc = self.model.data(w)
        u, r = complex(loc["u"][0]), complex(loc["r"][0])
        rho = abs(u)
        loc["rho'"] = (np.conj(u) * loc["u_t"]).real / rho if rho > 0 else np.inf
        W = self.mu * (np.conj(u) / rho if rho > 0 else 1.0) * loc["q"] * r
        c = float(np.vdot(W, W).real)
        pp = float(np.vdot(loc["P"], loc["P"]).real)
        zeta = complex(np.vdot(W, loc["P"])) / c if c > 0 else 0.0
        rest = max(pp - c * abs(zeta) ** 2, 0.0)
        # squares near the underflow range carry absolute errors that the relative
        # allowances do not cover: nothing is proven there (C and B̂ω are brought
        # within 2^±100 in LocalResolvent, so this needs a near-zero of P or W)
        unsafe = (c < _SAFE and bool(np.any(W != 0))) or 0 < pp < _SAFE
        loc.update(rho=rho, W=W, c=c, zeta=zeta, rest=rest, unsafe=unsafe,
                   p_norm=float(np.sqrt(pp)))
        return loc

    def rounding(self, loc, level):
        """:func:`~._platoon_bounds.rounding`."""
        return rounding(self, loc, level)

    def remainder(self, mid, half, left):
        """:func:`~._platoon_bounds.remainder`, ‖K_ρ‖ bounded at the left end."""
        return remainder(self, mid, half, k_bound(self, left["loc"], left["tau"]))

    def geometric(self, x, order=0):
        """The ``order``-th derivative of ``Σ_{k<N-1} x^k`` (x >= 0)."""
        k = self._k[order:]
        coef = np.ones_like(k)
        for j in range(order):
            coef = coef * (k - j)
        return float(np.sum(coef * x ** (k - order)))

    def _matvec(self, loc, x, scale, adjoint=False):
        """``(K_ρ + ζI) x / scale`` (or the adjoint), by the recursion of K_ρ."""
        a = [1.0, -loc["rho"]]
        if adjoint:
            y = lfilter([0.0, 1.0], a, x[::-1] / scale)[::-1]
            return y + np.conj(loc["zeta"]) * x / scale
        return lfilter([0.0, 1.0], a, x / scale) + loc["zeta"] * x / scale

    def sigma(self, loc):
        """A Rayleigh quotient of σ_max(T(e^{jω})): a lower bound (Lanczos, tol 1e-11)."""
        self.evaluations += 1
        if loc["unsafe"]:                          # ‖P‖: the last column of T̃
            return loc["p_norm"]
        n, scale = self.n, abs(loc["zeta"]) + self.geometric(loc["rho"])
        if not np.isfinite(scale) or not np.isfinite(loc["c"]):
            raise PlatoonOverflow(self._log_first_column(loc), loc["rho"], n)
        if n <= DENSE_SIGMA_MAX:
            v = sla.eigh(self._gram(loc) / (scale * scale), subset_by_index=[n - 1, n - 1],
                         check_finite=False)[1][:, 0]
        else:
            op = spla.LinearOperator((n, n), dtype=complex, matvec=lambda x: self._matvec(
                loc, self._matvec(loc, np.ravel(x), scale), scale, adjoint=True))
            v0 = self._v if self._v is not None else np.ones(n, dtype=complex)
            v = spla.eigsh(op, k=1, which="LA", v0=v0, tol=1e-11, ncv=min(n, 32))[1][:, 0]
        self._v = v
        m = np.linalg.norm(self._matvec(loc, v / np.linalg.norm(v), scale)) * scale
        return float(np.hypot(np.sqrt(loc["c"]) * m, np.sqrt(loc["rest"])))

    def _log_first_column(self, loc):
        """log ‖T̃ e_1‖, a lower bound of log σ_max, in logarithms (no overflow):
        ``‖T̃ e_1‖² = ‖P‖² + ‖W‖² Σ_{k<N-1} ρ^{2k}`` (K_ρ e_1 = (0, 1, ρ, …))."""
        log_sum = log_square_sums(loc["rho"], self.n - 1)[-1]
        return 0.5 * np.logaddexp(2 * _log_norm(loc["P"]), 2 * _log_norm(loc["W"]) + log_sum)

    def cheap(self, loc):
        """A proven bound on σ_max(T(e^{jω})) by ``‖K_ρ + ζI‖ <= |ζ| + Σρ^k`` (O(N);
        the sum's rounding is at most N ε of it); inf where `loc` is unsafe."""
        if loc["unsafe"]:
            return np.inf
        m = abs(loc["zeta"]) + self.geometric(loc["rho"])
        grow = 1 + (self.n + 8) * _EPS
        return float(np.hypot(np.sqrt(loc["c"]) * m, np.sqrt(loc["rest"])) * grow)

    def proves(self, loc, tau):
        """True when ``σ_max <= τ`` is proven for the computed quantities of `loc`:
        the cheap bound, else ``‖K_ρ + ζI‖ <= m`` with ``c m² + rest <= τ²`` by the
        O(N) test of :mod:`._finite_horizon` (module docstring).  The rounding of
        c, ζ and rest (formed from P and W) is allowed for in m."""
        if self.cheap(loc) <= tau:
            return True
        c = loc["c"]
        if loc["unsafe"] or not (c > 0 and 0 < tau < np.inf):
            return False
        x, p = np.sqrt(loc["rest"]) / tau, loc["p_norm"] / tau
        s = 1.0 - x * x - 16 * _EPS * (1.0 + p * p)
        if not 0 < s < np.inf:
            return False
        scale = tau / np.sqrt(c)
        m = scale * np.sqrt(s) * (1 - 8 * _EPS) - 8 * _EPS * scale
        return toeplitz_bounded(loc["rho"], loc["zeta"], m, self.n)

    def _gram(self, loc):
        """``(K_ρ + ζI)ᴴ(K_ρ + ζI)`` in closed form ((KᵀK)_ij = ρ^|i-j| Σ_{m<N-1-max(i,j)}
        ρ^2m)."""
        n, rho, zeta = self.n, loc["rho"], loc["zeta"]
        powers = rho ** np.arange(n, dtype=float)
        tails = np.concatenate([np.cumsum(powers[:n - 1] ** 2)[::-1], [0.0]])
        diff = np.subtract.outer(np.arange(n), np.arange(n))
        KtK = powers[np.abs(diff)] * tails[np.maximum.outer(np.arange(n), np.arange(n))]
        K = np.tril(powers[np.maximum(diff - 1, 0)], -1)        # K_ij = ρ^{i-j-1}, i > j
        H = KtK + zeta * K.T + np.conj(zeta) * K                 # (Kᵀ + ζ̄I)(K + ζI)
        H[np.diag_indices(n)] += abs(zeta) ** 2
        return H


def _peak(tr):
    """The largest value on a grid of [0, π] (points whose cheap bound is below the
    best value are not evaluated), its maxima refined by Brent's method."""
    grid = np.concatenate([[0.0], np.geomspace(1e-6, 0.1, _GRID // 2),
                           np.linspace(0.1, np.pi, _GRID // 2)])
    locs = [tr.local(w) for w in grid]
    cheap = np.array([tr.cheap(loc) for loc in locs])
    vals = np.zeros(len(grid))
    for k in np.argsort(cheap)[::-1]:
        if cheap[k] <= vals.max():
            break
        vals[k] = tr.sigma(locs[k])
    best, at = float(vals.max()), float(grid[vals.argmax()])
    for k in [k for k in np.argsort(vals)[::-1][:3] if vals[k] > 0]:     # evaluated ones
        a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
        res = minimize_scalar(lambda w: -tr.sigma(tr.local(w)), bounds=(a, b),
                              method="bounded", options={"xatol": 1e-12 * max(b, 1e-3)})
        if -res.fun > best:
            best, at = float(-res.fun), float(res.x)
    return best, at


def platoon_norm(problem, F, lam, mu, rtol=1e-6, max_steps=MAX_STEPS):
    """``(lower, upper, ω_peak, evaluations, steps)`` of a stable equal-weight platoon.

    The sweep (module docstring): arcs ``[a, b]`` whose end values are proven
    below ``γ - 2R`` with R the Taylor remainder of :mod:`._platoon_bounds`,
    because ``t ↦ ‖T̃₀ + t T̃₁‖`` is convex (its maximum on the arc is at an
    end).  ``upper = lower (1 + rtol)`` once [0, π] is covered; inf when
    `max_steps` steps did not suffice.

    Raises
    ------
    OverflowError
        The norm is proven beyond the float range.  When only σ_max's formation
        overflows (ρ^N beyond it, a small C), the result is the proven lower end
        ``‖T e_1‖`` with ``upper = inf``.
    """
    tr = PlatoonTransfer(problem, F, lam, mu)
    e = tr.model.exponent
    with np.errstate(over="ignore", invalid="ignore"):   # ρ^N beyond the float range: checked
        try:
            low, at = _peak(tr)
            low, upper, at, steps = sweep(tr, low, at, rtol, max_steps)
        except PlatoonOverflow as exc:
            # only a proven lower end: ‖T̃ e_1‖ (the overflow of Σρ^k alone proves no
            # norm beyond the float range when C or B̂ω is small: a review)
            low = np.exp(exc.log_lower + e * np.log(2.0)) * (1 - 1e-6)    # sums of N logs
            if not np.isfinite(low):
                raise OverflowError("the platoon's norm exceeds the float range") from exc
            return float(low), np.inf, float("nan"), tr.evaluations, 0
        low, upper = np.ldexp(low, e), np.ldexp(upper, e)
    if not np.isfinite(low):
        raise OverflowError("the platoon's norm exceeds the float range")
    if 0 < upper < np.finfo(float).tiny:               # a subnormal rounds to nearest
        upper = np.nextafter(upper, np.inf)
    return float(low), float(upper), at, tr.evaluations, steps
