"""Benchmark follower graphs, built vectorised as sparse adjacency matrices.

Every generator returns a :class:`scipy.sparse.csr_matrix` of shape
``(n_followers + 1, n_followers + 1)`` in the package convention (see
:mod:`hinf_tracking.core.topology`): node 0 is the leader, ``adjacency[i, j] > 0``
means node i receives from node j, ``adjacency[i, 0]`` is the pinning gain
``c_i`` of follower i, the leader's row is zero and the follower block is
symmetric (undirected follower links, Assumption 1).

Every connected component of the follower graph gets at least one pinned
follower (Assumption 2: a spanning tree rooted at the leader); components that
the random pinning missed get their lowest-numbered follower pinned with the
same gain.  No Python loop runs over nodes or edges, so a million followers
take a few seconds.
"""


import numpy as np
import scipy.optimize as sopt
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
import scipy.spatial as spatial

from .._validation import as_fraction, as_positive_float, as_positive_int
from ..exceptions import ParameterError

__all__ = [
    "erdos_renyi_adjacency",
    "random_geometric_adjacency",
    "ring_adjacency",
    "grid_adjacency",
    "rgg_radius",
    "even_pins",
]


def _assemble(n, rows, cols, weight, pins, pin_weight):
    """CSR adjacency from undirected follower edges (0-based follower indices
    ``rows[k] < cols[k]``) and pinned followers, one pin added per unpinned
    component."""
    rows = np.asarray(rows, dtype=np.int64)
    cols = np.asarray(cols, dtype=np.int64)
    pins = np.asarray(pins, dtype=np.int64)
    graph = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
    ncomp, labels = csgraph.connected_components(graph, directed=False)
    pinned = np.zeros(ncomp, dtype=bool)
    pinned[labels[pins]] = True
    if not pinned.all():
        _, first = np.unique(labels, return_index=True)   # lowest node per label
        pins = np.union1d(pins, first[~pinned])
    i = np.concatenate([rows, cols, pins]) + 1
    j = np.concatenate([cols, rows, np.full(pins.size, -1)]) + 1
    w = np.concatenate([np.full(2 * rows.size, float(weight)),
                        np.full(pins.size, float(pin_weight))])
    adj = sp.csr_matrix((w, (i, j)), shape=(n + 1, n + 1))
    adj.sum_duplicates()
    return adj


def _random_pins(rng, n, pinned_fraction):
    count = int(round(pinned_fraction * n))
    return rng.choice(n, size=count, replace=False) if count else np.empty(0, int)


