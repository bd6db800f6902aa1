"""ModeFamily: the one owner of Theorem 1's modes, near the stability boundary too.

Independent references here are computed without the package's norm code:
slycot's AB13DD called directly on hand-built mode matrices, scipy's sparse
Lanczos for λ_max, and frequency sweeps of the transfer function.
"""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import given, settings, strategies as st
from slycot import ab13dd

import hinf_tracking as ht
from hinf_tracking.tuning.optimiser import network_norm_and_gradient

from conftest import path_adjacency

F_SMALL = 0.3 * np.array(ht.PAPER_PRINTED["F"])


def weak_problem(adjacency):
    """The issue's set-up: paper leader, A = 0.7, B_w = 1.5, E = 1, C = 0.15 I, h = 0.2."""
    return ht.TrackingProblem(ht.PAPER_LEADER_A, 1, [[0.7]], [[1.5]], adjacency, [[1.0]],
                              0.15 * np.eye(3), h=0.2)


def raw_ab13dd(A, prob):
    """AB13DD on a mode with no stability test of ours in between."""
    n = A.shape[0]
    return ab13dd("D", "I", "S", "Z", n, prob.m_w, prob.p, A, np.eye(n), prob.B_hat_w,
                  prob.C, np.zeros((prob.p, prob.m_w)), 1e-10)


def sweep(A, prob, omegas):
    """max σ(C (e^{jω} I - A)⁻¹ B̂ω) over a frequency grid: a lower bound of the norm."""
    eye = np.eye(A.shape[0])
    return max(np.linalg.norm(prob.C @ np.linalg.solve(np.exp(1j * w) * eye - A,
                                                       prob.B_hat_w), 2) for w in omegas)


def ring(n_followers, pins):
    N = n_followers + 1
    i = np.arange(1, N)
    j = np.where(i == N - 1, 1, i + 1)
    rows = np.concatenate([i, j, pins])
    cols = np.concatenate([j, i, np.zeros(len(pins), dtype=int)])
    return sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(N, N))


# --- the family itself ----------------------------------------------------------
def test_matrices_and_systems_follow_the_formula(paper, paper_F):
    fam = ht.ModeFamily(paper, paper_F)
    FC = paper_F @ paper.C_tilde
    lams = np.array([-0.7, 0.1, 0.9])
    for lam, M in zip(lams, fam.matrices(lams)):
        np.testing.assert_allclose(M, np.array(ht.PAPER_LEADER_A) - (1 - lam) * FC,
                                   atol=1e-15)
    sys = fam.system(0.1, name="m")
    assert sys.input_labels == ["w[0]"] and sys.output_labels == ["e[0]", "e[1]", "e[2]"]
    assert sys.state_labels == ["rho[0]", "rho[1]", "rho[2]"] and sys.name == "m"
    with pytest.raises(ValueError, match="read-only"):
        fam.F[0, 0] = 1.0


def test_distinct_lambdas_map_back(paper_F):
    prob = weak_problem(path_adjacency(4))
    prob_ring = weak_problem(ring(8, np.arange(1, 9)))   # circulant: repeated pairs
    for p in (prob, prob_ring):
        fam = ht.ModeFamily(p, paper_F)
        unique, inverse = fam.distinct
        np.testing.assert_allclose(unique[inverse], p.eigenvalues, atol=1e-12)
        norms, _ = fam.norms()
        np.testing.assert_allclose(norms, fam.curve(p.eigenvalues)[0], rtol=1e-12)
    assert ht.ModeFamily(prob_ring, paper_F).distinct[0].size < prob_ring.n_followers


def test_curve_is_cached_and_matches_hinfnorm(paper, paper_F):
    fam = ht.ModeFamily(paper, paper_F)
    lams = np.linspace(-0.9, 0.99, 7)
    first = fam.curve(lams)[0]
    assert fam.curve(lams[::-1])[0].tolist() == first[::-1].tolist()
    for lam, val in zip(lams, first):
        assert val == pytest.approx(ht.hinfnorm(fam.system(lam))[0], rel=1e-12)
    assert fam.g(1.0) == np.inf                    # the leader's own marginal dynamics


