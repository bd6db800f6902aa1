"""A network lower bound for gains of any size: the first gain-dependent Markov
parameter, two modes at once, with a dual certificate (private; used by
:mod:`.network_bound`, whose docstring states the argument).

Notation.  Mode i is ``(Â - s_i F C̃, B̂ω, C, 0)`` with ``s_i = 1 - λ_i``; its
impulse response is ``g_k = C (Â - s_i F C̃)^{k-1} B̂ω``.  Let d be the first j
with ``C̃ Â^j B̂ω ≠ 0`` (exactly: no tolerance).  Then ``g_k = C Â^{k-1} B̂ω``
for ``k <= d + 1`` whatever F is, and

    g_{d+2} = C Â^{d+1} B̂ω - s_i (C F) β,      β = C̃ Â^d B̂ω.

The lower-triangular block Toeplitz matrix ``T_i(X)`` of ``g_1 .. g_{d+2}``
with ``X = C F`` is a compression of mode i's impulse-response operator, so
``‖T_i(F)‖∞ >= σ_max(T_i(CF))``.  Relaxing ``X = C F`` to any X gives a
convex problem, ``μ = min_X max_i σ_max(T_i(X))``, and ``μ`` is below every
gain's network norm.  ``σ_max(T^0 - s E(Xβ))`` is convex in s, so the two
extreme modes give the maximum over all of them.

The certificate is a point of the dual SDP: ``Z_i ⪰ 0`` with
``Σ tr Z_i = 1`` and ``Σ_i s_i corner(Z_i^{12}) βᵀ = 0``; then for every X,
``max_i σ_max(T_i(X)) >= Σ_i ⟨Z_i, dil(T_i(X))⟩ = Σ_i 2⟨Z_i^{12}, T^0⟩``.  It
is solved with PICOS and re-checked in numpy: each Z_i is rebuilt as
``Σ_k c_k q_k q_kᵀ`` with ``c_k >= 0`` (exactly positive semidefinite), and
the residual of the equality, ``ε = ‖N_β‖_F`` (``N_β`` the columns of N where β
is not exactly zero), costs ``2 ε R`` where R bounds ``‖Xβ‖_F`` at any X that
could beat the bound (beyond R the corner block alone is larger).  The Markov
parameters are exact rationals rounded once, so d needs no tolerance.
"""

import numpy as np

from .._constants import EPS
from ._bound_system import markov_parameters

__all__ = []  # private module

def markov_data(problem):
    """``(d, T0 blocks, G, β)`` of the problem's modes, or None when
    ``C̃ Â^j B̂ω = 0`` for every j: :func:`._bound_system.markov_parameters`
    (exact, so d needs no tolerance and each entry is rounded once, charged in
    :func:`_certify`)."""
    blocks, d, G, beta = markov_parameters(problem.leader_A, problem.B_hat_w,
                                           problem.C_tilde, problem.C)
    return None if d is None else (d, blocks, G, beta)


def toeplitz(blocks):
    """Lower-triangular block Toeplitz matrix of ``blocks`` (g_1 first)."""
    K = len(blocks)
    p, m = blocks[0].shape
    T = np.zeros((K * p, K * m))
    for r in range(K):
        for c in range(r + 1):
            T[r * p:(r + 1) * p, c * m:(c + 1) * m] = blocks[r - c]
    return T


def markov_network_bound(problem, s_values, solver="cvxopt"):
    """``(lower, info)``: the proven Markov bound of two modes (see the module docstring).

    ``lower`` is 0.0 with ``info["reason"]`` when there is nothing to prove
    (one scaling, no gain-dependent Markov parameter) or the solve fails.
    """
    s_pair = np.array([np.min(s_values), np.max(s_values)], float)
    data = markov_data(problem) if s_pair[1] > s_pair[0] > 0 else None
    if data is None:
        return 0.0, {"reason": "no gain-dependent Markov parameter or a single scaling"}
    d, blocks, G, beta = data
    T0 = toeplitz(blocks + [G])
    scale = max(float(np.linalg.norm(T0, 2)), 1e-300)
    points = _dual_point(T0 / scale, blocks[0].shape, beta, s_pair, solver)
    if points is None:
        return 0.0, {"reason": "the SDP was not solved", "d": d}
    # both sign conventions are checked; each check is a proof on its own
    lower, info = max((_certify(Z, T0, G, beta, s_pair) for Z in points),
                      key=lambda r: r[0])
    info.update(d=d, toeplitz_blocks=d + 2)
    return lower, info


