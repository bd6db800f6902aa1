"""The Riccati route of :mod:`.bounds`: the J-spectral DARE test and its γ bisection.

The test at one level γ (:func:`_probe`, through the extended symplectic
pencil of :func:`_pencil_dare`), its bisection (:func:`_bisect`), the radius
scalings and regularisations of singular problems (:func:`riccati_route`) and
the central filter gain at a given level (:func:`central_filter_gain`).  The
method and its references are the docstring of :mod:`.bounds`.
"""

import numpy as np
import scipy.linalg as sla

from .._constants import EPS, GAMMA_RTOL
from ..exceptions import InfeasibleError
from ..lti.riccati import kalman_gain
from ..lti.norms import hinfnorm_abcd
from ._bound_system import (closed_loop_norm, invariant_zeros, markov_bound, scaled_data,
                            zeros_on_circle)

#: radius scalings used for the proofs of ``lower`` (first that is regular)
_T_LOWER = (1.0 + 1e-5, 1.0 + 3e-5, 1.0 + 1e-4)
#: radius scalings swept for ``upper``, towards 1; the last one, 1 - 1e-7,
#: keeps the pushed modes resolvably inside the circle (several times
#: ZERO_CIRCLE_TOL away from the scaled zeros)
_T_UPPER = (1.0 - 1e-2, 1.0 - 1e-3, 1.0 - 1e-4, 1.0 - 1e-5, 1.0 - 1e-6,
            1.0 - 3e-7, 1.0 - 1e-7)
#: relative process-noise levels of the regularised (non right invertible) case
_EPS_REG = (1e-2, 1e-3, 1e-4, 1e-5, 1e-6)
_MAX_PROBES = 80


def _pencil_dare(a, b, q, r, robust=False):
    """Stabilising solution of ``aᵀXa - X - aᵀXb(r + bᵀXb)⁻¹bᵀXa + q = 0``.

    Returns ``(X or None, reason, ok_for_proof, cond(U1))``: ``X`` None with a reason when
    the ordered extended pencil has no n-dimensional stable deflating subspace
    (a proof that no stabilising solution exists, ``ok_for_proof=True``) or
    when that subspace is numerically not a graph (inconclusive).  With
    ``robust=True`` a wrong count is a proof only when the unit circle is
    clear of the pencil's rounding-level pseudospectrum
    (:func:`_circle_clear`); otherwise it is inconclusive.
    """
    n, m = b.shape
    H = np.zeros((2 * n + m, 2 * n + m))
    J = np.zeros_like(H)
    H[:n, :n] = a
    H[:n, 2 * n:] = b
    H[n:2 * n, :n] = -q
    H[n:2 * n, n:2 * n] = np.eye(n)
    H[2 * n:, 2 * n:] = r
    J[:n, :n] = np.eye(n)
    J[n:2 * n, n:2 * n] = a.T
    J[2 * n:, n:2 * n] = -b.T
    qq, _ = np.linalg.qr(H[:, 2 * n:], mode="complete")
    H2 = qq[:, m:].T @ H[:, :2 * n]
    J2 = qq[:, m:].T @ J[:, :2 * n]
    try:
        _, _, alpha, beta, _, Z = sla.ordqz(H2, J2, sort="iuc", output="real")
    except (ValueError, sla.LinAlgError) as exc:
        return None, f"QZ failed ({exc})", False, np.inf
    with np.errstate(divide="ignore", invalid="ignore"):
        mod = np.abs(alpha) / np.abs(beta)
    mod = np.where(np.abs(beta) == 0, np.inf, mod)
    on_circle = np.abs(mod - 1.0) <= 1e-9
    n_in = int(np.sum(mod < 1.0))
    if np.any(on_circle) or n_in != n:
        reason = ("the symplectic pencil has eigenvalues on the unit circle"
                  if np.any(on_circle) else f"{n_in} stable pencil eigenvalues for {n} states")
        if robust and (np.any(on_circle) or not _circle_clear(H2, J2)):
            return None, reason + " (not resolved from the circle at rounding level)", False, \
                np.inf
        return None, reason, True, np.inf
    U1, U2 = Z[:n, :n], Z[n:, :n]
    cond = float(np.linalg.cond(U1))
    if cond > 1e12:
        return None, f"stable subspace is not a graph (cond(U1) = {cond:.2g})", False, cond
    X = np.linalg.solve(U1.T, U2.T).T
    asym = np.linalg.norm(X - X.T) / max(1.0, np.linalg.norm(X))
    if asym > 1e-6:
        return None, f"Riccati solution not symmetric (relative {asym:.2g})", False, cond
    return 0.5 * (X + X.T), "", True, cond


