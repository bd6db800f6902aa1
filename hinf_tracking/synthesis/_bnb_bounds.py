"""The validated bounds of the gain branch and bound (:mod:`.optimum`, :mod:`.network_bound`).

Private module.  Everything here works on one box of gains
``F = F_c + ΔF``, ``|ΔF_jk| <= δ_jk``, and on the scalings ``s_i = 1 - λ_i`` of
the modes ``A_i(F) = Â - s_i F C̃``; the public docstrings state the arguments:

* :func:`frequency_bounds`: a lower bound, over the whole box, of
  ``σ_max(T_i(F)(e^{jθ}))`` at a set of frequencies (Woodbury and small gain
  around the centre, first order exact; for m_y = 1 also a ratio of affine
  functions minimised over the box's vertices);
* :func:`circle_unstable`: zero exclusion on circles, a proof that every
  gain of the box leaves some mode not Schur stable.

The characteristic polynomial's proofs (Jury, Schur–Cohn, the stabilising
box) are in :mod:`._bnb_polynomial`; :class:`ModeData` keeps their data.
"""

import functools

import numpy as np

from .._constants import EPS
from ._bnb_polynomial import polynomial_data

__all__ = []  # private module

#: frequencies (rad per sample) tried on every box, besides the centre's pole angles
BASE_THETAS = np.concatenate([np.pi * np.array([0.8, 0.6, 0.45, 0.3, 0.2]),
                              np.geomspace(0.4, 1e-3, 10), np.pi - np.geomspace(0.4, 1e-3, 10),
                              [np.pi]])
#: points of each circle of :func:`circle_unstable` (then 8 and, for m_y = 1, 64 times as many)
CIRCLE_POINTS = 64
#: relative size ``η`` of the resolvent's rounding above which a frequency gives no bound
MAX_ETA = 1e-3
#: rounding allowance of every bound, in units of ``n eps`` (see :func:`_centre_pieces`)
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
        if not np.all(self.s > 0):
            raise ValueError("the branch and bound's bounds need 1 - λ_i > 0 for every mode, "
                             f"got λ = {self.lams[self.s <= 0]}")
        self.n = self.A.shape[0]
        self.m = self.Ct.shape[0]
        self.ct_norm = float(np.linalg.norm(self.Ct, 2))
        self.charpoly_exact = self.charpoly = self.jury = self.schur = None
        if self.m == 1:
            self.charpoly_exact, self.charpoly, self.jury, self.schur = polynomial_data(self)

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
    """The centre's resolvent data at every (mode, frequency), with their rounding.

    The computed X is the exact inverse of ``M + E`` with ``‖E‖ <= e_M``,
    ``e_M = ROUNDING n eps (‖M‖ + ‖Â‖ + ‖Â - A_i(F_c)‖ + 1)`` (forming M from Â
    and ``s F_c C̃`` cancels; the inverse is backward stable to that order), so
    with ``η = e_M ‖X‖ < MAX_ETA`` the computed σ is within
    ``e_M ‖CX‖‖XB‖ / (1 - η)`` (plus the products' own rounding) and g, h, r
    within a relative ``η / (1 - η)`` of the exact ones (Frobenius norms
    throughout, which bound the 2-norms).
    """
    n = data.n
    z = np.exp(1j * thetas)
    M = z[None, :, None, None] * np.eye(n) - mats[:, None]
    try:
        X = np.linalg.inv(M)
    except np.linalg.LinAlgError:
        X = np.linalg.pinv(M)
    sizes = _frobenius(data.A) + _frobenius(data.A[None] - mats)[:, None] + 1.0
    e_M = ROUNDING * n * EPS * (_frobenius(M) + sizes)
    eta = e_M * _frobenius(X)
    CX, CtX = data.C @ X, data.Ct @ X
    XB = X @ data.B
    U, S, Vh = np.linalg.svd(data.C @ XB)
    u, v, top = U[..., :, 0], np.conj(Vh[..., 0, :]), S[..., 0]
    g = np.einsum("kqp,kqpn->kqn", np.conj(u), CX)
    h = np.einsum("mn,kqnw,kqw->kqm", data.Ct, XB, v)
    ok = (eta < MAX_ETA) & np.isfinite(top) & np.isfinite(eta)
    safe_eta = np.where(ok, eta, 0.0)
    err_top = (e_M * _frobenius(CX) * _frobenius(XB) / (1.0 - safe_eta)
               + ROUNDING * n * EPS * _frobenius(data.C) * _frobenius(X) * _frobenius(data.B))
    return {"n": n, "s": data.s[:, None], "top": np.where(ok, top, 0.0),
            "err_top": np.where(ok, err_top, np.inf), "rel": 4.0 * safe_eta / (1.0 - safe_eta),
            "ok": ok, "R": np.abs(np.real(g[..., :, None] * h[..., None, :])),
            "g": np.abs(g), "col": np.linalg.norm(CtX, axis=-2),
            "fro": np.linalg.norm(CtX, axis=(-2, -1)), "hn": np.linalg.norm(h, axis=-1),
            "gc": g, "hc": h, "r": CtX[..., 0, :]}


