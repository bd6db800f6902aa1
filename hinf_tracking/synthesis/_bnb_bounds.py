"""The validated bounds of the gain branch and bound (:mod:`.optimum`, :mod:`.network_bound`).

Private module.  Everything here works on one box of gains
``F = F_c + ΔF``, ``|ΔF_jk| <= δ_jk``, and on the scalings ``s_i = 1 - λ_i`` of
the modes ``A_i(F) = Â - s_i F C̃``; the public docstrings state the arguments:

* :func:`frequency_bounds`: a lower bound, over the whole box, of
  ``σ_max(T_i(F)(e^{jθ}))`` at a set of frequencies (Woodbury and small gain
  around the centre, first order exact; for m_y = 1 also a ratio of affine
  functions minimised over the box's vertices);
* :func:`jury_unstable`, :func:`schur_cohn_unstable` (m_y = 1) and
  :func:`circle_unstable`: proofs that every gain of the box leaves some mode
  not Schur stable;
* :func:`stabilising_box`: a box containing every gain that stabilises the
  modes (m_y = 1), from necessary conditions on the characteristic
  polynomial that are affine in F.
"""

from math import comb

import numpy as np

from .._constants import EPS

__all__ = []  # private module

#: frequencies (rad per sample) tried on every box, besides the centre's pole angles
BASE_THETAS = np.concatenate([np.pi * np.array([0.8, 0.6, 0.45, 0.3, 0.2]),
                              np.geomspace(0.4, 1e-3, 10), np.pi - np.geomspace(0.4, 1e-3, 10),
                              [np.pi]])
#: points of the unit circle of :func:`circle_unstable` (then 16 times as many)
CIRCLE_POINTS = 64
#: condition number of ``zI - A_c`` above which a frequency gives no bound
MAX_CONDITION = 1e10
#: relative rounding allowance of every bound, times ``n * cond``
ROUNDING = 64.0
#: the vertex (ratio) bound is used up to this many entries of F (``2^k`` vertices)
MAX_VERTEX_ENTRIES = 10


class ModeData:
    """Plain arrays of the branch and bound: Â, C̃, B̂ω, C, the scalings s_i."""

    def __init__(self, problem, lams):
        self.A = np.asarray(problem.leader_A, float)
        self.Ct = np.asarray(problem.C_tilde, float)
        self.B = np.asarray(problem.B_hat_w, float)
        self.C = np.asarray(problem.C, float)
        self.lams = np.asarray(lams, float)
        self.s = 1.0 - self.lams
        self.n = self.A.shape[0]
        self.m = self.Ct.shape[0]
        self.ct_norm = float(np.linalg.norm(self.Ct, 2))
        self.charpoly = charpoly_data(self) if self.m == 1 else None
        self.jury = jury_data(self) if self.m == 1 else None
        self.schur = schur_cohn_data(self) if self.m == 1 and self.n >= 2 else None

    def matrices(self, Fc):
        """The centre's mode matrices, shape (k, n, n)."""
        return self.A[None] - self.s[:, None, None] * (Fc @ self.Ct)[None]


def pole_thetas(ev):
    """Frequencies near the centre's poles: their angles and two neighbours each."""
    ev = ev[np.abs(ev) > 0.5]
    if ev.size == 0:
        return np.zeros(0)
    ang = np.abs(np.angle(ev))[:, None]
    off = np.clip(np.abs(1.0 - np.abs(ev)), 1e-4, 0.2)[:, None] * np.array([1.0, 4.0, 16.0])
    return np.clip(np.concatenate([ang, ang + off, ang - off], axis=1).ravel(), 0.0, np.pi)


