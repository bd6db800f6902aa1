"""The local LMI of the disk certificate, checked in numpy and solved by SDP.

The argument (a local dissipation inequality with multipliers T and S, a
Θ-weighted disk and half-plane holding D̆'s spectrum) is in
:mod:`hinf_tracking.directed.disk`; this module holds the certificate:
:func:`certify_disk` re-checks given matrices in numpy and returns the smallest
γ they prove, :func:`disk_certificate` finds them for a gain by SDP, and
:func:`local_q`, :func:`local_variables`, :func:`solve_local` are the PICOS pieces
the design (:mod:`hinf_tracking.directed.design`) shares.
"""

from dataclasses import dataclass

import numpy as np

from .._validation import as_positive_float
from ..core.problem import as_gain, as_problem
from ..exceptions import CertificateError, DimensionError
from .disk import SpectralDisk, candidate_disks, spectral_disk, uses_half_plane

__all__ = ["DiskCertificate", "certify_disk", "disk_certificate", "local_q",
           "local_variables", "solve_local", "SDP_TIME_LIMIT", "SDP_OPTIONS", "P_MAX_LADDER",
           "G_MAX"]

_CHECK = 1e-9                      # relative margin of the numpy re-check
#: seconds and PICOS options of each small disk SDP (cvxopt can stall on these)
SDP_TIME_LIMIT = 10.0
SDP_OPTIONS = (("max_iterations", 200),)
#: the bounds on ‖P‖ tried in turn (times p_max) when cvxopt fails on a disk SDP,
#: and the bound on γ² that keeps the SDP bounded
P_MAX_LADDER = (1.0, 1e-2, 1e-4)
G_MAX = 1e10


@dataclass(frozen=True)
class DiskCertificate:
    """A network H∞ bound ``gamma`` for a gain F, proven by a disk and a local LMI.

    Attributes
    ----------
    gamma : float
        ``gamma_local * sqrt(disk.cond)``, a proven bound on ``‖T_ωe‖∞``.
    gamma_local : float
    disk : SpectralDisk
    P, T : ndarray
        The local LMI's Lyapunov matrix and multiplier.
    F : ndarray
    margin : float
        Largest eigenvalue of the local LMI at ``gamma_local``, over ``max(1, ‖P‖)``
        (negative: certified).
    S : ndarray
        The half-plane multiplier (zero when the disk's half-plane is not used).
    """

    gamma: float
    gamma_local: float
    disk: SpectralDisk
    P: np.ndarray
    T: np.ndarray
    F: np.ndarray
    margin: float
    S: np.ndarray = None


def _local_blocks(problem, F, disk, P, T, S):
    """``L11, L12, L22`` of the local LMI ``[A_c F B̂]ᵀP[...] - Q``, where the
    (ρ, δ) block of Q is ``[[P - CᵀC - C̃ᵀ(r²T + 2(h - c)S)C̃, C̃ᵀS], [SC̃, T]]``."""
    Ac = problem.leader_A - (1.0 - disk.center) * F @ problem.C_tilde
    G = np.hstack([Ac, F])
    n, my = problem.order, problem.m_y
    Ct = problem.C_tilde
    h = disk.half_plane if uses_half_plane(disk) else 0.0
    Q = np.zeros((n + my, n + my))
    Q[:n, :n] = P - problem.C.T @ problem.C - Ct.T @ (
        disk.radius**2 * T + 2.0 * (h - disk.center) * S) @ Ct
    Q[:n, n:] = Ct.T @ S
    Q[n:, :n] = S @ Ct
    Q[n:, n:] = T
    L11 = G.T @ P @ G - Q
    L12 = G.T @ P @ problem.B_hat_w
    L22 = problem.B_hat_w.T @ P @ problem.B_hat_w
    return 0.5 * (L11 + L11.T), L12, 0.5 * (L22 + L22.T)


