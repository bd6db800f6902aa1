"""BreveSpectrum against dense numpy.linalg.eigvalsh on graphs of a few thousand nodes."""

import numpy as np
import pytest
import scipy.sparse as sp

from hinf_tracking import graphs, topology
from hinf_tracking.exceptions import DimensionError, InputTypeError, ParameterError
from hinf_tracking.spectral.spectrum import BreveSpectrum, Enclosure

H = 0.2


def _setup(adj, ev=None, **kw):
    adj = topology.as_adjacency(adj)
    D = topology.d_breve(adj, H)
    kappa = topology.kappa0(adj) + H
    if ev is None:
        ev = np.linalg.eigvalsh(D.toarray() if sp.issparse(D) else D)
    kw.setdefault("dense_max", 200)     # sparse routes on graphs of ~1000 nodes
    return BreveSpectrum(D, kappa, progress=False, **kw), ev, D, kappa


def _gap_points(ev, idx):
    """Points halfway between distinct neighbouring eigenvalues near ev[idx]."""
    distinct = np.unique(np.round(ev, 11))
    k = int(np.searchsorted(distinct, ev[idx]))
    k = min(max(k, 1), distinct.size - 1)
    return 0.5 * (distinct[k - 1] + distinct[k])


def _check_extremes(spec, ev):
    lo, hi = spec.extremes()
    assert isinstance(lo, Enclosure) and lo.rigorous and hi.rigorous
    # the dense reference is itself exact only to LAPACK's backward error
    # (n eps ‖D̆‖, as the module takes it): the rigorous Rayleigh-quotient
    # bound was measured 4e-15 above eigvalsh's λ_max on 600 followers
    tol = ev.size * np.finfo(float).eps * max(abs(ev[0]), abs(ev[-1]))
    # (applied where the bound is tight: the Lanczos/Rayleigh side of each end)
    assert lo.lo <= ev[0] <= lo.hi + tol and hi.lo - tol <= ev[-1] <= hi.hi
    assert abs(hi.value - ev[-1]) < 1e-10
    assert abs(lo.value - ev[0]) < 1e-10
    return lo, hi


def _check_window(spec, ev, a, b, complete=True):
    w = spec.eigenvalues_in(a, b)
    ref = ev[(ev >= a) & (ev <= b)]
    assert len(w.values) == ref.size
    np.testing.assert_allclose(w.values, ref, atol=1e-10, rtol=0)
    assert np.all(np.abs(w.values - ref) <= w.errors + 1e-13)
    if complete:
        assert w.count == ref.size and w.complete
    return w


# ---------------------------------------------------------------- dense route

def test_dense_route_small_graph_and_components():
    adj = graphs.erdos_renyi_adjacency(800, mean_degree=2.0, seed=4)   # many components
    spec, ev, D, _ = _setup(adj, dense_max=2000)
    assert spec.route == "dense" and spec.is_affordable
    _check_extremes(spec, ev)
    for x in (ev[0] - 1e-9, ev[100] + 1e-13, 0.3, ev[-1] + 1e-9):
        assert spec.count_below(x) == np.sum(ev < x)
    _check_window(spec, ev, ev[-30] - 1e-12, 1.0)
    # explicit components give the same answer
    comps = topology.follower_components(adj)
    spec2 = BreveSpectrum(D, spec.kappa, comps, progress=False)
    assert spec2.count_below(0.3) == spec.count_below(0.3)


def test_star_isolated_pinned_followers_multiplicity():
    adj = np.zeros((4001, 4001))
    adj[1:, 0] = np.where(np.arange(4000) % 2, 1.0, 0.5)   # nobody talks to anybody
    adj = sp.csr_matrix(adj)
    kappa = 1.0 + H                                    # D̆ is diagonal, known exactly
    ev = np.sort(1.0 - adj[1:, 0].toarray().ravel() / kappa)
    spec, _, _, _ = _setup(adj, ev=ev)
    assert spec.route == "dense" and spec.blocks[0].components == 4000
    i = spec.inertia(ev[0])
    assert (i.negative, i.zero, i.positive) == (0, 2000, 2000)
    w = _check_window(spec, ev, 0.0, 1.0)
    assert len(w) == 4000


