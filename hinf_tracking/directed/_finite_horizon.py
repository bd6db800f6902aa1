"""A proven O(N) test of ``‖K_ρ + ζI‖ <= m`` for the platoon route
(:mod:`hinf_tracking.directed.platoon`), K_ρ the N × N Toeplitz ``Σ_{k>=1} ρ^{k-1} S^k``.

``K_ρ + ζI`` maps inputs u_0 … u_{N-1} to the outputs of the scalar system
``x_{k+1} = ρ x_k + u_k``, ``y_k = x_k + ζ u_k``, ``x_0 = 0``.  With β = 1/m and
``û = u / β``, the norm is at most m when numbers ``p_1, …, p_N = 0`` satisfy,
at every step, the dissipation inequality (finite-horizon bounded-real lemma)::

    p_{k+1} |x_{k+1}|² - p_k |x_k|² + |y_k|² - |û_k|² <= 0   for all x_k, û_k

(summed, it telescopes to ``‖y‖² <= ‖û‖²`` since x_0 = 0 and p_N = 0).  Each
step is a 2 × 2 Hermitian matrix that must be negative semidefinite; at k = 0
only its input entry counts.  The backward Riccati recursion gives the
smallest such p_k, and it exists exactly when the norm is below m, so the test
is sharp: each p_k is inflated by :data:`INFLATE` (a relative margin against
rounding), and every 2 × 2 condition is then checked in floating point with
rounding allowances (8 ε of the magnitudes, plus 1e-300 for underflow, which
covers a product that underflows, at most 2^-1075 p, since den > 0 keeps
``p b² < 1`` and the recursion stops at p = 1e250;
``1 - |βζ|²`` is formed exactly, since it is small where ζ dominates).

The state is scaled by exact powers of two, ``x_k = 2^{e_k} ξ_k`` with
``2^{e_k}`` near the largest state that a unit input reaches at step k, so
that p, the coefficients and the test stay in the float range when ρ^N does
not: a platoon of 10⁴ cars has ‖K_ρ‖ near 1e174.  Scaling by powers of two is
exact, so the scaled system has exactly the impulse response ``β ρ^{i-j-1}``.
What is proven is ``‖β K_ρ + fl(βζ) I‖ <= 1`` with β = fl(1 / (m (1 - 16ε))),
hence ``‖K_ρ + ζI‖ <= m`` (the rounding of β and βζ is covered by the 16 ε).
"""

from fractions import Fraction

import numpy as np

__all__ = ["toeplitz_bounded", "log_square_sums", "INFLATE"]

_EPS = np.finfo(float).eps
#: relative inflation of each p_k above the Riccati value: the margin that the
#: rounding allowances of the 2 × 2 checks consume
INFLATE = 4096 * _EPS
_TINY = 1e-300
_MIN_NORMAL = np.finfo(float).tiny


def log_square_sums(rho, n):
    """``log Σ_{j<k} ρ^{2j}`` for k = 1 … n, without overflow (ρ >= 0, 0⁰ = 1): the
    squared norms of K_ρ's columns, in logarithms."""
    j = np.arange(n, dtype=float)
    terms = np.where(j == 0, 0.0, -np.inf) if rho == 0.0 else 2.0 * j * np.log(rho)
    return np.logaddexp.accumulate(terms)


def _exponents(rho, beta, n):
    """``e_0 … e_N``: 2^{e_k} near β (Σ_{j<k} ρ^{2j})^{1/2}, the reach of a unit input."""
    reach = np.log(beta) + 0.5 * log_square_sums(rho, n)                # steps 1 … N
    e = np.rint(reach / np.log(2.0))
    return np.clip(np.concatenate([e[:1], e]), -1000, 1000).astype(int)


def _one_minus_abs2(delta):
    """``1 - |δ|²`` correctly rounded (exact rational arithmetic: near |δ| = 1 the
    float difference would lose the digits that the test needs)."""
    x, y = Fraction(delta.real), Fraction(delta.imag)
    return float(1 - x * x - y * y)


