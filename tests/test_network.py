"""NetworkClosedLoop: the Kronecker system against Theorem 1's modes."""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, strategies as st

import hinf_tracking as ht
from hinf_tracking.exceptions import TheoremNotApplicableError

from conftest import leader_problem, ring_adjacency
from test_topology import undirected_graphs


def test_system_is_eq_error_dynamics(paper, paper_F):
    net = ht.NetworkClosedLoop(paper, paper_F)
    sys = net.system
    # block (i, j) of the state matrix, built entry by entry from the paper
    Ah, Ct = np.array(ht.PAPER_LEADER_A), np.array([[0.0, 0.0, 1.0]])
    D = paper.D_breve
    for i in range(4):
        for j in range(4):
            blk = sys.A[3 * i:3 * i + 3, 3 * j:3 * j + 3]
            want = (Ah if i == j else 0) - ((i == j) - D[i, j]) * paper_F @ Ct
            np.testing.assert_allclose(blk, want, atol=1e-14)
    np.testing.assert_allclose(sys.B, np.kron(np.eye(4), [[0], [0], [1.5]]))
    np.testing.assert_allclose(sys.C, np.kron(np.eye(4), 0.15 * np.eye(3)))
    np.testing.assert_allclose(net.A_sparse.toarray(), sys.A, atol=1e-14)


def test_paper_gain_agreement(paper, paper_F):
    net = ht.NetworkClosedLoop(paper, paper_F)
    a = net.agreement()
    assert a.theorem1_applies
    assert a.relative_gap <= 1e-6
    assert net.hinfnorm("modes")[0] == pytest.approx(net.hinfnorm("direct")[0], rel=1e-6)
    assert net.hinfnorm()[0] == pytest.approx(a.max_mode_norm)


def test_system_not_built_for_modes(paper, paper_F):
    net = ht.NetworkClosedLoop(paper, paper_F)
    net.hinfnorm("modes")
    assert "system" not in net.__dict__


@st.composite
def gains(draw):
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    F = np.array(ht.PAPER_PRINTED["F"]) * (1 + 0.5 * rng.standard_normal((3, 1)))
    return F


@given(undirected_graphs(max_followers=7), gains())
def test_network_norm_equals_max_mode_norm(graph, F):
    A, h = graph
    prob = leader_problem(A, h=h)
    net = ht.NetworkClosedLoop(prob, F)
    a = net.agreement()
    direct = net.hinfnorm("direct")[0]
    modes = net.hinfnorm("modes")[0]
    if np.isinf(direct) or np.isinf(modes):
        assert np.isinf(direct) and np.isinf(modes)
    else:
        assert modes == pytest.approx(direct, rel=1e-6)
        assert a.relative_gap <= 1e-6


@given(st.integers(0, 2**31 - 1), undirected_graphs(max_followers=5))
def test_random_leader_random_gain(seed, graph):
    rng = np.random.default_rng(seed)
    A, h = graph
    order, m_y = int(rng.integers(2, 5)), int(rng.integers(1, 3))
    Ah = rng.standard_normal((order, order))
    Ah *= 0.9 / np.max(np.abs(np.linalg.eigvals(Ah)))
    E = rng.standard_normal((m_y, 1))
    prob = ht.TrackingProblem(Ah, 1, [[0.1]], rng.standard_normal((1, 2)), A, E,
                              rng.standard_normal((2, order)), h=h)
    F = 0.2 * rng.standard_normal((order, m_y))
    net = ht.NetworkClosedLoop(prob, F)
    d, m = net.hinfnorm("direct")[0], net.hinfnorm("modes")[0]
    assert (np.isinf(d) and np.isinf(m)) or m == pytest.approx(d, rel=1e-6)


def test_directed_counterexample(paper_F):
    # leader -> 1 -> 2, a one-way chain: D̆ is a non-normal Jordan block
    A = np.zeros((3, 3))
    A[1, 0] = 1.0
    A[2, 1] = 1.0
    prob = leader_problem(A, require_undirected=False)
    net = ht.NetworkClosedLoop(prob, paper_F)
    a = net.agreement()
    assert not a.theorem1_applies
    assert np.all(np.isfinite(a.mode_norms))
    assert a.network_norm > a.max_mode_norm * 1.1      # the modes underestimate
    assert net.hinfnorm()[0] == pytest.approx(a.network_norm)   # auto -> direct
    with pytest.raises(TheoremNotApplicableError, match="symmetric"):
        net.hinfnorm("modes")


def test_sparse_problem_moderate_N_agrees(paper_F):
    prob = leader_problem(sp.csr_matrix(ring_adjacency(60)))
    net = ht.NetworkClosedLoop(prob, paper_F)
    assert net.agreement().relative_gap <= 1e-6


def test_bad_method(paper, paper_F):
    with pytest.raises(ValueError, match="method must be one of"):
        ht.NetworkClosedLoop(paper, paper_F).hinfnorm("fast")
