"""How :class:`~hinf_tracking.spectral.spectrum.BreveSpectrum` cuts D̆ into blocks.

Private module: the checks of D̆ and of the follower components, the dense
solution of the small components (all together, one :class:`DenseBlocks`) and
the route of every large one (one :class:`SparseBlock` each): ``"banded"``,
``"factor"`` or ``"matvec"`` from its reverse Cuthill-McKee envelope and the
symbolic analysis of its LDLᵀ factor.  The rules are in the docstring of
:mod:`hinf_tracking.spectral.spectrum`.
"""

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph

from .._constants import EPS
from .._progress import progress_bar
from .._validation import as_square, check_finite
from ..core.topology import BANDED_EIG_MAX_BANDWIDTH
from ..exceptions import DimensionError, InputTypeError, ParameterError
from ._blocks import DenseBlocks, SparseBlock
from ._lanczos import factor_rows, inf_norm, m_matrix, rcm_envelope
from ._ldl import Ldl
from ._ldl_tail import tail_factor

__all__ = []  # private module

#: smaller blocks are always dense, whatever the route
MIN_SPARSE = 64


def check_breve(D):
    """D̆ as a finite real square symmetric matrix (CSR when sparse).

    Parameters
    ----------
    D : ndarray or scipy.sparse matrix

    Returns
    -------
    ndarray or scipy.sparse.csr_matrix

    Raises
    ------
    InputTypeError, DimensionError, NonFiniteError
        Not a finite real square matrix.
    ParameterError
        Not symmetric (a directed follower graph).
    """
    if sp.issparse(D):
        mat = sp.csr_matrix(D, dtype=float) if np.isrealobj(D.data) else None
        if mat is None:
            raise InputTypeError(f"D_breve must be real, got dtype {D.dtype}")
        if mat.ndim != 2 or mat.shape[0] != mat.shape[1] or mat.shape[0] == 0:
            raise DimensionError(
                f"D_breve must be a non-empty square matrix, got shape {mat.shape}")
        check_finite(mat, "D_breve")
        asym = abs(mat - mat.T)
        scale = max(inf_norm(mat), 1.0)
        bad = asym.max() if asym.nnz else 0.0
    else:
        mat = as_square(D, "D_breve")
        scale = max(inf_norm(mat), 1.0)
        bad = float(np.max(np.abs(mat - mat.T)))
    if bad > 1e-12 * scale:
        raise ParameterError(
            "D_breve must be symmetric (BreveSpectrum needs an undirected follower "
            "graph: Theorem 1 decouples the network through an orthogonal "
            "diagonalisation of D̆, which exists only when D̆ is symmetric); got "
            f"max |D - Dᵀ| = {bad:.3g}: directed follower links")
    return mat


def component_labels(mat, components):
    """The component of every row of D̆, found or checked.

    Parameters
    ----------
    mat : scipy.sparse.csr_matrix
        D̆.
    components : list of array_like or None
        0-based row indices per component; None finds them from the pattern.

    Returns
    -------
    labels : ndarray of int64
    count : int

    Raises
    ------
    InputTypeError
        `components` is not a list of integer index arrays.
    ParameterError
        `components` is not a partition of the rows, or D̆ links two of them.
    """
    n = mat.shape[0]
    if components is None:
        ncomp, labels = csgraph.connected_components(mat, directed=False)
        return labels.astype(np.int64), int(ncomp)
    try:
        parts = [np.asarray(c, dtype=np.int64).ravel() for c in components]
    except (TypeError, ValueError):
        raise InputTypeError(
            "components must be a list of integer index arrays, got "
            f"{type(components).__name__}") from None
    allidx = np.concatenate(parts) if parts else np.empty(0, np.int64)
    if (allidx.size != n or np.any(allidx < 0) or np.any(allidx >= n)
            or np.unique(allidx).size != n):
        raise ParameterError(
            f"components must partition the {n} rows of D_breve (each index "
            f"0..{n - 1} exactly once), got {allidx.size} indices, "
            f"{np.unique(allidx).size} distinct")
    labels = np.empty(n, dtype=np.int64)
    for k, c in enumerate(parts):
        labels[c] = k
    coo = mat.tocoo()
    cross = labels[coo.row] != labels[coo.col]
    if np.any(cross):
        i = int(coo.row[np.argmax(cross)])
        j = int(coo.col[np.argmax(cross)])
        raise ParameterError(
            "components must be the blocks of D_breve: got D_breve"
            f"[{i}, {j}] != 0 between components {labels[i]} and {labels[j]}")
    return labels, len(parts)


def dense_eigvalsh(arr):
    """Eigenvalues of a dense symmetric block and their bounds ``n eps ‖A‖∞``."""
    size = arr.shape[0]
    return sla.eigvalsh(arr, check_finite=False), np.full(size, size * EPS * inf_norm(arr))


