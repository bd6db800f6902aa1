"""``synthesize(problem, method="auto")``: the best certified design within a budget.

A newcomer should not need to know which route works at which leader order.
:func:`design_auto` runs, within ``time_limit`` seconds,

1. the LMI routes that are affordable at this order (Theorem 2 up to order
   :data:`THEOREM2_MAX_ORDER`, the spectrum LMI up to order
   :data:`SPECTRUM_MAX_ORDER`, where one of its solves takes seconds rather
   than minutes), on the balanced leader (:mod:`hinf_tracking.synthesis.scaling`),
   each with a quarter of what is left of the budget (at most
   :data:`LMI_ROUTE_MAX_S`), its γ search stopped early on solver trouble and
   any solve still running at its share stopped;
2. :func:`~hinf_tracking.tuning.optimiser.tune` from the LMI gains, the
   scalable Riccati starts of :mod:`hinf_tracking.tuning.starts` (the
   Nelder–Mead baseline's own starts) and the observer start, ranked by their
   exact norm and run one after the other with all that is left (the
   baseline's budget split: no run is cut short for a screening round and
   restarted);
3. with any time still left, :func:`nelder_mead_polish` (the baseline's own
   optimiser) from the best gain;

and returns the design with the smallest certified γ.  Its
``details["auto_report"]`` names every route tried, its time, its certified
and achieved γ, and why it failed or was skipped.  The lower bound γ_single of
:mod:`hinf_tracking.synthesis.bounds` is attached, so the optimality gap
(achieved / lower bound) is stated.
"""

import time

import numpy as np

from .._validation import as_positive_float, as_radius
from ..analysis.family import ModeFamily
from ..core.problem import as_problem, require_undirected
from ..exceptions import HinfTrackingError, InfeasibleError
from ..spectral.spectral_norm import spectrum_route
from ..synthesis.design import Design
from .optimiser import SCREEN_FRACTION, start_list, tune

__all__ = ["design_auto", "nelder_mead_polish", "SPECTRUM_MAX_ORDER", "THEOREM2_MAX_ORDER",
           "LMI_ROUTE_MAX_S", "SCREEN_MIN_EVALUATIONS"]

#: the spectrum LMI is tried up to this leader order (its solves grow fast)
SPECTRUM_MAX_ORDER = 8
#: Theorem 2's LMI is tried up to this leader order: on the rotation leaders its
#: stabilisability solve (mu = 0) took 17 s at order 24 and did not finish in 60 s
#: at order 48 (benchmarks/README.md, 11a-11b), a quarter of auto's budget spent
#: for nothing
THEOREM2_MAX_ORDER = 24
#: seconds at most for each LMI route (a quarter of what is left, capped):
#: every route reports within this time, its solves stopped if need be
LMI_ROUTE_MAX_S = 60.0
#: the multi-start screens its starts (tune's screening round) only when each start's
#: share of the round affords at least this many exact norm evaluations; else the
#: starts run one after the other, uncut (order 48 on 20 followers: about 0.5 s per
#: evaluation, 20 per share, too few to rank the starts, and the screened run,
#: restarted at a kink, stalled)
SCREEN_MIN_EVALUATIONS = 30