@pytest.mark.parametrize("polish", [True, False])
def test_worst_mode_and_network_norm_agree_in_their_own_shapes(paper_F, polish):
    # network_norm answers "how large" as (norm, fpeak), like NetworkClosedLoop.hinfnorm;
    # worst_mode answers "which mode" as (λ, norm, fpeak)
    for prob in (ht.paper_example(), weak_problem(path_adjacency(6))):
        fam = ht.ModeFamily(prob, paper_F, polish=polish)
        lam, norm, fpeak = fam.worst_mode()
        assert fam.network_norm() == (norm, fpeak) == fam.worst_mode()[1:]
        assert np.min(np.abs(prob.eigenvalues - lam)) == 0       # an eigenvalue of D̆
        every = ht.ModeFamily(prob, paper_F, polish=polish).norms()[0]   # every mode exact
        assert fam.g(lam) == norm == pytest.approx(np.max(every), rel=1e-12)
        if polish:
            assert ht.NetworkClosedLoop(prob, paper_F).hinfnorm("modes") == (norm, fpeak)
    unstable = ht.ModeFamily(ht.paper_example(), 0 * paper_F, polish=polish)
    lam, norm, fpeak = unstable.worst_mode()
    assert norm == np.inf and unstable.network_norm() == (norm, fpeak)
    assert lam in unstable.eigenvalues


def test_norm_and_radius_gradients_match_finite_differences(paper, paper_F):
    fam = ht.ModeFamily(paper, paper_F)
    lam = paper.eigenvalues[-1]
    grad = fam.norm_gradient(lam)
    rho, rgrad = fam.radius_and_gradient()
    h = 1e-7
    for i in range(paper_F.size):
        dF = np.zeros_like(paper_F)
        dF.flat[i] = h
        plus, minus = fam.with_gain(paper_F + dF), fam.with_gain(paper_F - dF)
        fd = (plus.g(lam) - minus.g(lam)) / (2 * h)
        assert grad.flat[i] == pytest.approx(fd, rel=1e-4, abs=1e-6)
        fd_r = (np.max(plus.spectral_radii()) - np.max(minus.spectral_radii())) / (2 * h)
        assert rgrad.flat[i] == pytest.approx(fd_r, rel=1e-4, abs=1e-6)


# --- every route gives the same answer near the boundary -------------------------
def test_every_route_agrees_on_a_near_boundary_gain():
    prob = weak_problem(path_adjacency(3, pin=1e-6))
    fam = ht.ModeFamily(prob, F_SMALL)
    lam = prob.eigenvalues[-1]
    radius = fam.spectral_radii([lam])[0]
    assert 1e-9 < 1 - radius < 2.2e-8                      # closer than 2.2e-8
    ref, _ = raw_ab13dd(fam.matrix(lam), prob)
    routes = {
        "hinfnorm": ht.hinfnorm(fam.system(lam))[0],
        "mode_norms": ht.mode_norms(prob, F_SMALL)[0][-1],
        "network (modes)": ht.NetworkClosedLoop(prob, F_SMALL).hinfnorm()[0],
        "network (direct)": ht.NetworkClosedLoop(prob, F_SMALL).hinfnorm("direct")[0],
        "norm_vs_lambda": ht.norm_vs_lambda(prob, F_SMALL, [lam], tol=1e-10)[0],
        "tune's evaluation": network_norm_and_gradient(prob, F_SMALL)[0],
        "certificate": ht.certificates.mode_certificate(prob, F_SMALL, 2 * ref).max(),
        "family": fam.network_norm()[0],
    }
    assert np.isfinite(ref) and ref > 100
    for name, value in routes.items():
        assert value == pytest.approx(ref, rel=1e-6), name


# --- large weakly pinned networks (issue: ring of 5,000, path of 3,000) ----------
@pytest.mark.parametrize("adjacency, shape", [
    (ring(5000, [1, 2501]), "ring of 5000, two pins"),
    (sp.csr_matrix(path_adjacency(3000)), "path of 3000, pinned at one end"),
])
def test_large_weakly_pinned_networks_have_a_finite_exact_norm(adjacency, shape):
    prob = weak_problem(adjacency)
    norm, fpeak = ht.NetworkClosedLoop(prob, F_SMALL).hinfnorm()
    # independent: λ_max by sparse shift-invert Lanczos on κ(I - D̆), the mode
    # matrix written out, AB13DD called directly, and a frequency sweep
    M = (sp.identity(prob.n_followers) - prob.D_breve).tocsc() * prob.kappa
    mu_min = spla.eigsh(M, k=1, sigma=0.0, which="LM", return_eigenvectors=False)[0]
    lam_max = 1 - mu_min / prob.kappa
    A = np.array(ht.PAPER_LEADER_A) - (1 - lam_max) * F_SMALL @ np.array([[0, 0, 1.0]])
    assert 1 - np.max(np.abs(np.linalg.eigvals(A))) < 1.5e-8, shape   # inside old band
    ref, ref_peak = raw_ab13dd(A, prob)
    assert np.isfinite(norm), shape
    assert norm == pytest.approx(ref, rel=1e-6), shape
    grid = np.concatenate([np.geomspace(1e-9, np.pi, 4000), ref_peak * np.linspace(0.9, 1.1, 2001)])
    low = sweep(A, prob, grid)
    # the norm is determined only to about eps / (1 - ρ) ≈ 3e-8 this close to the circle
    assert low <= norm * (1 + 1e-6)
    assert low >= norm * (1 - 1e-4)


