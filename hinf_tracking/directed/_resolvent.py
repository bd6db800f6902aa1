"""The 3 × 3 resolvent data of the platoon route (:mod:`hinf_tracking.directed.platoon`),
kept apart from it: it describes one follower's loop, not the platoon.

With ``A_c = Â - c F C̃`` (Schur) and ``G(z) = (zI - A_c)⁻¹``, every local
quantity is ``X = s L G R``: ``P = C G B̂ω``, ``q = C G F``, ``r = C̃ G B̂ω`` and
``u = s C̃ G F``.  :meth:`LocalResolvent.data` gives each at ``z = e^{jω}`` with
G refined in long double (two Newton-Schulz steps; the residual bounds G's
error, carried into the allowance ``X~``; z, A_c and R are formed in long
double), and the norms that bound its derivatives on an arc (:func:`sups`).
C and B̂ω whose largest entry is beyond 2^±100 are first scaled by powers of
two to largest entries in [0.5, 1) (exact): T is homogeneous in each, and a C
of 1e-160 would otherwise make the squares ‖W‖² and ‖P‖² subnormal (a review:
an upper end 4.5x too small).

On the arc ``|ω - ω₀| <= δ``, with ``g₀ = ‖G(z₀)‖`` and ``δ g₀ < 1/2``, the
resolvent identity gives ``‖L G(z)‖ <= ‖L G₀‖ / (1 - δ g₀)`` (and the same for
``G R``), so in ``t = ω - ω₀``, from ``X' = -jz L G² R`` and
``X'' = z L G² R - 2 z² L G³ R``, ``|X'| <= ‖L G₀² R‖ + 2δ ‖LG‖‖G‖‖GR‖`` and
``‖L G³ R‖ <= ‖L G₀³ R‖ + 3δ ‖LG‖‖G‖²‖GR‖`` (sups on the arc on the right); or,
when A_c is diagonalisable with a moderate eigenvector condition, from the
partial fractions ``X = Σ aᵢ/(z - λᵢ)``: ``|X_z| <= Σ|aᵢ|/(dᵢ - δ)²`` and
``|X_zz| <= Σ 2|aᵢ|/(dᵢ - δ)³``, ``dᵢ = |z₀ - λᵢ|`` (``X' = jz X_z``,
``X'' = -z X_z - z² X_zz``), whichever is smaller.
"""

import numpy as np

__all__ = ["LocalResolvent", "sups"]

_EPS = np.finfo(float).eps
_EPS_LD = float(np.finfo(np.longdouble).eps)


def _partial_fractions(A, pairs):
    """Poles of ``(zI - A)⁻¹`` and, for each ``(name, (L, R))``, the norms of the
    residues of ``L (zI - A)⁻¹ R``, inflated for rounding by ``1e-6 + 100 ε cond(V)²``;
    ``{}`` when A is not safely diagonalisable (eigenvector condition above 1e4)."""
    lam, V = np.linalg.eig(A)
    cond = np.linalg.cond(V)
    if not cond <= 1e4:
        return lam, {}
    Vi = np.linalg.inv(V)
    grow = 1 + 1e-6 + 100 * _EPS * cond * cond
    res = {name: np.array([np.linalg.norm(np.outer(L @ V[:, i], Vi[i] @ R), 2)
                           for i in range(len(lam))]) * grow for name, (L, R) in pairs}
    return lam, res


def _exponent(M):
    """e with ``2^-e max|M|`` in [0.5, 1); 0 when it is within 2^±100 already (no
    scaling: the same numbers as unscaled) or M is zero.  (hinf_tracking.lti.norms
    scales a whole realisation for AB13DD by its own rule; this one only keeps the
    platoon's squares out of the subnormal range.)"""
    top = float(np.max(np.abs(M))) if np.size(M) else 0.0
    e = int(np.frexp(top)[1]) if top > 0 and np.isfinite(top) else 0
    return e if abs(e) > 100 else 0


