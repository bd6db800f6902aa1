"""The validated variation bound of :class:`~hinf_tracking.analysis.family.ModeFamily`.

Private module: the numerical work behind ``ModeFamily.variation_gains``,
``ModeFamily.variation_bound``, ``ModeFamily.local_lower_bound`` and
``ModeFamily.unstable_throughout``.  The
methods keep the caching and the count of norm evaluations, and their
docstrings state the arguments (Woodbury's identity and small gain for the
bound; PBH and a resolvent circle for instability).  The functions here take
plain arrays, so they neither import nor reach into the family.
"""

import numpy as np

from .._constants import EPS
from .._threads import small_dense
from .._validation import as_dt_value, is_discrete_dt
from ..lti.norms import hinfnorm_abcd
from ..lti.stability import STABLE, pole_classes

__all__ = []  # private module

#: relative allowance for the AB13DD accuracy of the three gains
GAIN_ALLOWANCE = 1e-8
#: points at which σ_min is checked on the resolvent circle
CIRCLE_POINTS = 64


def woodbury_gains(problem, A0, F, tol, polish):
    """The three gains of the variation bound around one mode.

    Parameters
    ----------
    problem : TrackingProblem
    A0 : ndarray, shape (order, order)
        The (real) mode matrix at the centre c.
    F : ndarray, shape (order, m_y)
        The gain.
    tol : float
        AB13DD's relative accuracy.
    polish : bool
        Whether AB13DD's peak is refined near the boundary.

    Returns
    -------
    a, b, d : float
        Exact H∞ norms of ``(A0, F, C)``, ``(A0, B̂ω, C̃)`` and ``(A0, F, C̃)``;
        A0 must be stable (not checked).
    """
    def norm(B, C):
        return _strict_norm(A0, B, C, problem.dt, tol, polish)

    return (norm(F, problem.C), norm(problem.B_hat_w, problem.C_tilde),
            norm(F, problem.C_tilde))


def _strict_norm(A, B, C, dt, tol, polish):
    """The exact H∞ norm of ``(A, B, C, 0)``, A stable (not checked)."""
    D = np.zeros((C.shape[0], B.shape[1]))
    return hinfnorm_abcd(A, B, C, D, dt, tol, check_stability=False, polish=polish)[0]


def variation_bound(gains, r):
    """``r a b / (1 - r d)`` with the gain allowance, inf when not proven.

    Parameters
    ----------
    gains : tuple of float
        ``(g, a, b, d)`` of ``ModeFamily.variation_gains``.
    r : float
        Radius around the centre, ``>= 0``.

    Returns
    -------
    float
    """
    g, a, b, d = gains
    grow = 1 + GAIN_ALLOWANCE
    if not np.isfinite(g) or r * d * grow >= 1.0:
        return float("inf")
    return float(r * a * b * grow / (1.0 - r * d * grow))