#: SVDs allowed to :func:`_circle_clear` per pencil
_CLEAR_BUDGET = 4000


def _circle_clear(H, J):
    """Whether ``σ_min(H - zJ) > 32 k eps (‖H‖ + ‖J‖)`` on the whole unit circle.

    Then no pencil within the backward error of QZ has an eigenvalue on the
    circle, so the computed count of eigenvalues inside is the exact one.
    ``θ -> σ_min(H - e^{jθ}J)`` is ‖J‖-Lipschitz: arcs of [0, π] (the pencil is
    real) are bisected until each midpoint clears the margin by ‖J‖ times the
    half-width, within :data:`_CLEAR_BUDGET` SVDs.
    """
    k = H.shape[0]
    nj = float(np.linalg.norm(J, 2))
    margin = 32 * k * EPS * (float(np.linalg.norm(H, 2)) + nj)
    half = np.pi / 128
    arcs = list(np.linspace(half, np.pi - half, 64))
    spent = 0
    while arcs:
        if spent + len(arcs) > _CLEAR_BUDGET:
            return False
        z = np.exp(1j * np.array(arcs))
        smin = np.linalg.svd(H[None] - z[:, None, None] * J[None], compute_uv=False)[:, -1]
        spent += len(arcs)
        open_ = [c for c, v in zip(arcs, smin) if not v - nj * half > margin]
        half /= 2
        arcs = [c + sgn * half for c in open_ for sgn in (-1.0, 1.0)]
    return True


def _probe(A, B, Ct, C, gamma, regular, verify=True, robust=False):
    """Riccati test at level γ.

    Returns a dict with ``status`` ("feasible", "infeasible" or
    "inconclusive"), ``proof`` (an infeasibility that is a proof), ``reason``,
    and for feasible probes ``L`` and its exact ``norm``.  With
    ``verify=False`` (probes that only serve the proofs of ``lower``) a probe
    that passes the Riccati conditions is "feasible" without the exact-norm
    re-check, and its ``norm`` is γ.
    """
    k, p = Ct.shape[0], C.shape[0]
    b = np.hstack([Ct.T, C.T])
    r = np.zeros((k + p, k + p))
    r[k:, k:] = -gamma**2 * np.eye(p)
    X, reason, sure, cond_u1 = _pencil_dare(A.T, b, B @ B.T, r, robust=robust)
    out = {"gamma": float(gamma), "status": "infeasible", "proof": False, "reason": reason}
    if X is None:
        out["status"] = "infeasible" if sure else "inconclusive"
        out["proof"] = bool(sure and regular)
        return out
    scale = max(1.0, float(np.linalg.norm(X, 2)))
    Rm = r + b.T @ X @ b
    try:
        res = A @ X @ A.T - X - A @ X @ b @ np.linalg.solve(Rm, b.T @ X @ A.T) + B @ B.T
    except np.linalg.LinAlgError:
        out.update(status="inconclusive", reason="singular R + BᵀXB")
        return out
    if np.max(np.abs(res)) > 1e-7 * scale:
        out.update(status="inconclusive",
                   reason=f"Riccati residual {np.max(np.abs(res)):.2g}")
        return out
    # a condition holds above `ok`, fails (a proof, for a regular problem)
    # below `-bad`, and is undecided in between (X has a wide dynamic range
    # near the optimum: its smallest eigenvalues are only known to ~1e-9 ‖X‖)
    ok, bad = 1e-10, 1e-7
    xmin = float(np.linalg.eigvalsh(X)[0]) / scale
    nab = gamma**2 * np.eye(p) - C @ X @ C.T
    nmin = float(np.linalg.eigvalsh(nab)[0])
    checks = [("X ⪰ 0", xmin + 2 * ok), ("γ²I - CXCᵀ ≻ 0", nmin / max(gamma**2, 1e-300))]
    if checks[1][1] > ok:
        Xt = X + X @ C.T @ np.linalg.solve(nab, C @ X)
        Ru = Ct @ Xt @ Ct.T
        rmin = float(np.linalg.eigvalsh(Ru)[0])
        checks.append(("C̃X̃C̃ᵀ ≻ 0", rmin / max(1.0, float(np.linalg.norm(Ru, 2)))))
    if robust:      # a failed condition proves only beyond the rounding of X
        bad = max(bad, 1e3 * X.shape[0] * EPS * cond_u1)
    for name, val in checks:
        if val <= ok:
            sure = val < -bad
            out.update(status="infeasible" if sure else "inconclusive",
                       proof=bool(sure and regular),
                       reason=f"{name} fails ({val:.3g})")
            return out
    L = A @ Xt @ Ct.T @ np.linalg.inv(Ru)
    if not verify:
        out.update(status="feasible", reason="", L=L, norm=float(gamma))
        return out
    norm = _filter_norm(A, L, Ct, B, C)
    if not norm < gamma * (1 + GAMMA_RTOL):
        out.update(status="inconclusive",
                   reason=f"Riccati test passed but the central gain's exact norm is "
                          f"{norm:.6g}")
        return out
    out.update(status="feasible", reason="", L=L, norm=float(norm))
    return out