# -- the second-order bound on g over an interval (issue 19, item 3) ----------------------

@st.composite
def hump_families(draw):
    """A random leader (scaled to spectral radius < 1; sometimes with a
    defective pole, sometimes non-normal), a random gain and an interval
    [c - r, c + r] whose centre mode is stable and whose radius keeps r d < 1."""
    m0 = draw(st.sampled_from([1, 2]))
    n = draw(st.integers(2, 3))
    order = n * m0
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    A = rng.standard_normal((order, order))
    kind = draw(st.sampled_from(["random", "defective", "non-normal"]))
    if kind == "defective":
        A = np.diag(np.full(order, 0.5)) + np.diag(np.ones(order - 1), 1)
    elif kind == "non-normal":
        A = np.triu(A) * 3.0
        np.fill_diagonal(A, rng.uniform(-0.9, 0.9, order))
    else:
        A *= draw(st.floats(0.5, 0.97)) / max(abs(np.linalg.eigvals(A)))
    m_y = draw(st.integers(1, m0))
    prob = ht.TrackingProblem(A, m0, 0.5 * np.eye(m0), rng.standard_normal((m0, 2)),
                              path_adjacency(3), rng.standard_normal((m_y, m0)),
                              rng.standard_normal((order, order)) * 0.3, h=0.3)
    fam = ht.ModeFamily(prob, rng.standard_normal((order, m_y)) * draw(st.floats(0.05, 1.0)))
    c = draw(st.floats(0.0, 1.0))
    share = draw(st.floats(1e-4, 0.9))
    return fam, c, share


def _mode_norm(fam, lam):
    """Independent: slycot's AB13DD on the hand-built mode matrix (inf if unstable)."""
    prob = fam.problem
    A = prob.leader_A - (1 - lam) * fam.F @ prob.C_tilde
    if max(abs(np.linalg.eigvals(A))) >= 1:
        return np.inf
    return raw_ab13dd(A, prob)[0]


@settings(max_examples=30)
@given(hump_families())
def test_property_second_order_bound_holds_and_is_sharper(data):
    fam, c, share = data
    g, a, b, d = fam.variation_gains(c)
    if not np.isfinite(g):
        return                                  # the mode at c is not stable: no bound
    r = share / d
    upper = fam.sup_bound(c, r)
    first_order = g + fam.variation_bound(c, r)
    assert g <= upper <= first_order * (1 + 2e-8)     # both carry AB13DD allowances
    samples = [_mode_norm(fam, x) for x in np.linspace(c - r, c + r, 41)]
    assert np.all(np.isfinite(samples))         # small gain: every mode there is stable
    assert max(samples) <= upper * (1 + 1e-9)


def test_second_order_bound_is_sharp_near_a_resonance():
    # the hump gain of test_spectral_routes: near the top of g the first-order
    # bound r a b / (1 - r d) is 10-10⁴ times the true variation; the
    # second-order one stays within a few times it
    from test_spectral_routes import A_HUMP, F_HUMP

    prob = ht.TrackingProblem(A_HUMP, 2, 0.5 * np.eye(2), np.eye(2), path_adjacency(3),
                              np.eye(2), np.eye(4), h=0.2)
    fam = ht.ModeFamily(prob, F_HUMP)
    grid = np.linspace(0.3, 0.7, 401)
    top = grid[int(np.argmax(fam.curve(grid)[0]))]
    for offset in (0.01, 0.03, 0.1):
        c, r = top + offset, 1e-3
        g = fam.g(c)
        true = max(_mode_norm(fam, x) for x in np.linspace(c - r, c + r, 81)) - g
        old = fam.variation_bound(c, r)
        new = fam.sup_bound(c, r) - g
        assert true <= new * (1 + 1e-6) and new <= 3.0 * true
        assert old >= 10.0 * true


