"""The agents' own equations against the network error dynamics."""

import control as ct
import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import assume, given, settings, strategies as st

import hinf_tracking as ht
from hinf_tracking.exceptions import DimensionError, NonFiniteError

from conftest import leader_problem, path_adjacency
from test_topology import undirected_graphs


def network_response(prob, F, rho0, w):
    """ρ(k) of NetworkClosedLoop.system, by control.forced_response."""
    sys = ht.NetworkClosedLoop(prob, F).system
    steps = w.shape[0]
    U = np.zeros((sys.ninputs, steps + 1))
    U[:, :steps] = w.reshape(steps, -1).T
    resp = ct.forced_response(sys, T=np.arange(steps + 1), U=U, X0=rho0.ravel(),
                              return_x=True)
    return resp.states.T.reshape(steps + 1, prob.n_followers, prob.order)


@pytest.mark.parametrize("sparse_graph", [False, True])
def test_agents_reproduce_error_dynamics(paper, paper_F, sparse_graph):
    prob = leader_problem(sp.csr_matrix(ht.PAPER_ADJACENCY)) if sparse_graph else paper
    rng = np.random.default_rng(1)
    steps = 300
    theta0 = rng.standard_normal(3)
    x0 = rng.standard_normal((4, 1))
    z0 = rng.standard_normal((4, 2, 1))
    w = ht.paper_disturbance(prob, steps)
    sim = ht.simulate(prob, paper_F, steps, theta0, x0, z0, disturbance=w)
    rho_net = network_response(prob, paper_F, sim.rho[0], w)
    np.testing.assert_allclose(sim.rho, rho_net, atol=1e-9 * max(1, np.abs(rho_net).max()))
    np.testing.assert_allclose(sim.e, sim.rho @ prob.C.T)
    # the leader follows (1) and ζ stacks (z, x)
    np.testing.assert_allclose(sim.theta[1], prob.leader_A @ theta0)
    np.testing.assert_allclose(sim.zeta[:, :, 2], sim.x[:, :, 0])


def test_multi_block_leader_and_multichannel(paper_F):
    # n = 2 blocks of size m0 = 2, two sensed outputs, two disturbance channels
    rng = np.random.default_rng(7)
    Ah = np.array([[1.0, 0.1, 0, 0], [0, 1.0, 0, 0], [0.2, 0, 0.9, 0.1], [0, 0.3, 0, 0.8]])
    prob = ht.TrackingProblem(Ah, 2, rng.standard_normal((2, 2)), rng.standard_normal((2, 2)),
                              path_adjacency(4), np.eye(2), np.eye(4), h=0.5)
    F = 0.3 * rng.standard_normal((4, 2))
    steps = 60
    w = rng.standard_normal((steps, 4, 2))
    sim = ht.simulate(prob, F, steps, rng.standard_normal(4), rng.standard_normal((4, 2)),
                      rng.standard_normal((4, 1, 2)), disturbance=lambda k: w[k])
    rho_net = network_response(prob, F, sim.rho[0], w)
    np.testing.assert_allclose(sim.rho, rho_net, atol=1e-8 * max(1, np.abs(rho_net).max()))


def test_tracking_without_disturbance(paper, paper_F):
    sim = ht.simulate(paper, paper_F, 3000, theta0=[1.0, -0.5, 2.0])
    assert sim.tracking_error[0] > 1
    assert sim.tracking_error[-1] < 1e-8 * sim.tracking_error[0]


def test_energy_bound_every_horizon(paper, paper_F):
    gamma = ht.NetworkClosedLoop(paper, paper_F).hinfnorm()[0]
    steps = 600
    sim = ht.simulate(paper, paper_F, steps, theta0=np.zeros(3),
                      disturbance=ht.paper_disturbance(paper, steps))
    assert sim.energy_w[-1] > 0
    assert np.all(sim.energy_e <= gamma**2 * sim.energy_w + 1e-12)
    np.testing.assert_allclose(sim.energy_e, np.cumsum(np.sum(sim.e**2, axis=(1, 2))))
    np.testing.assert_allclose(sim.energy_w[1:], np.cumsum(np.sum(sim.w**2, axis=(1, 2))))


def test_unpinned_follower_tracks_through_neighbours(paper_F):
    A = path_adjacency(4)           # only follower 1 hears the leader
    prob = leader_problem(A)
    assert prob.pinning.tolist() == [1.0, 0.0, 0.0, 0.0]
    sim = ht.simulate(prob, paper_F, 6000, theta0=[1.0, 0.3, -1.0])
    last = np.sum(sim.rho[-1] ** 2, axis=1)
    first = np.sum(sim.rho[0] ** 2, axis=1)
    assert np.all(last < 1e-6 * first)


def test_paper_disturbance_definition(paper):
    w = ht.paper_disturbance(paper, 300)
    assert w.shape == (300, 4, 1)
    k = 37
    np.testing.assert_allclose(w[k, :, 0], 25 * np.sin(np.arange(2, 6) * (k - 1)))
    assert np.all(w[201:] == 0) and np.any(w[200] != 0)


def test_summary_store(paper, paper_F):
    full = ht.simulate(paper, paper_F, 50, [1.0, 0, 0])
    summ = ht.simulate(paper, paper_F, 50, [1.0, 0, 0], store="summary")
    assert summ.x is None and summ.zeta is None
    np.testing.assert_allclose(summ.tracking_error, full.tracking_error)


def test_bad_simulation_inputs(paper, paper_F):
    with pytest.raises(DimensionError, match="theta0"):
        ht.simulate(paper, paper_F, 10, [1.0, 0])
    with pytest.raises(DimensionError, match="disturbance"):
        ht.simulate(paper, paper_F, 10, [1.0, 0, 0], disturbance=np.zeros((9, 4, 1)))
    with pytest.raises(NonFiniteError, match="x0"):
        ht.simulate(paper, paper_F, 10, [1.0, 0, 0], x0=np.full((4, 1), np.nan))
    with pytest.raises(ValueError, match="store"):
        ht.simulate(paper, paper_F, 10, [1.0, 0, 0], store="some")


@given(undirected_graphs(max_followers=6), st.integers(0, 2**31 - 1), st.booleans())
@settings(max_examples=15)
def test_agents_match_network_random_graphs(graph, seed, make_directed):
    # eq. (ErrorDynamics-2) holds for any graph, directed follower links included
    A, h = graph
    rng = np.random.default_rng(seed)
    if make_directed:
        A = A.copy()
        i, j = np.nonzero(A[1:, 1:])
        if i.size:
            A[1 + i[0], 1 + j[0]] = 0.0          # drop one direction of a link
        assume(not ht.topology.unreachable_from_leader(A))
    prob = leader_problem(A, h=h, require_undirected=False)
    F = np.array(ht.PAPER_PRINTED["F"]) * (1 + 0.3 * rng.standard_normal((3, 1)))
    steps = 40
    w = rng.standard_normal((steps, prob.n_followers, 1))
    sim = ht.simulate(prob, F, steps, rng.standard_normal(3),
                      rng.standard_normal((prob.n_followers, 1)),
                      rng.standard_normal((prob.n_followers, 2, 1)), disturbance=w)
    rho_net = network_response(prob, F, sim.rho[0], w)
    np.testing.assert_allclose(sim.rho, rho_net, atol=1e-8 * max(1, np.abs(rho_net).max()))
