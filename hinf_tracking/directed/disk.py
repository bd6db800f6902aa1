"""A certified H∞ bound for directed follower graphs: Θ-weighted disks.

Theorem 1 needs a symmetric D̆.  On a directed graph the network norm does not
decouple, but a *dissipativity* argument still splits the proof into one small
LMI and one property of the graph (Zhang, Lewis & Das 2011 and Hengster-Movric,
You, Lewis & Xie 2013 use the same disk idea for stability; here it carries an
H∞ bound).

The argument
------------
Write every follower's error dynamics (13) as the same subsystem driven by its
neighbours: with ``y_i = C̃ρ_i``, a real centre ``c`` and
``δ_i = Σ_j (D̆ - cI)_ij y_j``::

    ρ_i(k+1) = A_c ρ_i + F δ_i + B̂ω ω_i,   A_c = Â - (1 - c) F C̃,   e_i = C ρ_i.

1. *Local LMI.*  If ``P ≻ 0`` and ``T ≻ 0`` (m_y x m_y) satisfy, for all
   (ρ, δ, ω), with ``V = ρᵀPρ``::

       V(ρ⁺) - V(ρ) + |e|² - γ²|ω|² + r² yᵀT y - δᵀT δ < 0,

   then every follower dissipates with the supply ``γ²|ω|² - |e|² +
   (δᵀTδ - r² yᵀTy)``.
2. *Graph condition (the disk).*  If the positive diagonal Θ satisfies
   ``(D̆ - cI)ᵀ Θ (D̆ - cI) ⪯ r² Θ``, i.e. ``‖Θ^½ (D̆ - cI) Θ^-½‖₂ <= r``,
   then ``Σ_i θ_i (δ_iᵀTδ_i - r² y_iᵀTy_i) <= 0`` for every y (a Kronecker
   product of two positive semidefinite matrices).  Every eigenvalue of D̆ lies
   in the disk ``|λ - c| <= r``.
3. Summing θ_i times (1): ``Σ θ_i V_i`` is a strict Lyapunov function of the
   network (so it is stable) and ``Σ θ_i |e_i|² <= γ² Σ θ_i |ω_i|²`` summed over
   time, so ``‖T_ωe‖∞ <= γ √(θ_max / θ_min)``.
4. *A half-plane too.*  If also ``ΘD̆ + D̆ᵀΘ ⪯ 2hΘ`` with h < 1 (every λ_i then
   has Re λ <= h), then ``Σ_i θ_i (2 y_iᵀS v_i - 2h y_iᵀS y_i) <= 0`` for every
   ``S ⪰ 0``, ``v_i = δ_i + c y_i``, and (1) may add the supply
   ``2yᵀSδ - 2(h - c) yᵀSy``: the subsystem need only tolerate the disk cut by
   the half-plane, which is what lets a directed ring be certified (its disk
   alone touches λ = 1).  For a pinned digraph with a spanning tree the
   M-matrix scaling ``Θ = diag(p/q)``, ``Hq = 1``, ``Hᵀp = 1``, ``H = κ(I - D̆)``,
   gives ``ΘH + HᵀΘ ≻ 0``, i.e. h < 1 (:func:`mmatrix_theta`).

With Θ = I the bound does not grow with N: on a platoon with equal weights the
disk is exact (``c`` the diagonal of D̆, ``r`` the link weight over κ) and (1)
with ω = 0 says that the link transfer ``r C̃ (zI - A_c)⁻¹ F`` from the
predecessor's sensed error to one's own has H∞ norm below 1 (m_y = 1;
T-weighted otherwise): string stability.

Θ is chosen among a family ``Θ_α = diag((y/x)^α)``, ``0 <= α <= 1``, where x and
y are the right and left Perron vectors of the non-negative D̆ (regularised when
the graph is not strongly connected): α = 1 gives ``r`` down to the Perron root
minus ``c`` (the optimal diagonal scaling of a non-negative matrix), α = 0 gives
Θ = I.  ``r`` is a proven upper bound: the 2-norm of the dense scaled matrix
(backward-stable SVD, padded) up to :data:`DENSE_NORM_MAX` followers, the
Collatz–Wielandt bound ``ρ(|M|ᵀ|M|) <= max_i (|M|ᵀ|M| x)_i / x_i`` beyond.

Conventions are those of :mod:`hinf_tracking.core.topology` (node 0 is the
leader, ``adjacency[i, j] > 0`` means i receives from j).
"""

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .._validation import as_positive_float
from ..core.problem import as_gain, as_problem
from ..exceptions import CertificateError, ParameterError

