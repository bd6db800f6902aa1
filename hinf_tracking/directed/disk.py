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
   alone touches λ = 1) when it is short or has several pins: on rings of 15 or
   more followers with one pin the LMI was found infeasible (a review: 9 of 23
   rings of 4-60 followers with 1-5 pins).  For a pinned digraph with a
   spanning tree the M-matrix scaling ``Θ = diag(p/q)``, ``Hq = 1``,
   ``Hᵀp = 1``, ``H = κ(I - D̆)``, gives ``ΘH + HᵀΘ ≻ 0``, i.e. h < 1
   (:func:`mmatrix_theta`).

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

from ..core.problem import as_problem
from ..exceptions import ParameterError

__all__ = ["SpectralDisk", "spectral_disk", "candidate_disks", "perron_theta", "depth_theta",
           "mmatrix_theta", "uses_half_plane", "DENSE_NORM_MAX", "PERRON_ALPHAS", "DEPTH_QS",
           "MAX_COND"]

#: largest number of followers for which the disk radius is a dense 2-norm
DENSE_NORM_MAX = 1500
_PAD = 1e-12                       # relative padding of the computed 2-norm
PERRON_REG = 1e-3                  # regularisation of the Perron vectors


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
    ``ΘH + HᵀΘ ≻ 0``, i.e. a half-plane ``Re λ < 1`` in the Θ-weighted sense.
    NaN when H is singular in floating point (a link weight below the rounding
    of D̆'s diagonal: no M-matrix scaling is offered then)."""
    import scipy.sparse.linalg as spla

    n = problem.n_followers
    H = sp.csc_matrix(sp.identity(n) - sp.csr_matrix(problem.D_breve)) * problem.kappa
    try:
        lu = spla.splu(H)
    except RuntimeError:                     # "Factor is exactly singular"
        return np.full(n, np.nan)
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
    """Whether the local LMI carries the disk's half-plane term (h < 1)."""
    return bool(np.isfinite(disk.half_plane) and disk.half_plane < 1.0)