def frequency_bounds(data, mats, delta, thetas):
    """Lower bounds of ``σ_max(T_i(F)(e^{jθ}))`` over the box, per (mode, frequency).

    Parameters
    ----------
    data : ModeData
    mats : ndarray, shape (k, n, n)
        The centre's mode matrices ``A_i(F_c)``.
    delta : ndarray, shape (n, m_y)
        The half-widths δ of the box.
    thetas : ndarray, shape (q,)

    Returns
    -------
    lb : ndarray, shape (k, q)
        Valid lower bounds (0 where none is proven).
    top : ndarray, shape (k, q)
        ``σ_max(T_i(F_c)(e^{jθ}))`` at the centre.
    gains : ndarray, shape (n * m_y,)
        The largest bound with one entry's half-width halved (for the split).
    """
    pieces = _centre_pieces(data, mats, thetas)
    vertices = data.m == 1 and delta.size <= MAX_VERTEX_ENTRIES

    def bound(half):
        lb = _bound(pieces, half)
        return np.maximum(lb, _vertex_bound(pieces, half)) if vertices else lb

    lb = bound(delta)
    gains = np.empty(delta.size)
    for e in range(delta.size):
        half = delta.copy()
        half.ravel()[e] *= 0.5
        gains[e] = np.max(bound(half))
    return lb, pieces["top"], gains


def _centre_pieces(data, mats, thetas):
    """The centre's resolvent data at every (mode, frequency)."""
    n = data.n
    z = np.exp(1j * thetas)
    M = z[None, :, None, None] * np.eye(n) - mats[:, None]
    try:
        X = np.linalg.inv(M)
    except np.linalg.LinAlgError:
        X = np.linalg.pinv(M)
    cond = np.max(np.sum(np.abs(M), axis=-2), -1) * np.max(np.sum(np.abs(X), axis=-2), -1)
    CX, CtX = data.C @ X, data.Ct @ X
    XB = X @ data.B
    U, S, Vh = np.linalg.svd(data.C @ XB)
    u, v, top = U[..., :, 0], np.conj(Vh[..., 0, :]), S[..., 0]
    g = np.einsum("kqp,kqpn->kqn", np.conj(u), CX)
    h = np.einsum("mn,kqnw,kqw->kqm", data.Ct, XB, v)
    ok = (cond < MAX_CONDITION) & np.isfinite(top)
    return {"n": n, "s": data.s[:, None], "top": np.where(ok, top, 0.0), "cond": cond,
            "ok": ok, "R": np.abs(np.real(g[..., :, None] * h[..., None, :])),
            "g": np.abs(g), "col": np.linalg.norm(CtX, axis=-2),
            "fro": np.linalg.norm(CtX, axis=(-2, -1)), "hn": np.linalg.norm(h, axis=-1),
            "gc": g, "hc": h, "r": CtX[..., 0, :]}


def _bound(p, delta):
    """The bound of :func:`frequency_bounds` for half-widths `delta`.

    With ``X = (zI - A_i(F_c))⁻¹``, ``K = C̃XΔF`` and the top singular pair
    ``T_c v = σ u``, Woodbury gives ``u^H T(F) v = σ - s g ΔF h + s² gΔF (I + sK)⁻¹ K h``
    (``g = u^H C X``, ``h = C̃ X B̂ω v``), and ``‖T(F)‖ >= Re(u^H T(F) v)``:
    the linear term is bounded exactly over the box, the rest by
    ``s² α κ ‖h‖ / (1 - sκ)`` with ``α >= ‖gΔF‖``, ``κ >= ‖K‖`` (entrywise sums).
    """
    s = p["s"]
    lin = np.einsum("kqnm,nm->kq", p["R"], delta)
    rows = delta.sum(axis=1)
    alpha = p["g"] @ rows
    kappa = np.minimum(p["col"] @ rows, p["fro"] * np.linalg.norm(delta))
    sk = s * kappa
    ok = p["ok"] & (sk < 1.0)
    rem = s * s * alpha * kappa * p["hn"] / np.where(ok, 1.0 - sk, 1.0)
    loss = s * lin + rem
    lb = p["top"] - loss - ROUNDING * p["n"] * EPS * p["cond"] * (p["top"] + loss)
    return np.where(ok, np.maximum(lb, 0.0), 0.0)


