"""The periodic (Bloch) route of the directed network norm (hinf_tracking.directed.periodic).

The reference is AB13DD on the dense stacked system (conftest.stacked_ab13dd); no number is
copied from the paper or the issue.
"""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings, strategies as st

import hinf_tracking as ht
from conftest import stacked_ab13dd
from hinf_tracking.directed import (directed_network_norm, directed_ring_adjacency,
                                    platoon_adjacency, random_directed_adjacency)
from hinf_tracking.directed.periodic import cyclic_period, periodic_norm
from hinf_tracking.exceptions import ParameterError

PAPER = ht.paper_example()
F_PAPER = np.array(ht.PAPER_PRINTED["F"], dtype=float).reshape(-1, 1)


def _problem(adj):
    return PAPER.replace(adjacency=adj, require_undirected=False)



def _periodic_digraph(period, blocks, seed):
    """A random digraph of ``period * blocks`` followers, unchanged by i -> i + period:
    each follower hears two random others (the same offsets in every block), its
    predecessor (a ring: a spanning tree from any pin), and one pin per block."""
    rng = np.random.default_rng(seed)
    n = period * blocks
    adj = np.zeros((n + 1, n + 1))
    offsets = rng.integers(1, n, size=(period, 2))
    weights = rng.uniform(0.3, 2.0, size=(period, 3))
    pin = rng.integers(0, period)
    for i in range(n):
        a = i % period
        for off, w in zip((1, *offsets[a]), weights[a]):
            adj[1 + i, 1 + (i - off) % n] += w
        if a == pin:
            adj[1 + i, 0] = 1.0
    return sp.csr_matrix(adj)


def test_period_is_detected():
    assert cyclic_period(_problem(directed_ring_adjacency(40, n_pins=4)).D_breve) == 10
    assert cyclic_period(_problem(directed_ring_adjacency(40, n_pins=8)).D_breve) == 5
    assert cyclic_period(_problem(directed_ring_adjacency(40, n_pins=3)).D_breve) is None
    assert cyclic_period(_problem(platoon_adjacency(40)).D_breve) is None
    rand = random_directed_adjacency(40, in_degree=3, pinned_fraction=0.1, seed=1)
    assert cyclic_period(_problem(rand).D_breve) is None


@settings(max_examples=8, deadline=None)
@given(period=st.integers(1, 6), blocks=st.integers(2, 6), seed=st.integers(0, 2 ** 16),
       scale=st.floats(0.5, 1.5))
def test_generated_periodic_digraphs_match_ab13dd(period, blocks, seed, scale):
    """Random weights and offsets, complex Bloch blocks, gains off the printed one."""
    prob = _problem(_periodic_digraph(period, blocks, seed))
    p = cyclic_period(prob.D_breve)
    assert p is not None and period % p == 0
    F = F_PAPER * scale
    value, _, systems = periodic_norm(prob, F, p)
    assert systems == prob.n_followers // p // 2 + 1
    ref = stacked_ab13dd(prob, F)
    if np.isinf(ref):
        assert np.isinf(value)
    else:
        assert value == pytest.approx(ref, rel=1e-8)


def test_auto_takes_the_periodic_route():
    prob = _problem(directed_ring_adjacency(60, n_pins=6))
    res = directed_network_norm(prob, F_PAPER)
    assert res.route == "periodic" and res.kind == "exact"
    assert res.value == pytest.approx(stacked_ab13dd(prob, F_PAPER), rel=1e-8)


def test_route_periodic_refuses_other_graphs():
    with pytest.raises(ParameterError, match="periodic"):
        directed_network_norm(_problem(platoon_adjacency(40)), F_PAPER, route="periodic")


def test_unstable_periodic_network_is_inf():
    prob = _problem(directed_ring_adjacency(60, n_pins=6))
    res = directed_network_norm(prob, 40 * F_PAPER, route="periodic")
    assert res.value == np.inf and res.route == "periodic"


def test_the_real_bloch_systems_stay_real():
    """k = 0 and k = m/2 have phases ±1: their Bloch blocks must be exactly real, or
    AB13DD runs on a real form of twice the order (a review: a 128-follower ring
    with period 64 took longer than the direct route)."""
    from hinf_tracking.directed.periodic import _bloch_blocks

    prob = _problem(directed_ring_adjacency(12, n_pins=3))      # p = 4, m = 3
    prob6 = _problem(directed_ring_adjacency(24, n_pins=6))     # p = 4, m = 6
    for pr, m in ((prob, 3), (prob6, 6)):
        blocks = _bloch_blocks(pr.D_breve, 4)
        assert np.all(blocks[0].imag == 0)
        assert (m % 2 == 1) or np.all(blocks[m // 2].imag == 0)
    res = directed_network_norm(prob6, F_PAPER, route="periodic")
    assert res.value == pytest.approx(stacked_ab13dd(prob6, F_PAPER), rel=1e-8)
