"""The per-link transfer of a directed follower graph, and string stability.

Follower i's error is driven by follower j's sensed error ``y_j = C̃ρ_j``
through

    H_ij(z) = D̆_ij C̃ (zI - A_i)⁻¹ F,   A_i = Â - (1 - D̆_ii) F C̃,

the transfer from ``y_j`` to ``y_i`` (from (13) with only that link).  Along a
predecessor-following platoon the sensed errors are multiplied by H at every
car, so ``‖H‖∞ <= 1`` is the string-stability condition: the error does not
grow along the string, whatever its length.  (The transfer to the performance
output ``e_i = Cρ_i`` is ``C (zI - A_i)⁻¹ F`` times the same chain, a fixed
factor that does not grow with the number of cars.)
"""

import numpy as np
import scipy.sparse as sp

from ..core.problem import as_gain, as_problem
from ..lti.norms import hinfnorm_abcd

__all__ = ["link_norms", "largest_link_norm"]


def link_norms(problem, F, tol=1e-10):
    """‖H_ij‖∞ for every distinct (D̆_ii, D̆_ij) pair of follower links.

    Pairs whose binary mantissas agree to 12 decimals (weights summed in another
    order) share a row, measured with the exact weights of the first of them; a
    row's norm is of its own weights, whichever pairs it groups.

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like, shape (n*m0, m_y)
    tol : float, optional
        AB13DD's relative accuracy.

    Returns
    -------
    list of dict
        ``{"d_ii", "d_ij", "links", "norm", "fpeak"}``, largest norm first
        (``links``: how many follower links share the pair).  Empty when no
        follower hears another follower.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.directed import platoon_adjacency, link_norms
    >>> prob = ht.paper_example().replace(adjacency=platoon_adjacency(10),
    ...                                   require_undirected=False)
    >>> rows = link_norms(prob, ht.PAPER_PRINTED["F"])
    >>> len(rows), rows[0]["links"], bool(rows[0]["norm"] > 1)   # string unstable
    (1, 9, True)
    """
    problem = as_problem(problem)
    F = as_gain(F, problem)
    D = sp.coo_matrix(problem.D_breve)
    diag = np.asarray(sp.csr_matrix(problem.D_breve).diagonal()).ravel()
    off = D.row != D.col
    pairs = np.column_stack([diag[D.row[off]], D.data[off]])
    if not pairs.size:
        return []
    mant, expo = np.frexp(pairs)                 # mantissas equal to 12 decimals
    _, first, counts = np.unique(np.column_stack([np.round(mant, 12), expo]), axis=0,
                                 return_index=True, return_counts=True)
    FC = F @ problem.C_tilde
    rows = []
    for (dii, dij), count in zip(pairs[first], counts):
        A = problem.leader_A - (1.0 - dii) * FC
        value, fpeak = hinfnorm_abcd(A, F, dij * problem.C_tilde,
                                     np.zeros((problem.m_y, problem.m_y)), problem.dt, tol)
        rows.append({"d_ii": float(dii), "d_ij": float(dij), "links": int(count),
                     "norm": float(value), "fpeak": float(fpeak)})
    return sorted(rows, key=lambda r: -r["norm"])


def largest_link_norm(rows):
    """The largest ``norm`` of :func:`link_norms` rows (0 without follower links)."""
    return max((row["norm"] for row in rows), default=0.0)