def erdos_renyi_adjacency(n_followers, mean_degree=6.0, pinned_fraction=0.01,
                          pin_weight=1.0, weight=1.0, seed=None):
    """Erdős–Rényi G(n, p) follower graph, ``p = mean_degree / (n - 1)``.

    The number of edges is drawn from its binomial law and that many distinct
    follower pairs are drawn uniformly, which is exactly G(n, p).

    Parameters
    ----------
    n_followers : int
        Number of followers n (the matrix has n + 1 rows, leader first).
    mean_degree : float
        Expected follower degree ``p (n - 1)``; must be below ``n - 1``.
    pinned_fraction : float
        Fraction of followers pinned to the leader, chosen uniformly
        (rounded; then one more pin in each component that has none).
    pin_weight, weight : float
        Pinning gain ``c_i`` and follower link weight.
    seed : int, numpy.random.Generator or None
        Passed to :func:`numpy.random.default_rng`.

    Returns
    -------
    scipy.sparse.csr_matrix
        Adjacency of shape ``(n_followers + 1, n_followers + 1)``.

    Raises
    ------
    InputTypeError, ParameterError
        A non-numeric or out-of-range argument (the message names it).

    Examples
    --------
    >>> from hinf_tracking.core.graphs import erdos_renyi_adjacency
    >>> adj = erdos_renyi_adjacency(1000, seed=1)
    >>> adj.shape, adj[0].nnz
    ((1001, 1001), 0)
    >>> bool(abs(adj[1:, 1:] - adj[1:, 1:].T).max() == 0)
    True
    """
    n = as_positive_int(n_followers, "n_followers")
    mean_degree = as_positive_float(mean_degree, "mean_degree")
    pinned_fraction = as_fraction(pinned_fraction, "pinned_fraction")
    pin_weight = as_positive_float(pin_weight, "pin_weight")
    weight = as_positive_float(weight, "weight")
    if n > 1 and mean_degree >= n - 1:
        raise ParameterError(
            f"mean_degree must be below n_followers - 1 = {n - 1}, got {mean_degree}")
    rng = np.random.default_rng(seed)
    if n == 1:
        return _assemble(1, [], [], weight, [0], pin_weight)
    npairs = n * (n - 1) // 2
    m = int(rng.binomial(npairs, mean_degree / (n - 1)))
    # distinct pairs drawn with replacement are, given their number, a uniform
    # subset; a uniform m-subset of a uniform subset is a uniform m-subset
    keys = np.empty(0, dtype=np.int64)
    while keys.size < m:            # a few rounds at most
        need = m - keys.size
        i = rng.integers(0, n, size=need + need // 10 + 16, dtype=np.int64)
        j = rng.integers(0, n, size=i.size, dtype=np.int64)
        keep = i != j
        lo, hi = np.minimum(i[keep], j[keep]), np.maximum(i[keep], j[keep])
        keys = np.sort(np.concatenate([keys, lo * n + hi]))   # sorted unique
        keys = keys[np.concatenate([[True], keys[1:] != keys[:-1]])]
    if keys.size > m:
        keys = keys[rng.choice(keys.size, size=m, replace=False)]
    return _assemble(n, keys // n, keys % n, weight, _random_pins(rng, n, pinned_fraction),
                     pin_weight)


def rgg_radius(n_followers, mean_degree):
    """Connection radius giving the expected degree `mean_degree` in the unit square.

    Two uniform points of the unit square are closer than ``r <= 1`` with
    probability ``π r² - 8 r³ / 3 + r⁴ / 2`` (boundary effects included), so the
    radius solves ``(n - 1) (π r² - 8 r³ / 3 + r⁴ / 2) = mean_degree``.

    Parameters
    ----------
    n_followers : int
    mean_degree : float
        Must be below ``n_followers - 1``.

    Returns
    -------
    float

    Raises
    ------
    ParameterError
        `mean_degree` not below ``n_followers - 1``.

    Examples
    --------
    >>> from hinf_tracking.core.graphs import rgg_radius
    >>> round(rgg_radius(10**4, 6.0), 4)
    0.0139
    """
    n = as_positive_int(n_followers, "n_followers")
    mean_degree = as_positive_float(mean_degree, "mean_degree")
    if mean_degree >= n - 1:
        raise ParameterError(
            f"mean_degree must be below n_followers - 1 = {n - 1}, got {mean_degree}")
    target = mean_degree / (n - 1)

    def prob(r):
        return np.pi * r ** 2 - 8.0 * r ** 3 / 3.0 + r ** 4 / 2.0 - target

    return float(sopt.brentq(prob, 0.0, 1.0, xtol=1e-15, rtol=1e-14))


def random_geometric_adjacency(n_followers, mean_degree=6.0, pinned_fraction=0.01,
                               pin_weight=1.0, weight=1.0, seed=None):
    """Random geometric follower graph: uniform points in the unit square,
    linked when closer than the radius of :func:`rgg_radius`.

    Parameters
    ----------
    n_followers : int
    mean_degree : float
        Expected follower degree (boundary effects included).
    pinned_fraction : float
        Fraction of followers pinned to the leader, chosen uniformly; then one
        more pin in each component that has none.
    pin_weight, weight : float
        Pinning gain and follower link weight.
    seed : int, numpy.random.Generator or None
        Passed to :func:`numpy.random.default_rng`.

    Returns
    -------
    scipy.sparse.csr_matrix

    Raises
    ------
    InputTypeError, ParameterError
        A non-numeric or out-of-range argument (the message names it).

    Examples
    --------
    >>> from hinf_tracking.core.graphs import random_geometric_adjacency
    >>> adj = random_geometric_adjacency(2000, seed=0)
    >>> adj.shape
    (2001, 2001)
    >>> 5.0 < adj[1:, 1:].nnz / 2000 < 7.0
    True
    """
    n = as_positive_int(n_followers, "n_followers")
    mean_degree = as_positive_float(mean_degree, "mean_degree")
    pinned_fraction = as_fraction(pinned_fraction, "pinned_fraction")
    pin_weight = as_positive_float(pin_weight, "pin_weight")
    weight = as_positive_float(weight, "weight")
    rng = np.random.default_rng(seed)
    if n == 1:
        return _assemble(1, [], [], weight, [0], pin_weight)
    radius = rgg_radius(n, mean_degree)
    points = rng.random((n, 2))
    pairs = spatial.cKDTree(points).query_pairs(radius, output_type="ndarray")
    return _assemble(n, pairs[:, 0], pairs[:, 1], weight,
                     _random_pins(rng, n, pinned_fraction), pin_weight)


def ring_adjacency(n_followers, n_pins=1, pin_weight=1.0, weight=1.0, closed=True):
    """Followers on a ring (or a path when ``closed=False``) with evenly spaced pins.

    Followers ``0, n/k, 2n/k, ...`` (0-based, rounded down; ``k = n_pins``) hear
    the leader with gain `pin_weight`.  A small `pin_weight` gives
    ``λ_max`` of D̆ very close to 1: for one pin on a ring of n followers,
    ``1 - λ_max ≈ pin_weight / (n κ)``.

    Parameters
    ----------
    n_followers : int
    n_pins : int
        Number of pinned followers, ``1 <= n_pins <= n_followers``.
    pin_weight, weight : float
        Pinning gain and link weight.
    closed : bool
        Ring (True) or path (False).

    Returns
    -------
    scipy.sparse.csr_matrix

    Raises
    ------
    InputTypeError, ParameterError
        A non-numeric or out-of-range argument (the message names it).

    Examples
    --------
    >>> from hinf_tracking.core.graphs import ring_adjacency
    >>> adj = ring_adjacency(4, n_pins=2, pin_weight=0.5)
    >>> adj.toarray()
    array([[0. , 0. , 0. , 0. , 0. ],
           [0.5, 0. , 1. , 0. , 1. ],
           [0. , 1. , 0. , 1. , 0. ],
           [0.5, 0. , 1. , 0. , 1. ],
           [0. , 1. , 0. , 1. , 0. ]])
    """
    n = as_positive_int(n_followers, "n_followers")
    pins = even_pins(n, n_pins, "n_followers")
    pin_weight = as_positive_float(pin_weight, "pin_weight")
    weight = as_positive_float(weight, "weight")
    rows = np.arange(n - 1, dtype=np.int64)
    cols = rows + 1
    if closed and n > 2:
        rows, cols = np.append(rows, 0), np.append(cols, n - 1)
    return _assemble(n, rows, cols, weight, pins, pin_weight)


def even_pins(n, n_pins, limit):
    """Evenly spaced pinned followers: ``0, n/k, 2n/k, ...`` (0-based, rounded down).

    Parameters
    ----------
    n : int
        Number of followers.
    n_pins : int
        ``k``, with ``1 <= k <= n``.
    limit : str
        How the error message names n (e.g. ``"n_followers"``).

    Returns
    -------
    ndarray of int64

    Raises
    ------
    InputTypeError, ParameterError
        `n_pins` not a positive integer, or above n.

    Examples
    --------
    >>> from hinf_tracking.core.graphs import even_pins
    >>> even_pins(10, 3, "n_followers").tolist()
    [0, 3, 6]
    """
    k = as_positive_int(n_pins, "n_pins")
    if k > n:
        raise ParameterError(f"n_pins must be at most {limit} = {n}, got {k}")
    return (np.arange(k, dtype=np.int64) * n) // k


def grid_adjacency(rows, cols, n_pins=1, pin_weight=1.0, weight=1.0):
    """Followers on a ``rows x cols`` grid (4-neighbour links), row-major order.

    Grids have repeated eigenvalues when the pins respect a symmetry (one pin
    at the corner of a square grid does).  Pins are the followers
    ``0, n/k, 2n/k, ...`` of the row-major numbering (``n = rows cols``,
    ``k = n_pins``).

    Parameters
    ----------
    rows, cols : int
    n_pins : int
    pin_weight, weight : float

    Returns
    -------
    scipy.sparse.csr_matrix

    Raises
    ------
    InputTypeError, ParameterError
        A non-numeric or out-of-range argument (the message names it).

    Examples
    --------
    >>> from hinf_tracking.core.graphs import grid_adjacency
    >>> adj = grid_adjacency(2, 3)
    >>> adj.shape, int(adj[1:, 1:].nnz // 2)
    ((7, 7), 7)
    """
    r = as_positive_int(rows, "rows")
    c = as_positive_int(cols, "cols")
    n = r * c
    pins = even_pins(n, n_pins, "rows * cols")
    pin_weight = as_positive_float(pin_weight, "pin_weight")
    weight = as_positive_float(weight, "weight")
    idx = np.arange(n, dtype=np.int64).reshape(r, c)
    src = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel()])
    dst = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel()])
    return _assemble(n, src, dst, weight, pins, pin_weight)
