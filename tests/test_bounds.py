"""bounds: γ_single by the Riccati and LMI routes, and the honesty of its bracket."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import hinf_tracking as ht
from hinf_tracking.synthesis.bounds import (hinf_filter_gain, markov_lower_bound,
                                  single_mode_lower_bound)
from hinf_tracking.exceptions import InfeasibleError, NotDetectableError, ParameterError
from hinf_tracking.tuning.starts import rotation_problem

from conftest import path_adjacency
from test_synthesis import independent_mode_norms


def independent_norm(A, B, C):
    """H∞ norm without hinf_tracking: numpy stability and python-control's linfnorm."""
    import control as ct

    if np.max(np.abs(np.linalg.eigvals(A))) >= 1:
        return np.inf
    return ct.linfnorm(ct.ss(A, B, C, 0, True))[0]


def test_paper_markov_bound_is_first_markov_parameter(paper):
    # reference: C B̂ω = 0.15 * 1.5 (C = 0.15 I, B̂ω = (0, 0, 1.5)ᵀ, C̃B̂ω ≠ 0)
    assert markov_lower_bound(paper) == pytest.approx(0.15 * 1.5, rel=1e-14)


def test_paper_riccati_bracket_is_tight_and_its_gain_is_checked(paper):
    b = single_mode_lower_bound(paper)
    # the gain achieves `upper` (independent norm) and stabilises
    A = paper.leader_A - b.L @ paper.C_tilde
    assert independent_norm(A, paper.B_hat_w, paper.C) == pytest.approx(b.upper, rel=1e-6)
    assert b.lower <= b.upper <= b.lower * (1 + 1e-3)
    # no gain beats the first Markov parameter, so lower >= 0.225 is the proof
    assert b.lower >= 0.225 * (1 - 1e-12)
    # unit-circle leader modes that ω does not excite: the infimum is only approached
    assert not b.details["regular"]
    assert b.details["spectral_radius"] > 0.999


@pytest.mark.parametrize("radius", [0.98, 0.9])
def test_paper_routes_agree_at_a_decay_rate(paper, radius):
    ric = single_mode_lower_bound(paper, radius=radius)
    lmi = single_mode_lower_bound(paper, "lmi", radius=radius)
    assert ric.details["regular"]
    assert lmi.upper == pytest.approx(ric.upper, rel=1e-4)
    # the LMI gain, checked independently, is inside the Riccati bracket
    A = (paper.leader_A - lmi.L @ paper.C_tilde) / radius
    assert independent_norm(A, paper.B_hat_w, paper.C) >= ric.lower * (1 - 1e-9)
    assert ric.lower >= ric.upper * (1 - 2e-4)


def test_paper_routes_at_radius_one_bracket_consistently(paper):
    ric = single_mode_lower_bound(paper)
    lmi = single_mode_lower_bound(paper, "lmi")
    # the LMI's bounded P cannot reach the unattained infimum; it stays above
    assert ric.lower <= lmi.upper
    assert ric.upper <= lmi.upper
    both = single_mode_lower_bound(paper, "both")
    assert both.upper == pytest.approx(min(ric.upper, lmi.upper), rel=1e-9)


def test_paper_lower_bound_below_printed_and_tuned_gains(paper, paper_F):
    b = single_mode_lower_bound(paper)
    assert b.lower <= np.min(independent_mode_norms(paper, paper_F))


def test_hinf_filter_gain_meets_its_level(paper):
    L = hinf_filter_gain(paper, 0.3, radius=0.95)
    A = (paper.leader_A - L @ paper.C_tilde) / 0.95
    assert independent_norm(A, paper.B_hat_w, paper.C) < 0.3
    with pytest.raises(InfeasibleError, match="no H∞ filter gain"):
        hinf_filter_gain(paper, 0.2, radius=0.95)   # below the Markov bound 0.225


def test_rotation_leader_bound_is_below_starts():
    prob = rotation_problem(6)
    b = single_mode_lower_bound(prob)
    F = ht.tuning.observer_start(prob)
    norms = independent_mode_norms(prob, F)
    assert np.all(b.lower <= norms)
    assert b.lower <= b.upper


def test_errors(paper):
    with pytest.raises(ParameterError, match="method"):
        single_mode_lower_bound(paper, "newton")
    with pytest.raises(ParameterError, match="radius"):
        single_mode_lower_bound(paper, radius=1.5)
    blind = ht.TrackingProblem(np.diag([1.0, 1.2]), 1, 0.5, 1.0, path_adjacency(2),
                               1.0, np.eye(2), h=0.2)
    assert not blind.is_detectable          # block 1 unstable and not seen by E
    with pytest.raises(NotDetectableError, match="detectable"):
        single_mode_lower_bound(blind)


