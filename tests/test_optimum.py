"""The certified global optimum over small gains and the two-mode network bound."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hinf_tracking as ht
from hinf_tracking.synthesis import (GlobalOptimum, NetworkLowerBound, global_optimum,
                                     network_lower_bound)

ADJ3 = np.array([[0, 0, 0], [1.0, 0, 1], [0, 1, 0]])                  # leader -> 1 <-> 2
ADJ4 = np.array([[0, 0, 0, 0], [1.0, 0, 1, 0], [0, 1, 0, 1], [0.5, 0, 1, 0]])


def scalar_problem(a=0.9, bw=1.0, adj=ADJ3, h=0.5):
    return ht.TrackingProblem([[a]], 1, [[0.5]], [[bw]], adj, [[1.0]], [[1.0]], h=h)


def order2_problem(a21=0.3, a22=0.8, adj=ADJ3):
    return ht.TrackingProblem([[0.9, 0.0], [a21, a22]], 1, [[0.5]], [[1.0]], adj, [[1.0]],
                              np.eye(2), h=0.5)


def J(prob, F):
    return ht.ModeFamily(prob, np.reshape(F, (prob.order, 1))).network_norm()[0]


def test_scalar_optimum_matches_a_dense_grid():
    prob = scalar_problem()
    opt = global_optimum(prob, F0=[[0.5]], time_limit=30)
    assert isinstance(opt, GlobalOptimum) and opt.kind == "certified"
    assert opt.details["box_kind"] == "stabilising"
    lo, hi = opt.box
    grid = np.linspace(lo[0, 0], hi[0, 0], 801)[1:-1]
    best = min(J(prob, [x]) for x in grid)
    assert opt.lower <= best <= opt.upper / (1 - opt.rtol) + 1e-12
    assert opt.upper == pytest.approx(J(prob, opt.F), rel=1e-12)
    assert opt.gap <= opt.rtol and "certified" in opt.summary()


def test_order2_optimum_matches_a_grid():
    prob = order2_problem()
    opt = global_optimum(prob, F0=[[0.5], [0.5]], time_limit=60, rtol=0.02)
    assert opt.kind == "certified"
    lo, hi = opt.box
    g1 = np.linspace(lo[0, 0], hi[0, 0], 31)[1:-1]
    g2 = np.linspace(lo[1, 0], hi[1, 0], 31)[1:-1]
    best = min(J(prob, [x, y]) for x in g1 for y in g2)
    assert opt.lower <= best
    assert opt.upper <= best * (1 + 1e-9)       # the search beats a coarse grid


@st.composite
def small_problems(draw):
    a = draw(st.floats(-0.95, 1.05))
    bw = draw(st.floats(0.3, 2.0))
    adj = draw(st.sampled_from([ADJ3, ADJ4]))
    return scalar_problem(a=a, bw=bw, adj=adj)


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_problems(), st.integers(0, 2**31 - 1))
def test_bracket_contains_the_random_search_best(prob, seed):
    opt = global_optimum(prob, F0=np.zeros((1, 1)), time_limit=10)
    lo, hi = opt.box
    rng = np.random.default_rng(seed)
    samples = rng.uniform(lo[0, 0], hi[0, 0], 200)
    best = min(J(prob, [x]) for x in samples)
    assert opt.lower <= best
    if opt.kind == "certified":
        assert opt.upper <= opt.lower / (1 - opt.rtol) + 1e-12


@pytest.fixture(scope="module")
def order2_bound():
    prob = order2_problem()
    return prob, network_lower_bound(prob, time_limit=10)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=2, max_size=2))
def test_network_bound_never_above_a_gain_norm(order2_bound, entries):
    prob, nb = order2_bound
    assert nb.lower <= J(prob, entries)


def test_network_bound_against_designs_and_gamma_single(order2_bound):
    prob, nb = order2_bound
    assert isinstance(nb, NetworkLowerBound)
    assert nb.gamma_single <= nb.lower <= nb.upper
    assert nb.lower <= J(prob, nb.F) and "network lower bound" in nb.summary()
    opt = global_optimum(prob, F0=nb.F, time_limit=30, rtol=0.02)
    assert nb.lower <= opt.upper                          # never above the optimum's gain


def test_network_bound_falls_back_with_many_entries():
    prob = ht.TrackingProblem(0.9 * np.eye(7), 1, [[0.5]], [[1.0]], ADJ3, [[1.0]],
                              np.eye(7), h=0.5)
    nb = network_lower_bound(prob)
    # no branch and bound with 7 entries: the larger of γ_single and the Markov bound
    assert nb.method in ("single-mode", "two-mode Markov")
    assert nb.lower == max(nb.gamma_single, nb.details["markov"])
    assert "max_entries" in nb.details["reason"]
    rng = np.random.default_rng(0)
    assert all(nb.lower <= J(prob, rng.normal(size=7) * 0.3) for _ in range(10))


def test_bad_arguments():
    prob = scalar_problem()
    big = ht.TrackingProblem(0.9 * np.eye(7), 1, [[0.5]], [[1.0]], ADJ3, [[1.0]], np.eye(7),
                             h=0.5)
    with pytest.raises(ht.ParameterError, match="7 entries"):
        global_optimum(big, F0=np.zeros((7, 1)))
    for kw in ({"rtol": 0.0}, {"rtol": 1.0}, {"time_limit": -1.0}, {"max_entries": 0}):
        with pytest.raises(ht.ParameterError):
            global_optimum(prob, F0=[[0.5]], **kw)
    with pytest.raises(ht.InputTypeError):
        global_optimum("not a problem")
    with pytest.raises(ht.InputTypeError):
        global_optimum(prob, F0=[[0.5]], box=np.ones(2))
    with pytest.raises(ht.DimensionError):
        global_optimum(prob, F0=[[0.5]], box=([[1.0]], [[0.0]]))
    with pytest.raises(ht.DimensionError):
        global_optimum(prob, F0=[[0.5], [0.1]])
    directed = ht.TrackingProblem([[0.9]], 1, [[0.5]], [[1.0]],
                                  np.array([[0, 0, 0], [1.0, 0, 0], [0, 1, 0]]), [[1.0]],
                                  [[1.0]], h=0.5, require_undirected=False)
    if not directed.is_undirected:
        with pytest.raises(ht.TheoremNotApplicableError):
            global_optimum(directed, F0=[[0.5]])


def test_a_box_of_unstable_gains_is_refused():
    prob = scalar_problem()
    with pytest.raises(ht.InfeasibleError):
        global_optimum(prob, F0=[[0.5]], box=([[50.0]], [[60.0]]), time_limit=10)


def test_a_given_box_is_within_the_box():
    prob = scalar_problem()
    opt = global_optimum(prob, F0=[[0.2]], box=([[0.0]], [[0.4]]), time_limit=10)
    assert opt.details["box_kind"] == "given" and 0.0 <= opt.F[0, 0] <= 0.4
    assert opt.lower <= J(prob, [0.4]) and "search box" in opt.summary()


def test_paper_example_network_bound_and_certified_optimum():
    """The paper example: the two-mode bound beats γ_single, and the optimum is
    certified at 1 % from the bound's gain; no gain sampled in the search box,
    nor the printed gain, goes below either lower end."""
    prob = ht.paper_example()
    nb = network_lower_bound(prob, time_limit=120)
    assert nb.lower > 1.2 * nb.gamma_single
    printed = ht.ModeFamily(prob, ht.PAPER_PRINTED["F"]).network_norm()[0]
    assert nb.lower <= printed
    opt = global_optimum(prob, F0=nb.F, time_limit=120)
    assert opt.kind == "certified" and opt.upper <= opt.lower / (1 - opt.rtol) + 1e-12
    assert nb.lower <= opt.upper and opt.lower <= printed
    lo, hi = opt.box
    rng = np.random.default_rng(0)
    near = opt.F + 0.05 * (hi - lo) * rng.uniform(-1, 1, (150,) + opt.F.shape)
    wide = rng.uniform(lo, hi, (150,) + opt.F.shape)
    values = [J(prob, F) for F in np.concatenate([near, wide])]
    assert min(values) >= max(opt.lower, nb.lower) * (1 - 1e-9)


def test_design_with_optimality_reports_the_bracket_in_its_summary_and_the_cli_table():
    from hinf_tracking.app._cli_render import _designs_text
    from hinf_tracking.synthesis.optimality import with_optimality

    prob = order2_problem()
    d = ht.tune(prob, np.array([[0.1], [0.5]]), maxiter=20)
    d2 = with_optimality(d, time_limit=5.0, rtol=0.05)
    s = d2.summary()
    lo, hi = s["optimum_bracket"]
    assert lo <= hi <= d.achieved_gamma * (1 + 1e-9)
    assert s["best_lower_bound"] == pytest.approx(lo) and lo >= d.lower_bound
    assert "optimum_bracket" in d.summary() and d.summary()["optimum_bracket"] is None
    text = "\n".join(_designs_text({"infeasible": [], "summaries": [d.summary(), s]}, None))
    assert "the optimum over every gain is in" in text


def _unobservable_problem():
    """m_y = 1 with a leader mode that E does not see (found by a review): the
    stabilising-box programmes are unbounded and the box falls back to the seed's."""
    A = np.array([[-0.09945118682371472, 0.36005024584367934, 0.],
                  [-0.36005024584367934, -0.09945118682371472, 0.],
                  [0., 0., 0.3778392357014222]])
    adj = np.array([[0., 0., 0., 0., 0.],
                    [0.5634334055530106, 0., 1.0187339445592172, 1.8150559961509845, 0.],
                    [0., 1.0187339445592172, 0., 1.3764134787659978, 0.8881331314719463],
                    [1.4236606306722506, 1.8150559961509845, 1.3764134787659978, 0.,
                     1.871168724061601],
                    [1.7286253825059823, 0., 0.8881331314719463, 1.871168724061601, 0.]])
    C = np.array([[0.8684602112115102, -1.1297159617807548, -0.4218588261783162],
                  [0.2429388530987352, 1.8014208584493328, -0.7644641157203993]])
    return ht.TrackingProblem(A, 1, [[0.]], [[0.28403814525037085]], adj,
                              [[0.21057181237528058]], C, h=0.5482504494255231)


def test_a_box_around_the_seed_gives_no_global_network_bound():
    """The gain below lies outside the seed's box and beats that box's two-mode lower
    end; the network bound must not claim the box's end for every gain."""
    prob = _unobservable_problem()
    outside = np.array([[2.3984462396956685], [0.02367268308743233], [4.6490174884064865]])
    nb = network_lower_bound(prob, time_limit=5)
    assert nb.details["box_kind"] != "stabilising" and nb.method != "two-mode branch and bound"
    assert nb.lower == max(nb.gamma_single, nb.details["markov"]) <= J(prob, outside)
    assert "box" in nb.details["reason"]
    opt = global_optimum(prob, F0=[[0.0], [0.0], [1.0]], time_limit=5)
    assert opt.details["box_kind"] == "around the seed" and "search box" in opt.summary()
    from hinf_tracking.synthesis.optimality import with_optimality

    d = with_optimality(ht.tune(prob, np.array([[0.0], [0.0], [1.0]]), maxiter=5),
                        time_limit=5.0)
    assert d.best_lower_bound == d.lower_bound <= J(prob, outside)
