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
#: c in the error ``c · eps · cond(R) [cond(K2)] ‖W‖`` of the level-set matrix W
ROUNDING_FACTOR = 10.0
#: above this cond(M + aL) for both a = ±1, the Cayley point a = i is tried (a
#: peak at θ = 0 and a pole near θ = π: no real a is far from both), and taken
#: when its cond(M + aL) is COMPLEX_GAIN times smaller
CAYLEY_COND = 1e3
COMPLEX_GAIN = 100.0
#: a suspect eigenvalue (distance to the boundary within OFF_MARGIN times its
#: error) is a candidate when σ_min(W - s I) at its boundary point s is within
#: this times the error of W
PSEUDO_MARGIN = 10.0
#: a resolved eigenvalue farther from the boundary than this times its error
#: (itself an over-estimate: c = 10 and 1-norms) is off it
OFF_MARGIN = 3.0
#: inverse-iteration steps of that σ_min estimate
INVERSE_STEPS = 4
#: most suspect eigenvalues checked (each one complex LU of order 2n)
MAX_SUSPECTS = 64
#: the test is unreliable when a candidate's position error is above this share
#: of the least damping of A (1 - |λ| in discrete time, |Re λ| in continuous
#: time; the width of the sharpest possible peak): a crossing pair hidden in
#: that error is an arc of at most 1.2e-3 of the peak's width, where the peak
#: rises above the level by about 2e-7 of it
POSITION_SHARE = 3e-4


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


def boundary_matrix(A, B, C, D, gamma, discrete):
    """The level-set matrix at γ: W, whose eigenvalues s are on the imaginary
    axis exactly at the crossings, the error ε_W with which W is formed and its
    eigenvalues computed, and the Cayley point a (None in continuous time).

    Continuous time: the Hamiltonian, formed to ``c eps cond(R) ‖H‖``.
    Discrete time: ``W = (M + aL)⁻¹ (M - aL)`` for the a in {1, -1} with the
    better conditioned ``K2 = M + aL`` (an eigenvalue of the pencil near -a
    makes it ill-conditioned), or ``a = i`` (a complex W) when both have
    cond(K2) above :data:`CAYLEY_COND` and it does :data:`COMPLEX_GAIN` times
    better; W is formed to ``c eps cond(R) (cond(K2) ‖W‖ + ‖K2⁻¹‖ (‖M‖ + ‖L‖))``
    (the inverse is not backward stable for the pencil, so the error is W's
    own; the second term is the rounding of ``K1 = M - aL``, which dominates
    when ‖W‖ is small).
    """
    Abar, G, Q, cond = reduced_matrices(A, B, C, D, gamma)
    n = A.shape[0]
    eye, zero = np.eye(n), np.zeros((n, n))
    AbarH = Abar.conj().T
    level = ROUNDING_FACTOR * EPS * cond
    if not discrete:
        W = np.block([[Abar, G], [-Q, -AbarH]])
        return W, level * float(np.linalg.norm(W, 1)), None
    M = np.block([[Abar, G], [zero, eye]])
    L = np.block([[eye, zero], [Q, AbarH]])
    best = None
    for a in (1.0, -1.0, 1j):
        if a == 1j and best is not None and best[0] <= CAYLEY_COND:
            break                              # a real W is good enough
        K2 = M + a * L
        try:
            inv = np.linalg.inv(K2)
        except np.linalg.LinAlgError:          # -a is an eigenvalue of the pencil
            continue
        kappa = float(np.linalg.norm(K2, 1) * np.linalg.norm(inv, 1))
        # a complex W costs about 3x the real one: taken only when much better
        better = best is None or kappa * (COMPLEX_GAIN if a == 1j else 1.0) < best[0]
        if np.isfinite(kappa) and better:
            best = (kappa, a, inv)
    if best is None:
        raise NormComputationError("the level-set pencil has eigenvalues at z = ±1 and -i")
    kappa, a, inv = best
    W = inv @ (M - a * L)
    # the inverse's error, and K1 = M - aL's own rounding carried through it
    formed = kappa * float(np.linalg.norm(W, 1)) + float(np.linalg.norm(inv, 1)) * (
        float(np.linalg.norm(M, 1)) + float(np.linalg.norm(L, 1)))
    return W, level * formed, a


