"""Benchmark graph generators: convention, symmetry, pinning, sizes, errors."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph

from hinf_tracking import graphs, topology
from hinf_tracking.exceptions import InputTypeError, ParameterError


def _check_convention(adj, n):
    assert sp.isspmatrix_csr(adj) or sp.issparse(adj)
    assert adj.shape == (n + 1, n + 1)
    assert adj[0].nnz == 0                        # the leader only sends
    assert np.all(adj.diagonal() == 0)
    block = adj[1:, 1:]
    assert abs(block - block.T).max() == 0 if block.nnz else True
    topology.check_assumptions(topology.as_adjacency(adj))   # Assumption 2


@pytest.mark.parametrize("make", [graphs.erdos_renyi_adjacency,
                                  graphs.random_geometric_adjacency])
def test_random_graphs_convention_degree_and_pins(make):
    n = 5000
    adj = make(n, seed=3)
    _check_convention(adj, n)
    mean_deg = adj[1:, 1:].nnz / n
    assert 5.6 < mean_deg < 6.4
    pins = adj[1:, 0].nnz
    ncomp, labels = csgraph.connected_components(adj[1:, 1:], directed=False)
    assert pins >= round(0.01 * n)
    assert pins <= round(0.01 * n) + ncomp
    assert np.all(adj[1:, 0].data == 1.0)


def test_seed_reproducible_and_varies():
    a = graphs.erdos_renyi_adjacency(2000, seed=7)
    b = graphs.erdos_renyi_adjacency(2000, seed=7)
    c = graphs.erdos_renyi_adjacency(2000, seed=8)
    assert (a != b).nnz == 0
    assert (a != c).nnz > 0
    rng = np.random.default_rng(1)
    assert graphs.random_geometric_adjacency(500, seed=rng).shape == (501, 501)


def test_er_edge_count_matches_binomial_law():
    n, d = 20000, 6.0
    counts = [graphs.erdos_renyi_adjacency(n, d, seed=s)[1:, 1:].nnz // 2 for s in range(3)]
    mean = d * n / 2
    assert all(abs(c - mean) < 5 * np.sqrt(mean) for c in counts)


def test_rgg_radius_formula():
    r = graphs.rgg_radius(10**4, 6.0)
    p = np.pi * r**2 - 8 * r**3 / 3 + r**4 / 2
    assert (10**4 - 1) * p == pytest.approx(6.0, rel=1e-12)


def test_ring_and_path_structure():
    adj = graphs.ring_adjacency(10, n_pins=3, pin_weight=1e-4)
    _check_convention(adj, 10)
    assert sorted(adj[1:, 0].nonzero()[0].tolist()) == [0, 3, 6]
    assert np.allclose(adj[1:, 0].data, 1e-4)
    deg = np.asarray((adj[1:, 1:] > 0).sum(axis=1)).ravel()
    assert np.all(deg == 2)
    path = graphs.ring_adjacency(10, closed=False)
    deg = np.asarray((path[1:, 1:] > 0).sum(axis=1)).ravel()
    assert deg.tolist() == [1] + [2] * 8 + [1]


def test_grid_structure():
    adj = graphs.grid_adjacency(4, 5, n_pins=2)
    _check_convention(adj, 20)
    assert adj[1:, 1:].nnz == 2 * (4 * 4 + 3 * 5)


def test_unpinned_components_get_a_pin():
    # pinned_fraction = 0: one pin per component, at its lowest node
    adj = graphs.erdos_renyi_adjacency(3000, mean_degree=1.0, pinned_fraction=0.0, seed=2)
    ncomp, labels = csgraph.connected_components(adj[1:, 1:], directed=False)
    pins = adj[1:, 0].nonzero()[0]
    assert pins.size == ncomp
    assert np.unique(labels[pins]).size == ncomp
    topology.check_assumptions(topology.as_adjacency(adj))


def test_single_follower():
    for make in (graphs.erdos_renyi_adjacency, graphs.random_geometric_adjacency):
        adj = make(1, mean_degree=0.5, seed=0) if make is graphs.random_geometric_adjacency \
            else make(1, seed=0)
        assert adj.toarray().tolist() == [[0.0, 0.0], [1.0, 0.0]]


@pytest.mark.parametrize("call, name", [
    (lambda: graphs.erdos_renyi_adjacency(0), "n_followers"),
    (lambda: graphs.erdos_renyi_adjacency(10, mean_degree=9), "mean_degree"),
    (lambda: graphs.erdos_renyi_adjacency(10, pinned_fraction=1.5), "pinned_fraction"),
    (lambda: graphs.random_geometric_adjacency(10, pin_weight=-1), "pin_weight"),
    (lambda: graphs.ring_adjacency(5, n_pins=6), "n_pins"),
    (lambda: graphs.grid_adjacency(2, 2, n_pins=5), "n_pins"),
    (lambda: graphs.rgg_radius(5, 10.0), "mean_degree"),
])
def test_errors_name_the_argument(call, name):
    with pytest.raises(ParameterError, match=name):
        call()


def test_type_errors():
    with pytest.raises(InputTypeError, match="n_followers"):
        graphs.ring_adjacency(2.5)
    with pytest.raises(InputTypeError, match="pinned_fraction"):
        graphs.erdos_renyi_adjacency(10, pinned_fraction="a")


@pytest.mark.slow
def test_million_followers_fast():
    import time
    for make in (graphs.erdos_renyi_adjacency, graphs.random_geometric_adjacency):
        t = time.perf_counter()
        adj = make(10**6, seed=0)
        assert time.perf_counter() - t < 30
        assert adj.shape == (10**6 + 1, 10**6 + 1)
