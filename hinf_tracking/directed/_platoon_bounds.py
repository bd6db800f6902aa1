"""Proven bounds on how far ``T̃(ω) = I⊗P + K_ρ⊗W`` of a platoon moves, for the
sweep of :mod:`hinf_tracking.directed.platoon`.

Every local quantity is ``X = L G R`` with ``G = (zI - A_c)⁻¹`` (3 × 3).  On the
arc ``|ω - ω₀| <= δ``, with ``g₀ = ‖G(z₀)‖`` and ``δ g₀ < 1/2``, the resolvent
identity gives ``‖L G(z)‖ <= ‖L G₀‖ / (1 - δ g₀)`` (and the same for ``G R``),
so in ``t = ω - ω₀``, from ``X' = -jz L G² R`` and ``X'' = z L G² R - 2 z² L G³ R``,
``|X'| <= ‖L G₀² R‖ + 2δ ‖LG‖‖G‖‖GR‖`` and
``‖L G³ R‖ <= ‖L G₀³ R‖ + 3δ ‖LG‖‖G‖²‖GR‖``
(sups on the arc on the right); or, when A_c is diagonalisable with a
moderate eigenvector condition, from the partial fractions ``X = Σ aᵢ/(z - λᵢ)``:
``|X_z| <= Σ|aᵢ|/(dᵢ - δ)²`` and ``|X_zz| <= Σ 2|aᵢ|/(dᵢ - δ)³``, ``dᵢ = |z₀ - λᵢ|``
(``X' = jz X_z``, ``X'' = -z X_z - z² X_zz``), whichever is smaller.  Then ρ = |u| has
``|ρ''| <= |u''| + |u'|²/ρ`` and ``|ρ'| <= |ρ'(ω₀)| + δ sup|ρ''|``, the phase
``e = ρ/u`` has ``e'/e = -j Im(u'/u)``, so ``|e'| <= |u'|/ρ`` and
``|e''| <= |u''|/ρ + 2|u'|²/ρ²``, ``W = μ e q r`` by the product rule,
and ``‖d^k K_ρ/dρ^k‖ <= Σ_j (d/dρ)^k ρ^j`` (each power of S has norm 1).
"""

import numpy as np

__all__ = ["rounding", "remainder", "k_bound"]


def k_bound(tr, loc, level):
    """A bound on ``‖K_ρ‖`` at `loc` given ``σ_max <= level`` there."""
    k = tr.geometric(loc["rho"])
    w = np.sqrt(loc["c"])
    return min(k, (level + np.linalg.norm(loc["P"])) / w) if w > 0 else k


def rounding(tr, loc, level):
    """A bound on ``‖T̃ - T̃_computed‖`` at `loc` from the rounding allowances
    ``X~`` of its local quantities (given ``σ_max <= level`` there)."""
    dP, dq, dr, du = (loc[k + "~"] for k in ("P", "q", "r", "u"))
    rho, q0, r0 = loc["rho"], np.linalg.norm(loc["q"]), abs(loc["r"][0])
    if du >= rho:
        return np.inf
    de = 2.0 * du / (2.0 * rho - du)
    dW = tr.mu * (de * (q0 + dq) * (r0 + dr) + dq * (r0 + dr) + q0 * dr)
    w0 = np.sqrt(loc["c"])
    dK = du * tr.geometric(rho + du, 1)
    return dP + k_bound(tr, loc, level) * dW + dK * (w0 + dW)


def _sups(tr, loc, name, delta):
    """(sup |X|, sup |X'|, sup |X''|, max |X - X₀|) on the arc (module docstring);
    None when neither bound applies."""
    best = None
    g0 = loc["g"]
    if delta * g0 < 0.5:
        f = 1.0 / (1.0 - delta * g0)
        lg, gr, g1 = loc[name + "L"] * f, loc[name + "R"] * f, g0 * f
        d1 = loc[name + "'"] + 2.0 * delta * lg * g1 * gr
        best = (d1, d1 + 2.0 * (loc[name + "''"] + 3.0 * delta * lg * g1 * g1 * gr),
                lg * loc[name + "R"])
    if name in tr.residues and np.all(loc["dist"] > delta):
        a, gap = tr.residues[name], loc["dist"] - delta
        xz, xzz = np.sum(a / gap ** 2), np.sum(2.0 * a / gap ** 3)
        pf = (xz, xz + xzz, xz)
        best = pf if best is None else tuple(min(x, y) for x, y in zip(best, pf))
    if best is None:
        return None
    change = delta * best[2] + loc[name + "~"]
    return np.linalg.norm(loc[name]) + change, best[0], best[1], change


def remainder(tr, loc, delta, k_left):
    """``(δ²/2) sup ‖T̃''‖`` on ``|ω - ω₀| <= δ`` (inf when a bound does not apply).

    `loc` is at the centre ω₀; `k_left` bounds ``‖K_ρ‖`` at one end of the arc."""
    sups = [_sups(tr, loc, k, delta) for k in ("P", "q", "r", "u")]
    if any(x is None for x in sups):
        return np.inf
    P, q, r, u = sups
    lo = loc["rho"] - u[3]
    if lo <= 0:
        return np.inf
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
    return 0.5 * delta * delta * (P[2] + K2 * W0 + 2 * K1 * W1 + K0 * W2)