def _filter_norm(A, L, Ct, B, C):
    """Exact (AB13DD) norm of ``(A - L Ct, B, C, 0)``."""
    return hinfnorm_abcd(A - L @ Ct, B, C, np.zeros((C.shape[0], B.shape[1])), True)[0]


def _kalman_norm(A, B, Ct, C):
    """Exact norm of the closed loop with a unit-covariance Kalman gain."""
    try:
        L, _ = kalman_gain(A, Ct)
    except (ValueError, sla.LinAlgError):
        return np.inf
    return _filter_norm(A, L, Ct, B, C)


def _bisect(A, B, Ct, C, regular, rtol, hi_hint=None, verify=True):
    """Bisection of the Riccati test on (A, B, Ct, C).

    Returns ``(best feasible probe or None, largest proved-infeasible γ, history)``.
    The probes that would prove infeasibility are re-tested with
    ``robust=True`` (largest first) and only one that passes is the proof: the
    bisection's own probes steer it but do not prove.
    """
    history = []
    proofs = []

    def proved_level():
        for g in sorted(proofs, reverse=True):
            if _probe(A, B, Ct, C, g, regular, verify=False, robust=True)["proof"]:
                return max(g, lo0)
        return lo0

    def probe(g):
        res = _probe(A, B, Ct, C, g, regular, verify)
        history.append((res["gamma"], res["status"], res["reason"]))
        return res

    lo = lo0 = markov_bound(A, B, Ct, C)
    hi = hi_hint if hi_hint is not None and np.isfinite(hi_hint) else None
    if hi is None:
        hi = _kalman_norm(A, B, Ct, C)
    if not np.isfinite(hi) or hi <= 0:
        hi = max(1.0, 2.0 * lo) * float(np.linalg.norm(C, 2) * np.linalg.norm(B, 2) + 1.0)
    hi = max(hi * 1.01, lo * 1.01)
    best = None
    for _ in range(30):
        res = probe(hi)
        if res["status"] == "feasible":
            best = res
            break
        if res["proof"]:
            proofs.append(hi)
        hi *= 4.0
    if best is None:
        return None, proved_level(), history
    hi = best["norm"] * (1 + GAMMA_RTOL) if best["norm"] > lo else hi
    if lo <= 0:
        g = hi / 4.0
        for _ in range(20):
            res = probe(g)
            if res["status"] == "feasible":
                best, hi = res, g
                g /= 4.0
            else:
                if res["proof"]:
                    proofs.append(g)
                lo = g
                break
        if lo <= 0:
            return best, proved_level(), history
    while hi / lo - 1.0 > rtol and len(history) < _MAX_PROBES:
        mid = np.sqrt(lo * hi)
        res = probe(mid)
        if res["status"] == "feasible":
            if res["norm"] < best["norm"]:
                best = res
            hi = min(mid, res["norm"] * (1 + GAMMA_RTOL))
        else:
            if res["proof"]:
                proofs.append(mid)
            lo = mid
    return best, proved_level(), history


class _Sweep:
    """The bookkeeping of one Riccati route: its bisections, gains and tables.

    ``candidates`` are ``(exact norm, L, spectral radius)`` of the gains of Â
    found, ``sweep`` one row per bisection that gave a gain, ``history`` one
    ``(t, γ, status, reason)`` per probe.
    """

    def __init__(self, problem, radius, rtol, B, Cb, W, C):
        self.problem, self.radius, self.rtol = problem, radius, rtol
        self.B, self.Cb, self.W, self.C = B, Cb, W, C
        self.candidates, self.sweep, self.history = [], [], []

    def bisect(self, t, A_t, B_t, regular, hi_hint=None, verify=True):
        """Bisect the problem ``(A_t, B_t)`` (scaled by t); ``(best, proved)``."""
        best, proved, hist = _bisect(A_t, B_t, self.Cb, self.C, regular, self.rtol,
                                     hi_hint=hi_hint, verify=verify)
        self.history += [(t,) + h for h in hist]
        return best, proved

    def add(self, best, t, B_used):
        """Keep the gain of the best probe of the problem scaled by t, if any."""
        if best is None:
            return
        L = t * best["L"] @ self.W     # gain of the unscaled-by-t problem Â/radius
        L = self.radius * L            # gain of Â itself
        norm, rho = closed_loop_norm(self.problem, L, self.radius)
        self.sweep.append({"t": t, "gamma_t": best["gamma"], "norm": norm,
                           "spectral_radius": rho, "regularised": B_used is not self.B})
        if np.isfinite(norm):
            self.candidates.append((norm, L, rho))

    def warm(self, cases, lower):
        """Bisect each ``(t, A_t, B_t, regular)`` in turn, each from the previous
        level, until a gain comes within rtol of `lower`."""
        hint = None
        for t, A_t, B_t, regular in cases:
            best, _ = self.bisect(t, A_t, B_t, regular, hi_hint=hint)
            self.add(best, t, B_t)
            if best is not None:
                hint = best["gamma"]
            if self.candidates and min(c[0] for c in self.candidates) <= lower * (1 + self.rtol):
                break