__all__ = ["SpectralDisk", "DiskCertificate", "spectral_disk", "candidate_disks",
           "disk_certificate", "certify_disk", "perron_theta", "depth_theta",
           "mmatrix_theta", "uses_half_plane", "local_q", "local_variables", "solve_local",
           "DENSE_NORM_MAX", "PERRON_ALPHAS", "DEPTH_QS", "MAX_COND", "P_MAX_LADDER", "G_MAX"]

#: largest number of followers for which the disk radius is a dense 2-norm
DENSE_NORM_MAX = 1500
_PAD = 1e-12                       # relative padding of the computed 2-norm
_CHECK = 1e-9                      # relative margin of the numpy re-check
PERRON_REG = 1e-3                  # regularisation of the Perron vectors
#: seconds and PICOS options of each small disk SDP (cvxopt can stall on these)
SDP_TIME_LIMIT = 10.0
SDP_OPTIONS = (("max_iterations", 200),)
#: the bounds on ‖P‖ tried in turn (times p_max) when cvxopt fails on a disk SDP,
#: and the bound on γ² that keeps the SDP bounded
P_MAX_LADDER = (1.0, 1e-2, 1e-4)
G_MAX = 1e10


@dataclass(frozen=True)
class SpectralDisk:
    """A Θ-weighted disk ``‖Θ^½ (D̆ - cI) Θ^-½‖₂ <= radius`` (proven).

    Attributes
    ----------
    center, radius : float
    theta : ndarray
        The positive diagonal of Θ (normalised so that its smallest entry is 1).
    cond : float
        ``θ_max / θ_min``: the certified network bound is γ √cond.
    label : str
        How Θ was chosen ("identity", "perron^α", "depth q=...").
    how : str
        How the radius was bounded ("dense 2-norm" or "Collatz-Wielandt").
    half_plane : float
        A proven h with ``ΘD̆ + D̆ᵀΘ ⪯ 2hΘ`` (every λ_i has Re λ <= h); the local
        LMI uses it when h < 1 (inf: not used).
    """

    center: float
    radius: float
    theta: np.ndarray
    cond: float
    label: str
    how: str
    half_plane: float = float("inf")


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


def _dense(D):
    return D.toarray() if sp.issparse(D) else np.asarray(D, dtype=float)


def _perron(D, transpose=False, iters=2000):
    """Positive Perron vector of the non-negative ``D̆ + (PERRON_REG/n) J`` (power
    iteration; the regularisation makes it positive on any graph)."""
    n = D.shape[0]
    M = D.T if transpose else D
    x = np.full(n, 1.0 / n)
    for _ in range(iters):
        z = np.asarray(M @ x).ravel() + PERRON_REG * x.sum() / n
        z /= z.sum()
        if np.max(np.abs(z - x)) <= 1e-13 * np.max(z):
            return z
        x = z
    return x


def _norm_bound(M):
    """A proven upper bound on ‖M‖₂ and how it was obtained."""
    n = M.shape[0]
    if n <= DENSE_NORM_MAX:
        dense = _dense(M)
        return float(np.linalg.norm(dense, 2)) * (1 + _PAD) + 1e-300, "dense 2-norm"
    A = abs(sp.csr_matrix(M))
    x = np.ones(n)
    for _ in range(60):            # any positive x gives a valid bound; iterate to tighten
        z = A.T @ (A @ x)
        x = np.maximum(z / np.max(z), 1e-12)
    z = A.T @ (A @ x)
    return float(np.sqrt(np.max(z / x))) * (1 + _PAD), "Collatz-Wielandt"