def _check_disk(problem, disk):
    """Refuse a disk that the problem does not prove: its radius, θ_max/θ_min and
    half-plane are recomputed from D̆ and the disk's own Θ and centre (a review
    found a disk with its radius shrunk 5x accepted as a certificate)."""
    if not isinstance(disk, SpectralDisk):
        raise CertificateError(f"disk must be a SpectralDisk, got {type(disk).__name__}",
                               status="certificate failed")
    if not np.isfinite(disk.center):
        raise CertificateError(f"the disk's centre must be finite, got {disk.center!r}",
                               status="certificate failed")
    proven = spectral_disk(problem, theta=disk.theta, center=disk.center, label=disk.label)
    tight = 1.0 + 1e-12
    claims = [("radius", disk.radius, proven.radius), ("cond", disk.cond, proven.cond)]
    if uses_half_plane(disk):
        claims.append(("half-plane", disk.half_plane, proven.half_plane))
    for name, given, bound in claims:
        if not (np.isfinite(given) and given * tight >= bound):
            raise CertificateError(
                f"the disk's {name} {given!r} is not proven for this problem: D̆ and the "
                f"disk's Θ give {bound!r}", status="certificate failed")


def _symmetric(M, name, n):
    """The symmetric part of the n × n matrix `M` (DimensionError for another shape)."""
    M = np.asarray(M, dtype=float)
    if M.shape != (n, n):
        raise DimensionError(f"the disk certificate's {name} must be {n} x {n}, got shape "
                             f"{M.shape}")
    return 0.5 * (M + M.T)


def certify_disk(problem, F, disk, P, T, S=None):
    """Re-check a disk certificate in numpy and return its smallest proven γ.

    The local LMI is ``[[L11, L12], [L12ᵀ, L22 - γ² I]] ≺ 0``; with
    ``L11 ≺ 0`` it holds exactly for ``γ² > λ_max(L22 - L12ᵀ L11⁻¹ L12)``.
    The γ returned is padded until the whole matrix passes the margin.

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like
    disk : SpectralDisk
    P, T : array_like
        Symmetric, positive definite.
    S : array_like, optional
        The half-plane multiplier, positive semidefinite (None or with a disk
        whose half-plane is not used: zero).

    Returns
    -------
    DiskCertificate

    Raises
    ------
    CertificateError
        P or T is not positive definite, the disk is not proven for the
        problem (or its centre is not finite), or the (ρ, δ) block is not
        negative definite with margin.
    DimensionError
        P, T or S of the wrong shape.
    """
    problem = as_problem(problem)
    F = as_gain(F, problem)
    _check_disk(problem, disk)
    P = _symmetric(P, "P", problem.order)
    T = _symmetric(T, "T", problem.m_y)
    S = np.zeros_like(T) if (S is None or not uses_half_plane(disk)) else \
        _symmetric(S, "S", problem.m_y)
    if not (np.all(np.isfinite(P)) and np.all(np.isfinite(T)) and np.all(np.isfinite(S))):
        raise CertificateError("the disk certificate's P, T and S must be finite",
                               status="certificate failed")
    scale = max(1.0, float(np.linalg.norm(P, 2)))
    if np.linalg.eigvalsh(P)[0] <= 0 or np.linalg.eigvalsh(T)[0] <= 0 or \
            np.linalg.eigvalsh(S)[0] < 0:
        raise CertificateError("the disk certificate's P and T must be positive definite "
                               "and S positive semidefinite", status="certificate failed")
    L11, L12, L22 = _local_blocks(problem, F, disk, P, T, S)
    top = float(np.linalg.eigvalsh(L11)[-1])
    if top >= -_CHECK * scale:
        raise CertificateError(
            f"the disk certificate's (rho, delta) block is not negative definite: max eig "
            f"{top:.3g}, required below {-_CHECK * scale:.3g}", status="certificate failed")
    schur = L22 - L12.T @ np.linalg.solve(L11, L12)
    g = max(float(np.linalg.eigvalsh(0.5 * (schur + schur.T))[-1]), 0.0) + _CHECK * scale
    mw = problem.m_w
    for _ in range(60):
        full = np.block([[L11, L12], [L12.T, L22 - g * np.eye(mw)]])
        worst = float(np.linalg.eigvalsh(full)[-1])
        if worst < -_CHECK * scale:
            break
        g = g * 1.01 + _CHECK * scale
    else:
        raise CertificateError("the disk certificate fails its margin at every gamma tried",
                               status="certificate failed")
    gl = float(np.sqrt(g))
    return DiskCertificate(gl * float(np.sqrt(disk.cond)), gl, disk, P, T, F,
                           worst / scale, S)