def riccati_route(problem, radius, rtol):
    """The Riccati route of :func:`.bounds.single_mode_lower_bound`.

    Parameters
    ----------
    problem : TrackingProblem
    radius, rtol : float

    Returns
    -------
    lower : float
        The proved lower bound (at least the Markov bound).
    norm : float
        The smallest exact norm of a computed gain.
    L : ndarray
        That gain.
    info : dict
        The ``details`` entries of the route.

    Raises
    ------
    InfeasibleError
        No stabilising gain was found at any level.
    """
    A, B, Cb, W, C = scaled_data(problem, radius)
    zeros, nrank = invariant_zeros(A, B, Cb)
    right_inv = nrank == Cb.shape[0]
    regular = bool(right_inv and not zeros_on_circle(zeros))
    markov = markov_bound(A, B, Cb, C)
    lower = markov
    route = _Sweep(problem, radius, rtol, B, Cb, W, C)
    if regular:
        best, proved = route.bisect(1.0, A, B, True)
        lower = max(lower, proved)
        route.add(best, 1.0, B)
    elif right_inv:
        for t in _T_LOWER:
            if not zeros_on_circle(zeros, t):
                _, proved = route.bisect(t, A / t, B, True, verify=False)
                lower = max(lower, proved / t)
                break
        route.warm(((t, A / t, B, True) for t in _T_UPPER if not zeros_on_circle(zeros, t)),
                   lower)
    else:
        scale = float(np.linalg.norm(B, 2)) or 1.0
        route.warm(((1.0, A, np.hstack([B, eps * scale * np.eye(A.shape[0])]), False)
                    for eps in _EPS_REG), lower)
    history = route.history
    if not route.candidates:
        raise InfeasibleError(
            "the Riccati route found no stabilising gain L for Â - L C̃ at any level "
            f"(radius {radius:g}); expected at least the Kalman gain to pass",
            status=history[-1][3] if history else "no probe",
            hint="try method='lmi', or check that (C_tilde, A_hat/radius) is detectable")
    norm, L, rho = min(route.candidates, key=lambda c: c[0])
    info = {"markov_bound": markov, "regular": regular, "right_invertible": right_inv,
            "invariant_zeros": zeros * radius, "normal_rank": nrank,
            "spectral_radius": rho, "sweep": route.sweep, "history": history}
    return lower, norm, L, info


def central_filter_gain(problem, gamma, radius):
    """The central gain of :func:`.bounds.hinf_filter_gain` (validated arguments).

    The Riccati test at level `gamma` for ``Â/(radius t)``, t = 1 and then the
    scalings below 1 from 1 - 1e-7 down to 1 - 1e-2 (skipping those with a zero
    on the circle); the first central gain whose exact norm is below `gamma`
    wins.

    Parameters
    ----------
    problem : TrackingProblem
    gamma, radius : float

    Returns
    -------
    ndarray, shape (order, m_y)

    Raises
    ------
    InfeasibleError
        No scaling gave such a gain.
    """
    A, B, Cb, W, C = scaled_data(problem, radius)
    zeros, _ = invariant_zeros(A, B, Cb)
    reasons = []
    for t in [1.0] + list(_T_UPPER[::-1]):
        if zeros_on_circle(zeros, t):
            continue
        res = _probe(A / t, B, Cb, C, gamma, False)
        if res["status"] == "feasible":
            L = radius * t * res["L"] @ W
            norm, _ = closed_loop_norm(problem, L, radius)
            if norm < gamma:
                return L
            reasons.append(f"t={t:g}: exact norm {norm:.6g}")
        else:
            reasons.append(f"t={t:g}: {res['reason']}")
    raise InfeasibleError(
        f"no H∞ filter gain with norm < {gamma:.6g} at radius {radius:g}",
        status="; ".join(reasons[:3]),
        hint="raise gamma above single_mode_lower_bound(problem, radius=...).value")
