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


# --- directed follower graphs: the direct route equals the stacked system's norm -----
def _chain(n_followers, weight=1.0):
    """Leader -> 1 -> 2 -> ... -> n, each follower hearing only its predecessor: with
    equal weights D̆ is one Jordan block (defective), the predecessor-following platoon."""
    A = np.zeros((n_followers + 1, n_followers + 1))
    A[1, 0] = 1.0
    for i in range(2, n_followers + 1):
        A[i, i - 1] = weight
    return A


def _random_digraph(n_followers, seed, p=0.3):
    """A random directed follower graph with a spanning tree rooted at the leader."""
    rng = np.random.default_rng(seed)
    N = n_followers + 1
    A = np.where(rng.random((N, N)) < p, rng.uniform(0.5, 2.0, (N, N)), 0.0)
    np.fill_diagonal(A, 0.0)
    A[0, :] = 0.0
    for i in range(1, N):                      # a random tree: i hears an earlier node
        A[i, rng.integers(0, i)] = rng.uniform(0.5, 2.0)
    return A


def _stacked_references(net):
    """References for the stacked system, neither of which uses our stability rule:
    SLICOT AB13DD called directly (no scaling, no balancing), the largest eigenvalue
    modulus, and a refined sweep of σ_max (plain LU solves: a lower bound that must
    reach the norm)."""
    import scipy.optimize as opt
    from slycot import ab13dd

    sys = net.system
    A, B, C, D = (np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    raw = ab13dd("D", "I", "S", "Z", n, B.shape[1], C.shape[0], A, np.eye(n), B, C, D,
                 1e-10)[0]
    ev = np.linalg.eigvals(A)

    def sigma(w):
        G = C @ np.linalg.solve(np.exp(1j * w) * np.eye(n) - A, B)
        return np.linalg.svd(G, compute_uv=False)[0]

    grid = np.unique(np.concatenate([[0.0], np.geomspace(1e-6, np.pi, 300),
                                     np.abs(np.angle(ev[np.abs(ev) > 0.99]))]))
    vals = np.array([sigma(w) for w in grid])
    sweep = float(np.max(vals))
    for k in np.argsort(vals)[-3:]:
        lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
        res = opt.minimize_scalar(lambda w: -sigma(w), bounds=(lo, hi), method="bounded",
                                  options={"xatol": 1e-10})
        sweep = max(sweep, -res.fun)
    return float(raw), float(np.max(np.abs(ev))), sweep


@pytest.mark.parametrize("make", [
    lambda: _chain(3), lambda: _chain(12), lambda: _chain(40),          # defective D̆
    lambda: _chain(8, weight=0.7),
    lambda: _random_digraph(6, 0), lambda: _random_digraph(15, 1),
    lambda: _random_digraph(30, 2),
])
def test_directed_network_norm_equals_the_stacked_system(paper_F, make, rtol=1e-6):
    prob = leader_problem(make(), require_undirected=False)
    assert not prob.is_undirected
    net = ht.NetworkClosedLoop(prob, 0.3 * paper_F)
    raw, rho, sweep = _stacked_references(net)
    assert rho < 1                                  # stable (the paper's leader has a
    norm, _ = net.hinfnorm()                        # Jordan block at 1: modes are near it)
    assert np.isfinite(norm)
    assert norm >= raw * (1 - 1e-9)                 # never below plain AB13DD
    # the refined sweep reaches it (σ_max near the circle is only known to ~1e-6 here)
    assert sweep <= norm * (1 + rtol) and sweep >= norm * (1 - rtol)


@pytest.mark.slow
@pytest.mark.parametrize("make", [lambda: _chain(150), lambda: _random_digraph(150, 3, p=0.03)])
def test_directed_network_norm_equals_the_stacked_system_150_followers(paper_F, make):
    # faster twin: test_directed_network_norm_equals_the_stacked_system (up to 40).
    # On the 150-chain plain AB13DD is 2.5 % low (1.8052e7 against 1.8499e7, which
    # the sweep confirms to 2.5e-6: σ_max evaluations at a norm of 1.8e7 scatter by
    # ~3e-6); hinfnorm balances the realisation before AB13DD
    test_directed_network_norm_equals_the_stacked_system(paper_F, make, rtol=1e-5)