def local_q(problem, disk, P, T, S, g):
    """The PICOS matrix Q of the local LMI (see :func:`certify_disk`), its (ω, ω)
    block ``g I``; `S` None when the half-plane is not used."""
    import picos as pc

    n, my, mw = problem.order, problem.m_y, problem.m_w
    K = pc.Constant
    Ct = K(problem.C_tilde)
    mult = disk.radius**2 * T
    if S is not None:
        mult = mult + 2.0 * (disk.half_plane - disk.center) * S
    q11 = P - K(problem.C.T @ problem.C) - Ct.T * mult * Ct
    q12 = Ct.T * S if S is not None else K(np.zeros((n, my)))
    return pc.block([[q11, q12, K(np.zeros((n, mw)))],
                     [q12.T, T, K(np.zeros((my, mw)))],
                     [K(np.zeros((mw, n))), K(np.zeros((mw, my))), g * K(np.eye(mw))]])


def local_variables(problem, disk):
    """The PICOS variables (T, S, g) of the local LMI and their constraints."""
    import picos as pc

    my = problem.m_y
    T = pc.SymmetricVariable("T", my)
    S = pc.SymmetricVariable("S", my) if uses_half_plane(disk) else None
    g = pc.RealVariable("g")
    return T, S, g


def solve_local(pp, P, T, S, g, p_max, solver):
    """Add the bounds, minimise g, solve (time-limited); True when a point came back."""
    from ..synthesis.solvers import deadline, margin, solve

    n, my = P.shape[0], T.shape[0]
    pp.add_constraint(P << p_max * np.eye(n))
    pp.add_constraint(T >> margin(p_max) * np.eye(my))
    if S is not None:
        pp.add_constraint(S >> 0)
    pp.add_constraint(g <= G_MAX)          # a bounded problem: cvxopt stalls less
    pp.set_objective("min", g)
    with deadline(SDP_TIME_LIMIT):
        rec = solve(pp, solver, dict(SDP_OPTIONS))
    return bool(rec.ok and P.value is not None)


def _analysis_sdp(problem, F, disk, p_max, solver):
    """(P, T, S) minimising γ² of the local LMI for a fixed F, or None."""
    import picos as pc

    from ..synthesis.solvers import margin, value

    n, my, mw = problem.order, problem.m_y, problem.m_w
    Ac = problem.leader_A - (1.0 - disk.center) * F @ problem.C_tilde
    pp = pc.Problem()
    P = pc.SymmetricVariable("P", n)
    T, S, g = local_variables(problem, disk)
    PG = pc.block([[P * pc.Constant(Ac), P * pc.Constant(F), P * pc.Constant(problem.B_hat_w)]])
    Q = local_q(problem, disk, P, T, S, g)
    pp.add_constraint(pc.block([[P, PG], [PG.T, Q]]) >> margin(p_max) * np.eye(2 * n + my + mw))
    if not solve_local(pp, P, T, S, g, p_max, solver):
        return None
    return value(P), value(T), None if S is None else value(S)


def disk_certificate(problem, F, *, disks=None, p_max=1e6, solver="cvxopt"):
    """The best proven network H∞ bound of a given gain from the candidate disks.

    Valid for any follower graph with a spanning tree rooted at the leader,
    directed or not (module docstring for the proof).

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like, shape (n*m0, m_y)
    disks : list of SpectralDisk, optional
        Default :func:`candidate_disks`.
    p_max : float, optional
        Bound on ‖P‖₂ in the SDP.
    solver : str, optional
        A PICOS SDP solver.

    Returns
    -------
    DiskCertificate or None
        None when no disk gives a certificate (the gain may still be good: the
        argument is only sufficient).

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.directed import platoon_adjacency
    >>> prob = ht.paper_example().replace(adjacency=platoon_adjacency(4),
    ...                                   require_undirected=False)
    >>> cert = ht.disk_certificate(prob, ht.PAPER_PRINTED["F"])
    >>> bool(cert.gamma >= ht.directed_network_norm(prob, ht.PAPER_PRINTED["F"]).upper)
    True
    """
    from ..synthesis.solvers import check_solver

    problem = as_problem(problem)
    F = as_gain(F, problem)
    p_max = as_positive_float(p_max, "p_max")
    check_solver(solver, {})
    best = None
    for disk in (candidate_disks(problem) if disks is None else disks):
        sol = next((x for x in (_analysis_sdp(problem, F, disk, p_max * k, solver)
                                for k in P_MAX_LADDER) if x is not None), None)
        if sol is None:
            continue
        try:
            cert = certify_disk(problem, F, disk, *sol)
        except CertificateError:
            continue
        if best is None or cert.gamma < best.gamma:
            best = cert
    return best
