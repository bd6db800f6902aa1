"""Proven bounds on how far ``T̃(ω) = I⊗P + K_ρ⊗W`` of a platoon moves, for the
sweep of :mod:`hinf_tracking.directed.platoon`.

The local quantities P, q, r, u and the bounds on their derivatives on an arc
come from :mod:`hinf_tracking.directed._resolvent`.  Then ρ = |u| has
``|ρ''| <= |u''| + |u'|²/ρ`` and ``|ρ'| <= |ρ'(ω₀)| + δ sup|ρ''|``, the phase
``e = ρ/u`` has ``e'/e = -j Im(u'/u)``, so ``|e'| <= |u'|/ρ`` and
``|e''| <= |u''|/ρ + 2|u'|²/ρ²``, ``W = μ e q r`` by the product rule,
and ``‖d^k K_ρ/dρ^k‖ <= Σ_j (d/dρ)^k ρ^j`` (each power of S has norm 1).  Where
u nearly vanishes (its phase is then ill-defined) the same bounds are taken term by
term on ``Σ_j μ u^j S^{j+1} ⊗ q r`` instead; each function returns the smaller.
"""

import numpy as np

from ._resolvent import sups

__all__ = ["rounding", "remainder", "k_bound"]


def k_bound(tr, loc, level):
    """A bound on ``‖K_ρ‖`` at `loc` given ``σ_max <= level`` there."""
    k = tr.geometric(loc["rho"])
    w = np.sqrt(loc["c"])
    return min(k, (level + np.linalg.norm(loc["P"])) / w) if w > 0 else k


def rounding(tr, loc, level):
    """A bound on ``‖T̃ - T̃_computed‖`` at `loc` from the rounding allowances
    ``X~`` of its local quantities (given ``σ_max <= level`` there): the smaller
    of the bound through ρ and the phase and :func:`_direct_rounding`."""
    dP, dq, dr, du = (loc[k + "~"] for k in ("P", "q", "r", "u"))
    rho, q0, r0 = loc["rho"], np.linalg.norm(loc["q"]), abs(loc["r"][0])
    direct = _direct_rounding(tr, dP, dq, dr, du, rho, q0, r0)
    if du >= rho:
        return direct
    de = 2.0 * du / (2.0 * rho - du)
    dW = tr.mu * (de * (q0 + dq) * (r0 + dr) + dq * (r0 + dr) + q0 * dr)
    w0 = np.sqrt(loc["c"])
    dK = du * tr.geometric(rho + du, 1)
    return min(direct, dP + k_bound(tr, loc, level) * dW + dK * (w0 + dW))


def _direct_rounding(tr, dP, dq, dr, du, rho, q0, r0):
    """The same bound without the phase: ``T = I⊗P + Σ_j μ u^j S^{j+1} ⊗ q r``, term by
    term (each power of S has norm 1); finite where u vanishes."""
    top = rho + du
    qr, dqr = (q0 + dq) * (r0 + dr), dq * (r0 + dr) + q0 * dr
    return dP + abs(tr.mu) * (du * tr.geometric(top, 1) * qr + tr.geometric(top) * dqr)


def _direct_remainder(tr, P, q, r, u, delta):
    """``(δ²/2) sup ‖T''‖`` term by term, without the phase (finite where u vanishes):
    ``|(u^j)'| <= j U^{j-1} U'`` and ``|(u^j)''| <= j U^{j-1} U'' + j(j-1) U^{j-2} U'²``."""
    U, U1, U2 = u[0], u[1], u[2]
    s0, s1, s2 = tr.geometric(U), tr.geometric(U, 1), tr.geometric(U, 2)
    qr0, qr1 = q[0] * r[0], q[1] * r[0] + q[0] * r[1]
    qr2 = q[2] * r[0] + 2.0 * q[1] * r[1] + q[0] * r[2]
    terms = (s1 * U2 + s2 * U1 * U1) * qr0 + 2.0 * s1 * U1 * qr1 + s0 * qr2
    return 0.5 * delta * delta * (P[2] + abs(tr.mu) * terms)


def remainder(tr, loc, delta, k_left):
    """``(δ²/2) sup ‖T̃''‖`` on ``|ω - ω₀| <= δ`` (inf when a bound does not apply).

    `loc` is at the centre ω₀; `k_left` bounds ``‖K_ρ‖`` at one end of the arc."""
    found = [sups(tr.model, loc, k, delta) for k in ("P", "q", "r", "u")]
    if any(x is None for x in found):
        return np.inf
    P, q, r, u = found
    direct = _direct_remainder(tr, P, q, r, u, delta)
    lo = loc["rho"] - u[3]
    if lo <= 0:
        return direct
    hi = loc["rho"] + u[3]
    rho2 = u[2] + u[1] ** 2 / lo
    rho1 = min(u[1], abs(loc["rho'"]) + delta * rho2)
    e1, e2 = u[1] / lo, u[2] / lo + 2 * (u[1] / lo) ** 2
    mu = tr.mu
    W0 = mu * q[0] * r[0]
    W1 = mu * (e1 * q[0] * r[0] + q[1] * r[0] + q[0] * r[1])
    W2 = mu * (e2 * q[0] * r[0] + q[2] * r[0] + q[0] * r[2]
               + 2 * (e1 * q[1] * r[0] + e1 * q[0] * r[1] + q[1] * r[1]))
    s1, s2 = tr.geometric(hi, 1), tr.geometric(hi, 2)
    K1, K2 = rho1 * s1, rho2 * s1 + rho1 ** 2 * s2
    K0 = min(tr.geometric(hi), k_left + 2 * delta * K1)
    return min(direct, 0.5 * delta * delta * (P[2] + K2 * W0 + 2 * K1 * W1 + K0 * W2))