def _riccati(a, b, c, omd2, delta):
    """The inflated backward Riccati values ``p_0 … p_N`` (p_N = 0), or None when
    the recursion breaks down (the norm is not below the level).  The step is
    summed as positive terms (its closed form as one fraction cancels badly
    near the level when ρ and ζ are small: a review)."""
    n = len(a)
    p = [0.0] * (n + 1)
    nxt, grow = 0.0, 1.0 + INFLATE
    for k in range(n - 1, 0, -1):
        ak, bk, ck = a[k], b[k], c[k]
        den = omd2 - bk * bk * nxt
        if not den > 0.0:
            return None
        cross = abs(ak * bk * nxt + ck * delta)
        nxt = (ak * ak * nxt + ck * ck + cross * cross / den) * grow     # positive terms
        if not nxt < 1e250:
            return None
        p[k] = nxt
    return np.array(p)


def _checked(a, b, c, delta, omd2, p):
    """Every 2 × 2 dissipation condition, with rounding allowances (module docstring);
    `omd2` is ``1 - |δ|²`` correctly rounded."""
    p1, p0 = p[1:], p[:-1]
    ta, tb = a * a * p1, b * b * p1
    a11 = ta - p0 + c * c
    e11 = 8 * _EPS * (ta + p0 + c * c) + _TINY
    a22 = tb - omd2
    e22 = 8 * _EPS * (tb + omd2) + _TINY
    cross = a * b * p1 + c * delta
    e12 = 8 * _EPS * (np.abs(a * b * p1) + np.abs(c * delta)) + _TINY
    l1, l2, l12 = -a11 - e11, -a22 - e22, np.abs(cross) * (1 + 4 * _EPS) + e12
    if not l2[0] >= 0.0:                      # step 0: x_0 = 0, only the input entry
        return False
    l1, l2, l12 = l1[1:], l2[1:], l12[1:]
    det = l1 * l2 * (1 - 4 * _EPS) >= l12 * l12 * (1 + 4 * _EPS) + _TINY
    return bool(np.all((l1 >= 0.0) & (l2 >= 0.0) & det))


def toeplitz_bounded(rho, zeta, m, n):
    """True when ``‖K_ρ + ζI‖ <= m`` is proven (module docstring), K_ρ of order n.

    Parameters
    ----------
    rho : float
        ρ >= 0.
    zeta : complex
    m : float
        The level, > 0.
    n : int
        The order N >= 1.

    Returns
    -------
    bool
        False also when the test cannot be carried out in the float range
        (m beyond about 1e150 times the norm, |ζ| beyond about 1e150, ρ
        subnormal: the platoon route's cheap bound covers the first two).
    """
    rho, zeta, m, n = float(rho), complex(zeta), float(m), int(n)
    if not (n >= 1 and rho >= 0.0 and np.isfinite(rho) and 0.0 < m < np.inf
            and abs(zeta) < m):
        return False
    with np.errstate(over="ignore", under="ignore", invalid="ignore", divide="ignore"):
        beta = 1.0 / (m * (1.0 - 16 * _EPS))
        delta = zeta * beta
        if n == 1:
            return bool(abs(delta) * (1 + 4 * _EPS) <= 1.0)
        e = _exponents(rho, beta, n)
        a = np.ldexp(rho, e[:-1] - e[1:])         # exact: ρ, β and 1 times powers of two
        b = np.ldexp(beta, -e[1:])
        c = np.ldexp(1.0, e[:-1])
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b)) and b.min() >= _MIN_NORMAL
                and c.min() >= _MIN_NORMAL and (rho == 0.0 or a.min() >= _MIN_NORMAL)):
            return False
        omd2 = _one_minus_abs2(delta)
        p = _riccati(a.tolist(), b.tolist(), c.tolist(), omd2, delta)
        if p is None:
            return False
        return _checked(a, b, c, delta, omd2, p)