def _sym_max_bound(M):
    """A proven upper bound on λ_max((M + Mᵀ)/2): padded eigvalsh, or Gershgorin."""
    n = M.shape[0]
    if n <= DENSE_NORM_MAX:
        dense = _dense(M)
        top = float(np.linalg.eigvalsh(0.5 * (dense + dense.T))[-1])
        scale = float(np.max(np.abs(dense))) if dense.size else 0.0
        return top + _PAD * max(scale, 1e-300) * n
    Ms = 0.5 * (sp.csr_matrix(M) + sp.csr_matrix(M).T)
    diag = Ms.diagonal()
    off = np.asarray(abs(Ms).sum(axis=1)).ravel() - np.abs(diag)
    return float(np.max(diag + off)) * (1 + _PAD)


def mmatrix_theta(problem):
    """``Θ = diag(p / q)``, ``H q = 1``, ``Hᵀ p = 1``, ``H = κ(I - D̆)``: for a
    non-singular M-matrix H (a spanning tree rooted at the leader) it makes
    ``ΘH + HᵀΘ ≻ 0``, i.e. a half-plane ``Re λ < 1`` in the Θ-weighted sense."""
    import scipy.sparse.linalg as spla

    n = problem.n_followers
    H = sp.csc_matrix(sp.identity(n) - sp.csr_matrix(problem.D_breve)) * problem.kappa
    lu = spla.splu(H)
    q = lu.solve(np.ones(n))
    p = lu.solve(np.ones(n), trans="T")
    return p / q


def perron_theta(problem, alpha):
    """``Θ = diag((y/x)^α)`` from the Perron vectors of D̆ (module docstring)."""
    alpha = float(alpha)
    if not 0.0 <= alpha <= 1.0:
        raise ParameterError(f"alpha must be in [0, 1], got {alpha!r}")
    D = problem.D_breve
    theta = (_perron(D, transpose=True) / _perron(D)) ** alpha
    return theta / np.min(theta)


def depth_theta(problem, q):
    """``θ_i = q^depth_i``, depth the number of hops from the leader (0 < q <= 1).

    On a predecessor-following platoon it scales every link by √q exactly.
    """
    q = float(q)
    if not 0.0 < q <= 1.0:
        raise ParameterError(f"q must be in (0, 1], got {q!r}")
    import scipy.sparse.csgraph as csgraph

    adj = sp.csr_matrix(problem.adjacency)
    depth = csgraph.shortest_path(adj.T, indices=0, unweighted=True)[1:]
    return q ** (depth - np.min(depth))


def spectral_disk(problem, theta=None, center=None, label="identity"):
    """A proven Θ-weighted disk holding the spectrum of D̆.

    Parameters
    ----------
    problem : TrackingProblem
        Any follower graph (directed or not).
    theta : array_like, optional
        The positive diagonal of Θ (default: Θ = I); see :func:`perron_theta`
        and :func:`depth_theta`.
    center : float, optional
        The disk's centre (default: the smallest diagonal entry of D̆, which
        keeps ``D̆ - cI`` non-negative).
    label : str, optional
        How Θ was chosen (reported).

    Returns
    -------
    SpectralDisk

    Raises
    ------
    ParameterError
        A `theta` that is not positive or of the wrong length.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.directed import platoon_adjacency
    >>> prob = ht.paper_example().replace(adjacency=platoon_adjacency(5),
    ...                                   require_undirected=False)
    >>> disk = ht.spectral_disk(prob)      # touches λ = 1: no certificate is possible
    >>> round(disk.center, 4), round(disk.radius, 4), disk.cond
    (0.1667, 0.8333, 1.0)
    """
    problem = as_problem(problem)
    D = problem.D_breve
    diag = np.asarray(D.diagonal()).ravel()
    c = float(np.min(diag)) if center is None else float(center)
    theta = np.ones(diag.size) if theta is None else np.asarray(theta, dtype=float).ravel()
    if theta.shape != diag.shape or not np.all(np.isfinite(theta)) or np.any(theta <= 0):
        raise ParameterError(f"theta must be {diag.size} positive finite numbers, got "
                             f"shape {theta.shape}")
    theta = theta / np.min(theta)
    s = np.sqrt(theta)
    shift = D - c * (sp.identity(diag.size, format="csr") if sp.issparse(D)
                     else np.eye(diag.size))
    if sp.issparse(shift):
        M = sp.diags(s) @ shift @ sp.diags(1.0 / s)
    else:
        M = (s[:, None] * shift) / s[None, :]
    r, how = _norm_bound(M)
    return SpectralDisk(c, r, theta, float(np.max(theta)), str(label), how,
                        c + _sym_max_bound(M))


