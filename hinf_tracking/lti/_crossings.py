"""The level-set rule: which eigenvalues of a level's problem may lie on the
boundary (private; its one user is :mod:`hinf_tracking.lti.level_set`, whose
module docstring states the rule).

The pencil of a level and the Cayley map of the discrete one, the first-order
errors of eigenvalues and of group means, the pseudospectrum check of a
suspect eigenvalue, and the grouping of the candidates.
"""

import numpy as np
import scipy.linalg as sla

from .._constants import EPS
from ..exceptions import NormComputationError

__all__ = []  # private module

#: eigenvalues this close to the boundary are candidate crossings (discrete:
#: ``| |z| - 1 |``; continuous: ``|Re s|`` relative to ``|s|``; module docstring)
CANDIDATE_GAP = 1e-4
#: c in the rounding level ``c · eps · cond(R)`` of the level-set pencil's entries
ROUNDING_FACTOR = 10.0
#: a suspect eigenvalue (distance to the boundary within this times its error)
#: is a candidate when σ_min of the pencil at its boundary point is within this
#: times the pencil's backward error
PSEUDO_MARGIN = 10.0
#: a resolved candidate farther from the boundary than this times its error
#: (itself an over-estimate: c = 10 and the 1-norm in the backward error) is off it
OFF_MARGIN = 3.0
#: inverse-iteration steps of that σ_min estimate
INVERSE_STEPS = 4
#: most suspect eigenvalues checked (each one complex LU of order 2n)
MAX_SUSPECTS = 64
#: the test is unreliable when a candidate's position error is above this share
#: of the least damping of A (1 - |λ| in discrete time, |Re λ| in continuous
#: time; the width of the sharpest possible peak): a crossing pair hidden in
#: that error is an arc of at most 4e-4 of the peak's width, where the peak
#: rises above the level by about 1e-7 of it
POSITION_SHARE = 1e-4


def reduced_matrices(A, B, C, D, gamma):
    """``(Ā, B R⁻¹ Bᴴ, Cᴴ S C, cond(R))`` at level γ (module docstring)."""
    m = B.shape[1]
    R = gamma ** 2 * np.eye(m) - D.conj().T @ D
    try:
        chol = sla.cho_factor(R)
    except np.linalg.LinAlgError:
        raise NormComputationError(
            f"the level {gamma!r} is not above σ_max(D) = {sla.svdvals(D)[0]!r}: "
            "the level-set test needs γ² I - DᴴD positive definite") from None
    Rinv_Bh = sla.cho_solve(chol, B.conj().T)
    Rinv_DhC = sla.cho_solve(chol, D.conj().T @ C)
    Abar = A + B @ Rinv_DhC
    S = np.eye(D.shape[0]) + D @ sla.cho_solve(chol, D.conj().T)
    cond = float(np.max(np.diag(chol[0])) / np.min(np.diag(chol[0]))) ** 2
    return Abar, B @ Rinv_Bh, C.conj().T @ S @ C, cond


def cayley_point(near):
    """``a`` (``|a| = 1``) of the Cayley map ``s = (z - a)/(z + a)``, which sends
    ``z = -a`` to infinity: the end of [0, π] farther from the angle `near`
    where crossings are expected (π when none is given)."""
    return 1.0 if near is None or abs(near) <= np.pi / 2 else -1.0


def boundary_matrix(A, B, C, D, gamma, near):
    """The level-set problem at γ: the pencil ``K1 - s K2`` whose eigenvalues s
    are on the imaginary axis exactly at the crossings (the Hamiltonian with
    ``K2 = I``, or the Cayley transform of the symplectic pencil when `near`
    is not False), ``W = K2⁻¹ K1``, ``K2⁻¹`` (None for I), the Cayley point a
    and the rounding level ``c eps cond(R)`` of the entries."""
    Abar, G, Q, cond = reduced_matrices(A, B, C, D, gamma)
    n = A.shape[0]
    eye, zero = np.eye(n), np.zeros((n, n))
    AbarH = Abar.conj().T
    level = ROUNDING_FACTOR * EPS * cond
    if near is False:
        H = np.block([[Abar, G], [-Q, -AbarH]])
        return H, H, None, None, None, level
    a = cayley_point(near)
    M = np.block([[Abar, G], [zero, eye]])
    L = np.block([[eye, zero], [Q, AbarH]])
    K1, K2 = M - a * L, M + a * L
    try:
        inv = np.linalg.inv(K2)
    except np.linalg.LinAlgError:          # -a is an eigenvalue of the pencil
        raise NormComputationError("the level-set pencil has an eigenvalue at the "
                                   "Cayley point") from None
    return inv @ K1, K1, K2, inv, a, level