def second_order_sup(problem, A0, F, r, gains, tol, polish, target=None):
    """Validated upper bound on ``g(λ)`` over real ``|λ - c| <= r``, to second order.

    With ``H = (zI - A0)⁻¹``, ``K = (C H F)(C̃ H B̂ω)`` and
    ``K2 = (C H F)(C̃ H F)(C̃ H B̂ω)``, Woodbury's expansion is
    ``G_{c+δ} = G_c + δ K + δ² K2 + δ³ R(δ)`` with
    ``‖R(δ)(z)‖ <= a d² b / (1 - |δ| d)`` at every z (gains of
    :func:`woodbury_gains`), and also ``G_{c+δ} = G_c + δ K + δ² Q(δ)`` with
    ``‖Q(δ)(z)‖ <= a d b / (1 - |δ| d)``.  For real δ the norm of the affine
    part ``‖G_c + δ K‖∞`` is convex in δ, so at most its value at δ = ±r;
    hence, for ``|δ| <= r``,

        g(c + δ) <= max_± ‖G_c ± r K‖∞
                    + min(r² a d b, r² ‖K2‖∞ + r³ a d² b) / (1 - r d).

    (the first-order bound of :func:`variation_bound`, ``r a b / (1 - r d)``,
    is the same with ``‖G_c ± r K‖∞`` replaced by ``g(c) + r a b``).  The
    first-order term is resolved in frequency and direction: near a
    resonance, where ``a b`` is tens to thousands of times the slope of g,
    it stays within a few times the true variation (issue 19).  The gains
    carry the allowance ``max(GAIN_ALLOWANCE, 2 tol)``, the norms of
    ``G_c ± r K`` AB13DD's ``2 tol``; ``K2``'s norm is computed only when
    the bound without it does not reach below `target`.

    Parameters
    ----------
    problem : TrackingProblem
    A0 : ndarray
        The (real, stable) mode matrix at the centre c.
    F : ndarray
        The gain.
    r : float
        The radius, with ``r d < 1``.
    gains : tuple of float
        ``(g, a, b, d)`` at c (``ModeFamily.variation_gains``).
    tol, polish
        As for :func:`woodbury_gains`.
    target : float, optional
        Stop once the bound is below it.

    Returns
    -------
    upper : float
        inf when not proven (``r d >= 1`` or a gain not finite).
    norms : int
        H∞ norms computed (2 or 3).
    """
    g, a, b, d = gains
    grow = 1.0 + max(GAIN_ALLOWANCE, 2.0 * tol)
    a, b, d = a * grow, b * grow, d * grow
    if not (np.isfinite(g) and np.isfinite(a) and np.isfinite(b) and r * d < 1.0):
        return float("inf"), 0
    n = A0.shape[0]
    Bw, C, Ct = problem.B_hat_w, problem.C, problem.C_tilde
    Z, FC = np.zeros((n, n)), F @ Ct

    def norm(A, B, Cm):
        return _strict_norm(A, B, Cm, problem.dt, tol, polish) * grow

    # G_c + s K: x1 driven by w, x2 by C̃ x1 through F, e = C x1 + s C x2
    A2 = np.block([[A0, Z], [FC, A0]])
    B2 = np.vstack([Bw, np.zeros_like(Bw)])
    # the first-order term is a norm of the size of g itself: it carries
    # AB13DD's own relative accuracy 2 tol, not GAIN_ALLOWANCE (which would
    # put a floor of 1e-8 g under the bound, above the search's margins)
    first = (1.0 + 2.0 * tol) * max(_strict_norm(A2, B2, np.hstack([C, s * C]), problem.dt,
                                                  tol, polish) for s in (r, -r))
    upper = first + r * r * a * d * b / (1.0 - r * d)
    if target is not None and upper < target:
        return float(upper), 2
    A3 = np.block([[A0, Z, Z], [FC, A0, Z], [Z, FC, A0]])
    B3 = np.vstack([Bw, np.zeros((2 * n, Bw.shape[1]))])
    k2 = norm(A3, B3, np.hstack([np.zeros((C.shape[0], 2 * n)), C]))
    upper = min(upper, first + (r * r * k2 + r ** 3 * a * d * d * b) / (1.0 - r * d))
    return float(upper), 3


def local_lower_bound(problem, A0, F, omega, r):
    """A lower bound on ``min g(λ)`` over real ``|λ - c| <= r`` from the mode
    ``A0`` at c and one frequency `omega` (its peak), third order in r.

    At the point z of `omega`, with ``H = (zI - A0)⁻¹``, ``P = C H F``,
    ``Q = C̃ H F`` and ``S = C̃ H B̂ω``, Woodbury's identity gives the mode at
    ``c + δ`` exactly, ``G_{c+δ}(z) = G + δ P (I - δQ)⁻¹ S`` with
    ``G = C H B̂ω``.  With (σ, u, w) the top singular triple of G(z),
    ``g(c + δ) >= σ_max(G_{c+δ}(z)) >= Re u* G_{c+δ}(z) w``, and for ``r ‖Q‖ < 1``

        Re u* G_{c+δ} w >= σ + δ Re t1 + δ² Re t2
                           - |δ|³ ‖P* u‖ ‖Q‖² ‖S w‖ / (1 - r ‖Q‖)

    with ``t1 = u* P S w``, ``t2 = u* P Q S w``; the quadratic is minimised over
    ``|δ| <= r`` exactly (an unstable mode has g = inf, above any bound).  At
    the top of a hump t1 is g's slope there, near 0, where the first-order
    bound ``g(c) - r a b / (1 - r d)`` pays the full gains.  The matrices are
    formed in floating point: the bound subtracts ``64 (n + m) eps cond(zI -
    A0)`` times the norms of the factors of its terms (``‖C‖ ‖HB̂ω‖`` for G,
    ...).  -inf when ``r ‖Q‖ >= 1`` or nothing is finite.
    """
    discrete = is_discrete_dt(problem.dt)
    z = np.exp(1j * omega * as_dt_value(problem.dt)) if discrete else 1j * omega
    if not np.isfinite(z):
        return -np.inf
    n = A0.shape[0]
    Z = z * np.eye(n) - A0
    with np.errstate(all="ignore"):
        cond = np.linalg.cond(Z)
        HF, HB = np.linalg.solve(Z, F), np.linalg.solve(Z, problem.B_hat_w)
        P, Q = problem.C @ HF, problem.C_tilde @ HF
        S, G = problem.C_tilde @ HB, problem.C @ HB
        U, sv, Wh = np.linalg.svd(G)
        pu, sw = P.conj().T @ U[:, 0], S @ Wh[0].conj()
        t1, t2 = (pu.conj() @ sw).real, (pu.conj() @ Q @ sw).real
        nq = np.linalg.norm(Q, 2)
        if not (np.isfinite(cond) and np.isfinite(sv[0]) and r * nq < 1.0):
            return -np.inf
        ends = [r * t1 + r * r * t2, -r * t1 + r * r * t2]
        if t2 > 0 and abs(t1) < 2 * t2 * r:                 # the vertex is inside
            ends.append(-t1 * t1 / (4 * t2))
        cubic = r ** 3 * np.linalg.norm(pu) * nq * nq * np.linalg.norm(sw) / (1 - r * nq)
        # rounding: each product is accurate relative to the norms of its
        # factors, not to its value (a badly scaled C: ‖C‖‖HB‖ >> σ)
        c_hb = np.linalg.norm(problem.C, 2) * np.linalg.norm(HB, 2)
        ct_hf = np.linalg.norm(problem.C_tilde, 2) * np.linalg.norm(HF, 2)
        ct_hb = np.linalg.norm(problem.C_tilde, 2) * np.linalg.norm(HB, 2)
        c_hf = np.linalg.norm(problem.C, 2) * np.linalg.norm(HF, 2)
        size = (c_hb + r * c_hf * ct_hb * (1.0 + r * ct_hf) + cubic
                + r ** 3 * c_hf * ct_hf ** 2 * ct_hb / (1 - r * nq))
        allow = 64.0 * (n + G.shape[0] + G.shape[1]) * EPS * cond * size
    low = float(sv[0] + min(ends) - cubic - allow)
    return low if np.isfinite(low) else -np.inf


