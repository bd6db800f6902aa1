"""Stability of the network error dynamics on a directed follower graph.

Stability still decouples when D̆ is not symmetric: in a Schur basis of D̆
(``D̆ = U R Uᴴ``, U unitary, R upper triangular) the network matrix
``I ⊗ Â - (I - D̆) ⊗ F C̃`` is unitarily similar to a block upper-triangular
matrix whose diagonal blocks are the modes ``Â - (1 - λ_i) F C̃`` at the complex
eigenvalues λ_i of D̆, and this holds for a defective D̆ too (a platoon with
equal weights is one Jordan block).  So the network is stable iff every mode is.

The eigenvalues are taken block by block over the strongly connected components
of the follower digraph (D̆ is block triangular in that order): a platoon's
components are single cars, so its eigenvalues are D̆'s diagonal *exactly*,
where a dense ``eig`` of the Jordan block would scatter them by ``ε^(1/N)``.
A component larger than :data:`DENSE_BLOCK_MAX` is not decomposed; the caller
then needs another proof (a disk certificate, :mod:`hinf_tracking.directed.disk`).
"""

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph

from ..analysis.family import ModeFamily, unique_eigenvalues
from ..core.problem import as_gain, as_problem
from ..lti.stability import STABLE

__all__ = ["directed_eigenvalues", "DirectedStability", "directed_stability",
           "DENSE_BLOCK_MAX"]

#: largest strongly connected component whose eigenvalues are computed densely
DENSE_BLOCK_MAX = 3000


def directed_eigenvalues(D, max_block=DENSE_BLOCK_MAX):
    """Eigenvalues of D̆ by strongly connected components.

    Parameters
    ----------
    D : ndarray or sparse matrix
        D̆ (any square real matrix).
    max_block : int, optional
        Components larger than this are skipped.

    Returns
    -------
    eigenvalues : ndarray, complex
        The eigenvalues of the components that were decomposed.
    complete : bool
        False when a component was larger than `max_block`.

    Examples
    --------
    >>> import numpy as np
    >>> from hinf_tracking.directed.stability import directed_eigenvalues
    >>> ev, complete = directed_eigenvalues(np.array([[0.5, 0.0], [0.3, 0.5]]))
    >>> ev.real.tolist(), complete
    ([0.5, 0.5], True)
    """
    Ds = sp.csr_matrix(D)
    count, labels = csgraph.connected_components(Ds, directed=True, connection="strong")
    sizes = np.bincount(labels, minlength=count)
    diag = Ds.diagonal()
    single = sizes[labels] == 1
    out = [diag[single].astype(complex)]
    complete = True
    for comp in np.flatnonzero(sizes > 1):
        idx = np.flatnonzero(labels == comp)
        if idx.size > max_block:
            complete = False
            continue
        out.append(np.linalg.eigvals(Ds[idx][:, idx].toarray()))
    return np.concatenate(out), complete


@dataclass(frozen=True)
class DirectedStability:
    """Whether the network is stable, and how that was decided.

    Attributes
    ----------
    stable : bool or None
        None when the eigenvalues of D̆ could not all be computed.
    spectral_radius : float
        Largest spectral radius over the modes that were checked.
    worst_lambda : complex
        The eigenvalue of D̆ of the worst mode.
    how : str
    multiplicity : int
        The largest multiplicity of an eigenvalue of D̆ among those computed
        (a platoon with equal weights: N, one Jordan block).
    """

    stable: object
    spectral_radius: float
    worst_lambda: complex
    how: str
    multiplicity: int = 1


def directed_stability(problem, F, max_block=DENSE_BLOCK_MAX):
    """Decide stability of the network from the modes at the complex λ_i.

    Each mode is judged by the package's stability rule
    (:mod:`hinf_tracking.lti.stability`, through
    :meth:`~hinf_tracking.analysis.family.ModeFamily.is_stabilising`).

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like, shape (n*m0, m_y)
    max_block : int, optional
        See :func:`directed_eigenvalues`.

    Returns
    -------
    DirectedStability

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.directed import platoon_adjacency, directed_stability
    >>> prob = ht.paper_example().replace(adjacency=platoon_adjacency(50),
    ...                                   require_undirected=False)
    >>> directed_stability(prob, ht.PAPER_PRINTED["F"]).stable
    True
    """
    problem = as_problem(problem)
    F = as_gain(F, problem)
    ev, complete = directed_eigenvalues(problem.D_breve, max_block)
    lams, inverse = unique_eigenvalues(ev) if ev.size else (ev, np.zeros(0, int))
    multiplicity = int(np.bincount(inverse).max()) if ev.size else 1
    if lams.size:       # one batched eigen-solve gives both the verdict and the radii
        classes, poles, _ = ModeFamily(problem, F).classify(lams)
        radii = np.max(np.abs(poles), axis=1)
        modes_stable = bool(np.all(classes == STABLE))
    else:
        radii, modes_stable = np.zeros(1), True
    k = int(np.argmax(radii))
    worst = complex(lams[k]) if lams.size else complex("nan")
    if not complete:
        return DirectedStability(None if modes_stable else False, float(radii[k]), worst,
                                 "modes of the components up to max_block only", multiplicity)
    return DirectedStability(modes_stable, float(radii[k]), worst,
                             "every mode, eigenvalues by strongly connected component",
                             multiplicity)
