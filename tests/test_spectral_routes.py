"""The network norm's route is chosen by predicted cost, and every route is exact.

Interior peaks of g(λ) = ‖Â − (1−λ)FC̃‖∞ are the hard case for the sparse
routes (issue 19): a gain whose g has a hump strictly inside the spectrum, on
a randomly numbered 2-D mesh with a closed-form spectrum, and on random graphs
against the dense reference (every eigenvalue from LAPACK, every distinct
mode: ``ModeFamily.worst_mode``).
"""

import dataclasses
import math

import numpy as np
import pytest
import scipy.sparse as sp

import hinf_tracking as ht
from hinf_tracking.analysis.family import unique_eigenvalues
from hinf_tracking.core.graphs import erdos_renyi_adjacency, random_geometric_adjacency
from hinf_tracking.spectral import _routes, spectral_norm
from hinf_tracking.spectral._routes import RouteCost, RoutePlan, machine_constants
from hinf_tracking.spectral.spectral_norm import network_norm

# A stable 4th-order leader (m0 = 2, spectral radius 0.88) and a gain whose
# g(1 - t) has one hump at t ≈ 0.48 on t in [0, 1] (found by a random search):
# ends 10.5 and 12.6, peak 19.3.  With F scaled by 1 / (1 - λmin) the
# spectrum [λmin, λmax] maps onto t in [(1 - λmax) / (1 - λmin), 1].
A_HUMP = np.array([[0.695, -0.195, -0.125, -1.936], [0.23, 0.272, 0.876, -0.242],
                   [0.047, -0.35, -0.584, -0.354], [-0.171, 0.673, 0.001, -0.392]])
F_HUMP = np.array([[0.218, -0.676], [1.143, -1.888], [-0.214, 0.665], [-1.338, 0.361]])


def hump_problem(adj, lam_min=None):
    prob = ht.TrackingProblem(A_HUMP, 2, 0.5 * np.eye(2), np.eye(2), adj, np.eye(2),
                              np.eye(4), h=0.2)
    lo = prob.lambda_extremes[0] if lam_min is None else lam_min
    return prob, F_HUMP / (1.0 - lo)


def mesh(rows, cols, seed):
    """A rows x cols mesh, followers randomly numbered, pinned along two sides
    (first row and first column, weight 1 each: the corner gets 2), and its
    eigenvalues of D̆ in closed form.

    ``M = L + diag(c) = M_r ⊗ I + I ⊗ M_c`` with ``M_n`` the path Laplacian
    plus one at an end (diagonal 2, ..., 2, 1), whose eigenvalues are
    ``2 - 2 cos((2k - 1) π / (2n + 1))``; every node has degree 4 with its
    pins, so ``κ = 4 + h`` and ``λ = 1 - (μ_i + ν_j) / κ``.
    """
    n = rows * cols
    perm = np.random.default_rng(seed).permutation(n)
    idx = perm.reshape(rows, cols)
    src = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel()])
    dst = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel()])
    pins = np.zeros((rows, cols))
    pins[0, :] += 1.0
    pins[:, 0] += 1.0
    pinned = pins.ravel() > 0
    i = np.concatenate([src, dst, idx.ravel()[pinned]]) + 1
    j = np.concatenate([dst, src, np.full(int(pinned.sum()), -1)]) + 1
    w = np.concatenate([np.ones(2 * src.size), pins.ravel()[pinned]])
    adj = sp.csr_matrix((w, (i, j)), shape=(n + 1, n + 1))

    def path(m):
        k = np.arange(1, m + 1)
        return 2.0 - 2.0 * np.cos((2 * k - 1) * np.pi / (2 * m + 1))

    mu = (path(rows)[:, None] + path(cols)[None, :]).ravel()
    return adj, np.sort(1.0 - mu / 4.2)


def closed_form_norm(fam, eigenvalues):
    unique, _ = unique_eigenvalues(eigenvalues)
    norms = fam.curve(unique)[0]
    k = int(np.argmax(norms))
    return float(norms[k]), float(unique[k])


