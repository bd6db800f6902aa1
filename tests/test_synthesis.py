"""Theorem 2 and the spectrum design, each result re-checked here with code
that does not use the synthesis module (LMIs rebuilt by hand, mode norms via
python-control's own linfnorm plus an eigenvalue test)."""

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings

import hinf_tracking as ht
from hinf_tracking.exceptions import (InfeasibleError, NotDetectableError, ParameterError,
                                      SolverNotInstalledError, TheoremNotApplicableError)

from conftest import leader_problem, path_adjacency
from test_topology import undirected_graphs


def independent_mode_norms(prob, F):
    """Mode norms without hinf_tracking: eigvalsh + numpy stability + ct.linfnorm."""
    out = []
    for lam in np.linalg.eigvalsh(np.asarray(prob.D_breve)):
        A = prob.leader_A - (1 - lam) * F @ prob.C_tilde
        if np.max(np.abs(np.linalg.eigvals(A))) >= 1:
            out.append(np.inf)
        else:
            out.append(ct.linfnorm(ct.ss(A, prob.B_hat_w, prob.C, 0, True))[0])
    return np.array(out)


def check_theorem2_by_hand(prob, d):
    """LMIs (16) and (17) typed out again from the paper."""
    P, V, eps, g = d.P, d.V, d.eps, d.gamma
    Ah, Ct, Bw, C = prob.leader_A, prob.C_tilde, prob.B_hat_w, prob.C
    lam0 = np.max(np.abs(np.linalg.eigvalsh(np.asarray(prob.D_breve))))
    n = Ah.shape[0]
    X = P @ Ah - V @ Ct
    M16 = np.block([
        [-P, X, P @ Bw, V],
        [X.T, -P + C.T @ C / g**2 + eps * lam0**2 * Ct.T @ Ct, np.zeros((n, 1)),
         np.zeros((n, 1))],
        [(P @ Bw).T, np.zeros((1, n)), -np.eye(1), np.zeros((1, 1))],
        [V.T, np.zeros((1, n)), np.zeros((1, 1)), -eps * np.eye(1)]])
    M17 = np.block([[np.eye(C.shape[0]), C], [C.T, g**2 * P]])
    # (17) is implied by (16): its (2,2) block gives P ≻ CᵀC/γ² (README)
    assert np.linalg.eigvalsh(M16[n:2 * n, n:2 * n])[-1] < 0
    assert np.linalg.eigvalsh(P - C.T @ C / g**2)[0] > 0
    assert np.allclose(M16, M16.T, atol=1e-8 * max(1, np.abs(M16).max()))
    scale = max(1.0, np.linalg.norm(P, 2))
    assert np.linalg.eigvalsh(M16)[-1] < -1e-9 * scale
    assert np.linalg.eigvalsh(M17)[0] > 0
    assert np.linalg.eigvalsh(P)[0] > 0
    np.testing.assert_allclose(d.F, np.linalg.solve(P, V), rtol=1e-10)
    norms = independent_mode_norms(prob, d.F)
    assert np.all(np.isfinite(norms)) and np.max(norms) < g
    np.testing.assert_allclose(d.mode_norms, norms, rtol=1e-7)


def test_paper_feasibility_gamma1_eps025(paper):
    d = ht.synthesize(paper, gamma=1.0, eps=0.25)
    assert d.method == "theorem2" and d.gamma == 1.0 and d.eps == 0.25
    assert d.mode_norms.shape == (4,)
    assert d.achieved_gamma < 1.0
    assert d.lmi_margin < 0 and d.p_norm <= d.p_max
    check_theorem2_by_hand(paper, d)


def test_paper_printed_gain_by_exact_norms(paper, paper_F):
    # the paper claims ‖T_ωe‖∞ < γ = 1 for its printed F; check it
    norms = independent_mode_norms(paper, paper_F)
    np.testing.assert_allclose(ht.mode_norms(paper, paper_F)[0], norms, rtol=1e-8)
    assert np.max(norms) < ht.PAPER_PRINTED["gamma"]


