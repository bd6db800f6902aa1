"""The characteristic polynomial's proofs of the gain branch and bound (m_y = 1; private).

For one measured output the characteristic polynomial of every mode,
``det(zI - Â + s_i F C̃) = χ(z) + s_i Σ_j F_j q_j(z)`` (matrix determinant
lemma), is affine in F.  Its coefficients are computed exactly (rational
arithmetic) and rounded once; on them:

* :func:`jury_unstable`: necessary Schur conditions, affine in F, violated on
  the whole box;
* :func:`schur_cohn_unstable`: the same after one Schur–Cohn step, quadratic
  in F with an exact remainder;
* :func:`stabilising_box`: the bounding box of the affine conditions, which
  holds every stabilising gain.

:func:`polynomial_data` builds what :class:`._bnb_bounds.ModeData` keeps.
"""

from fractions import Fraction
from math import comb

import numpy as np

from .._constants import EPS
from ._exact import fractions, product, rounded

__all__ = []  # private module


def polynomial_data(data):
    """``(exact, rounded, jury, schur)`` for a :class:`._bnb_bounds.ModeData` with m_y = 1.

    ``exact`` and ``rounded`` are :func:`charpoly_data` as Fractions and floats,
    ``jury`` is :func:`jury_data`, ``schur`` is :func:`schur_cohn_data` (None for n = 1).
    """
    exact = charpoly_data(data)
    floats = (rounded(exact[0]), rounded(exact[1]))
    schur = schur_cohn_data(exact, data.s) if data.n >= 2 else None
    return exact, floats, jury_data(exact, data.s), schur


def faddeev_leverrier(A):
    """``(c, N)``: char. poly coefficients ``[1, c_1..c_n]``, ``adj(zI - A) = Σ N_k z^{n-1-k}``.

    Exact: the recursion runs in rational arithmetic on the float entries of A
    (``fractions.Fraction``), so ``c`` and the ``N_k`` are lists of Fractions;
    in floating point the recursion loses many digits on non-normal or large
    leaders, which the instability proofs cannot allow.  O(n⁴) rational
    operations: meant for the small orders of the branch and bound.
    """
    n = A.shape[0]
    Af = fractions(A)
    eye = [[Fraction(int(i == j)) for j in range(n)] for i in range(n)]
    N, c = [eye], [Fraction(1)]
    for k in range(1, n + 1):
        AN = product(Af, N[-1])
        c.append(-sum(AN[i][i] for i in range(n)) / k)
        if k < n:
            N.append([[AN[i][j] + (c[-1] if i == j else 0) for j in range(n)]
                      for i in range(n)])
    return c, N


def charpoly_data(data):
    """``(coef, Q)``: ``det(zI - Â + s F C̃) = Σ_k (coef + s [0, Q F])_k z^{n-k}`` (m_y = 1).

    Both are exact rationals (lists of Fractions; ``Q[k-1][j]`` the
    coefficient of ``z^{n-k}`` per unit ``s F_j``); :func:`._exact.rounded` gives floats.
    """
    coef, N = faddeev_leverrier(data.A)
    ct = fractions(data.Ct[:1])
    return coef, [product(ct, Nk)[0] for Nk in N]


def _exact_combination(weights, vectors):
    """``weights @ vectors`` exactly, rounded once: float weights (r, K), and K
    Fractions or K lists of J Fractions."""
    if isinstance(vectors[0], list):
        return rounded(product(fractions(weights), vectors))
    return rounded(product(fractions(weights), [[v] for v in vectors]))[:, 0]


def jury_data(exact, s):
    """Affine maps F -> the necessary Schur conditions of every mode (m_y = 1).

    Returns ``(v0, W)``: for mode i and condition r, the value at F is
    ``v0[i, r] + W[i, r] @ F.ravel()``; a mode is Schur stable only if every
    value is >= 0.  Rows: ``p(1)``, ``(-1)^n p(-1)``, ``1 ∓ a_n`` and
    ``binom(n, k) ∓ a_k`` for k < n.  ``v0`` and ``W / s`` are exact rationals
    rounded once.
    """
    c, Q = exact                                           # Q[k-1][j]: coef of z^{n-k}
    n = len(c) - 1
    signs = (-1.0) ** np.arange(n + 1)
    rows, offs = [np.ones(n + 1), signs], [0.0, 0.0]
    for kk in range(1, n + 1):
        e = np.zeros(n + 1)
        e[kk] = 1.0
        bound = 1.0 if kk == n else float(comb(n, kk))
        rows += [-e, e]
        offs += [bound, bound]
    L = np.array(rows)                                     # (r, n+1) on [1, a_1..a_n]
    v0 = _exact_combination(np.column_stack([offs, L]), [Fraction(1)] + list(c))
    Wq = _exact_combination(L[:, 1:], Q)                   # (r, n): per unit s F
    v0 = np.repeat(v0[None], s.size, axis=0)
    W = s[:, None, None] * Wq[None]
    return v0, W


def jury_unstable(data, Fc, delta):
    """Whether a necessary Schur condition fails for some mode on the whole box."""
    if data.jury is None:
        return False
    v0, W = data.jury
    f, d = Fc.ravel(), delta.ravel()
    centre = v0 + W @ f
    spread = np.abs(W) @ d
    slack = 1e3 * EPS * (np.abs(v0) + np.abs(W) @ (np.abs(f) + d) + 1.0)
    return bool(np.any(centre + spread + slack < 0.0))