@st.composite
def small_problems(draw):
    m0 = draw(st.sampled_from([1, 2]))
    n = draw(st.integers(2, 3))
    order = n * m0
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((order, order)) * draw(st.floats(0.3, 0.8))
    m_y = draw(st.integers(1, m0))
    E = rng.standard_normal((m_y, m0))
    Bw = rng.standard_normal((m0, draw(st.integers(1, 2))))
    C = rng.standard_normal((draw(st.integers(1, order)), order)) * 0.3
    prob = ht.TrackingProblem(A, m0, 0.5 * np.eye(m0), Bw, path_adjacency(3), E, C, h=0.3)
    return prob, rng


@settings(max_examples=25)
@given(small_problems())
def test_property_lower_bound_below_every_mode_of_stabilising_gains(data):
    prob, rng = data
    if not prob.is_detectable:
        return
    b = single_mode_lower_bound(prob, rtol=1e-4)
    assert 0 <= b.lower <= b.upper == b.value
    gains = [ht.tuning.observer_start(prob)]
    s_min, s_max = 1 - prob.lambda_extremes[1], 1 - prob.lambda_extremes[0]
    gains.append(b.L / rng.uniform(s_min, s_max))          # the optimal L rescaled
    for F in gains:
        norms = independent_mode_norms(prob, F)
        finite = norms[np.isfinite(norms)]
        assert np.all(finite >= b.lower * (1 - 1e-9))
        if b.upper <= b.lower * (1 + 1e-4):                 # a tight bracket
            assert np.all(finite >= b.value * (1 - 2e-4))


def _mp_pencil_stable_count(A, Ct, B, C, gamma, t, dps=80):
    """Eigenvalues of the filtering DARE's extended pencil inside the unit circle, in
    80-digit arithmetic (the reference for a count that double precision gets wrong)."""
    import mpmath as mp

    with mp.workdps(dps):
        n, k, p = A.shape[0], Ct.shape[0], C.shape[0]
        a = mp.matrix(A.T.tolist()) / mp.mpf(t)
        b = mp.matrix(np.hstack([Ct.T, C.T]).tolist())
        q = mp.matrix((B @ B.T).tolist())
        m = k + p
        size = 2 * n + m
        H, J = mp.zeros(size, size), mp.zeros(size, size)
        for i in range(n):
            for j in range(n):
                H[i, j], H[n + i, j], J[n + i, n + j] = a[i, j], -q[i, j], a[j, i]
            H[n + i, n + i], J[i, i] = 1, 1
            for j in range(m):
                H[i, 2 * n + j], J[2 * n + j, n + i] = b[i, j], -b[i, j]
        for j in range(k, m):
            H[2 * n + j, 2 * n + j] = -mp.mpf(gamma) ** 2
        shift = mp.mpf("0.37")
        mu = mp.eig(mp.inverse(H - shift * J) * J, left=False, right=False)
        z = [shift + 1 / x for x in mu if abs(x) > mp.mpf(10) ** -40]
        return sum(abs(zz) < 1 for zz in z)


def test_riccati_count_proof_is_refused_when_a_jordan_chain_blurs_it():
    """A leader with a Jordan chain of length 4 at z = 1: at t = 1 + 1e-5 the scaled
    zeros sit 1e-5 inside the circle and split by eps^(1/4) ~ 1e-4, so double
    precision counted 3 stable pencil eigenvalues for 5 states (80 digits: 5) and
    claimed γ_single >= 0.300019 from it (found by a review)."""
    from hinf_tracking.synthesis._bound_riccati import _probe

    n = 5
    A = np.eye(n)
    A[-1, -1] = 0.5
    A[np.arange(1, n), np.arange(n - 1)] = 1.0
    Ct, B, C = np.eye(n)[-1:], np.eye(n)[:, -1:], 0.3 * np.eye(n)
    gamma, t = 0.3000220289172243, 1.00001
    assert _mp_pencil_stable_count(A, Ct, B, C, gamma, t) == n      # no proof exists
    assert not _probe(A / t, B, Ct, C, gamma, True, verify=False, robust=True)["proof"]
    prob = ht.TrackingProblem(A, 1, [[0.5]], [[1.0]], np.array([[0, 0], [1.0, 0]]), [[1.0]],
                              C, h=0.5)
    lb = ht.synthesis.single_mode_lower_bound(prob)
    assert lb.lower < gamma / t - 1e-9    # the false proof is not the lower end