def on_boundary(s, a):
    """Each eigenvalue's distance to the boundary, its frequency, its nearest
    boundary point in the s-plane, ``|dz/ds|`` (rounding errors from s to z),
    and its position in the plane of the boundary (z, or s)."""
    if a is None:
        return np.abs(s.real), s.imag, 1j * s.imag, np.ones(s.size), s
    with np.errstate(all="ignore"):
        z = a * (1.0 + s) / (1.0 - s)
        factor = 2.0 / np.abs(1.0 - s) ** 2
        unit = np.exp(1j * np.angle(z))
        foot = (unit - a) / (unit + a)
    return np.abs(np.abs(z) - 1.0), np.angle(z), foot, factor, z


class Pencil:
    """``K1 - s K2`` with the rounding level of its entries: the backward error
    ``level (‖K1‖ + |s| ‖K2‖)`` of an eigenvalue s (W's eigensolver and the
    solve that formed W are backward stable for the pencil)."""

    def __init__(self, K1, K2, inv, level):
        self.K1, self.K2, self.inv, self.level = K1, K2, inv, level
        self.n1 = float(np.linalg.norm(K1, 1))
        self.n2 = 1.0 if K2 is None else float(np.linalg.norm(K2, 1))

    def error(self, s):
        return self.level * (self.n1 + np.abs(s) * self.n2)

    def left(self, Y):
        """W's left eigenvectors as the pencil's: ``K2⁻ᴴ Y``."""
        return Y if self.inv is None else self.inv.conj().T @ Y

    def reaches(self, foot):
        """Whether the pencil's rounding-level pseudospectrum reaches the boundary
        point `foot`: ``σ_min(K1 - foot K2) <= PSEUDO_MARGIN error(foot)``, σ_min
        from one LU by inverse iteration on ``(XᴴX)⁻¹`` (:data:`INVERSE_STEPS`
        steps).  The iteration can only under-estimate ‖X⁻¹‖, so it
        over-estimates σ_min; the margin covers that (near a defective
        eigenvalue the smallest singular value is far below the next one, where
        the iteration converges fast)."""
        X = self.K1 - foot * (np.eye(self.K1.shape[0]) if self.K2 is None else self.K2)
        try:
            lu = sla.lu_factor(X, check_finite=False)
        except (np.linalg.LinAlgError, ValueError):
            return True
        v = np.random.default_rng(0).standard_normal(X.shape[0]) + 0j
        growth = 0.0
        with np.errstate(all="ignore"):
            for _ in range(INVERSE_STEPS):
                v /= np.linalg.norm(v)
                v = sla.lu_solve(lu, sla.lu_solve(lu, v, check_finite=False), trans=2,
                                 check_finite=False)
                growth = np.sqrt(np.linalg.norm(v))        # ≈ ‖X⁻¹‖ from (XᴴX)⁻¹
        return not np.isfinite(growth) or 1.0 / growth <= PSEUDO_MARGIN * self.error(foot)