def _frobenius(a):
    """Frobenius norms over the last two axes (upper bounds of the 2-norms)."""
    return np.linalg.norm(a, axis=(-2, -1))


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
    lb = p["top"] - loss - p["err_top"] - p["rel"] * loss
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
    steps = d[:, None] * _vertex_signs(d.size)                       # (n, 2^n)
    s, top = p["s"], p["top"]
    r = p["r"]
    nu_lin = top[..., None] * r - p["hc"][..., :1] * p["gc"]          # (k, q, n)
    nu = top[..., None] + s[..., None] * np.real(nu_lin @ steps)
    den = np.abs(1.0 + s[..., None] * (r @ steps))
    # rounding of X (see _centre_pieces) carried through ν and p, for every vertex
    rn, gn, hn, dn = (np.linalg.norm(r, axis=-1), np.linalg.norm(p["gc"], axis=-1),
                      np.abs(p["hc"][..., 0]), float(np.linalg.norm(d)))
    mag = top * rn + hn * gn
    err_nu = (p["err_top"] * (1.0 + s * rn * dn) + p["rel"] * s * mag * dn
              + ROUNDING * p["n"] * EPS * s * mag * np.sum(d))
    err_den = p["rel"] * s * rn * dn + ROUNDING * p["n"] * EPS * (1.0 + s * rn * np.sum(d))
    low = np.min((nu - err_nu[..., None]) / (den + err_den[..., None]), axis=-1)
    return np.where(p["ok"] & np.isfinite(low), np.maximum(low, 0.0), 0.0)


@functools.lru_cache(maxsize=None)
def _vertex_signs(k):
    """The ``2^k`` sign patterns of a box's vertices, shape (k, 2^k) (read-only)."""
    signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * k, indexing="ij")).reshape(k, -1)
    signs.flags.writeable = False
    return signs


# -- zero exclusion on circles -----------------------------------------------------------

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
    # the count that must not change: >= 1 pole inside a small circle, < n inside |z| = 1
    unit_circle = (cz == 0) & (cr == 1.0)
    for pts in CIRCLE_POINTS * np.array(levels):
        if data.jury is not None:
            margin, lip, inside = _rouche_margin(data, idx, Fc, delta, cz, cr, pts)
            counted = np.where(unit_circle, (inside >= 0) & (inside < data.n), inside >= 1)
        else:
            margin, lip = np.array([_resolvent_margin(data, mats[i], i, Fc, delta, z, r, pts)
                                    for i, z, r in circles]).T
            counted = np.ones(margin.shape, bool)      # eigvals, protected by the slack
        if np.any((margin > lip * np.pi / pts) & counted):
            return True
        if not np.any(margin > 0):
            return False
    return False


def _rouche_margin(data, idx, Fc, delta, cz, cr, pts):
    """Per circle ``(min_l m(ζ_l), Lipschitz constant of m in the angle, roots inside)``.

    The roots of ``p_c`` inside the circle are counted by the winding number of
    the samples (-1 when the samples cannot prove it); the count is not taken
    from the computed eigenvalues, which may sit on the wrong side of a circle
    near a root.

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
    lip_c = np.array([_shift_lipschitz(Pc[c], cz[c], cr[c]) for c in range(cz.size)])
    lip = lip_c + np.array([s[c] * sum(d[j] * _shift_lipschitz(Q[:, j], cz[c], cr[c])
                                       for j in range(d.size)) for c in range(cz.size)])
    big = np.abs(cz) + cr
    # rounding of Pc = coef + s Q F_c and of the evaluations, before cancellation
    size = np.sum(np.abs(coef)) + s * np.sum(np.abs(Q) @ (np.abs(Fc[:, 0]) + d))
    slack = 1e3 * EPS * (size + 1.0) * np.maximum(big, 1.0) ** n
    # roots of p_c inside the circle: the winding number, exact from the samples
    # when |p_c| stays above the Lipschitz allowance of a whole arc
    steps = np.angle(np.roll(pc, -1, axis=1) / np.where(pc != 0, pc, 1.0))
    winding = np.rint(np.sum(steps, axis=1) / (2 * np.pi)).astype(int)
    sure = np.min(np.abs(pc), axis=1) - slack > lip_c * 2 * np.pi / pts
    return np.min(f, axis=1) - slack, lip, np.where(sure, winding, -1)


def _shift_lipschitz(coef, z0, r):
    """``Σ_k k |p^{(k)}(z0)| r^k / k!`` for the polynomial `coef` (highest power first)."""
    c = np.asarray(coef, complex)
    total, fact = 0.0, 1.0
    for k in range(1, c.size):
        c = np.polyder(c)
        fact *= k
        total += k * abs(np.polyval(c, z0)) * r ** k / fact
    return total * (1.0 + 1e-12) + 1e-300


def _resolvent_margin(data, A, i, Fc, delta, z, r, pts):
    """``(min_l σ_min(ζ_l I - A) - s_i ‖δ‖_F ‖C̃‖₂ - slack, r)``.

    The slack covers the rounding of ``A = Â - s_i F_c C̃`` before its
    cancellation and of the SVDs: ``8 n eps max(‖Â‖ + s_i ‖F_c‖ ‖C̃‖ + r + |z|, 1)``.
    """
    zeta = z + r * np.exp(2j * np.pi * np.arange(pts) / pts)
    smin = np.linalg.svd(zeta[:, None, None] * np.eye(data.n) - A, compute_uv=False)[:, -1]
    pert = data.s[i] * np.linalg.norm(delta) * data.ct_norm
    size = (np.linalg.norm(data.A, 2) + data.s[i] * np.linalg.norm(Fc, 2) * data.ct_norm
            + r + abs(z))
    slack = 8.0 * data.n * EPS * max(size, 1.0)
    return float(np.min(smin)) - pert - slack, r