def test_mesh_interior_peak_is_exact_against_the_closed_form():
    adj, ev = mesh(60, 62, seed=1)
    prob, F = hump_problem(adj, lam_min=ev[0])
    assert prob.n_followers > spectral_norm.KNOWN_DENSE_MAX       # a route is chosen
    fam = ht.ModeFamily(prob, F)
    ref, lam = closed_form_norm(ht.ModeFamily(prob, F), ev)
    assert ev[0] + 0.1 < lam < ev[-1] - 0.1                      # strictly interior
    assert ref > 1.2 * max(fam.g(ev[0]), fam.g(ev[-1]))
    res = network_norm(fam)
    assert res.exact and res.value == pytest.approx(ref, rel=1e-9)
    assert res.lam == pytest.approx(lam, abs=1e-9)
    assert res.route in ("dense", "banded", "factor")
    assert {r.route for r in res.routes} >= {"dense", prob.spectrum.route}
    chosen = next(r for r in res.routes if r.route == res.route)
    assert np.isfinite(chosen.predicted) and chosen.actual > 0
    assert "predicted cost (interior peak" in res.method


@pytest.fixture(scope="module")
def rgg():
    """A random geometric graph (factor route) with the interior-peak gain."""
    return hump_problem(random_geometric_adjacency(3050, 6.0, 0.01, seed=2))


def test_random_geometric_graph_agrees_with_dense(rgg):
    prob, F = rgg
    lam, ref, _ = ht.ModeFamily(prob, F).worst_mode()
    ev = prob.eigenvalues
    assert ev[0] < lam < ev[-1]
    res = network_norm(ht.ModeFamily(prob, F))
    assert res.exact and res.value == pytest.approx(ref, rel=1e-9)
    assert res.lam == pytest.approx(lam, abs=1e-12)
    assert len(res.routes) == 2 and res.prediction_seconds > 0


@pytest.fixture(scope="module")
def expander():
    """An Erdős–Rényi graph of mean degree 10 with the interior-peak gain, and its
    dense reference ``(lam, ref)`` (shared: each of its two tests took seconds)."""
    prob, F = hump_problem(erdos_renyi_adjacency(3050, 10.0, 0.01, seed=3))
    lam, ref, _ = ht.ModeFamily(prob, F).worst_mode()
    return prob, F, lam, ref


def test_small_expander_with_an_interior_peak_takes_the_cheap_route(expander):
    # mean degree 10: the factor exceeds flop_budget, so the oracle is on the
    # matvec route, which cannot be exact for an interior hump (predicted inf);
    # the planner weighs the dense route and the kept factorisation and runs
    # the cheaper (the predictions are timings of this machine: assert the
    # rule, not which one wins), and the answer is exact
    prob, F, lam, ref = expander
    assert prob.spectrum.route == "matvec"
    res = network_norm(ht.ModeFamily(prob, F))
    costs = {r.route: r for r in res.routes}
    assert costs["matvec"].predicted == math.inf and math.isnan(costs["matvec"].actual)
    assert np.isfinite(costs["dense"].predicted) and np.isfinite(costs["factor"].predicted)
    first = min(("dense", "factor"), key=lambda r: costs[r].predicted)
    assert costs[first].actual > 0 and res.route in (first, "dense") and res.exact
    ev = prob.eigenvalues
    assert ev[0] < lam < ev[-1]
    assert res.value == pytest.approx(ref, rel=1e-9)
    assert "matvec: predicted inf" in repr(res)


def test_a_factorisable_matvec_block_gives_the_planner_a_factor_route(monkeypatch, expander):
    # the factor of this expander exceeds flop_budget but fits fill_budget: the
    # oracle is on the matvec route and keeps the factorisation; with the
    # dense route made dear, the planner counts with it, and the answer is exact
    prob, F, _, ref = expander
    assert prob.spectrum.route == "matvec"
    assert prob.spectrum.on_factor_route().route == "factor"
    monkeypatch.setattr(_routes, "_dense_cost", lambda *args: (1e6, "dear, for the test"))
    res = network_norm(ht.ModeFamily(prob, F))
    costs = {r.route: r for r in res.routes}
    assert res.route == "factor" and res.exact
    assert np.isfinite(costs["factor"].predicted) and costs["factor"].actual > 0
    assert "factorised all the same" in costs["factor"].note
    assert "shift-invert Lanczos checked by inertia counts" in res.method
    assert res.value == pytest.approx(ref, rel=1e-9)