def test_dense_input():
    D = np.array([[0.5, 0.25, 0.0], [0.25, 0.5, 0.0], [0.0, 0.0, 0.9]])
    spec = BreveSpectrum(D, 4.0, progress=False)
    assert spec.route == "dense"
    assert spec.count_in(0.2, 0.8) == 2
    np.testing.assert_allclose(spec.eigenvalues_in(-1, 1).values, [0.25, 0.75, 0.9])
    assert spec.gap().value == pytest.approx(0.1)


# ------------------------------------------------------- banded / factor route

@pytest.mark.parametrize("n", [1000, pytest.param(3000, marks=pytest.mark.slow)])
def test_weak_ring_banded_extremes_gap_counts_windows(n):
    adj = graphs.ring_adjacency(n, pin_weight=2e-4 * n / 3000)
    spec, ev, _, kappa = _setup(adj)
    assert spec.route == "banded" and spec.is_affordable
    lo, hi = _check_extremes(spec, ev)
    assert 1 - hi.value < 1e-7
    g = spec.gap()
    assert g.lo <= 1 - ev[-1] <= g.hi or abs(g.value - (1 - ev[-1])) < 1e-15
    assert g.rigorous and g.width < 1e-13
    # counts at points just beside eigenvalues, ring eigenvalues are near-double
    for idx in (0, 5, n // 2, n - 10, n - 1):
        for x in (ev[idx] - 1e-11, ev[idx] + 1e-11):
            i = spec.inertia(x)
            if i.margin < 1e-11:
                assert i.negative == np.sum(ev < x)
        x = _gap_points(ev, idx)
        assert spec.count_below(x) == np.sum(ev < x)
    _check_window(spec, ev, _gap_points(ev, n - 10), 1.0)
    _check_window(spec, ev, -1.0, _gap_points(ev, 7))
    _check_window(spec, ev, _gap_points(ev, n // 2), _gap_points(ev, n // 2 + 6))


def test_grid_repeated_eigenvalues_banded():
    # square grid pinned at a corner: the diagonal reflection gives exactly
    # repeated eigenvalues (antisymmetric modes of a symmetric pair of paths)
    adj = graphs.grid_adjacency(30, 30)
    spec, ev, _, _ = _setup(adj)
    assert spec.route == "banded"
    assert np.min(np.diff(ev)) < 1e-12          # there are repeats
    _check_extremes(spec, ev)
    # a window around a repeated eigenvalue near the top
    d = np.diff(ev)
    rep = int(np.flatnonzero(d < 1e-12)[-1])
    a, b = _gap_points(ev, rep - 2), 1.0
    w = _check_window(spec, ev, a, b)
    assert np.sum(np.diff(w.values) < 1e-12) >= 1


@pytest.mark.parametrize("n", [1500, pytest.param(3000, marks=pytest.mark.slow)])
def test_rgg_factor_route_and_disconnected(n):
    adj = graphs.random_geometric_adjacency(n, seed=1)
    spec, ev, _, _ = _setup(adj, fill_budget=60 * n)
    assert spec.route == "factor" and len(spec.blocks) == 2
    assert spec.blocks[0].route == "dense" and spec.blocks[0].components > 1
    _check_extremes(spec, ev)
    for idx in (3, n - 10):
        x = _gap_points(ev, idx)
        assert spec.count_below(x) == np.sum(ev < x)
    _check_window(spec, ev, _gap_points(ev, n - 8), 1.0)
    _check_window(spec, ev, -1.0, _gap_points(ev, 4))


def test_forced_factor_route_on_er():
    adj = graphs.erdos_renyi_adjacency(1000, seed=5)
    spec, ev, _, _ = _setup(adj, route="factor")
    assert spec.route == "factor"
    _check_extremes(spec, ev)
    x = _gap_points(ev, 995)
    assert spec.count_in(x, 1.0) == np.sum(ev >= x)
    w = spec.eigenvalues_in(x, 1.0)
    np.testing.assert_allclose(w.values, ev[ev >= x], atol=1e-10, rtol=0)
    assert w.count == np.sum(ev >= x)


def test_fill_reducing_ldl_admits_geometric_graphs_beyond_the_rcm_envelope():
    # a random geometric graph whose RCM envelope exceeds the budget while its
    # AMD-ordered L is far smaller: factor route, counts exact against eigvalsh
    n = 1500
    adj = graphs.random_geometric_adjacency(n, seed=3)
    spec, ev, D, _ = _setup(adj, fill_budget=15 * n)
    big = max(spec.blocks, key=lambda b: b.size)
    assert big.route in ("factor", "banded") and big.fill is not None
    assert big.envelope > 15 * n >= big.fill
    assert "AMD-ordered LDLᵀ" in big.reason
    for idx in (0, 7, n // 3, n // 2, n - 40, len(ev) - 1):
        x = _gap_points(ev, idx)
        i = spec.inertia(x)
        assert i.margin < 1e-9 and "AMD" in i.how
        assert (i.negative, i.zero, i.positive) == (np.sum(ev < x), 0, np.sum(ev > x))
    _check_extremes(spec, ev)
    _check_window(spec, ev, _gap_points(ev, n // 2), _gap_points(ev, n // 2 + 9))


def test_ldl_margin_covers_the_backward_error_of_the_factors():
    # the a-posteriori margin bounds ‖L D Lᵀ - P(M - sI)Pᵀ‖₂ of the computed factors
    adj = graphs.random_geometric_adjacency(500, seed=2)
    spec, ev, D, kappa = _setup(adj, route="factor")
    blk = [b for b in spec._blocks if b.route == "factor"][0]
    M = blk.M
    mu = np.linalg.eigvalsh(M.toarray())
    for s in (0.3 * kappa, 0.5 * (mu[len(mu) // 2] + mu[len(mu) // 2 + 1])):
        neg, zero, pos, margin = blk.inertia_mu(s)
        assert (neg, zero, pos) == (np.sum(mu < s), 0, np.sum(mu > s))
        ldl = blk.ldl
        assert ldl.factor(s)
        from cvxopt import cholmod, matrix
        perm = matrix(np.arange(M.shape[0], dtype=float))
        cholmod.solve(ldl._F, perm, sys=8)
        q = np.argsort(np.array(perm).ravel().astype(int))
        absL, d, _ = ldl.factors()
        # signs of L are lost in |L|: rebuild L from a fresh factorisation
        assert ldl.factor(s)
        Lc = cholmod.getfactor(ldl._F)
        ldl.shift = None
        colptr, rowind, vals = Lc.CCS
        L = sp.csc_matrix((np.array(vals).ravel(), np.array(rowind).ravel(),
                           np.array(colptr).ravel()), shape=M.shape)
        np.testing.assert_array_equal(L.diagonal(), d)
        L.setdiag(1.0)
        E = (L @ sp.diags(d) @ L.T - (M - s * sp.identity(M.shape[0]))[q][:, q]).toarray()
        assert np.linalg.norm(E, 2) <= margin


def test_flop_budget_sends_expanders_to_the_matvec_route():
    adj = graphs.erdos_renyi_adjacency(800, seed=6)
    spec, _, _, _ = _setup(adj, flop_budget=1e5)
    assert spec.route == "matvec" and "flop_budget" in spec.reason
    spec, ev, _, _ = _setup(adj, fill_budget=10**8, flop_budget=1e12)
    assert spec.route == "factor"
    x = _gap_points(ev, 400)
    assert spec.count_below(x) == np.sum(ev < x)


# ------------------------------------------------------------- matvec route

@pytest.fixture(scope="module")
def er3000():
    """An Erdős–Rényi graph of 3000 followers and LAPACK's eigenvalues of its D̆
    (computed once: seconds each time; every test builds its own spectrum)."""
    adj = graphs.erdos_renyi_adjacency(3000, 6.0, 0.01, seed=1)
    ev = np.linalg.eigvalsh(topology.d_breve(topology.as_adjacency(adj), H).toarray())
    ev.flags.writeable = False
    return adj, ev


@pytest.mark.parametrize("centre, half", [(0.49, 1e-5), (0.2, 1e-4), (0.8, 3e-6)])
def test_matvec_narrow_windows_prove_each_value_by_its_residual(er3000, centre, half):
    # a window too narrow for the window filter's capped degree: a delta
    # filter at its centre; every value is within its error of an eigenvalue
    # (reference: LAPACK), and nothing claims the window complete
    adj, ev = er3000
    spec, _, _, _ = _setup(adj, ev=ev, fill_budget=1000)
    assert spec.route == "matvec"
    w = spec.eigenvalues_in(centre - half, centre + half)
    assert "delta filter" in w.how and not w.complete and w.count is None
    assert w.values.size > 0
    for v, e in zip(w.values, w.errors):
        assert np.min(np.abs(ev - v)) <= e
        assert abs(v - centre) < 0.02                # near the window, not anywhere


@pytest.mark.parametrize("degree, seed", [(6.0, 1), (3.0, 2), (12.0, 3)])
def test_matvec_lambda_min_bound_is_rho_of_abs_m(degree, seed):
    # μ_max(M) <= ρ(|M|) <= max (|M|y)_i / y_i is tight at the Perron vector of
    # |M|, which the bound now uses (from a Ritz vector of D̆, as before, it was
    # 0.79 below λ_min at 10⁵ followers); reference: LAPACK on |M| and on D̆
    adj = graphs.erdos_renyi_adjacency(1500, degree, 0.01, seed=seed)
    spec, ev, D, kappa = _setup(adj, fill_budget=1000)
    assert spec.route == "matvec"
    lo = spec.extremes()[0]
    assert lo.rigorous and lo.lo <= ev[0] <= lo.hi and "ρ(|M|)" in lo.how
    big = [b for b in spec._blocks if b.route == "matvec"][0]
    rho = np.linalg.eigvalsh(np.abs(big.M.toarray()))[-1]
    # a valid bound on ρ(|M|), and tight to ARPACK's tolerance
    assert 1.0 - rho / kappa - 1e-7 <= lo.lo <= 1.0 - rho / kappa + 1e-12
    if degree == 6.0:        # the top eigenvector of M is localised: ρ(|M|) is near μ_max
        assert ev[0] - lo.lo < 0.02 * (ev[-1] - ev[0])


@pytest.mark.parametrize("n", [800, pytest.param(3000, marks=pytest.mark.slow)])
def test_matvec_route_er_extremes_and_end_windows(n):
    adj = graphs.erdos_renyi_adjacency(n, seed=1)
    spec, ev, _, _ = _setup(adj, fill_budget=1000)
    assert spec.route == "matvec" and not spec.is_affordable
    assert "fill_budget" in spec.reason
    lo, hi = _check_extremes(spec, ev)
    assert "Collatz-Wielandt" in hi.how and "Lanczos" in lo.how
    assert hi.hi < 1.0
    w = _check_window(spec, ev, _gap_points(ev, n - 6), 1.0, complete=False)
    assert w.count is None and not w.complete and "not proven" in w.how
    _check_window(spec, ev, -1.0, _gap_points(ev, 5), complete=False)
    with pytest.raises(ParameterError, match="fill_budget"):
        spec.count_below(0.5)


def test_matvec_bipartite_lower_bound_is_tight():
    # a path is bipartite: μ_max(M) = ρ(|M|), so the λ_min bound is tight
    adj = graphs.ring_adjacency(300, closed=False)
    spec, ev, _, _ = _setup(adj, route="matvec")
    lo, hi = _check_extremes(spec, ev)
    assert "ρ(|M|)" in lo.how and lo.width < 1e-5


def test_matvec_interior_window_chebyshev():
    adj = graphs.ring_adjacency(400, n_pins=7, pin_weight=0.5)
    spec, ev, _, _ = _setup(adj, route="matvec")
    a, b = _gap_points(ev, 200), _gap_points(ev, 206)
    w = _check_window(spec, ev, a, b, complete=False)
    assert "Chebyshev" in w.how


# ------------------------------------------------------------------ errors

def test_input_errors():
    with pytest.raises(ParameterError, match="symmetric"):
        BreveSpectrum(np.array([[0.5, 0.1], [0.2, 0.5]]), 2.0)
    with pytest.raises(DimensionError, match="square"):
        BreveSpectrum(np.ones((2, 3)), 2.0)
    with pytest.raises(ParameterError, match="kappa"):
        BreveSpectrum(np.eye(2) * 0.5, -1.0)
    with pytest.raises(InputTypeError, match="progress"):
        BreveSpectrum(np.eye(2) * 0.5, 2.0, progress="yes")
    with pytest.raises(ParameterError, match="route"):
        BreveSpectrum(np.eye(2) * 0.5, 2.0, route="fast")
    D = sp.csr_matrix(np.array([[0.5, 0.1, 0], [0.1, 0.5, 0], [0, 0, 0.5]]))
    with pytest.raises(ParameterError, match="partition"):
        BreveSpectrum(D, 2.0, components=[[0, 1]])
    with pytest.raises(ParameterError, match="between components"):
        BreveSpectrum(D, 2.0, components=[[0, 2], [1]])
    spec = BreveSpectrum(D, 2.0, progress=False)
    with pytest.raises(ParameterError, match="a <= b"):
        spec.count_in(0.6, 0.4)
    with pytest.raises(InputTypeError, match="x"):
        spec.count_below("a")


def test_window_too_many_raises():
    adj = graphs.ring_adjacency(1000, pin_weight=0.5)
    spec, ev, _, _ = _setup(adj)
    with pytest.raises(ParameterError, match="max_count"):
        spec.eigenvalues_in(-1.0, 1.0, max_count=50)


def test_progress_bars_run(capsys):
    adj = graphs.ring_adjacency(500, pin_weight=0.5)
    D = topology.d_breve(topology.as_adjacency(adj), H)
    spec = BreveSpectrum(D, topology.kappa0(adj) + H, progress=True, dense_max=100)
    spec.extremes()
    assert "Lanczos" in capsys.readouterr().err


def test_rayleigh_quotient_lower_bound_holds_in_exact_arithmetic():
    # the bound used for λ_max on the matvec route, against the Rayleigh
    # quotient of the same vector computed exactly (fractions)
    from fractions import Fraction

    from hinf_tracking.spectral._lanczos import rayleigh_lower

    adj = graphs.erdos_renyi_adjacency(300, seed=3)
    D = sp.csr_matrix(topology.d_breve(topology.as_adjacency(adj), H))
    assert D.min() >= 0
    y = np.abs(np.linalg.eigh(D.toarray())[1][:, -1]) + 1e-3
    row = int(np.max(np.diff(D.indptr)))
    bound = rayleigh_lower(D, y, row)
    coo = D.tocoo()
    yf = [Fraction(float(v)) for v in y]
    Dy = [Fraction(0)] * y.size
    for i, j, v in zip(coo.row, coo.col, coo.data):
        Dy[i] += Fraction(float(v)) * yf[j]
    rq = sum(a * b for a, b in zip(yf, Dy)) / sum(a * a for a in yf)
    assert Fraction(bound) <= rq
    assert float(rq) - bound < 1e-14            # and it is tight


@pytest.mark.parametrize("n, h, pin", [(60, 0.2, 1.0), (40, 0.7, 2.5), (33, 0.05, 1.0)])
def test_matvec_ends_hold_a_regular_bipartite_spectrum_exactly(n, h, pin):
    # K_{n,n}, every follower pinned: Gershgorin's bounds are attained
    # (λ = d ∓ n a exactly for the stored floats), so they must carry their own
    # rounding (a review found both ends 1e-16 inside the spectrum)
    from fractions import Fraction

    rows = [1 + i for i in range(n) for _ in range(n)] + [1 + n + j for j in range(n)
                                                         for _ in range(n)]
    cols = [1 + n + j for _ in range(n) for j in range(n)] + [1 + i for _ in range(n)
                                                             for i in range(n)]
    rows += list(range(1, 2 * n + 1))
    cols += [0] * (2 * n)
    vals = [1.0] * (2 * n * n) + [pin] * (2 * n)
    adj = sp.csr_matrix((vals, (rows, cols)), shape=(2 * n + 1, 2 * n + 1))
    D = topology.d_breve(adj, h)
    kappa = topology.kappa0(adj) + h
    d, a = float(D.diagonal()[0]), float(D[0, n])
    spec = BreveSpectrum(D, kappa, progress=False, dense_max=3, route="matvec")
    lo, hi = spec.extremes()
    assert Fraction(lo.lo) <= Fraction(d) - n * Fraction(a)
    assert Fraction(hi.hi) >= Fraction(d) + n * Fraction(a)