def schur_cohn_data(exact, s):
    """Quadratic necessary Schur conditions of every mode, after one Schur–Cohn step (m_y = 1).

    With ``p(z) = Σ_k a_k z^{n-k}`` (a_0 = 1) and ``|a_n| < 1``, Rouché on the
    unit circle gives: p is Schur stable iff ``p_1(z) = (p(z) - a_n z^n p(1/z)) / z``
    is, ``p_1(z) = Σ_{k<n} c_k z^{n-1-k}``, ``c_k = a_k - a_n a_{n-k}``,
    ``c_0 = 1 - a_n² > 0``.  Necessary for that: ``p_1(1) >= 0``,
    ``(-1)^{n-1} p_1(-1) >= 0``, ``c_0 ∓ c_{n-1} >= 0`` (for n = 3, with
    :func:`jury_data`, these are also sufficient).  Each condition is
    ``L1(F) - a_n(F) L2(F)`` with ``L1 = Σ w_k a_k`` and ``L2 = Σ w_k a_{n-k}``
    affine in F.  Returns ``(l1, L1, l2, L2, an, An)``: per mode and condition,
    the values at F = 0 and the gradients (``an``, ``An`` per mode), exact
    rationals (from :func:`charpoly_data`) rounded once.
    """
    coef, Q = exact                                        # a(F) = coef + s [0, Q F]
    n = len(coef) - 1
    grad = [[Fraction(0)] * n] + Q                         # d a_k / d(s F), (n+1) x n
    k = np.arange(n)
    weights = [np.ones(n), (-1.0) ** k]
    for sign in (-1.0, 1.0):
        w = np.zeros(n)
        w[0], w[n - 1] = 1.0, w[n - 1] + sign
        weights.append(w)
    Wt = np.array(weights)                                 # (r, n) on c_0 .. c_{n-1}
    rev = [n - kk for kk in k]                             # a_{n-k}
    l1, l2 = _exact_combination(Wt, coef[:n]), _exact_combination(Wt, [coef[j] for j in rev])
    L1 = _exact_combination(Wt, grad[:n])
    L2 = _exact_combination(Wt, [grad[j] for j in rev])
    sv = s[:, None, None]
    return (np.repeat(l1[None], s.size, 0), sv * L1[None],
            np.repeat(l2[None], s.size, 0), sv * L2[None],
            np.full(s.size, float(coef[n])), s[:, None] * rounded(grad[n])[None])


def schur_cohn_unstable(data, Fc, delta):
    """Whether a condition of :func:`schur_cohn_data` fails for some mode on the whole box.

    ``g(F_c + Δ) = g(F_c) + ∇g(F_c) Δ - (∇a_n Δ)(∇L2 Δ)`` exactly, so
    ``max_box g <= g_c + |∇g| δ + (|∇a_n| δ)(|∇L2| δ)``.
    """
    if data.schur is None:
        return False
    l1, L1, l2, L2, an, An = data.schur
    f, d = Fc.ravel(), delta.ravel()
    v1, v2, va = l1 + L1 @ f, l2 + L2 @ f, an + An @ f          # (k, r), (k, r), (k,)
    g = v1 - va[:, None] * v2
    grad = L1 - va[:, None, None] * L2 - v2[..., None] * An[:, None, :]
    top = g + np.abs(grad) @ d + (np.abs(An) @ d)[:, None] * (np.abs(L2) @ d)
    size = (np.abs(l1) + np.abs(L1) @ (np.abs(f) + d)
            + (np.abs(an) + np.abs(An) @ (np.abs(f) + d))[:, None]
            * (np.abs(l2) + np.abs(L2) @ (np.abs(f) + d)) + 1.0)
    return bool(np.any(top + 1e3 * EPS * size < 0.0))


def stabilising_box(data):
    """``(lo, hi)`` of a box holding every F that makes every mode Schur stable, or None.

    m_y = 1 only: the necessary conditions of :func:`jury_data` are affine in F,
    so each side of the box is a linear programme over their intersection
    (scipy's HiGHS), widened by a relative 1e-6 for the LP's tolerance.  None
    when m_y > 1 or a programme is unbounded or fails.
    """
    from scipy.optimize import linprog

    if data.jury is None:
        return None
    v0, W = data.jury
    A_ub = -W.reshape(-1, W.shape[-1])
    b_ub = v0.ravel()
    lo, hi = [], []
    for j in range(data.n):
        e = np.zeros(data.n)
        e[j] = 1.0
        ends = []
        for sign in (1.0, -1.0):
            res = linprog(sign * e, A_ub=A_ub, b_ub=b_ub, bounds=(None, None), method="highs")
            if res.status != 0:
                return None
            ends.append(float(res.x[j]))
        lo.append(ends[0])
        hi.append(ends[1])
    lo, hi = np.array(lo), np.array(hi)
    pad = 1e-6 * np.maximum(hi - lo, 1.0) + 1e-9
    return (lo - pad).reshape(-1, 1), (hi + pad).reshape(-1, 1)