def test_theorem2_minimum_is_certified_and_below_feasibility_level(paper):
    d = ht.synthesize(paper)
    check_theorem2_by_hand(paper, d)
    assert d.gamma < 1.0 and d.solve_time < 30
    assert d.details["gamma_lower"] < d.gamma <= d.details["gamma_lower"] * (1 + 2e-3)


def test_bisection_against_single_sdp_same_bound(paper):
    bis = ht.synthesize(paper, eps=0.25, p_max=1e5, rtol=1e-4)
    sdp = ht.synthesize(paper, eps=0.25, p_max=1e5, route="sdp")
    check_theorem2_by_hand(paper, bis)
    check_theorem2_by_hand(paper, sdp)
    # same problem, two routes: they agree to the bisection tolerance plus the
    # slack that the interior-point solver leaves at the SDP's optimum
    assert sdp.gamma == pytest.approx(bis.gamma, rel=2e-3)


def test_larger_p_bound_never_worse(paper):
    small = ht.synthesize(paper, eps=0.25, p_max=1e4)
    large = ht.synthesize(paper, eps=0.25, p_max=1e6)
    assert large.gamma <= small.gamma * (1 + 2e-3)
    assert small.p_norm <= 1e4 * (1 + 1e-6)


def test_spectrum_design_certified_and_not_worse(paper):
    t2 = ht.synthesize(paper)
    sp = ht.synthesize(paper, method="spectrum")
    assert sp.gamma <= t2.gamma * (1 + 1e-9)
    norms = independent_mode_norms(paper, sp.F)
    assert np.all(np.isfinite(norms)) and np.max(norms) < sp.gamma
    # re-check the extended bounded-real LMIs by hand
    G, W = sp.details["G"], sp.details["W"]
    np.testing.assert_allclose(sp.F, np.linalg.solve(G, W), rtol=1e-10)
    n, p = 3, 3
    for Pi, lam in zip(sp.details["P_i"], sp.details["lambdas"]):
        GA = G @ paper.leader_A - (1 - lam) * W @ paper.C_tilde
        # the γ-form of de Oliveira et al. with (G, W, P_i) scaled back by γ
        g = sp.gamma
        Gs, Ps, GAs = g * G, g * Pi, g * GA
        M = np.block([[Gs + Gs.T - Ps, GAs, Gs @ paper.B_hat_w, np.zeros((n, p))],
                      [GAs.T, Ps, np.zeros((n, 1)), paper.C.T],
                      [(Gs @ paper.B_hat_w).T, np.zeros((1, n)), g * np.eye(1),
                       np.zeros((1, p))],
                      [np.zeros((p, n)), paper.C, np.zeros((p, 1)), g * np.eye(p)]])
        assert np.linalg.eigvalsh(0.5 * (M + M.T))[0] > 0


def test_spectrum_affine_in_lambda_form(paper):
    d = ht.synthesize(paper, method="spectrum", max_modes=2)
    assert d.details["affine_in_lambda"]
    norms = independent_mode_norms(paper, d.F)
    assert np.max(norms) < d.gamma


def test_fixed_gamma_spectrum(paper):
    d = ht.synthesize(paper, gamma=0.6, method="spectrum")
    assert d.achieved_gamma < 0.6


@settings(max_examples=4)
@given(undirected_graphs(max_followers=6))
def test_spectrum_never_worse_than_theorem2_random_graphs(graph):
    A, h = graph
    prob = leader_problem(A, h=h)
    try:
        t2 = ht.synthesize(prob, rtol=1e-2)
    except InfeasibleError:
        t2 = None          # Theorem 2 can fail at every γ when λ0 is near 1
    sp = ht.synthesize(prob, method="spectrum", rtol=1e-2)
    if t2 is not None:
        assert sp.gamma <= t2.gamma * (1 + 1e-9)
    assert np.max(independent_mode_norms(prob, sp.F)) < sp.gamma