class LocalResolvent:
    """P, q, r and u of one follower's loop, with their Taylor data (module docstring).

    Parameters
    ----------
    problem : TrackingProblem
        C̃ with one row, B̂ω with one column.
    F : ndarray, shape (order, 1)
    d : float
        The shift is ``c = 1 - d``: ``A_c = Â - (1 - d) F C̃`` (formed in long
        double, so it matches ``1 - d`` in D̆'s coupling exactly).
    u_scale : float
        ``u = u_scale C̃ G F``.
    """

    def __init__(self, problem, F, d, u_scale=1.0):
        ld = np.longdouble
        self._A_ld = problem.leader_A.astype(ld) - (ld(1) - ld(d)) * (
            F.astype(ld) @ problem.C_tilde.astype(ld))
        self.A_c = self._A_ld.astype(float)
        B, C = problem.B_hat_w, problem.C
        eb, ec = _exponent(B), _exponent(C)
        #: P, q and r are of ``2^-ec C`` and ``2^-eb B̂ω`` (exact scalings, module
        #: docstring): the platoon's T is ``2^exponent`` times theirs
        self.exponent = eb + ec
        self.B, self.C = np.ldexp(B, -eb), np.ldexp(C, -ec)
        self.Ct, self.F = problem.C_tilde, F
        self.u_scale = float(u_scale)
        self._pairs = (("P", "C", "B", 1.0), ("q", "C", "F", 1.0), ("r", "Ct", "B", 1.0),
                       ("u", "Ct", "F", self.u_scale))
        self._mats = mats = {"C": self.C, "Ct": self.Ct, "B": self.B, "F": self.F}
        self.poles, self.residues = _partial_fractions(self.A_c, [
            (name, (s * mats[L], mats[R])) for name, L, R, s in self._pairs])
        self._norms = {k: np.linalg.norm(v, 2) for k, v in mats.items()}

    def _inverse(self, w):
        """``G = (e^{jw} I - A_c)⁻¹`` in long double (z and R formed in long double
        too) and a bound on its relative error."""
        n = self.A_c.shape[0]
        z = np.exp(1j * np.longdouble(w))
        Rl = z * np.eye(n, dtype=np.clongdouble) - self._A_ld
        R = Rl.astype(complex)
        sv = np.linalg.svd(R, compute_uv=False)
        Gl = np.linalg.inv(R).astype(np.clongdouble)
        eye = np.eye(n, dtype=np.clongdouble)
        for _ in range(2):                              # Newton-Schulz steps
            Gl = Gl + Gl @ (eye - Rl @ Gl)
        resid = float(np.sqrt((np.abs(eye - Rl @ Gl) ** 2).sum())) \
            + 8 * _EPS_LD * sv[0] / sv[-1]
        return Gl, 1.0 / sv[-1], resid

    def data(self, w):
        """The local quantities at ``e^{jw}`` and their Taylor data (a dict)."""
        z = np.exp(1j * w)
        Gl, g, resid = self._inverse(w)
        G = Gl.astype(complex)
        loc = {"w": w, "z": z, "g": g, "dist": np.abs(z - self.poles)}
        mats = self._mats
        left = {"C": np.linalg.norm(self.C @ G, 2), "Ct": np.linalg.norm(self.Ct @ G)}
        right = {}
        for k in ("B", "F"):
            G2R = G @ G @ mats[k]
            right[k] = (np.linalg.norm(G @ mats[k]), G2R, G @ G2R)
        for name, L, R, s in self._pairs:
            X = s * (mats[L].astype(np.clongdouble) @ Gl @ mats[R].astype(np.clongdouble))
            loc[name] = X[:, 0].astype(complex)
            loc[name + "L"] = s * left[L]
            loc[name + "R"] = right[R][0]
            loc[name + "'"] = s * np.linalg.norm(mats[L] @ right[R][1])
            loc[name + "''"] = s * np.linalg.norm(mats[L] @ right[R][2])
            loc[name + "~"] = (s * self._norms[L] * self._norms[R] * g * 2 * resid
                               + 2 * _EPS * np.linalg.norm(loc[name]))
        loc["u_t"] = -1j * z * self.u_scale * complex((self.Ct @ right["F"][1])[0, 0])
        return loc


def sups(model, loc, name, delta):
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
    if name in model.residues and np.all(loc["dist"] > delta):
        a, gap = model.residues[name], loc["dist"] - delta
        xz, xzz = np.sum(a / gap ** 2), np.sum(2.0 * a / gap ** 3)
        pf = (xz, xz + xzz, xz)
        best = pf if best is None else tuple(min(x, y) for x, y in zip(best, pf))
    if best is None:
        return None
    change = delta * best[2] + loc[name + "~"]
    return np.linalg.norm(loc[name]) + change, best[0], best[1], change