def design_auto(problem, time_limit=60.0, solver="cvxopt", radius=None):
    """The best certified design this machine finds within `time_limit` seconds.

    Parameters
    ----------
    problem : TrackingProblem
        Undirected follower graph.
    time_limit : float, optional
        Seconds for all routes together; an LMI solve still running at its
        route's share is stopped (:func:`hinf_tracking.synthesis.solvers.deadline`), so
        the call returns within about `time_limit` plus the final exact
        certificate.
    solver : str, optional
        The PICOS solver of the LMI routes.
    radius : float in (0, 1], optional
        A required decay rate: the LMI routes add their disk constraint
        (``synthesize(radius=)``) and :func:`~hinf_tracking.tuning.optimiser.tune`
        keeps every mode's spectral radius at most `radius`
        (``radius_max=radius``).  None (default): only stability is required,
        as the H∞ norm itself asks.  The H∞ norm does not see leader modes
        that the disturbance does not excite, so the γ-optimal gain may then
        leave such a mode close to the unit circle (slow tracking); the
        design's spectral radius is in its ``details`` and in the report.

    Returns
    -------
    Design
        ``details["auto_report"]``: one dict per route (``route``, ``status``,
        ``seconds``, ``gamma``, ``achieved_gamma``, ``spectral_radius``): the
        LMI routes, ``"tune (multi-start)"`` (its status says whether the
        starts were screened or run one after the other) and, with time left,
        ``"nelder-mead polish"``.

    Raises
    ------
    InfeasibleError
        No route returned a certified design (the message lists why).

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> d = ht.synthesize(ht.paper_example(), method="auto", time_limit=3)
    >>> d.gamma >= d.achieved_gamma >= d.lower_bound
    True

    (A 5 s budget keeps this example quick; every route within 30 s is
    ``tests/test_auto.py``'s.)
    """
    problem = as_problem(problem)
    require_undirected(problem, "synthesize(method='auto')")
    time_limit = as_positive_float(time_limit, "time_limit")
    radius = as_radius(radius, allow_none=True)
    t0 = time.perf_counter()
    deadline = t0 + time_limit
    report, designs = [], []

    def left():
        return deadline - time.perf_counter()

    def record(route, design=None, status="", seconds=0.0):
        report.append({"route": route, "status": status or (design.status if design else ""),
                       "seconds": seconds,
                       "gamma": design.gamma if design else np.nan,
                       "achieved_gamma": design.achieved_gamma if design else np.nan,
                       "spectral_radius": design.spectral_radius if design else np.nan})

    _lmi_routes(problem, solver, radius, left, record, designs)
    extra = [(f"{d.method} design", d.F) for d in designs]
    if left() > 0.5:
        _tune_routes(problem, extra, radius, deadline, record, designs)
    else:
        record("tune (multi-start)", status="skipped: time limit")
    if not designs:
        raise InfeasibleError(
            "method='auto' found no certified design within "
            f"{time_limit:g} s; tried: " + "; ".join(f"{r['route']}: {r['status']}"
                                                    for r in report),
            hint="raise time_limit, or check that (C_tilde, A_hat) is detectable")
    best = min(designs, key=lambda d: d.gamma)
    return best.replace(details={**best.details, "auto_report": report},
                        status=f"auto (best of {len(designs)} certified designs): "
                               f"{best.status}",
                        solve_time=time.perf_counter() - t0)


def _lmi_routes(problem, solver, radius, left, record, designs):
    """The LMI routes affordable at this leader order, each with a quarter of what is
    left (at most :data:`LMI_ROUTE_MAX_S`); their designs are appended to `designs`."""
    from ..synthesis.lmi_design import lmi_synthesize

    routes = []
    if problem.order <= THEOREM2_MAX_ORDER:
        routes.append("theorem2")
    else:
        record("theorem2", status=f"skipped: leader order {problem.order} > "
                                  f"{THEOREM2_MAX_ORDER} (its mu = 0 solve takes minutes)")
    if problem.order <= SPECTRUM_MAX_ORDER:
        routes.append("spectrum")
    else:
        record("spectrum", status=f"skipped: leader order {problem.order} > "
                                  f"{SPECTRUM_MAX_ORDER} (one solve takes minutes)")
    for route in routes:
        share = min(0.25 * left(), LMI_ROUTE_MAX_S)
        if share <= 0.5:
            record(route, status="skipped: time limit")
            continue
        t1 = time.perf_counter()
        try:       # the balanced leader first (certified in the original coordinates)
            d = lmi_synthesize(problem, method=route, solver=solver, time_limit=share,
                               warm_start=False, balance=True, radius=radius)
        except (InfeasibleError, HinfTrackingError, ArithmeticError) as exc:
            record(route + " (balanced)", status=f"failed: {exc}",
                   seconds=time.perf_counter() - t1)
            continue
        designs.append(d)
        record(route + " (balanced)", d, seconds=time.perf_counter() - t1)


