"""Directed follower graphs: the stacked network norm, stability, disk certificates,
designs and string stability (hinf_tracking.directed).

Every reference is computed independently here: AB13DD on the dense stacked system
(the direct route), a dense SVD for the disk radius, numpy eigenvalues of the stacked
state matrix for stability.  No number is copied from the paper or the issue.
"""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import hinf_tracking as ht
from conftest import stacked_ab13dd
from hinf_tracking.analysis.stacked import stacked_matrices, stacked_state_matrix
from hinf_tracking.directed import (certify_disk, directed_eigenvalues,
                                    directed_network_norm, directed_ring_adjacency,
                                    directed_stability, link_norms, platoon_adjacency,
                                    random_directed_adjacency, spectral_disk, tune_directed)
from hinf_tracking.exceptions import (CertificateError, DimensionError, GraphError,
                                      InfeasibleError, InputTypeError, ParameterError,
                                      SpanningTreeError)

PAPER = ht.paper_example()
F_PAPER = np.array(ht.PAPER_PRINTED["F"])


def _directed(adj):
    return PAPER.replace(adjacency=adj, require_undirected=False)


def _direct_reference(prob, F):
    """AB13DD on the dense stacked system, built from its definition (conftest)."""
    return stacked_ab13dd(prob, F, tol=1e-10)


# -- the network norm ------------------------------------------------------------------

@pytest.mark.parametrize("adj", [
    lambda: platoon_adjacency(12),                           # one Jordan block
    lambda: platoon_adjacency(12, weight=0.7),
    lambda: directed_ring_adjacency(15, n_pins=3),
    lambda: random_directed_adjacency(25, pinned_fraction=0.2, seed=1),
    lambda: platoon_adjacency(10, bidirectional=True, back_weight=0.3),
], ids=["platoon", "platoon-0.7", "ring", "random", "asymmetric-bidirectional"])
def test_sparse_route_equals_the_stacked_system(adj):
    prob = _directed(adj())
    ref = _direct_reference(prob, F_PAPER)
    res = directed_network_norm(prob, F_PAPER, route="sparse", certify=False)
    assert res.lower == pytest.approx(ref, rel=1e-6)
    assert res.lower <= ref * (1 + 1e-9)          # evaluations: never above the peak
    # the level-set test closes the bracket: exact, and the upper end holds the peak
    assert res.kind == "exact" and res.upper_from.startswith("level-set")
    assert ref * (1 - 1e-9) <= res.upper <= res.lower * (1 + 1e-6)
    direct = directed_network_norm(prob, F_PAPER, route="direct")
    assert direct.kind == "exact" and direct.value == pytest.approx(ref, rel=1e-9)


@pytest.mark.slow
def test_sparse_route_equals_the_stacked_system_at_150_followers():
    prob = _directed(random_directed_adjacency(150, pinned_fraction=0.1, seed=7))
    ref = _direct_reference(prob, F_PAPER)
    res = directed_network_norm(prob, F_PAPER, route="sparse", certify=False)
    assert res.lower == pytest.approx(ref, rel=1e-6)
    assert res.kind == "exact" and ref * (1 - 1e-9) <= res.upper


@settings(max_examples=12)
@given(n=st.integers(2, 9), seed=st.integers(0, 10_000), scale=st.floats(0.3, 2.0))
def test_network_norm_property_random_digraphs(n, seed, scale):
    prob = _directed(random_directed_adjacency(n, in_degree=2, pinned_fraction=0.3,
                                               seed=seed))
    F = scale * F_PAPER
    ref = _direct_reference(prob, F)
    net = ht.NetworkClosedLoop(prob, F)
    if np.isinf(ref):
        assert np.isinf(net.hinfnorm()[0])
        return
    assert net.hinfnorm()[0] == pytest.approx(ref, rel=1e-9)
    res = directed_network_norm(prob, F, route="sparse", certify=False)
    assert res.lower == pytest.approx(ref, rel=1e-5)
    if res.kind == "exact":                       # the level-set upper end holds the peak
        assert res.lower <= ref * (1 + 1e-9) and ref <= res.upper * (1 + 1e-9)


def test_the_largest_mode_norm_is_not_the_network_norm_on_a_platoon():
    prob = _directed(platoon_adjacency(15))
    norms, _ = ht.mode_norms(prob, F_PAPER, eigenvalues=np.unique(prob.eigenvalues))
    net = ht.NetworkClosedLoop(prob, F_PAPER).hinfnorm()[0]
    assert net > 1.5 * np.max(norms)          # the error grows along the string