def test_end_peak_on_an_expander_keeps_the_sparse_route():
    prob = ht.TrackingProblem(ht.PAPER_LEADER_A, 1, [[0.5]], [[1.5]],
                              erdos_renyi_adjacency(3050, 10.0, 0.01, seed=3), [[1.0]],
                              0.15 * np.eye(3), h=0.2)
    res = network_norm(ht.ModeFamily(prob, ht.PAPER_PRINTED["F"]))
    costs = {r.route: r for r in res.routes}
    assert res.exact and {"matvec", "dense"} <= set(costs)
    # the predictions are timings of this machine: assert the rule, not the outcome.
    # The cheaper prediction runs first; dense runs only when matvec overran or
    # ended with a bracket (on a loaded machine the deadline can pass).
    first = min(costs.values(),
                key=lambda r: math.inf if math.isnan(r.predicted) else r.predicted)
    assert not math.isnan(first.actual)                      # it was run
    assert res.route in (first.route, "dense")


def test_a_sparse_route_past_its_deadline_gives_way_to_dense(rgg):
    prob, F = rgg
    spec = prob.spectrum
    plan = RoutePlan((spec.route, "dense"),
                     {spec.route: RouteCost(spec.route, 1.0), "dense": RouteCost("dense", 2.0)},
                     deadline=0.0, interior=True, seconds=0.0)
    fam = ht.ModeFamily(prob, F)
    search, costs, notes = spectral_norm._run_plan(fam, plan, 1e-6, 20000, False)
    assert search.src.route == "dense" and search.bounds()[0]
    assert "stopped at its deadline" in notes
    assert all(c.actual >= 0 for c in costs)


def test_explicit_spectra_and_small_graphs_record_one_route():
    prob = ht.paper_example()
    res = network_norm(ht.ModeFamily(prob, ht.PAPER_PRINTED["F"]))
    assert res.route == "dense" and len(res.routes) == 1
    assert math.isnan(res.routes[0].predicted) and res.prediction_seconds == 0.0
    # a report built by older callers keeps its defaults
    fields = {f.name: f.default for f in dataclasses.fields(res)}
    assert fields["route"] == "" and fields["routes"] == ()


def test_the_machine_constants_are_measured_once():
    first = machine_constants(factor=True)
    assert all(v > 0 for v in first.values())
    assert machine_constants(factor=True) == first


# -- the interval search: what was settled is looked at again; no norms at the end --

class _Known:
    """A spectrum source without counts (as the matvec route) whose windows
    return given eigenvalues exactly."""

    route, can_count = "matvec", False

    def __init__(self, ev):
        self.ev = np.sort(np.asarray(ev, float))

    def enclosure(self):
        lo, hi = float(self.ev[0]), float(self.ev[-1])
        return lo, hi, lo, hi, 0.0, 0.0

    def count(self, a, b):
        return None

    def window(self, a, b, max_count=None):
        vals = self.ev[(self.ev >= a) & (self.ev <= b)]
        return vals, np.zeros(vals.size), False


class _NoBar:
    def update(self):
        pass

    def close(self):
        pass


def _small_hump_family():
    prob = ht.TrackingProblem(A_HUMP, 2, 0.5 * np.eye(2), np.eye(2), ht.paper_example().adjacency,
                              np.eye(2), np.eye(4), h=0.2)
    return ht.ModeFamily(prob, F_HUMP)            # g(λ) on [0, 1]: hump at λ ≈ 0.52


