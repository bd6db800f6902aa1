"""The exact network norm of a directed graph invariant under a rotation of its labels.

When relabelling follower i as ``i + p (mod N)`` leaves D̆ unchanged (p a proper
divisor of N: a directed ring pinned every p followers, a periodic string
closed on itself), D̆ is block circulant with ``m = N/p`` blocks of order p::

    D̆ = Σ_j Πʲ ⊗ B_j,   Π the cyclic shift of order m,

and the unitary Fourier matrix of order m block-diagonalises it:
``D̆ ≅ diag(D̂_0, …, D̂_{m-1})`` with ``D̂_k = Σ_j e^{2πi jk/m} B_j``.  The stacked
input and output maps are ``I ⊗ B̂ω`` and ``I ⊗ C``, so the same unitary
change of coordinates (on states, inputs and outputs) splits the stacked system
(13) into m independent systems of p followers::

    A_k = I_p ⊗ Â - (I_p - D̂_k) ⊗ F C̃,   B_k = I_p ⊗ B̂ω,   C_k = I_p ⊗ C,

and ``‖T‖∞ = max_k ‖T_k‖∞`` exactly (and the network is stable iff every A_k
is Schur).  D̂_{m-k} is the complex conjugate of D̂_k, so ``‖T_{m-k}‖∞ = ‖T_k‖∞``
and only ``k <= m/2`` is computed.  A complex T_k is measured by AB13DD on its
real form ``[[Re, -Im], [Im, Re]]`` (same singular values, each twice).  This is
the Bloch (Floquet) decomposition of a periodic lattice; it needs the
rotation in the given labels (it does not search for a relabelling).
"""

import numpy as np
import scipy.sparse as sp

from ..lti.norms import hinfnorm_abcd

__all__ = ["cyclic_period", "periodic_norm", "PERIOD_MAX", "PERIOD_RTOL"]

#: largest period p handled (each Bloch system has 3p complex states)
PERIOD_MAX = 64
#: relative tolerance of "unchanged by the rotation" (:func:`cyclic_period`); the
#: Bloch blocks come from D̆'s first block row, so the norm is that of the block
#: circulant matrix with that row, within this relative distance of D̆
PERIOD_RTOL = 8 * np.finfo(float).eps


def cyclic_period(D, period_max=PERIOD_MAX):
    """The smallest proper divisor p of N (``p <= period_max``) such that D is
    unchanged by relabelling i as i + p (mod N), to :data:`PERIOD_RTOL` times
    its largest entry (weights summed in another order differ by an ulp); None
    when there is none."""
    D = sp.csr_matrix(D)
    n = D.shape[0]
    tol = PERIOD_RTOL * (abs(D).max() if D.nnz else 0.0)
    for p in range(1, min(period_max, n // 2) + 1):
        if n % p:
            continue
        perm = (np.arange(n) + p) % n
        diff = D[perm][:, perm] - D
        if diff.nnz == 0 or abs(diff).max() <= tol:
            return p
    return None


def _real_form(M):
    return np.block([[M.real, -M.imag], [M.imag, M.real]])


def _bloch_blocks(D, p):
    """``[D̂_0, …, D̂_{⌊m/2⌋}]`` of the block-circulant D (module docstring)."""
    D = sp.csr_matrix(D)
    m = D.shape[0] // p
    row = D[:p].toarray().reshape(p, m, p)            # B_j = row[:, j, :]
    phases = np.exp(2j * np.pi * np.outer(np.arange(m // 2 + 1), np.arange(m)) / m)
    if m % 2 == 0:      # k = m/2 is real (k = 0 is: exp(0) = 1): exactly ±1, so its
        phases[m // 2] = (-1.0) ** np.arange(m)     # Bloch system keeps its real order
                                                    # (np.exp leaves 1e-16 imaginary parts)
    return np.einsum("kj,ajb->kab", phases, row)


def periodic_norm(problem, F, p, tol=1e-10):
    """``(norm, ω_peak, systems)``: the network norm by the Bloch decomposition.

    `p` is from :func:`cyclic_period`.  ``systems`` is the number of Bloch
    systems measured (``⌊m/2⌋ + 1``).  The norm is inf when a Bloch system is
    unstable.
    """
    FC = F @ problem.C_tilde
    eye = np.eye(p)
    B = np.kron(eye, problem.B_hat_w)
    C = np.kron(eye, problem.C)
    Br, Cr = _real_form(B), _real_form(C)             # of every complex Bloch system
    best, at = 0.0, 0.0
    blocks = _bloch_blocks(problem.D_breve, p)
    for Dk in blocks:
        A = np.kron(eye, problem.leader_A) - np.kron(eye - Dk, FC)
        real = np.abs(Dk.imag).max() == 0
        args = (A.real, B, C) if real else (_real_form(A), Br, Cr)
        value, w = hinfnorm_abcd(*args, np.zeros((args[2].shape[0], args[1].shape[1])),
                                 problem.dt, tol)
        if value > best:
            best, at = float(value), float(w)
        if not np.isfinite(best):
            break
    return best, at, len(blocks)
