"""The decoupled mode systems of Theorem 1.

For an undirected follower graph D̆ = Q Λ Qᵀ with Q orthogonal, and the change
of variables ρ̃ = (Qᵀ ⊗ I) ρ, ω̃ = (Qᵀ ⊗ I) ω turns the network error dynamics
(ErrorDynamics-2) into N-1 independent systems

    ρ̃_i(k+1) = (Â - (1 - λ_i) F C̃) ρ̃_i(k) + B̂ω ω̃_i(k),   ẽ_i = C ρ̃_i.

Because Q ⊗ I is orthogonal, the network's H∞ norm is exactly the largest
mode norm (Theorem 1).  Every function here works for any gain F of shape
``(n*m0, m_y)``, with no synthesis involved.

For a directed follower graph (``require_undirected=False``) the λ_i may be
complex; the mode for a complex λ is returned as its *real* realisation of
order ``2*n*m0`` (and twice the inputs and outputs): ``[[Re A, -Im A], [Im A,
Re A]]`` with ``B`` and ``C`` repeated block-diagonally.  By a unitary change of
state, input and output coordinates it is ``diag(G_λ(z), conj(G_λ(conj z)))``,
so it has the same H∞ norm and the same stability as the complex mode.  On such graphs Theorem 1 does not hold: the
largest mode norm is in general *not* the network norm.
"""

import numpy as np

from ._validation import as_gain
from .norms import STABILITY_TOL, hinfnorm_abcd

__all__ = ["mode_matrix", "decoupled_modes", "mode_norms", "norm_vs_lambda",
           "mode_spectral_radii", "unique_eigenvalues", "PROGRESS_MIN_MODES"]

#: per-mode loops over more unique modes than this show a tqdm progress bar
#: (when ``progress`` is left at None and stderr is a terminal)
PROGRESS_MIN_MODES = 2000


def mode_matrix(problem, F, lam):
    """``Â - (1 - λ) F C̃`` for one (real or complex) λ."""
    F = as_gain(F, problem)
    return problem.leader_A - (1.0 - lam) * (F @ problem.C_tilde)


def _realify(A, B, C):
    Ar, Ai = A.real, A.imag
    Ab = np.block([[Ar, -Ai], [Ai, Ar]])
    Bb = np.block([[B, np.zeros_like(B)], [np.zeros_like(B), B]])
    Cb = np.block([[C, np.zeros_like(C)], [np.zeros_like(C), C]])
    return Ab, Bb, Cb


def _mode_abcd(problem, FC, lam):
    A = problem.leader_A - (1.0 - lam) * FC
    if np.iscomplexobj(A) and np.any(A.imag != 0):
        A, B, C = _realify(A, problem.B_hat_w, problem.C)
    else:
        A, B, C = np.real(A), problem.B_hat_w, problem.C
    return A, B, C, np.zeros((C.shape[0], B.shape[1]))


def decoupled_modes(problem, F):
    """The N-1 mode systems of Theorem 1 as discrete-time ``control.StateSpace``.

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like, shape (n*m0, m_y)
        Any estimator gain; no synthesis is needed.

    Returns
    -------
    list of control.StateSpace
        Mode i is ``(Â - (1-λ_i) F C̃, B̂ω, C, 0, dt)``, in the order of
        ``problem.eigenvalues``.  (For a complex λ of a directed graph, the
        real realisation described in the module docstring.)

    Raises
    ------
    DimensionError
        F has the wrong shape.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> prob = ht.paper_example()
    >>> modes = ht.decoupled_modes(prob, ht.PAPER_PRINTED["F"])
    >>> len(modes), modes[0].nstates, modes[0].isdtime()
    (4, 3, True)
    """
    import control as ct

    F = as_gain(F, problem)
    FC = F @ problem.C_tilde
    out = []
    for lam in problem.eigenvalues:
        A, B, C, D = _mode_abcd(problem, FC, lam)
        out.append(ct.ss(A, B, C, D, problem.dt))
    return out