@pytest.mark.parametrize("revisit", [False, True])
def test_intervals_settled_below_a_raised_lower_end_are_revisited(revisit, monkeypatch):
    # an interval settled while the lower end was g at the ends (12.6: its sup
    # was within BRACKET_SHARE of that gap) keeps the bracket's upper end at its
    # sup unless it is examined again once a window has found the eigenvalue at
    # the top of the hump (19.3): then all of it is excluded
    from hinf_tracking.spectral._interval_search import IntervalSearch

    monkeypatch.setattr(IntervalSearch, "revisit_settled", revisit)
    monkeypatch.setattr(IntervalSearch, "seed_top", lambda self: None)   # (it would find 0.524)
    fam = _small_hump_family()
    top = 0.524
    search = IntervalSearch(fam, _Known([0.0, top, 1.0]), 1e-6)
    old_low = search.best_low
    a, b = 0.647, 0.653
    sup = fam.g(0.65) + fam.variation_bound(0.65, 0.003)
    assert old_low < fam.g(top) < sup < 1.01 * fam.g(top)    # settled then, split now
    search.heap = []
    search.revisit = [(a, b, sup, 0.65, old_low)]
    search.to_search = [(0.50, 0.54, fam.g(0.52) + 1.0, fam.g(0.52))]
    search.run(100, _NoBar())
    exact, lower, upper = search.bounds()
    assert lower == pytest.approx(fam.g(top), rel=1e-12) and lower > old_low
    if revisit:
        assert exact and upper == lower and search.revisit == []
        inside = [(x0, x1) for x0, x1 in search.excluded if a <= x0 and x1 <= b]
        assert sum(x1 - x0 for x0, x1 in inside) == pytest.approx(b - a)   # all of it
    else:
        assert not exact and upper == sup


def test_an_interval_budget_spent_costs_no_norm_at_the_end():
    from hinf_tracking.spectral._interval_search import IntervalSearch

    fam = _small_hump_family()
    search = IntervalSearch(fam, _Known(np.linspace(0.0, 1.0, 50)), 1e-6)
    search.run(40, _NoBar())
    assert search.heap                              # the budget was spent
    before = fam.evaluations
    exact, lower, upper = search.bounds()
    assert fam.evaluations == before                # the open intervals' sups were known
    assert not exact and lower <= fam.g(0.52) <= upper
    assert upper >= max(-key for key, *_ in search.heap)


def test_a_window_whose_end_sits_on_an_eigenvalue_is_widened(monkeypatch):
    # a mesh's spectrum has structure: the search's bisection points can land
    # on an eigenvalue (a double one 1.3e-13 from an end at 3,600 followers),
    # and counts cannot prove such a window complete; the end is moved out.
    # Windows with an end on an eigenvalue (closed form), once without widening
    # (some are then incomplete: those whose end eigenvalue the count put
    # inside) and once with it (all complete, every eigenvalue found)
    from hinf_tracking.spectral import _blocks, _spectrum_sources
    from hinf_tracking.spectral.spectrum import BreveSpectrum

    adj, ev = mesh(12, 13, seed=5)
    prob, _ = hump_problem(adj, lam_min=ev[0])
    spec = BreveSpectrum(prob.D_breve, prob.kappa, prob.components, dense_max=50,
                         progress=False)
    assert spec.route in ("banded", "factor")
    src = _spectrum_sources.spectrum_source(prob, spec)
    src.enclosure()
    ends = [(ev[k], ev[k] + 0.6 * (ev[k + 6] - ev[k])) for k in range(40, 110, 7)]
    ends += [(ev[k] - 0.6 * (ev[k] - ev[k - 6]), ev[k]) for k in range(40, 110, 7)]
    monkeypatch.setattr(_blocks, "WIDEN_TRIES", 0)
    plain = [src.window(a, b)[2] for a, b in ends]
    assert not all(plain)
    monkeypatch.undo()
    for (a, b), was in zip(ends, plain):
        values, errors, complete = src.window(a, b)
        assert complete
        found = np.sort(values[(values > a + 1e-9) & (values < b - 1e-9)])
        np.testing.assert_allclose(found, ev[(ev > a + 1e-9) & (ev < b - 1e-9)], atol=1e-10)
        if was:
            assert values.min() >= a - 1e-9 and values.max() <= b + 1e-9   # not moved
        assert values.min() > a - 1e-2 * (b - a) and values.max() < b + 1e-2 * (b - a)


