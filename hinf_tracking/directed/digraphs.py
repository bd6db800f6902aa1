"""Directed follower graphs: platoons, directed rings and random digraphs.

Every generator returns a :class:`scipy.sparse.csr_matrix` of shape
``(n_followers + 1, n_followers + 1)`` in the package convention (see
:mod:`hinf_tracking.core.topology`): node 0 is the leader, ``adjacency[i, j] > 0``
means node i receives from node j, and ``adjacency[i, 0]`` is the pinning gain
of follower i.  Unlike :mod:`hinf_tracking.core.graphs`, the follower block is
*not* symmetric: pass the result to ``TrackingProblem(...,
require_undirected=False)``.  Every generator gives a graph with a directed
spanning tree rooted at the leader (Assumption 2).
"""

import numpy as np
import scipy.sparse as sp

from .._validation import as_flag, as_fraction, as_positive_float, as_positive_int
from ..core.graphs import even_pins
from ..exceptions import ParameterError

__all__ = ["platoon_adjacency", "directed_ring_adjacency", "random_directed_adjacency"]


def _csr(n, rows, cols, weights):
    """CSR adjacency of n followers from 1-based (receiver, sender) pairs."""
    adj = sp.csr_matrix((np.asarray(weights, dtype=float),
                         (np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64))),
                        shape=(n + 1, n + 1))
    adj.sum_duplicates()
    return adj


def platoon_adjacency(n_cars, weight=1.0, *, bidirectional=False, back_weight=None):
    """A vehicle platoon: car i hears car i - 1, car 1 hears the leader.

    Parameters
    ----------
    n_cars : int
        Number of followers (cars behind the leader).
    weight : float, optional
        Weight of each predecessor link (and of car 1's pin).
    bidirectional : bool, optional
        Car i also hears car i + 1 (a bidirectional platoon, undirected when
        ``back_weight`` equals ``weight``).
    back_weight : float, optional
        Weight of the links from the car behind (default `weight`).

    Returns
    -------
    scipy.sparse.csr_matrix

    Raises
    ------
    InputTypeError, ParameterError
        A non-numeric or out-of-range argument (the message names it).

    Examples
    --------
    >>> from hinf_tracking.directed.digraphs import platoon_adjacency
    >>> platoon_adjacency(3).toarray()
    array([[0., 0., 0., 0.],
           [1., 0., 0., 0.],
           [0., 1., 0., 0.],
           [0., 0., 1., 0.]])
    """
    n = as_positive_int(n_cars, "n_cars")
    w = as_positive_float(weight, "weight")
    both = as_flag(bidirectional, "bidirectional")
    wb = w if back_weight is None else as_positive_float(back_weight, "back_weight")
    rows = np.arange(1, n + 1)
    cols = rows - 1
    weights = np.full(n, w)
    if both and n > 1:
        rows = np.concatenate([rows, np.arange(1, n)])
        cols = np.concatenate([cols, np.arange(2, n + 1)])
        weights = np.concatenate([weights, np.full(n - 1, wb)])
    return _csr(n, rows, cols, weights)


def directed_ring_adjacency(n_followers, n_pins=1, weight=1.0, pin_weight=1.0):
    """A directed ring: follower i hears follower i - 1 (and follower 1 hears n).

    Pins are the followers ``1, 1 + n/k, 1 + 2n/k, ...`` (1-based, rounded
    down, ``k = n_pins``).

    Parameters
    ----------
    n_followers : int
        At least 2.
    n_pins : int, optional
        ``1 <= n_pins <= n_followers``.
    weight, pin_weight : float, optional

    Returns
    -------
    scipy.sparse.csr_matrix

    Raises
    ------
    InputTypeError, ParameterError

    Examples
    --------
    >>> from hinf_tracking.directed.digraphs import directed_ring_adjacency
    >>> directed_ring_adjacency(3).toarray()
    array([[0., 0., 0., 0.],
           [1., 0., 0., 1.],
           [0., 1., 0., 0.],
           [0., 0., 1., 0.]])
    """
    n = as_positive_int(n_followers, "n_followers")
    if n < 2:
        raise ParameterError(f"a directed ring needs n_followers >= 2, got {n}")
    pins = even_pins(n, n_pins, "n_followers") + 1          # 1-based node indices
    w = as_positive_float(weight, "weight")
    wp = as_positive_float(pin_weight, "pin_weight")
    node = np.arange(1, n + 1)
    pred = np.where(node == 1, n, node - 1)
    rows = np.concatenate([node, pins])
    cols = np.concatenate([pred, np.zeros(pins.size, dtype=np.int64)])
    return _csr(n, rows, cols, np.concatenate([np.full(n, w), np.full(pins.size, wp)]))


def random_directed_adjacency(n_followers, in_degree=3, pinned_fraction=0.01, weight=1.0,
                              pin_weight=1.0, seed=None):
    """A random digraph: each follower hears about `in_degree` others, plus a chain.

    Follower i (1-based) hears follower i - 1 (the chain, which reaches every
    follower from follower 1, so the graph has a spanning tree rooted at the
    leader) and ``in_degree - 1`` further followers drawn uniformly (repeats and
    self-draws are dropped, so the mean in-degree is slightly below
    `in_degree`).  Follower 1 and a random `pinned_fraction` of the others
    hear the leader.  No Python loop runs over nodes.

    Parameters
    ----------
    n_followers : int
    in_degree : int, optional
        At least 1.
    pinned_fraction : float, optional
        In [0, 1].
    weight, pin_weight : float, optional
    seed : int or numpy.random.Generator, optional

    Returns
    -------
    scipy.sparse.csr_matrix

    Raises
    ------
    InputTypeError, ParameterError

    Examples
    --------
    >>> from hinf_tracking.directed.digraphs import random_directed_adjacency
    >>> adj = random_directed_adjacency(100, seed=1)
    >>> adj.shape, bool(adj[1, 0] > 0)
    ((101, 101), True)
    """
    n = as_positive_int(n_followers, "n_followers")
    d = as_positive_int(in_degree, "in_degree")
    frac = as_fraction(pinned_fraction, "pinned_fraction")
    w = as_positive_float(weight, "weight")
    wp = as_positive_float(pin_weight, "pin_weight")
    rng = np.random.default_rng(seed)
    node = np.arange(2, n + 1)
    rows = [node]
    cols = [node - 1]
    if d > 1 and n > 1:
        extra_rows = np.repeat(np.arange(1, n + 1), d - 1)
        extra_cols = rng.integers(1, n + 1, size=extra_rows.size)
        keep = extra_rows != extra_cols
        rows.append(extra_rows[keep])
        cols.append(extra_cols[keep])
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    pair = np.unique(rows * (n + 1) + cols)             # drop repeated draws
    rows, cols = pair // (n + 1), pair % (n + 1)
    count = int(round(frac * n))
    pins = np.union1d([1], rng.choice(np.arange(1, n + 1), size=count, replace=False))
    return _csr(n, np.concatenate([rows, pins]),
                np.concatenate([cols, np.zeros(pins.size, dtype=np.int64)]),
                np.concatenate([np.full(rows.size, w), np.full(pins.size, wp)]))