def unique_eigenvalues(eigenvalues, rtol=1e-12):
    """Group eigenvalues equal within ``rtol * max(1, |λ|)``.

    Returns
    -------
    unique : ndarray
        One representative per group.
    inverse : ndarray of int
        ``unique[inverse] ≈ eigenvalues``.
    """
    ev = np.asarray(eigenvalues)
    if ev.size == 0:
        return ev, np.zeros(0, dtype=int)
    order = np.lexsort((np.imag(ev), np.real(ev)))
    sorted_ev = ev[order]
    gaps = np.abs(np.diff(sorted_ev))
    scale = rtol * np.maximum(1.0, np.abs(sorted_ev[1:]))
    new_group = np.concatenate([[True], gaps > scale])
    group_id = np.cumsum(new_group) - 1
    unique = sorted_ev[new_group]
    inverse = np.empty(ev.size, dtype=int)
    inverse[order] = group_id
    return unique, inverse


def _progress(iterable, total, progress):
    if progress is False or (progress is None and total <= PROGRESS_MIN_MODES):
        return iterable
    from tqdm.auto import tqdm

    return tqdm(iterable, total=total, desc="mode norms", unit="mode",
                disable=None if progress is None else False)


def mode_spectral_radii(problem, FC, lams):
    """Spectral radius of ``Â - (1-λ)FC̃`` for every λ, in one batched call.

    ``FC`` is the product ``F @ problem.C_tilde``.
    """
    lams = np.asarray(lams)
    stacks = (problem.leader_A - FC)[None, :, :] + lams[:, None, None] * FC[None, :, :]
    return np.max(np.abs(np.linalg.eigvals(stacks)), axis=1)


def _norms_for(problem, FC, lams, tol, progress, radius=None):
    """Exact norms of the modes at `lams`, with one batched stability check.

    ``radius``: the spectral radii of these modes, when the caller already has
    them (from :func:`mode_spectral_radii`).
    """
    lams = np.asarray(lams)
    norms = np.empty(lams.size)
    fpeaks = np.empty(lams.size)
    if lams.size == 0:
        return norms, fpeaks
    if radius is None:
        radius = mode_spectral_radii(problem, FC, lams)
    dt = problem.dt
    for k in _progress(range(lams.size), lams.size, progress):
        A, B, C, D = _mode_abcd(problem, FC, lams[k])
        stable = radius[k] < 1.0 - STABILITY_TOL
        norms[k], fpeaks[k] = hinfnorm_abcd(A, B, C, D, dt, tol,
                                            check_stability=not stable)
    return norms, fpeaks


def mode_norms(problem, F, tol=1e-10, eigenvalues=None, dedupe_rtol=1e-12,
               progress=None):
    """Exact H∞ norm and peak frequency of every decoupled mode.

    Eigenvalues equal within `dedupe_rtol` are computed once, the stability
    of all modes is checked in one batched eigenvalue call, and each stable
    mode goes through SLICOT AB13DD with no StateSpace object built.

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like, shape (n*m0, m_y)
    tol : float, optional
        AB13DD's relative accuracy.
    eigenvalues : array_like, optional
        Defaults to ``problem.eigenvalues``.
    dedupe_rtol : float, optional
    progress : bool or None, optional
        tqdm progress bar: None shows it for more than
        :data:`PROGRESS_MIN_MODES` unique modes on a terminal, True always,
        False never.

    Returns
    -------
    norms, fpeaks : ndarray
        One entry per eigenvalue, in the order of `eigenvalues`.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> prob = ht.paper_example()
    >>> norms, _ = ht.mode_norms(prob, ht.PAPER_PRINTED["F"])
    >>> bool(norms.max() < 1)
    True
    """
    F = as_gain(F, problem)
    ev = problem.eigenvalues if eigenvalues is None else np.asarray(eigenvalues)
    unique, inverse = unique_eigenvalues(ev, dedupe_rtol)
    norms, fpeaks = _norms_for(problem, F @ problem.C_tilde, unique, tol, progress)
    return norms[inverse], fpeaks[inverse]


def norm_vs_lambda(problem, F, lambdas, tol=1e-8):
    """H∞ norm of ``Â - (1-λ) F C̃`` over a grid of real λ (for plots).

    Returns
    -------
    ndarray
        ``inf`` where the mode is unstable.

    Examples
    --------
    >>> import numpy as np, hinf_tracking as ht
    >>> prob = ht.paper_example()
    >>> curve = ht.norm_vs_lambda(prob, ht.PAPER_PRINTED["F"], [-0.5, 0.0, 0.5, 1.0])
    >>> bool(np.isinf(curve[-1]))      # λ = 1: no correction, the leader's own dynamics
    True
    """
    F = as_gain(F, problem)
    norms, _ = _norms_for(problem, F @ problem.C_tilde,
                          np.asarray(lambdas, dtype=float), tol, progress=False)
    return norms
