"""The platoon route of the directed network norm (hinf_tracking.directed.platoon).

Every reference is independent of the route: AB13DD on the dense stacked system, or
a dense SVD of the stacked transfer matrix ``C (zI - A)⁻¹ B`` at one frequency.  No
number is copied from the paper or the issue.
"""

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

import hinf_tracking as ht
from conftest import stacked_ab13dd
from hinf_tracking.analysis.stacked import stacked_matrices
from hinf_tracking.directed import (directed_network_norm, directed_ring_adjacency,
                                    platoon_adjacency)
from hinf_tracking.directed._platoon_bounds import k_bound, remainder
from hinf_tracking.directed.platoon import PlatoonTransfer, platoon_norm, platoon_structure
from hinf_tracking.exceptions import InputTypeError, ParameterError

PAPER = ht.paper_example()
F_PAPER = np.array(ht.PAPER_PRINTED["F"], dtype=float).reshape(-1, 1)


def _platoon(n, weight=1.0, **kw):
    return PAPER.replace(adjacency=platoon_adjacency(n, weight, **kw), require_undirected=False)


def _dense_sigma(prob, F, w):
    """σ_max of the stacked transfer matrix at e^{jw}, by a dense SVD."""
    A, B, C, _ = stacked_matrices(prob, F)
    T = C @ np.linalg.solve(np.exp(1j * w) * np.eye(A.shape[0]) - A, B)
    return np.linalg.norm(T, 2)



def test_structure_is_detected_exactly():
    lam, mu = platoon_structure(_platoon(6).D_breve)
    assert 0 < lam < 1 and mu > 0
    assert platoon_structure(_platoon(6, bidirectional=True, back_weight=0.5).D_breve) is None
    assert platoon_structure(directed_ring_adjacency(6)) is None
    adj = platoon_adjacency(6).toarray()
    adj[3, 2] = 1.5                                    # one unequal link
    assert platoon_structure(PAPER.replace(adjacency=adj,
                                           require_undirected=False).D_breve) is None
    assert platoon_structure(np.eye(1)) is None


@pytest.mark.parametrize("n, weight", [(2, 1.0), (7, 1.0), (30, 1.0), (12, 3.0)])
def test_bracket_holds_ab13dd(n, weight):
    prob = _platoon(n, weight)
    lam, mu = platoon_structure(prob.D_breve)
    low, up, w, _, _ = platoon_norm(prob, F_PAPER, lam, mu, rtol=1e-6)
    ref = stacked_ab13dd(prob, F_PAPER)
    assert np.isfinite(up) and up <= low * (1 + 1e-6) * (1 + 1e-12)
    assert low <= ref * (1 + 1e-9) and ref <= up * (1 + 1e-9)
    assert _dense_sigma(prob, F_PAPER, w) == pytest.approx(low, rel=1e-9)


@settings(max_examples=6, deadline=None)
@given(n=st.integers(2, 14), weight=st.floats(0.3, 4.0),
       scale=st.floats(0.6, 1.6), seed=st.integers(0, 2 ** 16))
def test_generated_gains_bracket_ab13dd(n, weight, scale, seed):
    """Gains far from the printed one (scaled, perturbed), both ends against AB13DD."""
    prob = _platoon(n, weight)
    lam, mu = platoon_structure(prob.D_breve)
    F = F_PAPER * (scale + 0.2 * np.random.default_rng(seed).standard_normal(F_PAPER.shape))
    mode = prob.leader_A - (1 - lam) * F @ prob.C_tilde
    assume(np.abs(np.linalg.eigvals(mode)).max() < 0.999)   # stable, not nearly unstable
    low, up, _, _, _ = platoon_norm(prob, F, lam, mu, rtol=1e-5)
    ref = stacked_ab13dd(prob, F)
    assert low <= ref * (1 + 1e-9)
    assert ref <= up * (1 + 1e-9)


