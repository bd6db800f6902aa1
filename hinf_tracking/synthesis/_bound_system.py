"""The system data of the single-mode filtering problem of :mod:`.bounds`.

The row basis of C̃, the invariant zeros and normal rank of ``(Â, B̂ω, C̃, 0)``,
the Markov bound and the exact closed-loop norm of a gain L: the pieces that
the public functions of :mod:`.bounds`, its Riccati route
(:mod:`._bound_riccati`) and its LMI route (:mod:`._bound_lmi`) share.
"""

import numpy as np
import scipy.linalg as sla

from .._constants import EPS
from ..lti.norms import hinfnorm_abcd
from ._exact import fractions, product, rounded

#: relative distance of an invariant zero from the circle |z| = radius below
#: which the problem counts as singular (about twice the sqrt(eps) accuracy of
#: a computed double zero, e.g. the paper's Jordan block at z = 1)
ZERO_CIRCLE_TOL = 3e-8


def row_basis(Ct):
    """``(Cb, W)``: Cb has full row rank, the row space of C̃, and ``Cb = W C̃``.

    The families ``{L C̃}`` and ``{L' Cb}`` coincide (``L = L' W``), so the
    Riccati test and the LMI work with Cb; W is the identity when E has full
    row rank.

    Parameters
    ----------
    Ct : ndarray, shape (m_y, order)

    Returns
    -------
    Cb : ndarray, shape (k, order)
    W : ndarray, shape (k, m_y)
    """
    U, s, Vt = np.linalg.svd(Ct, full_matrices=False)
    tol = max(Ct.shape) * EPS * (s[0] if s.size else 0.0)
    k = int(np.sum(s > tol))
    if k == Ct.shape[0]:
        return Ct, np.eye(Ct.shape[0])
    W = (U[:, :k] / s[:k]).T          # W C̃ = V_kᵀ
    return Vt[:k], W


def scaled_data(problem, radius):
    """``(A, B, Cb, W, C)``: ``Â/radius``, B̂ω, the row basis Cb = W C̃ and C.

    Parameters
    ----------
    problem : TrackingProblem
    radius : float

    Returns
    -------
    tuple of ndarray
    """
    A = problem.leader_A / radius
    B, C = problem.B_hat_w, problem.C
    Cb, W = row_basis(problem.C_tilde)
    return A, B, Cb, W, C


def invariant_zeros(A, B, Ct):
    """Finite invariant zeros and normal rank of ``(A, B, Ct, 0)`` via SLICOT AB08ND.

    Parameters
    ----------
    A, B, Ct : ndarray

    Returns
    -------
    zeros : ndarray of complex
    normal_rank : int
    """
    from slycot import ab08nd

    n, m, p = A.shape[0], B.shape[1], Ct.shape[0]
    nu, rank, *_, Af, Bf = ab08nd(n, m, p, A, B, Ct, np.zeros((p, m)))
    if nu == 0:
        return np.zeros(0, complex), int(rank)
    z = sla.eigvals(Af[:nu, :nu], Bf[:nu, :nu])
    return z[np.isfinite(z)], int(rank)


def zeros_on_circle(zeros, t=1.0):
    """Whether some zero of ``A/t`` lies on the unit circle (within :data:`ZERO_CIRCLE_TOL`).

    Parameters
    ----------
    zeros : ndarray
        The invariant zeros of the unscaled data.
    t : float, optional
        The radius scaling ``A → A/t``.

    Returns
    -------
    bool
    """
    return bool(np.any(np.abs(np.abs(zeros) / t - 1.0) <= ZERO_CIRCLE_TOL))


def markov_parameters(A, B, Ct, C):
    """The Markov parameters of ``(A - L Ct, B, C, 0)`` that do not depend on L, exactly.

    While ``Ct A^j B = 0`` the parameters ``C A^j B`` do not depend on L; d is
    the first j with ``Ct A^j B ≠ 0``.  The products run in rational
    arithmetic (:mod:`._exact`) and each entry is rounded once, so d is
    decided without a tolerance and a cancelling product is not mistaken for
    a nonzero one.

    Parameters
    ----------
    A, B, Ct, C : ndarray

    Returns
    -------
    blocks : list of ndarray
        ``C A^j B`` for ``j = 0 .. d`` (for every j < order when there is no d).
    d : int or None
    G, beta : ndarray or None
        ``C A^{d+1} B`` and ``Ct A^d B``: the next parameter is
        ``G - (C L) beta`` (None when there is no d).
    """
    Af, Cf, Ctf = fractions(A), fractions(C), fractions(Ct)
    power = fractions(B)
    blocks = []
    for d in range(A.shape[0]):
        blocks.append(rounded(product(Cf, power)))
        beta = product(Ctf, power)
        if any(x != 0 for row in beta for x in row):
            return blocks, d, rounded(product(Cf, product(Af, power))), rounded(beta)
        power = product(Af, power)
    return blocks, None, None, None


def markov_bound(A, B, Ct, C):
    """The Markov bound of ``(A - L Ct, B, C, 0)`` (see :func:`.bounds.markov_lower_bound`).

    Parameters
    ----------
    A, B, Ct, C : ndarray

    Returns
    -------
    float
        The largest singular value of the stack of the L-independent Markov
        parameters ``C A^j B`` (:func:`markov_parameters`).
    """
    blocks = markov_parameters(A, B, Ct, C)[0]
    return float(sla.svdvals(np.vstack(blocks))[0]) if blocks else 0.0


def closed_loop_radius(problem, L):
    """The spectral radius of ``Â - L C̃``.

    Parameters
    ----------
    problem : TrackingProblem
    L : ndarray, shape (order, m_y)

    Returns
    -------
    float
    """
    Acl = problem.leader_A - L @ problem.C_tilde
    return float(np.max(np.abs(np.linalg.eigvals(Acl))))


def closed_loop_norm(problem, L, radius):
    """Exact norm of ``((Â - L C̃)/radius, B̂ω, C, 0)`` and the spectral radius of ``Â - L C̃``.

    Parameters
    ----------
    problem : TrackingProblem
    L : ndarray, shape (order, m_y)
    radius : float

    Returns
    -------
    norm, spectral_radius : float
    """
    Acl = problem.leader_A - L @ problem.C_tilde
    rho = closed_loop_radius(problem, L)
    norm = hinfnorm_abcd(Acl / radius, problem.B_hat_w, problem.C,
                         np.zeros((problem.p, problem.m_w)), True)[0]
    return float(norm), rho
