"""``synthesize(method="auto")`` on a directed follower graph.

The routes, each within a share of the time limit, the best certified design
returned (with the table of routes in ``details["auto_report"]``):

1. the disk design (:func:`~hinf_tracking.directed.design.disk_synthesize`),
   certified by a disk and a local LMI, any N;
2. a start from the *undirected* theory: the gain tuned (Theorem 1, exact
   norm) for the graph with its follower links symmetrised (kept only if it
   stabilises the directed network);
3. :func:`~hinf_tracking.directed.tune.tune_directed` from each start, on the
   exact network norm, when the stacked system is small enough for AB13DD
   (its certificate is then the exact norm itself).
"""

import time

import numpy as np
import scipy.sparse as sp

from .._validation import as_positive_float
from ..core.problem import as_problem
from ..exceptions import HinfTrackingError, InfeasibleError
from .design import certified_design, disk_synthesize
from .stability import directed_stability
from .tune import MAX_TUNED_ENTRIES, MAX_TUNED_STATES, tune_directed

__all__ = ["directed_auto"]


def _symmetrised_start(problem, seconds):
    """The tuned gain of the graph with symmetrised follower links (Theorem 1's
    exact norm, multi-start from the scalable Riccati starts)."""
    from ..tuning.optimiser import tune

    adj = problem.adjacency
    adj = adj.toarray() if sp.issparse(adj) else np.array(adj)
    block = adj[1:, 1:]
    adj[1:, 1:] = np.maximum(block, block.T)
    sym = problem.replace(adjacency=adj, require_undirected=True)
    return tune(sym, time_limit=seconds).F


def directed_auto(problem, time_limit=60.0, solver="cvxopt"):
    """The best certified design of the directed routes within `time_limit`.

    Parameters
    ----------
    problem : TrackingProblem
        A directed follower graph (any graph works).
    time_limit : float, optional
    solver : str, optional

    Returns
    -------
    DirectedDesign
        ``method="auto"``.

    Raises
    ------
    InfeasibleError
        No route gave a certified design.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.directed import platoon_adjacency
    >>> prob = ht.paper_example().replace(adjacency=platoon_adjacency(5),
    ...                                   require_undirected=False)
    >>> d = ht.synthesize(prob, method="auto", time_limit=4)
    >>> d.method, bool(d.achieved_gamma <= d.gamma)
    ('auto', True)
    """
    problem = as_problem(problem)
    time_limit = as_positive_float(time_limit, "time_limit")
    t0 = time.perf_counter()
    report, designs, starts = [], [], []

    def run(route, make):
        t1 = time.perf_counter()
        try:
            out = make()
        except (HinfTrackingError, ArithmeticError, np.linalg.LinAlgError) as exc:
            report.append({"route": route, "status": f"failed: {exc}", "gamma": np.nan,
                           "seconds": time.perf_counter() - t1})
            return None
        report.append({"route": route, "status": "ok", "seconds": time.perf_counter() - t1,
                       "gamma": getattr(out, "gamma", np.nan)})
        return out

    disk = run("disk", lambda: disk_synthesize(problem, solver=solver))
    if disk is not None:
        designs.append(disk)
        starts.append(("disk", disk.F))
    F_sym = run("tune on the symmetrised graph", lambda: _symmetrised_start(
        problem, max(0.2 * (time_limit - (time.perf_counter() - t0)), 1.0)))
    if F_sym is not None and directed_stability(problem, F_sym).stable:
        starts.append(("the symmetrised graph's tuned gain", F_sym))
    small = problem.n_followers * problem.order <= MAX_TUNED_STATES
    if small and problem.order * problem.m_y <= MAX_TUNED_ENTRIES:
        for k, (name, F) in enumerate(starts):
            left = time_limit - (time.perf_counter() - t0)
            if left <= 0.5:
                break
            share = left / (len(starts) - k)
            tuned = run(f"tune from {name}", lambda F=F, share=share: certified_design(
                problem, tune_directed(problem, F, time_limit=share)[0], "tune",
                time.perf_counter()))
            if tuned is not None:
                designs.append(tuned)
    if not designs:
        raise InfeasibleError("method='auto' found no certified design on this directed "
                              "graph; tried: " + "; ".join(f"{r['route']}: {r['status']}"
                                                          for r in report),
                              hint="raise time_limit, or check detectability")
    best = min(designs, key=lambda d: d.gamma)
    from dataclasses import replace

    return replace(best, method="auto", status=f"auto (best of {len(designs)}): {best.method}",
                   solve_time=time.perf_counter() - t0,
                   details={**best.details, "auto_report": report})