#: largest θ_max / θ_min of a candidate disk
MAX_COND = 1e150
#: Perron exponents and depth ratios of the default candidate disks
PERRON_ALPHAS = (0.5, 1.0)
DEPTH_QS = (0.99, 0.9, 0.6)


def candidate_disks(problem, perron_alphas=PERRON_ALPHAS, depth_qs=DEPTH_QS):
    """The disks a design or a certificate tries: Θ = I, Perron and depth scalings.

    A scaling whose ``θ_max / θ_min`` would exceed :data:`MAX_COND` (a long
    platoon with a small q) is skipped: its bound would be useless, and its
    weights would underflow.  Disks that reach λ = 1 (where the mode is Â
    itself) are dropped: no local LMI can hold there when Â is not Schur.
    """
    disks = [spectral_disk(problem)]
    theta = mmatrix_theta(problem)
    if np.all(np.isfinite(theta)) and np.all(theta > 0) and \
            np.max(theta) / np.min(theta) <= MAX_COND:
        disks.append(spectral_disk(problem, theta, label="M-matrix"))
    for a in perron_alphas:
        theta = perron_theta(problem, a)
        if np.all(np.isfinite(theta)) and np.max(theta) <= MAX_COND:
            disks.append(spectral_disk(problem, theta, label=f"perron^{a:g}"))
    import scipy.sparse.csgraph as csgraph

    depth = csgraph.shortest_path(sp.csr_matrix(problem.adjacency).T, indices=0,
                                  unweighted=True)[1:]
    span = float(np.max(depth) - np.min(depth))
    for q in depth_qs:
        if span * np.log(1.0 / q) <= np.log(MAX_COND):
            disks.append(spectral_disk(problem, depth_theta(problem, q),
                                       label=f"depth q={q:g}"))
    return [d for d in disks if d.center + d.radius < 1.0]


def uses_half_plane(disk):
    """Whether the local LMI carries the half-plane term (h < 1)."""
    return bool(np.isfinite(disk.half_plane) and disk.half_plane < 1.0)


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
        P or T is not positive definite, or the (ρ, δ) block is not negative
        definite with margin.
    """
    problem = as_problem(problem)
    F = as_gain(F, problem)
    P = 0.5 * (np.asarray(P, float) + np.asarray(P, float).T)
    T = 0.5 * (np.asarray(T, float) + np.asarray(T, float).T)
    S = np.zeros_like(T) if (S is None or not uses_half_plane(disk)) else \
        0.5 * (np.asarray(S, float) + np.asarray(S, float).T)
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


def _value(x):
    return None if x is None else np.atleast_2d(np.array(x.value, dtype=float))


def _analysis_sdp(problem, F, disk, p_max, solver):
    """(P, T, S) minimising γ² of the local LMI for a fixed F, or None."""
    import picos as pc

    from ..synthesis.solvers import margin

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
    return _value(P), _value(T), _value(S)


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