@pytest.mark.parametrize("w0, half", [(0.0105, 2e-5), (0.02, 4e-4), (0.4, 0.05), (2.0, 0.3)])
def test_remainder_bounds_the_arc(w0, half):
    """The key inequality: on an arc, σ <= max(ends) + 2R, checked by dense SVDs."""
    prob = _platoon(40)
    tr = PlatoonTransfer(prob, F_PAPER, *platoon_structure(prob.D_breve))
    ends = [_dense_sigma(prob, F_PAPER, w) for w in (w0 - half, w0 + half)]
    left = tr.local(w0 - half)
    r = remainder(tr, tr.local(w0), half, k_bound(tr, left, ends[0] * (1 + 1e-9)))
    assert np.isfinite(r)
    inside = [_dense_sigma(prob, F_PAPER, w) for w in np.linspace(w0 - half, w0 + half, 41)]
    assert max(inside) <= max(ends) + 2 * r


def test_point_proof_is_sharp():
    """The O(N) proof (_finite_horizon) holds just above σ_max and never below it."""
    prob = _platoon(60)
    tr = PlatoonTransfer(prob, F_PAPER, *platoon_structure(prob.D_breve))
    for w in (0.011, 0.3):
        loc, ref = tr.local(w), _dense_sigma(prob, F_PAPER, w)
        assert tr.sigma(loc) == pytest.approx(ref, rel=1e-9)
        assert tr.proves(loc, ref * (1 + 1e-7))
        assert not tr.proves(loc, ref * (1 - 1e-7))
        assert tr.cheap(loc) >= ref


def test_auto_takes_the_platoon_route():
    prob = _platoon(40)
    res = directed_network_norm(prob, F_PAPER)
    assert res.route == "platoon" and res.kind == "exact"
    ref = stacked_ab13dd(prob, F_PAPER)
    assert res.lower <= ref * (1 + 1e-9) <= res.upper * (1 + 2e-9)


def test_route_platoon_refuses_other_graphs():
    ring = PAPER.replace(adjacency=directed_ring_adjacency(40), require_undirected=False)
    with pytest.raises(ParameterError, match="platoon"):
        directed_network_norm(ring, F_PAPER, route="platoon")


def test_unstable_platoon_is_inf():
    prob = _platoon(40)
    res = directed_network_norm(prob, 40 * F_PAPER, route="platoon")
    assert res.value == np.inf and res.route == "platoon"


# -- corners found by a review: zeros of the link transfer, peaks at ω = 0, the float range

def _leader_platoon(A_hat, n):
    """A two-state leader with C̃ = e_last, on a platoon of n cars."""
    return ht.TrackingProblem(np.asarray(A_hat, float), 1, [[0.5]], [[1.5]],
                              platoon_adjacency(n), [[1.0]], np.array([[1.0, 1.0]]), h=0.2,
                              require_undirected=False)


def _placed(prob, poles):
    """F with ``Â - (1 - λ) F C̃`` at `poles`."""
    from scipy.signal import place_poles

    lam, _ = platoon_structure(prob.D_breve)
    Ct = prob.C_tilde
    return place_poles(prob.leader_A.T, ((1 - lam) * Ct).T, poles).gain_matrix.T


def test_zero_of_the_link_transfer_on_the_circle():
    """u = μ C̃ G F vanishes at ω = π: the phase is undefined there, the sweep still closes."""
    prob = _platoon(6)
    lam, mu = platoon_structure(prob.D_breve)
    v = (prob.C_tilde @ np.linalg.inv(-np.eye(3) - prob.leader_A)).ravel()
    F = F_PAPER - np.outer(v, v @ F_PAPER) / (v @ v)
    assert abs(PlatoonTransfer(prob, F, lam, mu).local(np.pi)["rho"]) < 1e-12
    low, up, _, _, _ = platoon_norm(prob, F, lam, mu)
    ref = stacked_ab13dd(prob, F)
    assert np.isfinite(up) and low <= ref * (1 + 1e-9) and ref <= up * (1 + 1e-9)


@pytest.mark.parametrize("pole", [0.999, 0.99999])
def test_peak_at_zero_frequency(pole):
    """A pole near z = 1 puts the peak at ω = 0, sharper than any grid point."""
    prob = _leader_platoon([[0.9, 0.0], [1.0, 0.5]], 5)
    F = _placed(prob, [pole, 0.3])
    lam, mu = platoon_structure(prob.D_breve)
    low, up, _, _, _ = platoon_norm(prob, F, lam, mu)
    ref = _dense_sigma(prob, F, 0.0)
    assert np.isfinite(up) and low <= ref * (1 + 1e-9) <= up * (1 + 2e-9)


