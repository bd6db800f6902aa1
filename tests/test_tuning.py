"""tune: exact-norm local optimisation that never returns a worse gain."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import hinf_tracking as ht
from hinf_tracking.exceptions import InfeasibleError, ParameterError
from hinf_tracking.tuning.optimiser import network_norm_and_gradient

from conftest import leader_problem
from test_synthesis import independent_mode_norms
from test_topology import undirected_graphs


def test_gradient_matches_finite_differences(paper, paper_F):
    val, grad = network_norm_and_gradient(paper, paper_F)
    fd = np.zeros_like(paper_F)
    h = 1e-7
    for i in range(paper_F.size):
        E = np.zeros_like(paper_F)
        E.flat[i] = h
        fd.flat[i] = (network_norm_and_gradient(paper, paper_F + E)[0]
                      - network_norm_and_gradient(paper, paper_F - E)[0]) / (2 * h)
    np.testing.assert_allclose(grad, fd, rtol=1e-4, atol=1e-6)


def test_tune_improves_paper_gain_and_keeps_decay_rate(paper, paper_F):
    start = np.max(independent_mode_norms(paper, paper_F))
    d = ht.tune(paper, paper_F)
    norms = independent_mode_norms(paper, d.F)
    assert np.max(norms) == pytest.approx(d.achieved_gamma, rel=1e-8)
    assert d.achieved_gamma < start
    assert d.details["spectral_radius"] <= d.details["radius_max"] + 1e-12


def test_tune_from_unstable_start_stabilises_first(paper):
    F0 = np.array([[0.0], [0.0], [-0.1]])
    assert not ht.ModeFamily(paper, F0).is_stabilising()         # really unstable
    # maxiter=50: the same stages (stabilise, BFGS, SQP, Nelder-Mead) as the
    # default 200, whose extra SQP iterations gain 1.5e-6 (relative) in 8x the time
    d = ht.tune(paper, F0, radius_max=None, maxiter=50)
    assert "stabilise: spectral radius" in d.status
    norms = independent_mode_norms(paper, d.F)
    assert np.all(np.isfinite(norms))
    assert np.max(norms) == pytest.approx(d.achieved_gamma, rel=1e-8)
    assert d.details["spectral_radius"] < 1
    # and better than the paper's printed gain (0.4132 against 0.3760, measured)
    assert d.achieved_gamma < ht.ModeFamily(paper, ht.PAPER_PRINTED["F"]).network_norm()[0]


def test_tune_bad_radius(paper, paper_F):
    with pytest.raises(ParameterError, match="radius_max"):
        ht.tune(paper, paper_F, radius_max=2.0)


def test_tune_hopeless_start():
    Ah = np.diag([1.2, 1.0, 0.5])
    prob = ht.TrackingProblem(Ah, 1, [[0.5]], [[1.0]], np.array([[0, 0], [1.0, 0]]),
                              [[1.0]], np.eye(3), h=0.2)
    with pytest.raises(InfeasibleError):
        ht.tune(prob, np.zeros((3, 1)), maxiter=5)


@settings(max_examples=5)
@given(undirected_graphs(max_followers=6), st.integers(0, 2**31 - 1))
def test_tune_never_worse_than_start(graph, seed):
    A, h = graph
    prob = leader_problem(A, h=h)
    rng = np.random.default_rng(seed)
    F0 = np.array(ht.PAPER_PRINTED["F"]) * (1 + 0.3 * rng.standard_normal((3, 1)))
    start = np.max(independent_mode_norms(prob, F0))
    d = ht.tune(prob, F0, maxiter=30)
    assert d.achieved_gamma <= start
    assert np.max(independent_mode_norms(prob, d.F)) == pytest.approx(d.achieved_gamma,
                                                                      rel=1e-8)


def test_spectral_radius_gradient(paper, paper_F):
    from hinf_tracking.tuning.optimiser import spectral_radius_and_gradient

    lams = paper.eigenvalues
    _, grad = spectral_radius_and_gradient(paper, paper_F, lams)
    fd = np.zeros_like(paper_F)
    h = 1e-7
    for i in range(paper_F.size):
        E = np.zeros_like(paper_F)
        E.flat[i] = h
        fd.flat[i] = (spectral_radius_and_gradient(paper, paper_F + E, lams)[0]
                      - spectral_radius_and_gradient(paper, paper_F - E, lams)[0]) / (2 * h)
    np.testing.assert_allclose(grad, fd, rtol=1e-4, atol=1e-8)


def test_tune_without_a_start_where_theorem2_fails():
    # weakly pinned followers: Theorem 2 is infeasible for every γ here
    A = np.zeros((3, 3))
    A[1:, 0] = [0.01, 0.2]
    prob = leader_problem(A, h=1.0)
    with pytest.raises(InfeasibleError):
        ht.synthesize(prob, eps=0.25)
    d = ht.tune(prob)                    # observer start, no LMI
    norms = independent_mode_norms(prob, d.F)
    assert np.all(np.isfinite(norms))
    assert np.max(norms) == pytest.approx(d.achieved_gamma, rel=1e-8)
    assert d.details["spectral_radius"] <= d.details["radius_max"] + 1e-12


def test_observer_start_needs_detectability():
    from hinf_tracking.exceptions import NotDetectableError
    from hinf_tracking.tuning.optimiser import observer_start

    Ah = np.diag([1.2, 1.0, 0.5])
    prob = ht.TrackingProblem(Ah, 1, [[0.5]], [[1.0]], np.array([[0, 0], [1.0, 0]]),
                              [[1.0]], np.eye(3), h=0.2)
    with pytest.raises(NotDetectableError):
        observer_start(prob)