def fixed_unstable_pole(A_hat, F, C_tilde, stability_tol):
    """Whether Â has a pole, not stable, that no mode moves (PBH).

    Parameters
    ----------
    A_hat, F, C_tilde : ndarray
        The leader matrix Â, the gain and C̃.
    stability_tol : float or None
        The stability rule (None: the resolved rule).

    Returns
    -------
    bool
        True when an eigenvalue z of Â, not stable, has ``σ_min([zI - Â, F])``
        or ``σ_min([zI - Â; C̃])`` at rounding level: it is then an eigenvalue
        of every mode.
    """
    A = np.asarray(A_hat, float)
    n = A.shape[0]
    ev, classes = pole_classes(A, True, stability_tol)
    tol = 100.0 * n * EPS * max(
        np.linalg.norm(A, 2), np.linalg.norm(F, 2), np.linalg.norm(C_tilde, 2), 1.0)
    for z, cls in zip(ev, classes):
        if cls == STABLE:
            continue
        zI = z * np.eye(n) - A
        ctrl = np.linalg.svd(np.hstack([zI, F]), compute_uv=False)[-1]
        obs = np.linalg.svd(np.vstack([zI, C_tilde]), compute_uv=False)[-1]
        if min(ctrl, obs) <= tol:
            return True
    return False


def pole_stays_outside(A, F, C_tilde, r):
    """Whether a pole of A stays outside the unit circle under ``A + δ F C̃``, ``|δ| <= r``.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        The mode matrix at the centre.
    F, C_tilde : ndarray
        The gain and C̃.
    r : float
        The radius.

    Returns
    -------
    bool
        True when, for some pole z with ``|z| > 1``, on a circle of radius s
        around z that stays outside the unit circle and holds no other computed
        pole, ``σ_min(ζI - A)`` exceeds ``r ‖F‖₂ ‖C̃‖₂`` at
        :data:`CIRCLE_POINTS` points by more than half an arc (σ_min is
        1-Lipschitz in ζ) and a rounding allowance.  False means "not proven".
    """
    A = np.asarray(A)
    n = A.shape[0]
    with small_dense(n):
        ev = np.linalg.eigvals(A)
        norm_e = float(r) * np.linalg.norm(F, 2) * np.linalg.norm(C_tilde, 2)
        slack = 4.0 * n * EPS * max(np.linalg.norm(A, 2), 1.0)
        for k in np.argsort(-np.abs(ev)):
            z = ev[k]
            if not abs(z) > 1.0:
                break
            others = np.abs(np.delete(ev, k) - z)
            s = 0.5 * min(abs(z) - 1.0, float(np.min(others)) if others.size else np.inf)
            if not s > 0:
                continue
            m = CIRCLE_POINTS
            zeta = z + s * np.exp(2j * np.pi * np.arange(m) / m)
            smin = np.linalg.svd(zeta[:, None, None] * np.eye(n) - A,
                                 compute_uv=False)[:, -1]
            arc = 2.0 * np.pi * s / m
            if np.min(smin) > norm_e + 0.5 * arc + slack:
                return True
    return False