def _vertex_bound(p, delta):
    """The ratio bound of :func:`frequency_bounds` (m_y = 1), for half-widths `delta`.

    For m_y = 1 the rank-one update ``s ΔF C̃`` makes both
    ``p(ΔF) = 1 + s rΔF`` (``r = C̃X``; ``det(zI - A_i(F)) / det(zI - A_i(F_c))``)
    and ``ν(ΔF) = u^H T(F) v p(ΔF) = σ + s (σ r - h g) ΔF`` affine in ΔF
    (Sherman–Morrison), so ``‖T(F)‖ >= Re ν / |p|`` wherever ``p ≠ 0`` (where
    ``p = 0`` the mode has a pole on the circle and J = inf).  For τ >= 0,
    ``Re ν - τ|p|`` is concave in ΔF, so it is >= 0 on the box when it is at
    the box's vertices: the bound is the smallest ``Re ν / |p|`` over the
    ``2^(n m_y)`` vertices.  It is exact at the vertices and needs no
    small-gain condition, so it settles boxes whose gains reach a pole on
    the circle (``|p|`` small there), where the Woodbury bound gives nothing.
    """
    d = delta[:, 0]
    signs = _VERTEX_SIGNS.get(d.size)
    if signs is None:
        signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * d.size, indexing="ij")).reshape(d.size, -1)
        _VERTEX_SIGNS[d.size] = signs
    steps = d[:, None] * signs                                       # (n, 2^n)
    s, top = p["s"], p["top"]
    r = p["r"]
    nu_lin = top[..., None] * r - p["hc"][..., :1] * p["gc"]          # (k, q, n)
    nu = top[..., None] + s[..., None] * np.real(nu_lin @ steps)
    den = np.abs(1.0 + s[..., None] * (r @ steps))
    # rounding of X (relative n eps cond) carried through ν and p, per vertex
    unit = ROUNDING * p["n"] * EPS * p["cond"]
    err_nu = unit * (top + np.abs(s) * (np.abs(nu_lin) @ d))
    err_den = unit * (1.0 + np.abs(s) * (np.abs(r) @ d))
    low = np.min((nu - err_nu[..., None]) / (den + err_den[..., None]), axis=-1)
    return np.where(p["ok"] & np.isfinite(low), np.maximum(low, 0.0), 0.0)


#: vertex sign patterns of :func:`_vertex_bound`, per number of entries
_VERTEX_SIGNS = {}


# -- instability proofs ------------------------------------------------------------------

def faddeev_leverrier(A):
    """``(c, N)``: char. poly coefficients ``[1, c_1..c_n]``, ``adj(zI - A) = Σ N_k z^{n-1-k}``."""
    n = A.shape[0]
    N = [np.eye(n)]
    c = [1.0]
    for k in range(1, n + 1):
        AN = A @ N[-1]
        c.append(-np.trace(AN) / k)
        if k < n:
            N.append(AN + c[-1] * np.eye(n))
    return np.array(c), N


def charpoly_data(data):
    """``(coef, Q)``: ``det(zI - Â + s F C̃) = Σ_k (coef + s [0, Q F])_k z^{n-k}`` (m_y = 1)."""
    coef, N = faddeev_leverrier(data.A)
    return coef, np.array([(data.Ct @ Nk)[0] for Nk in N])


def jury_data(data):
    """Affine maps F -> the necessary Schur conditions of every mode (m_y = 1).

    Returns ``(v0, W)``: for mode i and condition r, the value at F is
    ``v0[i, r] + W[i, r] @ F.ravel()``; a mode is Schur stable only if every
    value is >= 0.  Rows: ``p(1)``, ``(-1)^n p(-1)``, ``1 ∓ a_n`` and
    ``binom(n, k) ∓ a_k`` for k < n.
    """
    n = data.n
    c, Q = data.charpoly                                   # Q[k-1, j]: coef of z^{n-k}
    signs = (-1.0) ** np.arange(n + 1)
    rows, offs = [np.ones(n + 1), signs], [0.0, 0.0]
    for kk in range(1, n + 1):
        e = np.zeros(n + 1)
        e[kk] = 1.0
        bound = 1.0 if kk == n else float(comb(n, kk))
        rows += [-e, e]
        offs += [bound, bound]
    L = np.array(rows)                                     # (r, n+1) on [1, a_1..a_n]
    v0 = np.array(offs) + L @ c                            # at F = 0
    Wq = L[:, 1:] @ Q                                      # (r, n): per unit s F
    v0 = np.repeat(v0[None], data.s.size, axis=0)
    W = data.s[:, None, None] * Wq[None]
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


