"""The two-mode Markov bound of ``network_lower_bound``: proven for gains of any size.

The reference is the exact network norm ``J(F)`` (``ModeFamily``) of gains:
random ones, the designs' and tuned ones.  The bound must never be above any
of them, must be at most the certified global optimum where that exists, and
its numpy re-check must stay valid when the dual point is perturbed.
"""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hinf_tracking as ht
from hinf_tracking.synthesis import _markov_bound as mk
from hinf_tracking.synthesis import global_optimum, network_lower_bound
from hinf_tracking.tuning.starts import rotation_problem

from conftest import path_adjacency, ring_adjacency, star_adjacency


def J(prob, F):
    return ht.ModeFamily(prob, np.asarray(F, float)).network_norm()[0]


def _extremes(prob):
    return 1.0 - np.array(prob.lambda_extremes, float)


def _leader(kind, n, rng):
    if kind == "rotation":
        A = np.zeros((n, n))
        for k in range(0, n - 1, 2):
            c, s = np.cos(0.2 * (k + 1)), np.sin(0.2 * (k + 1))
            A[k:k + 2, k:k + 2] = [[c, -s], [s, c]]
        if n % 2:
            A[-1, -1] = 0.9
        return A + np.tril(rng.normal(size=(n, n)) * 0.1, -1)
    if kind == "integrators":
        return np.eye(n) + np.diag(np.ones(n - 1), -1)
    A = rng.normal(size=(n, n))
    return A / np.max(np.abs(np.linalg.eigvals(A)))


@st.composite
def problems(draw):
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    m0, blocks = draw(st.sampled_from([(1, 2), (1, 3), (1, 4), (2, 1), (2, 2)]))
    order = m0 * blocks
    my = draw(st.integers(1, 2))
    kind = draw(st.sampled_from(["rotation", "integrators", "random"]))
    adj = draw(st.sampled_from([path_adjacency(3), ring_adjacency(4), star_adjacency(4)]))
    A = _leader(kind, order, rng)
    prob = ht.TrackingProblem(A, m0, 0.5 * np.eye(m0), rng.normal(size=(m0, 1)), adj,
                              rng.normal(size=(my, m0)), rng.normal(size=(order, order)),
                              h=0.5)
    return prob, seed


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_markov_bound_never_above_a_gain_norm(case):
    prob, seed = case
    lower, info = mk.markov_network_bound(prob, _extremes(prob))
    rng = np.random.default_rng(seed)
    gains = [rng.normal(size=(prob.order, prob.m_y)) * scale
             for scale in (0.05, 0.3, 1.0) for _ in range(3)]
    for F in gains:
        assert lower <= J(prob, F) * (1 + 1e-9), (lower, info)


def _filter_gain(prob):
    """The single-mode H∞ filter gain of γ_single's upper end, as a network gain."""
    L = np.asarray(ht.synthesis.single_mode_lower_bound(prob).L)
    return L / (1.0 - float(np.mean(prob.lambda_extremes)))


def test_markov_bound_on_the_rotation_leaders_beats_gamma_single():
    """Rotation leaders of the benchmark family: γ_single's proven end is only the
    first Markov parameter there, and the two-mode Markov bound is well above it."""
    for order in (6, 12):
        prob = rotation_problem(order)
        nb = network_lower_bound(prob, time_limit=5)
        assert nb.method == "two-mode Markov" and nb.lower > 1.2 * nb.gamma_single
        info = nb.details["markov_info"]
        assert info["residual_cost"] < 1e-9 and info["toeplitz_blocks"] == info["d"] + 2
        assert nb.lower <= J(prob, _filter_gain(prob)) * (1 + 1e-9)


def test_markov_bound_below_the_certified_optimum():
    prob = ht.paper_example()
    lower, _ = mk.markov_network_bound(prob, _extremes(prob))
    opt = global_optimum(prob, F0=ht.PAPER_PRINTED["F"], time_limit=60)
    assert opt.kind == "certified" and 0 < lower <= opt.lower