def test_second_order_bound_stops_at_a_target_and_is_inf_when_not_proven():
    fam = ht.ModeFamily(ht.paper_example(), ht.PAPER_PRINTED["F"])
    g, a, b, d = fam.variation_gains(0.5)
    r = 0.1 / d
    before = fam.evaluations
    full = fam.sup_bound(0.5, r)
    assert fam.evaluations - before == 3                  # ±r and K2
    before = fam.evaluations
    early = fam.sup_bound(0.5, r, target=2.0 * full)
    assert fam.evaluations - before == 2 and full <= early < 2.0 * full
    assert fam.sup_bound(0.5, 1.0 / d) == np.inf           # r d = 1: small gain fails
    unstable = fam.with_gain(0.0 * fam.F)
    assert unstable.sup_bound(0.5, 1e-3) == np.inf


@settings(max_examples=40)
@given(hump_families(), st.booleans())
def test_property_local_lower_bound_holds(data, at_peak):
    # min g over [c - r, c + r] >= the bound from the mode at c at one frequency
    # (its peak, or any other); reference: slycot's AB13DD on hand-built modes
    fam, c, share = data
    g, a, b, d = fam.variation_gains(c)
    if not np.isfinite(g):
        return
    r = share / d
    omega = fam.curve([c])[1][0] if at_peak else 0.37
    low = fam.local_lower_bound(c, r, omega)
    samples = [_mode_norm(fam, x) for x in np.linspace(c - r, c + r, 41)]
    assert low <= min(samples) * (1 + 1e-9) + 1e-12
    assert low <= g * (1 + 1e-9)


def test_local_lower_bound_is_second_order_at_the_top_of_a_hump():
    # at the top of g the first-order bound g - r a b / (1 - r d) loses about
    # 200x what the second-order one does (measured 0.039 against 2.3e-4 at
    # r = 1e-4 on this hump), which is what lets a matvec bracket close
    from test_spectral_routes import A_HUMP, F_HUMP

    prob = ht.TrackingProblem(A_HUMP, 2, 0.5 * np.eye(2), np.eye(2), path_adjacency(3),
                              np.eye(2), np.eye(4), h=0.2)
    fam = ht.ModeFamily(prob, F_HUMP)
    grid = np.linspace(0.3, 0.7, 401)
    g_grid, f_grid = fam.curve(grid)
    k = int(np.argmax(g_grid))
    for r in (1e-3, 1e-4):
        low = fam.local_lower_bound(grid[k], r, f_grid[k])
        true = min(_mode_norm(fam, x) for x in np.linspace(grid[k] - r, grid[k] + r, 81))
        first = g_grid[k] - fam.variation_bound(grid[k], r)
        assert first < low <= true
        assert g_grid[k] - low < 0.05 * (g_grid[k] - first)
    assert fam.local_lower_bound(grid[k], 1e6, f_grid[k]) == -np.inf   # r ‖Q‖ >= 1


def test_local_lower_bound_pays_the_rounding_of_a_badly_scaled_output():
    # C = [1e-3, 1e8] in rotated coordinates with B̂ω along an eigenvector of Â
    # that C̃ does not see: g ≡ |C B̂ω| / (1 - μ) is tiny against ‖C‖‖H B̂ω‖, so
    # the rounding of C H B̂ω is relative to that product, not to σ (a review
    # found the bound 1.2e-5 above the 60-digit g in 20 of 40 seeds); the
    # reference: the same stored floats at 60 digits (mpmath)
    import mpmath as mp

    mp.mp.dps = 60
    for seed in range(6):
        rng = np.random.default_rng(seed)
        T = np.linalg.qr(rng.standard_normal((2, 2)))[0]
        A = T @ np.array([[0.6, 1.0], [0.0, -0.3]]) @ T.T
        prob = ht.TrackingProblem(A, 2, np.eye(2), T @ np.array([[1.0], [0.0]]),
                                  np.array([[0, 0, 0], [1.0, 0, 1], [0, 1, 0]]),
                                  np.array([[0.0, 1.0]]) @ T.T,
                                  np.array([[1e-3, 1e8]]) @ T.T, h=0.5)
        F = T @ np.array([[0.3], [0.2]])
        low = ht.ModeFamily(prob, F).local_lower_bound(0.5, 1e-6, 0.0)

        def mat(x):
            return mp.matrix(np.asarray(x, float).tolist())

        def g_at(lam, w):
            A0 = mat(prob.leader_A) - (1 - mp.mpf(lam)) * mat(F) * mat(prob.C_tilde)
            H = mp.inverse(mp.exp(1j * w) * mp.eye(2) - A0)
            return abs((mat(prob.C) * H * mat(prob.B_hat_w))[0])
        ws = [mp.pi * k / 40 for k in range(41)]
        true = min(max(g_at(x, w) for w in ws) for x in (0.5 - 1e-6, 0.5, 0.5 + 1e-6))
        assert low <= true