def test_mesh_interior_peak_on_the_factor_route_is_exact():
    # the factor route alone (no dense fallback) on an interior peak: the first
    # window at the top of g, then the second-order bound and counts
    from hinf_tracking.spectral.spectrum import BreveSpectrum

    adj, ev = mesh(30, 31, seed=1)
    prob, F = hump_problem(adj, lam_min=ev[0])
    spec = BreveSpectrum(prob.D_breve, prob.kappa, prob.components, dense_max=100,
                         progress=False)
    assert spec.route in ("banded", "factor")
    ref, lam = closed_form_norm(ht.ModeFamily(prob, F), ev)
    res = network_norm(ht.ModeFamily(prob, F), spec)
    assert res.exact and res.value == pytest.approx(ref, rel=1e-9)
    assert res.lam == pytest.approx(lam, abs=1e-9)


def test_erdos_renyi_interior_peak_on_the_factor_route_agrees_with_dense():
    # an expander on the factor route: its windows can hold an unconverged Ritz
    # value besides the counted eigenvalues (at 3,050 followers the bracket
    # stayed [19.3413, 73.6] before the count best-converged pairs were taken)
    from hinf_tracking.spectral.spectrum import BreveSpectrum

    prob, F = hump_problem(erdos_renyi_adjacency(1200, 6.0, 0.01, seed=1))
    spec = BreveSpectrum(prob.D_breve, prob.kappa, prob.components, dense_max=100,
                         progress=False)
    assert spec.route == "factor"
    lam, ref, _ = ht.ModeFamily(prob, F).worst_mode()
    assert prob.eigenvalues[0] < lam < prob.eigenvalues[-1]
    res = network_norm(ht.ModeFamily(prob, F), spec)
    assert res.exact and res.value == pytest.approx(ref, rel=1e-9)


def test_a_window_with_an_unconverged_ritz_value_keeps_the_counted_best(monkeypatch):
    # Rayleigh-Ritz can leave one more Ritz value inside a window than the
    # count (an unconverged vector, residual ~1e-2 on an expander of 3,050
    # followers); the count best-converged pairs give Kahan's bound, not all
    from hinf_tracking.spectral import _blocks
    from hinf_tracking.spectral.spectrum import BreveSpectrum

    adj, ev = mesh(12, 13, seed=5)
    prob, _ = hump_problem(adj, lam_min=ev[0])
    spec = BreveSpectrum(prob.D_breve, prob.kappa, prob.components, dense_max=50,
                         progress=False)
    a, b = 0.5 * (ev[60] + ev[61]), 0.5 * (ev[66] + ev[67])
    real = _blocks.rayleigh_ritz

    def with_a_spurious_pair(mat, X, norm_a):
        theta, V, R, slack = real(mat, X, norm_a)
        mid = prob.kappa * (1.0 - 0.5 * (a + b))          # the window's centre, in M
        junk = np.full((R.shape[0], 1), 1e-2 / np.sqrt(R.shape[0]))
        return (np.append(theta, mid), np.column_stack([V, V[:, :1]]),
                np.column_stack([R, junk]), slack)

    monkeypatch.setattr(_blocks, "rayleigh_ritz", with_a_spurious_pair)
    w = spec.eigenvalues_in(a, b)
    assert w.count == 6 and w.complete
    np.testing.assert_allclose(w.values, ev[61:67], atol=1e-10)
    assert np.all(w.errors < 1e-9)


def test_count_estimates_start_from_the_enclosure():
    # before any count, the enclosure's ends stand for counted points (no
    # eigenvalue below lo or above hi): every interval has a finite estimate,
    # so none is split for ever without a count
    from hinf_tracking.spectral import _spectrum_sources
    from hinf_tracking.spectral.spectrum import BreveSpectrum

    adj, ev = mesh(12, 13, seed=5)
    prob, _ = hump_problem(adj, lam_min=ev[0])
    spec = BreveSpectrum(prob.D_breve, prob.kappa, prob.components, dense_max=50,
                         progress=False)
    src = _spectrum_sources.spectrum_source(prob, spec)
    lo, hi = src.enclosure()[:2]
    right = (lo + 0.9 * (hi - lo), hi)
    assert src.estimate(*right) == pytest.approx(ev.size * 0.1)
    src.count(lo + 0.4 * (hi - lo), lo + 0.5 * (hi - lo))            # two counted points
    below = int(np.sum(ev < lo + 0.5 * (hi - lo)))
    assert src.estimate(*right) == pytest.approx((ev.size - below) * 0.1 / 0.5)