def on_boundary(s, a):
    """Each eigenvalue's distance to the boundary, its frequency, its nearest
    boundary point in the s-plane, ``|dz/ds|`` (rounding errors from s to z),
    and its position in the plane of the boundary (z, or s).

    In discrete time the distance is ``| |z| - 1 | = 4 |Re s| / (|1 - s|² (|z| + 1))``,
    which has no cancellation: ``abs(abs(z) - 1)`` cannot resolve a distance
    below one ulp, and a review found true crossings of an oversampled system
    (every pole near z = 1, so every s near 0 and ‖W‖ tiny) dropped as off the
    circle by 1e-16."""
    if a is None:
        return np.abs(s.real), s.imag, 1j * s.imag, np.ones(s.size), s
    with np.errstate(all="ignore"):
        z = a * (1.0 + s) / (1.0 - s)
        factor = 2.0 / np.abs(1.0 - s) ** 2
        gap = 2.0 * factor * np.abs(s.real) / (np.abs(z) + 1.0)
    return gap, np.angle(z), 1j * s.imag, factor, z


def reaches_boundary(W, foot, error):
    """Whether the ε_W-pseudospectrum of W reaches the boundary point `foot`:
    ``σ_min(W - foot I) <= PSEUDO_MARGIN ε_W``, σ_min from one LU by inverse
    iteration on ``(XᴴX)⁻¹`` (:data:`INVERSE_STEPS` steps).  The iteration can
    only under-estimate ‖X⁻¹‖, so it over-estimates σ_min; the margin covers
    that (near a defective eigenvalue the smallest singular value is far below
    the next one, where the iteration converges fast)."""
    X = W - foot * np.eye(W.shape[0])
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
    return not np.isfinite(growth) or 1.0 / growth <= PSEUDO_MARGIN * error


def candidates(W, error, a):
    """The eigenvalues that may lie on the boundary (level_set_crossings's
    docstring): frequencies, positions, first-order errors ``κ_k ε_W`` (times
    |dz/ds|), distances to the boundary, right and left eigenvectors and
    |dz/ds|, sorted by frequency."""
    s, left, right = sla.eig(W, left=True, right=True, check_finite=False)
    with np.errstate(all="ignore"):
        kappa = 1.0 / np.abs(np.sum(left.conj() * right, axis=0))     # unit vectors
    gap, where, foot, factor, point = on_boundary(s, a)
    moved = kappa * error * factor
    scale = np.ones(s.size) if a is not None else \
        np.abs(s) + np.sqrt(EPS) * float(np.linalg.norm(W, 1))
    in_band = np.isfinite(gap) & (gap <= CANDIDATE_GAP * scale)
    suspect = np.flatnonzero(~in_band & np.isfinite(foot) & ~(gap > OFF_MARGIN * moved))
    if suspect.size > MAX_SUSPECTS:
        raise Unreliable(
            f"the level-set test is unreliable: {suspect.size} eigenvalues could have been "
            f"moved onto the boundary by rounding (more than {MAX_SUSPECTS} to check)",
            np.sort(where[in_band]), widen=False)
    keep = in_band.copy()
    for k in suspect:
        keep[k] = reaches_boundary(W, foot[k], error)
    k = np.flatnonzero(keep & np.isfinite(where))     # z = ∞ (s = 1) has no angle
    k = k[np.argsort(where[k])]
    return where[k], point[k], moved[k], gap[k], right[:, k], left[:, k], factor[k]


def projector_norm(X, Y):
    """``‖X (YᴴX)⁻¹ Yᴴ‖₂`` for a group of eigenvalues (unit right X and left Y):
    the condition number of the group's mean (Kato; Stewart & Sun, ch. V)."""
    _, rx = np.linalg.qr(X)
    _, ry = np.linalg.qr(Y)
    try:
        core = rx @ np.linalg.solve(Y.conj().T @ X, ry.conj().T)
    except np.linalg.LinAlgError:
        return float("inf")
    return float(np.linalg.norm(core, 2))


def grouped(cand, error, limit):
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
    w, point, moved, gap, X, Y, factor = cand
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
            mean_err = projector_norm(X[:, g], Y[:, g]) * error * float(np.max(factor[g]))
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