def test_markov_bound_with_a_delay_before_the_measurement():
    """E B_ω = 0 (d = 1): the Toeplitz matrix has three blocks."""
    A = np.array([[0.9, 0, 0, 0], [0.3, 0.8, 0, 0], [0, 0.2, 0.7, 1.0], [0, 0, 0, 0.6]])
    prob = ht.TrackingProblem(A, 2, 0.5 * np.eye(2), [[0.0], [1.0]], path_adjacency(3),
                              [[1.0, 0.0]], np.eye(4), h=0.5)
    lower, info = mk.markov_network_bound(prob, _extremes(prob))
    assert info["d"] == 1 and info["toeplitz_blocks"] == 3 and lower > 0
    rng = np.random.default_rng(1)
    for scale in (0.1, 1.0, 5.0):
        for _ in range(10):
            assert lower <= J(prob, rng.normal(size=(4, 1)) * scale) * (1 + 1e-9)


def test_a_perturbed_dual_point_still_gives_a_valid_bound():
    """The numpy re-check proves whatever point it is given: perturbing the dual
    point only lowers the bound (through the residual it pays for)."""
    prob = rotation_problem(6)
    s = _extremes(prob)
    d, blocks, G, beta = mk.markov_data(prob)
    T0 = mk.toeplitz(blocks + [G])
    points = mk._dual_point(T0, blocks[0].shape, beta, np.array([s.min(), s.max()]), "cvxopt")
    best = max(mk._certify(Z, T0, G, beta, np.array([s.min(), s.max()]))[0] for Z in points)
    rng = np.random.default_rng(0)
    bad = [[Z + noise * rng.normal(size=Z.shape) for Z in Zs]
           for Zs in points for noise in (1e-6, 1e-2, 1.0)]
    lows = [mk._certify(Z, T0, G, beta, np.array([s.min(), s.max()]))[0] for Z in bad]
    assert max(lows) <= best + 1e-9
    assert max(lows) <= J(prob, _filter_gain(prob))


def test_markov_bound_with_a_nearly_rank_deficient_measurement():
    """E = diag(1, τ) with τ tiny: a numerical rank of β dropped the second channel, and
    a gain F = diag(q, q/τ) beat the bound (found by a review); only exactly zero
    columns of β are dropped now."""
    adj = np.array([[0, 0, 0], [1.0, 0, 0.05], [1.0, 0.05, 0]])
    for tiny in (1e-30, 1e-250):
        prob = ht.TrackingProblem(0.9 * np.eye(2), 2, 0.5 * np.eye(2), np.eye(2), adj,
                                  np.diag([1.0, tiny]), np.eye(2), h=0.5)
        s = _extremes(prob)
        lower, _ = mk.markov_network_bound(prob, s)
        q = 0.9 * 2 / (s[0] + s[1])
        assert lower <= J(prob, np.diag([q, q / tiny])) * (1 + 1e-9)


def test_markov_data_is_exact():
    """C B̂ω = 0 exactly, though floating point gives 1 (found by a review): the
    Markov parameters are formed in rationals, so the bound claims nothing there."""
    K = 2.0 ** 30
    C, Bw = np.array([[K + 1, K, 1.0]]), np.array([[K - 1], [-K], [1.0]])
    assert (C @ Bw).item() != 0                      # the float product is wrong
    adj = np.array([[0, 0, 0], [1.0, 0, 0.05], [1.0, 0.05, 0]])
    prob = ht.TrackingProblem(np.zeros((3, 3)), 3, 0.5 * np.eye(3), Bw, adj, [[0, 0, 1.0]],
                              C, h=0.5)
    d, blocks, G, beta = mk.markov_data(prob)
    assert d == 0 and blocks[0].item() == 0.0
    assert mk.markov_network_bound(prob, _extremes(prob))[0] == 0.0