def _exact_norm(problem, F, radius=None):
    """The exact network norm of F; inf when a mode is unstable (or beyond `radius`)."""
    fam = ModeFamily(problem, F)
    try:
        if radius is not None and np.max(fam.spectral_radii()) > radius:
            return np.inf
        value = float(fam.network_norm()[0])
    except (HinfTrackingError, ArithmeticError, np.linalg.LinAlgError, ValueError):
        return np.inf
    return value if np.isfinite(value) else np.inf


def _ranked_starts(problem, extra, radius, record):
    """``([(name, F, norm)], seconds)``: the LMI gains `extra`, then the baseline's own
    starts (:func:`~hinf_tracking.tuning.starts.scalable_starts`, in its order) and
    the observer start, sorted by their exact norm (stable: ties keep that order),
    and the mean time of one exact norm of a stabilising start."""
    try:
        pairs = start_list(problem, None, "auto", 0, None)
    except InfeasibleError as exc:
        pairs = []
        record("scalable starts", status=f"failed: {exc}")
    # the baseline's starts first, the observer start after them (start_list puts it
    # first); the sort below is stable
    pairs = [p for p in pairs if p[0] != "observer"] + [p for p in pairs if p[0] == "observer"]
    pairs = list(extra) + pairs
    if spectrum_route(problem) is not None:
        return [(name, F, np.nan) for name, F in pairs], np.nan
    ranked, times = [], []
    for name, F in pairs:
        t1 = time.perf_counter()
        norm = _exact_norm(problem, F, radius)
        if np.isfinite(norm):
            times.append(time.perf_counter() - t1)
        ranked.append((name, F, norm))
    ranked.sort(key=lambda r: r[2] if np.isfinite(r[2]) else np.inf)
    return ranked, float(np.mean(times)) if times else np.nan


def _tune_routes(problem, extra, radius, deadline, record, designs):
    """The multi-start tuning route, then the Nelder-Mead polish.

    With cheap evaluations (:data:`SCREEN_MIN_EVALUATIONS`) the ranked starts go
    to :func:`~hinf_tracking.tuning.optimiser.tune`'s screened multi-start:
    starts that tune to different local minima are compared.  With expensive
    ones the baseline's budget split (one start after the other, each run to its
    end; :func:`_sequential_tune`).  Time left at the end goes to
    :func:`nelder_mead_polish` from the best gain (the baseline's own optimiser).
    """
    t1 = time.perf_counter()
    ranked, t_eval = _ranked_starts(problem, extra, radius, record)
    left = deadline - time.perf_counter()
    per_start = SCREEN_FRACTION * left / (max(len(ranked), 1) * t_eval) \
        if np.isfinite(t_eval) and t_eval > 0 else np.inf
    try:
        if not ranked:
            raise InfeasibleError("no start")
        if len(ranked) > 1 and per_start >= SCREEN_MIN_EVALUATIONS:
            best = tune(problem, starts=[(name, F) for name, F, _ in ranked],
                        radius_max=radius, time_limit=max(left, 0.5))
            best = best.replace(status=f"screened ({per_start:.0f} evaluations a start): "
                                       + best.status)
        else:
            best = _sequential_tune(problem, ranked, radius, deadline, per_start)
    except InfeasibleError as exc:
        record("tune (multi-start)", status=f"failed: {exc}", seconds=time.perf_counter() - t1)
        return
    designs.append(best)
    record("tune (multi-start)", best, seconds=time.perf_counter() - t1)
    if deadline - time.perf_counter() > 1.0 and spectrum_route(problem) is None:
        t1 = time.perf_counter()
        polished = nelder_mead_polish(problem, best.F, deadline, radius=radius)
        designs.append(polished)
        record("nelder-mead polish", polished, seconds=time.perf_counter() - t1)