def test_undirected_graphs_keep_theorem_1():
    net = ht.NetworkClosedLoop(PAPER, F_PAPER)
    spectral = net.hinfnorm()[0]
    assert spectral == net.norm_report().value
    assert directed_network_norm(PAPER, F_PAPER).value == pytest.approx(spectral, rel=1e-8)


def test_a_bracket_is_never_returned_as_a_number():
    prob = _directed(platoon_adjacency(30))       # without the level-set test: the disk
    res = directed_network_norm(prob, F_PAPER, route="sparse", level_set_states=0)
    assert res.kind == "bracket" and np.isnan(res.value)
    assert res.lower <= res.upper
    assert res.relative_width > 0


# -- stability -------------------------------------------------------------------------

def test_platoon_eigenvalues_are_exact_where_dense_eig_scatters():
    prob = _directed(platoon_adjacency(60))
    ev, complete = directed_eigenvalues(prob.D_breve)
    assert complete and np.all(ev == prob.D_breve.diagonal())


@settings(max_examples=15)
@given(n=st.integers(2, 10), seed=st.integers(0, 10_000), scale=st.floats(0.05, 3.0))
def test_stability_decouples_through_the_complex_modes(n, seed, scale):
    prob = _directed(random_directed_adjacency(n, in_degree=2, pinned_fraction=0.2,
                                               seed=seed))
    F = scale * F_PAPER
    A = stacked_state_matrix(prob, F).toarray()
    rho = np.max(np.abs(np.linalg.eigvals(A)))
    verdict = directed_stability(prob, F)
    if abs(rho - 1) > 1e-6:                      # away from the boundary: the plain test
        assert verdict.stable == (rho < 1)
        assert verdict.spectral_radius == pytest.approx(rho, abs=1e-6)


# -- disks and certificates ----------------------------------------------------------

@pytest.mark.parametrize("theta", ["identity", "perron", "depth"])
def test_disk_radius_is_an_upper_bound_of_the_scaled_norm(directed_problem, theta):
    from hinf_tracking.directed import depth_theta, perron_theta

    th = {"identity": None, "perron": perron_theta(directed_problem, 0.5),
          "depth": depth_theta(directed_problem, 0.8)}[theta]
    disk = spectral_disk(directed_problem, th)
    D = directed_problem.D_breve.toarray()
    s = np.sqrt(disk.theta)
    M = (s[:, None] * (D - disk.center * np.eye(D.shape[0]))) / s[None, :]
    assert disk.radius >= np.linalg.svd(M, compute_uv=False)[0]
    ev = np.linalg.eigvals(D)
    assert np.all(np.abs(ev - disk.center) <= disk.radius * (1 + 1e-9))


def test_half_plane_bound_and_m_matrix_scaling_hold(directed_problem):
    from hinf_tracking.directed import mmatrix_theta

    theta = mmatrix_theta(directed_problem)
    D = directed_problem.D_breve.toarray()
    H = directed_problem.kappa * (np.eye(D.shape[0]) - D)
    Th = np.diag(theta)
    assert np.all(theta > 0) and np.linalg.eigvalsh(Th @ H + H.T @ Th)[0] > 0
    disk = spectral_disk(directed_problem, theta)
    scaled = disk.theta                          # normalised like the disk's
    lhs = np.diag(scaled) @ D + D.T @ np.diag(scaled)
    assert np.all(np.linalg.eigvalsh(2 * disk.half_plane * np.diag(scaled) - lhs) >= -1e-12)
    assert np.all(np.linalg.eigvals(D).real <= disk.half_plane + 1e-12)
    assert disk.half_plane < 1


def test_a_directed_ring_gets_a_certified_design_through_the_half_plane():
    prob = _directed(directed_ring_adjacency(10))
    d = ht.synthesize(prob, method="disk")
    cert = d.certificate
    assert cert.S is not None and cert.S.item() > 0       # the half-plane term is used
    assert cert.gamma >= _direct_reference(prob, cert.F)
    with pytest.raises(CertificateError):
        certify_disk(prob, cert.F, cert.disk, cert.P, cert.T, -cert.S)