def test_theorem2_infeasible_for_every_gamma_detected_fast():
    # two followers that only hear the leader, one of them very weakly: the λ_i
    # are 1 - c_i/κ, both positive, and λ0 is close to 1.  Theorem 2 needs one
    # Lyapunov matrix for every |λ| <= λ0, negative λ included, i.e. a gain
    # margin the leader's double integrator forbids; the spectrum design only
    # needs the two actual eigenvalues.
    A = np.zeros((3, 3))
    A[1:, 0] = [0.01, 0.2]
    prob = leader_problem(A, h=1.0)
    assert prob.lambda0 > 0.99 and np.all(prob.eigenvalues > 0)
    with pytest.raises(InfeasibleError, match="every gamma"):
        ht.synthesize(prob, eps=0.25)
    sp = ht.synthesize(prob, method="spectrum", rtol=1e-2)
    assert np.max(independent_mode_norms(prob, sp.F)) < sp.gamma


def test_infeasible_gamma_raises_with_status_and_hint(paper):
    with pytest.raises(InfeasibleError) as info:
        ht.synthesize(paper, gamma=0.05, eps=0.25)
    assert info.value.status and "raise gamma" in str(info.value)


def test_cvxopt_global_options_untouched(paper):
    import cvxopt.solvers as cvs
    before = dict(cvs.options)
    cvs.options["show_progress"] = True
    cvs.options["my_marker"] = 1
    try:
        ht.synthesize(paper, gamma=1.0, eps=0.25)
        assert cvs.options["show_progress"] is True and cvs.options["my_marker"] == 1
    finally:
        cvs.options.clear()
        cvs.options.update(before)


def test_solver_options_are_per_problem(paper):
    with pytest.raises(InfeasibleError):
        ht.synthesize(paper, gamma=1.0, eps=0.25, max_iterations=1)
    assert ht.synthesize(paper, gamma=1.0, eps=0.25).achieved_gamma < 1


@pytest.mark.parametrize("kw, exc, text", [
    (dict(gamma=0.0), ParameterError, "gamma must be > 0"),
    (dict(gamma=-1.0), ParameterError, "gamma must be > 0"),
    (dict(eps=0.0), ParameterError, "eps must be > 0"),
    (dict(method="riccati"), ParameterError, "method must be one of"),
    (dict(solver="nosuch"), ParameterError, "solver must be one of"),
    (dict(solver="mosek"), SolverNotInstalledError, "not installed"),
    (dict(route="fast"), ParameterError, "route"),
    (dict(bogus_option=1), ParameterError, "solver option"),
])
def test_bad_arguments(paper, kw, exc, text):
    with pytest.raises(exc, match=text):
        ht.synthesize(paper, **kw)


def test_undetectable_pair_refused():
    Ah = np.diag([1.2, 1.0, 0.5])         # θ1 unstable and invisible through θ3
    prob = ht.TrackingProblem(Ah, 1, [[0.5]], [[1.0]], path_adjacency(2), [[1.0]],
                              np.eye(3), h=0.2)
    with pytest.raises(NotDetectableError, match="detectable"):
        ht.synthesize(prob, gamma=1.0, eps=0.25)


def test_directed_graph_refused():
    A = path_adjacency(2)
    A[1, 2] = 0.0
    prob = leader_problem(A, require_undirected=False)
    with pytest.raises(TheoremNotApplicableError):
        ht.synthesize(prob, gamma=1.0, eps=0.25)


def test_paper_printed_gain_has_a_theorem2_certificate(paper, paper_F):
    # the paper says its F comes from LMI (16) at γ = 1, ε = 0.25: some P must
    # certify it there (V = P F); the certificate is re-checked by hand
    d = ht.theorem2_certificate(paper, paper_F, 1.0, 0.25)
    np.testing.assert_allclose(d.F, paper_F)
    check_theorem2_by_hand(paper, d)
    # Theorem 2 is only sufficient: far below the gain's true norm no P exists
    with pytest.raises(InfeasibleError):
        ht.theorem2_certificate(paper, paper_F, 0.6)