def test_proof_is_scale_free():
    """With C scaled by 1e154 (τ² would overflow; C is now brought to unit size by a
    power of two first) the proof still never accepts τ < σ."""
    base = _platoon(30)
    prob = ht.TrackingProblem(base.leader_A, 1, base.follower_A, base.B_w, base.adjacency,
                              base.E, base.C * 1e154, h=base.h, require_undirected=False)
    tr = PlatoonTransfer(prob, F_PAPER, *platoon_structure(prob.D_breve))
    assert tr.model.exponent > 500
    for w in (0.0213, 1.0):
        loc = tr.local(w)
        s = tr.sigma(loc)
        assert not tr.proves(loc, 0.999 * s)


def test_norm_beyond_the_float_range_is_a_bracket():
    """A link gain of 3.45 over 600 cars: the norm exceeds 1e308; no crash, no claim."""
    prob = _leader_platoon([[0.9, 0.0], [1.0, 0.5]], 600)
    res = directed_network_norm(prob, _placed(prob, [0.6, -0.6]), route="platoon")
    assert res.kind == "bracket" and res.upper == np.inf and res.lower > 1e300


@pytest.mark.parametrize("k", [-528, -535, 500])
def test_a_tiny_or_huge_output_map_scales_the_norm_exactly(k):
    """T is linear in C: a C scaled by 2^k gives 2^k times the norm (a review: at
    C 2^-535 the squares ‖W‖², ‖P‖² were subnormal and the upper end 4.5x low)."""
    base = _platoon(20)
    ref = directed_network_norm(base, F_PAPER, route="platoon")
    res = directed_network_norm(base.replace(C=base.C * 2.0 ** k), F_PAPER, route="platoon")
    assert res.kind == "exact"
    assert res.lower == pytest.approx(ref.lower * 2.0 ** k, rel=1e-12, abs=0)
    assert res.upper == pytest.approx(ref.upper * 2.0 ** k, rel=1e-12, abs=0)


def test_the_platoon_shape_is_read_from_the_sparse_pattern():
    """`platoon_structure` compares sparse matrices (a review: 2.4 GB dense at 10⁴)."""
    from hinf_tracking.directed import random_directed_adjacency

    import tracemalloc

    big = _platoon(10_000)
    other = PAPER.replace(adjacency=random_directed_adjacency(10_000, seed=0),
                          require_undirected=False).D_breve
    tracemalloc.start()
    lam, mu = platoon_structure(big.D_breve)
    assert platoon_structure(other) is None
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 50e6                          # one dense 10⁴ x 10⁴ array: 800 MB
    assert mu > 0 and lam == big.D_breve[0, 0]
    assert platoon_structure(_platoon(5, bidirectional=True).D_breve) is None
    assert platoon_structure(_platoon(5).D_breve.toarray()) is not None


@pytest.mark.parametrize("kw, err", [({"rtol": 0.0}, ParameterError),
                                     ({"certify": "no"}, InputTypeError)])
def test_bad_width_or_flag_is_refused_before_any_work(kw, err):
    with pytest.raises(err):
        directed_network_norm(_platoon(40), F_PAPER, **kw)


def test_an_overflow_of_the_row_sum_alone_claims_no_norm_beyond_the_float_range():
    """A review: Σρ^k overflows at 600 cars whatever C is, and the route claimed the
    bracket [max float, inf] also for C 1e-200 times smaller (norm near 1e123).
    Now only the first column's norm ‖T e_1‖ (a lower end) is claimed there."""
    prob = _leader_platoon([[0.9, 0.0], [1.0, 0.5]], 600)
    F = _placed(prob, [0.6, -0.6])
    small = prob.replace(C=prob.C * 1e-200)
    res = directed_network_norm(small, F, route="platoon")
    assert res.kind == "bracket" and res.upper == np.inf
    assert 1e100 < res.lower < 1e150            # the old claim was 1.8e308