def test_disk_design_is_certified_and_the_certificate_is_rejected_when_perturbed():
    prob = _directed(platoon_adjacency(8))
    d = ht.synthesize(prob, method="disk")
    cert = d.certificate
    again = certify_disk(prob, cert.F, cert.disk, cert.P, cert.T, cert.S)
    assert again.gamma == pytest.approx(cert.gamma, rel=1e-9)
    assert again.gamma >= _direct_reference(prob, cert.F)
    assert d.achieved_gamma <= d.gamma
    with pytest.raises(CertificateError):
        certify_disk(prob, 4 * cert.F, cert.disk, cert.P, cert.T, cert.S)
    with pytest.raises(CertificateError):
        certify_disk(prob, cert.F, cert.disk, -cert.P, cert.T, cert.S)
    bigger = type(cert.disk)(cert.disk.center, 3 * cert.disk.radius, cert.disk.theta,
                             cert.disk.cond, "wrong", "test", cert.disk.half_plane)
    with pytest.raises(CertificateError):
        certify_disk(prob, cert.F, bigger, cert.P, cert.T, cert.S)
    # a disk that claims more than D̆ proves (a review: radius / 5 or cond = 0 was
    # accepted, with γ 0.31 against the norm 0.89 of a 10-car platoon)
    for radius, cond in ((cert.disk.radius / 5, cert.disk.cond), (cert.disk.radius, 0.0)):
        fake = type(cert.disk)(cert.disk.center, radius, cert.disk.theta, cond,
                               cert.disk.label, "test", cert.disk.half_plane)
        with pytest.raises(CertificateError, match="not proven for this problem"):
            certify_disk(prob, cert.F, fake, cert.P, cert.T, cert.S)
    with pytest.raises(CertificateError, match="finite"):
        certify_disk(prob, cert.F, cert.disk, np.full_like(cert.P, np.nan), cert.T, cert.S)
    # a review: a NaN centre and a P of the wrong shape escaped as numpy errors
    nan_centre = type(cert.disk)(np.nan, cert.disk.radius, cert.disk.theta, cert.disk.cond,
                                 cert.disk.label, "test", cert.disk.half_plane)
    with pytest.raises(CertificateError, match="centre"):
        certify_disk(prob, cert.F, nan_centre, cert.P, cert.T, cert.S)
    with pytest.raises(DimensionError, match="P must be 3 x 3"):
        certify_disk(prob, cert.F, cert.disk, cert.P[:2, :2], cert.T, cert.S)


def test_a_weight_below_the_rounding_of_the_diagonal_gets_no_m_matrix_disk():
    # a review: a legal platoon whose link weight 1e-17 makes κ(I - D̆) exactly
    # singular in floating point crashed the disk design inside SuperLU
    from hinf_tracking.directed import candidate_disks, mmatrix_theta

    adj = platoon_adjacency(4).toarray()
    adj[2, 1] = 1e-17
    prob = _directed(adj)
    assert np.all(np.isnan(mmatrix_theta(prob)))
    assert all(d.label != "M-matrix" for d in candidate_disks(prob))
    try:
        d = ht.disk_synthesize(prob)
    except InfeasibleError:
        return
    assert d.gamma >= _direct_reference(prob, d.F)


@pytest.mark.parametrize("weak", [3e-13, 1e-12, 3.7e-10])
def test_a_weak_link_is_measured_with_its_own_weight(weak):
    # a review: the pairs were rounded to 12 decimals and measured rounded (a link
    # of 2.5e-13 was reported with norm 0).  ‖H_ij‖ is linear in D̆_ij: the weak
    # row over its weight is the unit-weight transfer's norm, computed here by AB13DD
    import control
    import scipy.sparse as sp

    adj = platoon_adjacency(3).toarray()
    adj[3, 1], adj[3, 2] = 1.0, weak
    prob = _directed(adj)
    D = prob.D_breve.toarray() if sp.issparse(prob.D_breve) else np.asarray(prob.D_breve)
    row = [r for r in link_norms(prob, F_PAPER) if r["d_ij"] == D[2, 1]]
    assert len(row) == 1
    A = prob.leader_A - (1 - D[2, 2]) * F_PAPER @ prob.C_tilde
    unit = control.norm(control.ss(A, F_PAPER, prob.C_tilde, 0, prob.dt), p="inf", tol=1e-10)
    assert row[0]["norm"] == pytest.approx(D[2, 1] * unit, rel=1e-8)


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(3, 7))
def test_the_direct_route_upper_end_is_above_every_evaluation(seed, n):
    # a review: the direct route returned AB13DD's value (a lower end) as its upper
    # end too, and a design's certified γ came out 2e-11 below σ_max at one frequency
    prob = _directed(random_directed_adjacency(n, pinned_fraction=0.3, seed=seed))
    res = directed_network_norm(prob, F_PAPER, route="direct")
    A, B, C, D = stacked_matrices(prob, F_PAPER)
    w = np.concatenate([np.linspace(0, np.pi, 400), np.geomspace(1e-5, 0.1, 200),
                        [res.fpeak]])                   # dt = True: rad per sample
    eye = np.eye(A.shape[0])
    top = max(np.linalg.norm(C @ np.linalg.solve(np.exp(1j * x) * eye - A, B) + D, 2)
              for x in w)
    assert res.upper == res.lower * (1 + 2 * 1e-10)       # AB13DD's value, 1 + 2 tol
    assert top <= res.upper