def _sequential_tune(problem, ranked, radius, deadline, per_start):
    """:func:`~hinf_tracking.tuning.optimiser.tune` from each ranked start in turn, each
    with all that is left: the best-ranked start's run is never cut for a screening
    round and restarted (restarting BFGS at the kink where the screening stopped it
    stalled at order 48 on 20 followers: 1337.6 -> 1337.6, where one uncut run of the
    same length reached 675).  Raises InfeasibleError when no start could be tuned."""
    tuned, tried = [], []
    for name, F, norm in ranked:
        if tuned and deadline - time.perf_counter() <= 0.5:
            break
        try:
            d = tune(problem, F, radius_max=radius,
                     time_limit=max(deadline - time.perf_counter(), 0.5))
        except InfeasibleError as exc:
            tried.append(f"{name}: failed ({exc})")
            continue
        tried.append(f"{name}: {norm:.6g} -> {d.achieved_gamma:.6g}")
        tuned.append(d.replace(details={**d.details, "start": name}))
    if not tuned:
        raise InfeasibleError("no start could be tuned: " + "; ".join(tried))
    best = min(tuned, key=lambda d: d.gamma)
    return best.replace(status=f"sequential ({per_start:.0f} evaluations a start if "
                               f"screened): best of {len(tuned)} starts ("
                               + "; ".join(tried) + "): " + best.status)


class _Spent(Exception):
    """Raised inside the Nelder-Mead objective when the deadline has passed."""


def nelder_mead_polish(problem, F0, deadline, radius=None):
    """Nelder-Mead on the exact network norm from F0 until `deadline`.

    The baseline of the high-order benchmark (``benchmarks/bench_tuning.py``):
    ``scipy.optimize.minimize(method="Nelder-Mead")`` on the exact norm (inf
    when a mode is unstable, or beyond `radius`), the best point evaluated
    kept.  Derivative-free, it moves at the kinks where the gradient methods
    of :func:`~hinf_tracking.tuning.optimiser.tune` stop.

    Parameters
    ----------
    problem : TrackingProblem
        Undirected follower graph (every distinct mode is evaluated).
    F0 : array_like, shape (n*m0, m_y)
        Stabilising start.
    deadline : float
        ``time.perf_counter()`` value at which the search stops.
    radius : float in (0, 1], optional
        Largest spectral radius allowed; None: only stability.

    Returns
    -------
    Design
        ``method="tune"``, certified by the exact norms of every mode; never
        worse than F0.

    Examples
    --------
    >>> import time, hinf_tracking as ht
    >>> prob = ht.paper_example()
    >>> d = nelder_mead_polish(prob, ht.PAPER_PRINTED["F"], time.perf_counter() + 1)
    >>> bool(d.gamma <= ht.ModeFamily(prob, ht.PAPER_PRINTED["F"]).network_norm()[0])
    True
    """
    from scipy.optimize import minimize

    t0 = time.perf_counter()
    F0 = np.array(F0, dtype=float)
    best = {"value": _exact_norm(problem, F0, radius), "x": F0.ravel().copy(), "nfev": 1}

    def objective(x):
        if time.perf_counter() > deadline:
            raise _Spent
        best["nfev"] += 1
        value = _exact_norm(problem, x.reshape(F0.shape), radius)
        if value < best["value"]:
            best["value"], best["x"] = value, x.copy()
        return value

    try:
        minimize(objective, F0.ravel(), method="Nelder-Mead",
                 options={"maxfev": 200 * F0.size, "xatol": 1e-8, "fatol": 1e-10})
        stop = "converged"
    except _Spent:
        stop = "stopped: time limit"
    F = best["x"].reshape(F0.shape)
    fam = ModeFamily(problem, F)
    norms, _ = fam.norms(progress=False)
    gamma = float(np.max(norms))
    status = f"Nelder-Mead polish to {gamma:.6g} in {best['nfev']} evaluations ({stop})"
    return Design(problem, F, gamma, "tune", status, norms,
                  solve_time=time.perf_counter() - t0, iterations=best["nfev"],
                  details={"F0": F0, "spectral_radius": float(np.max(fam.spectral_radii()))})
