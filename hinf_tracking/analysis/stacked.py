"""The stacked network error system of eq. (13): the one owner of its matrices.

    ρ(k+1) = [I ⊗ Â - (I - D̆) ⊗ (F C̃)] ρ(k) + (I ⊗ B̂ω) ω(k),   e(k) = (I ⊗ C) ρ(k),

with ρ_2, ..., ρ_N stacked agent by agent.  Used by
:class:`~hinf_tracking.analysis.network.NetworkClosedLoop` and by the directed-graph
routes of :mod:`hinf_tracking.directed`.
"""

import numpy as np
import scipy.sparse as sp

from ..core.problem import as_gain, as_problem

__all__ = ["stacked_state_matrix", "stacked_matrices"]


def stacked_state_matrix(problem, F):
    """The network state matrix ``I ⊗ Â - (I - D̆) ⊗ F C̃`` as a sparse CSR matrix.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.analysis.stacked import stacked_state_matrix
    >>> stacked_state_matrix(ht.paper_example(), ht.PAPER_PRINTED["F"]).shape
    (12, 12)
    """
    problem = as_problem(problem)
    FC = as_gain(F, problem) @ problem.C_tilde
    eye = sp.identity(problem.n_followers, format="csr")
    D = problem.D_breve if sp.issparse(problem.D_breve) else sp.csr_matrix(problem.D_breve)
    return (sp.kron(eye, problem.leader_A) - sp.kron(eye - D, FC)).tocsr()


def stacked_matrices(problem, F):
    """Dense ``(A, B, C, D)`` of the stacked system.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.analysis.stacked import stacked_matrices
    >>> [m.shape for m in stacked_matrices(ht.paper_example(), ht.PAPER_PRINTED["F"])]
    [(12, 12), (12, 4), (12, 12), (12, 4)]
    """
    problem = as_problem(problem)
    FC = as_gain(F, problem) @ problem.C_tilde
    eye = np.eye(problem.n_followers)
    D = problem.D_breve.toarray() if sp.issparse(problem.D_breve) else problem.D_breve
    A = np.kron(eye, problem.leader_A) - np.kron(eye - D, FC)
    B = np.kron(eye, problem.B_hat_w)
    C = np.kron(eye, problem.C)
    return A, B, C, np.zeros((C.shape[0], B.shape[1]))