def test_disk_certificate_bounds_the_exact_norm_on_the_canonical_digraphs(directed_problem):
    F = ht.synthesize(directed_problem, method="disk").F
    cert = ht.disk_certificate(directed_problem, F)
    assert cert is not None
    assert cert.gamma >= _direct_reference(directed_problem, F) * (1 - 1e-9)


def test_disk_certificate_on_an_undirected_graph_bounds_theorem_1():
    cert = ht.disk_certificate(PAPER, F_PAPER)
    assert cert is not None
    assert cert.gamma >= ht.NetworkClosedLoop(PAPER, F_PAPER).hinfnorm()[0]


# -- string stability ------------------------------------------------------------------

def test_link_transfer_of_a_platoon_has_dc_gain_one_and_sets_the_growth():
    prob = _directed(platoon_adjacency(10))
    (row,) = link_norms(prob, F_PAPER)
    A = prob.leader_A - (1 - row["d_ii"]) * F_PAPER @ prob.C_tilde
    dc = row["d_ij"] * prob.C_tilde @ np.linalg.solve(np.eye(3) - A, F_PAPER)
    assert dc.item() == pytest.approx(1.0, rel=1e-9)       # the leader's integrator
    assert row["norm"] > 1                                   # the printed F amplifies
    short = ht.NetworkClosedLoop(_directed(platoon_adjacency(20)), F_PAPER).hinfnorm()[0]
    long = ht.NetworkClosedLoop(_directed(platoon_adjacency(40)), F_PAPER).hinfnorm()[0]
    # 20 more cars: the link gain to the 20th power, up to a factor that grows slowly
    assert row["norm"] ** 20 < long / short < 1.2 * row["norm"] ** 20


def test_string_stable_design_lowers_the_link_norm():
    prob = _directed(platoon_adjacency(6))
    plain = ht.synthesize(prob, method="disk")
    stable = ht.synthesize(prob, method="disk", string_stable=True)
    assert stable.link_norm < plain.link_norm
    assert stable.link_norm < 1.01
    assert stable.achieved_gamma <= stable.gamma
    assert directed_stability(prob, stable.F).spectral_radius <= 0.999 + 1e-12


# -- tune and auto ----------------------------------------------------------------------

def test_tune_on_a_directed_graph_never_worsens_its_start():
    prob = _directed(directed_ring_adjacency(6, n_pins=2))
    start = directed_network_norm(prob, F_PAPER).value
    d = ht.tune(prob, F_PAPER, maxiter=40)
    assert isinstance(d, ht.DirectedDesign) and d.method == "tune"
    # γ is the direct route's upper end: AB13DD's value times 1 + 2 tol
    assert d.achieved_gamma <= d.gamma <= d.achieved_gamma * (1 + 3e-10)
    assert d.achieved_gamma <= start
    assert d.gamma == pytest.approx(_direct_reference(prob, d.F), rel=1e-9)


def test_auto_on_a_directed_graph_returns_the_best_certified_route():
    prob = _directed(platoon_adjacency(5))
    d = ht.synthesize(prob, method="auto", time_limit=5)
    routes = [r["route"] for r in d.details["auto_report"]]
    assert routes[0] == "disk" and any(r.startswith("tune") for r in routes)
    assert d.achieved_gamma <= d.gamma
    assert d.gamma <= min(r["gamma"] for r in d.details["auto_report"]
                          if np.isfinite(r["gamma"])) * (1 + 1e-12)


# -- bad input ---------------------------------------------------------------------------