def _dual_point(T0, shape, beta, s_pair, solver):
    """Dual points ``[Z_min, Z_max]`` of the primal SDP ``min t`` s.t.
    ``[[tI, T_i(X)], [T_i(X)ᵀ, tI]] ⪰ 0`` (both signs of the off-diagonal blocks,
    since a dual's sign convention is the solver's), or None.

    Solved in this process with PICOS (the duals are needed), with cvxopt's
    global options restored afterwards.
    """
    import picos as pc

    from .solvers import check_solver, cvxopt_options_preserved

    check_solver(solver, {})
    p, m = shape
    rows, cols = T0.shape
    K = rows // p
    my = beta.shape[0]
    pp = pc.Problem()
    X = pc.RealVariable("X", (p, my))
    t = pc.RealVariable("t")
    corner = np.zeros((rows, p))
    corner[(K - 1) * p:, :] = np.eye(p)
    first = np.zeros((m, cols))
    first[:, :m] = np.eye(m)
    cons = []
    for s in s_pair:
        T = pc.Constant(T0) - s * (pc.Constant(corner) * X * pc.Constant(beta @ first))
        cons.append(pp.add_constraint(pc.block([[t * np.eye(rows), T],
                                                [T.T, t * np.eye(cols)]]) >> 0))
    pp.set_objective("min", t)
    with cvxopt_options_preserved():
        try:
            pp.solve(solver=solver, verbosity=0, duals=True)
        except (pc.SolutionFailure, ArithmeticError, ValueError):
            return None
    duals = [c.dual for c in cons]
    if any(z is None for z in duals):
        return None
    out = []
    for sign in (1.0, -1.0):
        Zs = []
        for z in duals:
            Z = np.array(z, dtype=float).reshape(rows + cols, rows + cols)
            Z[:rows, rows:] *= sign
            Z[rows:, :rows] *= sign
            Zs.append(Z)
        out.append(Zs)
    return out


def _certify(Zs, T0, G, beta, s_pair):
    """The numpy re-check of a dual point: ``(lower, info)``."""
    rows = T0.shape[0]
    p, m = G.shape
    K = rows // p
    factors = []
    for Z in Zs:
        w, V = np.linalg.eigh(0.5 * (Z + Z.T))
        keep = w > 0
        factors.append((w[keep], V[:, keep]))
    trace = sum(float(np.sum(c * np.sum(Q * Q, axis=0))) for c, Q in factors)
    if not trace > 0:
        return 0.0, {"reason": "the dual point is zero"}
    obj, N = 0.0, np.zeros((p, m))
    for (c, Q), s in zip(factors, s_pair):
        Q1, Q2 = Q[:rows], Q[rows:]
        obj += 2.0 * float(np.sum(c * np.einsum("ik,ij,jk->k", Q1, T0, Q2)))
        N += s * (Q1[(K - 1) * p:K * p] * c) @ Q2[:m].T
    obj, N = obj / trace, N / trace
    # |⟨Xβ, N⟩| <= ‖Xβ‖_F ‖N_β‖_F, with N_β the columns of N where β is not
    # exactly zero (Xβ vanishes in the others); no numerical rank is used
    live = np.any(beta != 0.0, axis=0)
    resid = float(np.linalg.norm(N[:, live]))
    gnorm = float(np.linalg.norm(G, 2))
    width = max(1, min(p, int(np.sum(live))))              # rank(Xβ) <= width
    R = np.sqrt(width) * (abs(obj) + gnorm) / s_pair[1]
    size = sum(float(np.sum(c)) for c, _ in factors) / trace
    # the evaluation's rounding, and T0's (each entry rounded once from exact)
    rounding = 64 * (rows + T0.shape[1]) * EPS * size * float(np.linalg.norm(T0)) * 2 \
        + 2.0 * EPS * size * float(np.linalg.norm(T0))
    lower = obj - 2.0 * resid * R - rounding
    info = {"dual_objective": obj, "residual": resid, "residual_cost": 2.0 * resid * R,
            "rounding": rounding}
    return max(lower, 0.0), info