def schur_cohn_data(data):
    """Quadratic necessary Schur conditions of every mode, after one Schur–Cohn step (m_y = 1).

    With ``p(z) = Σ_k a_k z^{n-k}`` (a_0 = 1) and ``|a_n| < 1``, Rouché on the
    unit circle gives: p is Schur stable iff ``p_1(z) = (p(z) - a_n z^n p(1/z)) / z``
    is, ``p_1(z) = Σ_{k<n} c_k z^{n-1-k}``, ``c_k = a_k - a_n a_{n-k}``,
    ``c_0 = 1 - a_n² > 0``.  Necessary for that: ``p_1(1) >= 0``,
    ``(-1)^{n-1} p_1(-1) >= 0``, ``c_0 ∓ c_{n-1} >= 0`` (for n = 3, with
    :func:`jury_data`, these are also sufficient).  Each condition is
    ``L1(F) - a_n(F) L2(F)`` with ``L1 = Σ w_k a_k`` and ``L2 = Σ w_k a_{n-k}``
    affine in F.  Returns ``(l1, L1, l2, L2, an, An)``: per mode and condition,
    the values at F = 0 and the gradients (``an``, ``An`` per mode).
    """
    n = data.n
    coef, Q = data.charpoly                                # a(F) = coef + s [0, Q F]
    grad = np.concatenate([np.zeros((1, n)), Q])           # d a_k / d(s F), (n+1, n)
    k = np.arange(n)
    weights = [np.ones(n), (-1.0) ** k]
    for sign in (-1.0, 1.0):
        w = np.zeros(n)
        w[0], w[n - 1] = 1.0, w[n - 1] + sign
        weights.append(w)
    Wt = np.array(weights)                                 # (r, n) on c_0 .. c_{n-1}
    l1, l2 = Wt @ coef[:n], Wt @ coef[n - k]
    L1, L2 = Wt @ grad[:n], Wt @ grad[n - k]
    sv = data.s[:, None, None]
    return (np.repeat(l1[None], data.s.size, 0), sv * L1[None],
            np.repeat(l2[None], data.s.size, 0), sv * L2[None],
            np.full(data.s.size, coef[n]), data.s[:, None] * grad[n][None])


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


def circle_unstable(data, mats, Fc, delta, ev):
    """Whether some mode keeps a pole outside the unit circle on the whole box.

    Zero exclusion on a circle Γ: when ``ζI - A_i(F)`` is invertible for every
    ζ on Γ and every F of the (connected) box, the number of poles of mode i
    inside Γ does not change over the box.  Γ is either a circle around a pole
    z of the centre with ``|z| > 1`` (radius half the distance to the unit
    circle and to the other poles: a pole then stays outside the unit circle),
    or the unit circle itself (the centre's pole outside stays outside).  The
    test, at :data:`CIRCLE_POINTS` points of Γ with a Lipschitz allowance for
    the arcs between them:

    * m_y = 1: zero exclusion from the value set of
      ``p_F(ζ) = χ(ζ) + s_i Σ_j F_j q_j(ζ)`` (matrix determinant lemma), a
      zonotope (:func:`_rouche_margin`); up to 64² points;
    * otherwise: ``σ_min(ζI - A_i(F_c)) > s_i ‖δ‖_F ‖C̃‖₂`` (σ_min is
      1-Lipschitz in ζ); up to 8 × 64 points.
    """
    circles = []
    for i in np.flatnonzero(np.max(np.abs(ev), axis=1) > 1.0 + 1e-12):
        for kk in np.flatnonzero((np.abs(ev[i]) > 1.0) & (ev[i].imag >= 0)):
            z = ev[i, kk]
            others = np.abs(np.delete(ev[i], kk) - z)
            r = 0.5 * min(abs(z) - 1.0, float(np.min(others)) if others.size else np.inf)
            if r > 0:
                circles.append((i, z, r))
        circles.append((i, 0.0, 1.0))
    if not circles:
        return False
    idx = np.array([c[0] for c in circles])
    cz = np.array([c[1] for c in circles], complex)
    cr = np.array([c[2] for c in circles])
    levels = (1, 8, 64) if data.jury is not None else (1, 8)
    for pts in CIRCLE_POINTS * np.array(levels):
        if data.jury is not None:
            margin, lip = _rouche_margin(data, idx, Fc, delta, cz, cr, pts)
        else:
            margin, lip = np.array([_resolvent_margin(data, mats[i], i, delta, z, r, pts)
                                    for i, z, r in circles]).T
        if np.any(margin > lip * np.pi / pts):
            return True
        if not np.any(margin > 0):
            return False
    return False