def _star(followers, pin):
    rows = [1] + list(range(2, followers + 1)) + [1] * (followers - 1)
    cols = [0] + [1] * (followers - 1) + list(range(2, followers + 1))
    return sp.csr_matrix((np.r_[pin, np.ones(2 * (followers - 1))], (rows, cols)),
                         shape=(followers + 1, followers + 1))


def test_a_repeated_eigenvalue_of_almost_the_whole_block_is_answered_by_its_count():
    """Complete graph of 120 followers, all pinned: λ_min has multiplicity 119, and the
    hump gain peaks there.  The factor route asked a Lanczos window for almost every
    eigenvalue of the block and raised ParameterError (found by a review); the count
    alone now places the cluster."""
    from hinf_tracking.spectral.spectrum import BreveSpectrum

    n = 120
    adj = sp.lil_matrix((n + 1, n + 1))
    adj[1:, 1:] = 1.0
    adj.setdiag(0)
    adj[1:, 0] = 1.0
    adj = adj.tocsr()
    prob, _ = hump_problem(adj)
    ev = np.linalg.eigvalsh(prob.D_breve.toarray())
    F = 0.48 * hump_problem(adj, lam_min=ev[0])[1]
    unique, _ = unique_eigenvalues(ev)
    ref = float(np.max(ht.ModeFamily(prob, F).curve(unique)[0]))
    spec = BreveSpectrum(prob.D_breve, prob.kappa, prob.components, dense_max=64,
                         progress=False)
    assert spec.route == "factor"
    rep = network_norm(ht.ModeFamily(prob, F), spec, progress=False)
    assert rep.exact and abs(rep.lower - ref) <= 1e-9 * ref


@pytest.mark.slow
def test_a_star_whose_leaves_share_one_eigenvalue_on_the_default_route():
    """3,500 followers, hub pinned 0.05: 3,498 leaves share λ, more than a window may
    hold; the default call raised ParameterError, the dense route says inf."""
    prob = ht.TrackingProblem(ht.PAPER_LEADER_A, 1, [[0.5]], [[1.5]], _star(3500, 0.05),
                              [[1.0]], 0.15 * np.eye(3), h=0.2)
    rep = network_norm(ht.ModeFamily(prob, ht.PAPER_PRINTED["F"]), progress=False)
    assert rep.exact and rep.lower == np.inf


def test_a_barely_pinned_star_is_not_given_a_wrong_exact_value():
    """3,000 followers, hub pinned 0.2: 1 - λ_max = 2.2e-8 and LAPACK's λ_max is 69 eps
    off, so every eigenvalue taken as exact gave an "exact" norm 3.7e-7 low (found by
    a review).  The dense route hands such problems to the factorisation route; its
    answer holds g at the true λ_max (closed form: the star's symmetric 2x2 block)."""
    import mpmath as mp

    n, pin = 3000, 0.2
    prob = ht.TrackingProblem(ht.PAPER_LEADER_A, 1, [[0.5]], [[1.5]], _star(n, pin),
                              [[1.0]], 0.15 * np.eye(3), h=0.2)
    with mp.workdps(50):
        k = mp.sqrt(n - 1)
        block = mp.matrix([[n - 1 + mp.mpf(pin), -k], [-k, 1]])    # L + G on (hub, mean leaf)
        mu = min(mp.eig(block, left=False, right=False), key=lambda x: mp.re(x))
        lam_true = float(1 - mp.re(mu) / mp.mpf(prob.kappa))
    g_true = float(ht.ModeFamily(prob, ht.PAPER_PRINTED["F"]).curve([lam_true])[0][0])
    rep = network_norm(ht.ModeFamily(prob, ht.PAPER_PRINTED["F"]), progress=False)
    assert rep.route == "factor"
    assert rep.lower <= g_true * (1 + 1e-12) and g_true <= rep.upper * (1 + 1e-12)