@pytest.mark.parametrize("call, exc, fragment", [
    (lambda: platoon_adjacency(0), ParameterError, "n_cars must be a positive integer"),
    (lambda: platoon_adjacency(3, weight=-1), ParameterError, "weight"),
    (lambda: directed_ring_adjacency(1), ParameterError, "n_followers >= 2"),
    (lambda: directed_ring_adjacency(4, n_pins=5), ParameterError, "n_pins must be at most"),
    (lambda: random_directed_adjacency(5, pinned_fraction=2), ParameterError,
     "pinned_fraction must be in [0, 1]"),
    (lambda: directed_network_norm(_directed(platoon_adjacency(3)), F_PAPER, route="x"),
     ParameterError, "route"),
    (lambda: directed_network_norm(None, F_PAPER), InputTypeError, "problem must be"),
    (lambda: spectral_disk(_directed(platoon_adjacency(3)), theta=[1, -1, 1]),
     ParameterError, "theta must be 3 positive finite numbers"),
    (lambda: tune_directed(_directed(platoon_adjacency(3)), 0 * F_PAPER), InfeasibleError,
     "F0 does not stabilise"),
    (lambda: ht.synthesize(_directed(platoon_adjacency(3)), gamma=1.0, eps=0.25),
     ht.TheoremNotApplicableError, "method='disk'"),
])
def test_bad_input_gets_a_clear_error(call, exc, fragment):
    import re

    with pytest.raises(exc, match=re.escape(fragment)):
        call()


def test_a_digraph_without_a_spanning_tree_or_with_negative_weights_is_refused():
    adj = platoon_adjacency(4).toarray()
    adj[3, 2] = 0.0                         # cars 3 and 4 no longer hear anyone
    with pytest.raises(SpanningTreeError, match="3, 4"):
        _directed(adj)
    adj = platoon_adjacency(4).toarray()
    adj[2, 1] = -1.0
    with pytest.raises(GraphError, match="weights must be >= 0"):
        _directed(adj)


# -- the spec and the CLI ------------------------------------------------------------------

def test_directed_spec_runs_the_directed_routes(tmp_path):
    import json
    import os

    from hinf_tracking.app.cli import main
    from hinf_tracking.app.spec import load_spec, problem_from_spec

    path = os.path.join(os.path.dirname(__file__), "..", "examples", "platoon6.toml")
    problem, _ = problem_from_spec(load_spec(path))
    assert not problem.is_undirected and problem.adjacency[2, 1] > 0 == problem.adjacency[1, 2]
    main(["design", path, "--out", str(tmp_path), "--quiet"])
    results = json.loads((tmp_path / "results.json").read_text())
    methods = [d["method"] for d in results["directed"]["designs"]]
    assert methods[0] == "disk" and "theorem2" not in results
    for row in results["norms"].values():
        assert row["kind"] == "exact" and row["route"] == "direct"


def test_an_unstable_network_has_norm_inf_on_both_routes():
    prob = _directed(directed_ring_adjacency(6, n_pins=2))
    F = 40 * F_PAPER                                     # far too much gain
    assert directed_stability(prob, F).stable is False
    fpeaks = []
    for route in ("direct", "sparse"):
        res = directed_network_norm(prob, F, route=route)
        assert res.kind == "exact" and np.isinf(res.value) and res.route == route
        fpeaks.append(res.fpeak)
    # both at the angle of the stacked matrix's largest pole (a review: NaN on "direct")
    M = stacked_state_matrix(prob, F)
    ev = np.linalg.eigvals(M.toarray() if hasattr(M, "toarray") else M)
    angle = abs(np.angle(ev[np.argmax(np.abs(ev))]))
    assert fpeaks == pytest.approx([angle, angle], abs=1e-9)


def test_an_evaluation_beyond_the_float_range_claims_nothing():
    from hinf_tracking.directed._sparse_transfer import SparseTransfer, sigma_or_nan

    transfer = SparseTransfer(np.array([[0.5]]), [[1e200]], [[1e200]], 1)
    assert np.isnan(sigma_or_nan(transfer, 0.0))
    assert np.isnan(sigma_or_nan(transfer, 0.0, exact=True))


def test_the_top_eigenvector_survives_lapack_s_subset_routine():
    # found by the benchmark: disk_synthesize on a 300-car platoon raised IndexError,
    # since eigh(subset_by_index=...) returned no vector for this Gram matrix T^H T
    # (the design's, saved from that run; its largest eigenvalue 0.050625 is repeated)
    import os

    import scipy.sparse as sp

    from hinf_tracking.directed._sparse_transfer import top_eigenvector

    d = np.load(os.path.join(os.path.dirname(__file__), "data", "eigh_subset_failure.npz"))
    n = int(d["n"])
    G = sp.coo_matrix((d["data"], (d["row"], d["col"])), shape=(n, n)).toarray()
    v = top_eigenvector(G)
    top = np.linalg.eigvalsh(G)[-1]
    assert np.linalg.norm(v) == pytest.approx(1.0)
    assert np.real(v.conj() @ G @ v) == pytest.approx(top, rel=1e-12)