def _rouche_margin(data, idx, Fc, delta, cz, cr, pts):
    """Per circle ``(min_l m(ζ_l), Lipschitz constant of m in the angle)``.

    ``m(ζ)`` is a lower bound of ``min_box |p_F(ζ)|``: the value set
    ``p_c(ζ) + s_i Σ_j [-δ_j, δ_j] q_j(ζ)`` is a zonotope, and its distance from
    0 is at least ``|p_c| - s_i Σ_j δ_j |Re(conj(p̂_c) q_j)|`` (``p̂_c = p_c / |p_c|``).
    The Lipschitz constant of ``φ -> p(z_0 + r e^{jφ})`` is at most
    ``Σ_k k |p^{(k)}(z_0)| r^k / k!`` (the polynomial shifted to the circle's
    centre), for p_c and for every q_j; ``min_box |p_F|`` is Lipschitz with
    the constant of p_c plus ``s_i Σ_j δ_j`` times those of the q_j.
    """
    n = data.n
    zeta = cz[:, None] + cr[:, None] * np.exp(2j * np.pi * np.arange(pts) / pts)[None]
    coef, Q = data.charpoly
    s = data.s[idx]
    Pc = coef[None] + s[:, None] * np.concatenate([[0.0], Q @ Fc[:, 0]])[None]
    V = np.cumprod(np.concatenate([np.ones_like(zeta)[..., None],
                                   np.repeat(zeta[..., None], n, axis=-1)], axis=-1),
                   axis=-1)[..., ::-1]                      # ζ^n .. ζ^0
    d = delta[:, 0]
    pc = np.einsum("cpk,ck->cp", V, Pc)
    qv = V[..., 1:] @ Q                                     # (circles, pts, n): q_j(ζ)
    unit = np.where(pc != 0, np.conj(pc) / np.where(pc != 0, np.abs(pc), 1.0), 0.0)
    f = np.abs(pc) - s[:, None] * (np.abs(np.real(unit[..., None] * qv)) @ d)
    lip = np.array([_shift_lipschitz(Pc[c], cz[c], cr[c])
                    + s[c] * sum(d[j] * _shift_lipschitz(Q[:, j], cz[c], cr[c])
                                 for j in range(d.size))
                    for c in range(cz.size)])
    big = np.abs(cz) + cr
    slack = 1e3 * EPS * (np.sum(np.abs(Pc), axis=1) + s * np.sum(np.abs(Q) @ d) + 1.0) * big ** n
    return np.min(f, axis=1) - slack, lip


def _shift_lipschitz(coef, z0, r):
    """``Σ_k k |p^{(k)}(z0)| r^k / k!`` for the polynomial `coef` (highest power first)."""
    c = np.asarray(coef, complex)
    total, fact = 0.0, 1.0
    for k in range(1, c.size):
        c = np.polyder(c)
        fact *= k
        total += k * abs(np.polyval(c, z0)) * r ** k / fact
    return total * (1.0 + 1e-12) + 1e-300


def _resolvent_margin(data, A, i, delta, z, r, pts):
    """``(min_l σ_min(ζ_l I - A) - s_i ‖δ‖_F ‖C̃‖₂, r)``."""
    zeta = z + r * np.exp(2j * np.pi * np.arange(pts) / pts)
    smin = np.linalg.svd(zeta[:, None, None] * np.eye(data.n) - A, compute_uv=False)[:, -1]
    pert = data.s[i] * np.linalg.norm(delta) * data.ct_norm
    slack = 8.0 * data.n * EPS * max(np.linalg.norm(A, 2), 1.0)
    return float(np.min(smin)) - pert - slack, r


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