def candidates(W, pencil, a):
    """The eigenvalues that may lie on the boundary (level_set_crossings's
    docstring): frequencies, positions, first-order errors, distances to the
    boundary, right, left and pencil-left eigenvectors, and backward errors
    (times |dz/ds|), sorted by frequency."""
    s, left, right = sla.eig(W, left=True, right=True, check_finite=False)
    Yt = pencil.left(left)
    backward = pencil.error(s)
    with np.errstate(all="ignore"):
        cond = np.linalg.norm(Yt, axis=0) / np.abs(np.sum(left.conj() * right, axis=0))
    gap, where, foot, factor, point = on_boundary(s, a)
    moved = cond * backward * factor
    scale = np.ones(s.size) if a is not None else \
        np.abs(s) + np.sqrt(EPS) * pencil.n1
    in_band = np.isfinite(gap) & (gap <= CANDIDATE_GAP * scale)
    suspect = np.flatnonzero(~in_band & np.isfinite(foot) & ~(gap > PSEUDO_MARGIN * moved))
    if suspect.size > MAX_SUSPECTS:
        raise Unreliable(
            f"the level-set test is unreliable: {suspect.size} eigenvalues could have been "
            f"moved onto the boundary by rounding (more than {MAX_SUSPECTS} to check)",
            np.sort(where[in_band]), widen=False)
    keep = in_band.copy()
    for k in suspect:
        conj = np.isrealobj(W) and foot[k].imag < 0
        keep[k] = pencil.reaches(foot[k].conjugate() if conj else foot[k])
    k = np.flatnonzero(keep)
    k = k[np.argsort(where[k])]
    return (where[k], point[k], moved[k], gap[k], right[:, k], left[:, k], Yt[:, k],
            backward[k] * factor[k])


def projector_norm(X, Y, Yt):
    """``‖X (YᴴX)⁻¹ Ỹᴴ‖₂`` for a group of eigenvalues (right X, left Y of W, and
    Ỹ those of the pencil): the condition number of the group's mean under a
    perturbation of the pencil (Kato; Stewart & Sun, ch. V)."""
    _, rx = np.linalg.qr(X)
    _, ry = np.linalg.qr(Yt)
    try:
        core = rx @ np.linalg.solve(Y.conj().T @ X, ry.conj().T)
    except np.linalg.LinAlgError:
        return float("inf")
    return float(np.linalg.norm(core, 2))


def grouped(cand, limit):
    """The frequencies of the candidates that may be crossings.

    Candidates whose first-order error discs overlap (distance at most twice
    the sum of their errors, in the plane of the boundary) are not resolved
    from each other and form a group (the pair z, 1/z̄ that the crossings of a
    peak become when γ is just above it, or crossings closer than rounding
    resolves).  A group's error is the larger of the first-order error of its
    mean and half its spread: its members are kept, but they locate the
    crossings no better than that.  A resolved candidate farther from the
    boundary than :data:`OFF_MARGIN` times its error is off it and dropped.
    Unreliable (with the kept frequencies as guesses) when a kept candidate or
    group is placed worse than `limit`.
    """
    w, point, moved, gap, X, Y, Yt, backward = cand
    if w.size == 0:
        return w
    apart = np.abs(np.diff(point)) > 2.0 * (moved[1:] + moved[:-1])
    kept, worst = [], None
    for g in np.split(np.arange(w.size), np.flatnonzero(apart) + 1):
        if g.size == 1:
            if gap[g[0]] > OFF_MARGIN * moved[g[0]]:
                continue                                # resolved, and off the boundary
            err = moved[g[0]]
        else:
            mean_err = projector_norm(X[:, g], Y[:, g], Yt[:, g]) * float(np.max(backward[g]))
            err = max(mean_err, float(np.ptp(w[g])) / 2)
        kept.extend(w[g].tolist())
        if not err <= limit and (worst is None or err > worst[1]):
            worst = (float(np.mean(w[g])), err)
    if worst is not None:
        raise Unreliable("the level-set test is unreliable: a candidate crossing near "
                         f"{worst[0]:.6g} is placed to {worst[1]:.3g}, above the "
                         f"{limit:.3g} allowed", np.unique(kept))
    return np.unique(kept)


class Unreliable(NormComputationError):
    """An unreliable level-set test, with its best guesses of the crossings
    (σ_max there is still a valid lower end), and whether a wider level can
    help (not when the eigenvalues are ill-conditioned whatever the level)."""

    def __init__(self, message, guesses, widen=True):
        super().__init__(message)
        self.guesses = np.asarray(guesses, float)
        self.widen = widen