def _factor_route(M, bw, env, fill_budget, flop_budget):
    """``(route, reason, ldl, alternative)`` of a block whose factor is worth
    analysing; `alternative` is the factorisation of a block sent to the
    matvec route by `flop_budget` alone (the route planner of ``network_norm``
    may still take it when g peaks inside the spectrum)."""
    ldl = Ldl(M)
    if ldl.nnz is None:     # counts unreadable: the envelope rule
        ok = env <= fill_budget
        fill = (f"RCM envelope {env} {'<=' if ok else '>'} fill_budget="
                f"{fill_budget} (bounds the fill of LDLᵀ in RCM order)")
        fits = ok
    else:
        fits = ldl.nnz <= fill_budget
        ok = fits and ldl.flops <= flop_budget
        ldl = (tail_factor(M, ldl) if fits else None) or ldl
        tail = (f"; the last {ldl.n - ldl.k} columns of L dense (BLAS-3 LDLᵀ)"
                if hasattr(ldl, "k") else "")
        fill = (f"AMD-ordered LDLᵀ: {ldl.nnz} entries of L "
                f"({'<=' if fits else '>'} fill_budget="
                f"{fill_budget}), {ldl.flops:.3g} flops "
                f"({'<=' if ldl.flops <= flop_budget else '>'} flop_budget="
                f"{flop_budget:.3g}) from the symbolic analysis{tail}")
    if ok and ldl.nnz is not None and env + factor_rows(M) <= 2 * ldl.nnz:
        # banded: the RCM order fills little more and keeps every row of
        # L short (a ring's AMD order ends with a dense row, whose
        # rounding bound would widen the count margins)
        ldl = Ldl(M, natural=True)
        fill += f"; RCM order kept (envelope {env})"
    if ok:
        return ("banded" if bw <= BANDED_EIG_MAX_BANDWIDTH else "factor",
                f"RCM bandwidth {bw}; {fill}", ldl, None)
    return ("matvec", f"RCM bandwidth {bw}; {fill}: a factorisation would fill in; "
            "matrix-vector products only", None,
            ldl if fits and ldl.nnz is not None else None)


def sparse_block(block, kappa, route, fill_budget, flop_budget, progress):
    """One large component as a :class:`SparseBlock` on its route.

    Parameters
    ----------
    block : scipy.sparse matrix
        The component's block of D̆.
    kappa : float
    route : {None, "factor", "matvec"}
        A forced route, or None to choose.
    fill_budget : int
    flop_budget : float
    progress : bool

    Returns
    -------
    SparseBlock
    """
    perm, pm, bw, env = rcm_envelope(block)
    M = m_matrix(pm, kappa)
    ldl = alternative = None
    if route == "matvec":
        r, why = "matvec", "route='matvec' forced"
    elif route == "factor":
        r, why = "factor", "route='factor' forced"
    elif bw * (bw + 1) // 2 > fill_budget and env > fill_budget:
        # RCM's widest level set (~ bw rows) is a separator; a fill-reducing
        # order of a graph without smaller ones ends with a dense clique of
        # about that size (a screen, not a bound: it saves the symbolic
        # analysis of expander-like graphs)
        r = "matvec"
        why = (f"RCM bandwidth {bw}: a separator of ~{bw} rows would fill "
               f"~{bw * (bw + 1) // 2} > fill_budget={fill_budget} entries of L;"
               " matrix-vector products only")
    else:
        r, why, ldl, alternative = _factor_route(M, bw, env, fill_budget, flop_budget)
    return SparseBlock(pm, kappa, r, why, bw, env, progress, M=M, ldl=ldl,
                       alternative=alternative)


def diagonal_blocks(mat, labels, count, kappa, *, dense_max, fill_budget, flop_budget,
                    route, progress):
    """The blocks of D̆: the dense components together first, then one per large one.

    Parameters
    ----------
    mat : ndarray or scipy.sparse.csr_matrix
        D̆ (dense only when `labels` is None).
    labels : ndarray of int or None
        The component of every row (:func:`component_labels`); None: one
        dense block.
    count : int
        The number of components.
    kappa : float
    dense_max, fill_budget, flop_budget, route, progress
        As for :class:`~hinf_tracking.spectral.spectrum.BreveSpectrum`.

    Returns
    -------
    list of DenseBlocks and SparseBlock
    """
    if labels is None:          # dense input, one block
        eigs, errs = dense_eigvalsh(mat)
        return [DenseBlocks(eigs, errs, 1)]
    order = np.argsort(labels, kind="stable")
    sizes = np.bincount(labels, minlength=count)
    # components in label order, contiguous after permuting by `order`
    starts = np.concatenate([[0], np.cumsum(sizes)])
    pm = mat[order][:, order].tocsr()
    blocks, eigs, errs, dense_count = [], [], [], 0
    single = np.flatnonzero(sizes == 1)
    if single.size:          # isolated followers: the diagonal entries
        eigs.append(pm.diagonal()[starts[single]])
        errs.append(np.full(single.size, 0.0))
        dense_count += single.size
    multi = np.flatnonzero(sizes > 1)
    with progress_bar(bool(progress and multi.size > 50), total=int(multi.size),
                      desc="components", unit="block") as bar:
        for k in multi:
            s0, s1 = starts[k], starts[k + 1]
            block = pm[s0:s1, s0:s1]
            if s1 - s0 <= max(dense_max, MIN_SPARSE) or route == "dense":
                e, r = dense_eigvalsh(block.toarray())
                eigs.append(e)
                errs.append(r)
                dense_count += 1
            else:
                blocks.append(sparse_block(block, kappa, route, fill_budget, flop_budget,
                                           progress))
            bar.update()
    if dense_count:
        blocks.insert(0, DenseBlocks(np.concatenate(eigs), np.concatenate(errs), dense_count))
    return blocks


def factorised_blocks(blocks):
    """`blocks` with each matvec block on the factor route with its kept
    factorisation (``SparseBlock.on_factor_route``); None when one has none."""
    out = [b.on_factor_route() if b.route == "matvec" else b for b in blocks]
    return None if any(b is None for b in out) else out
