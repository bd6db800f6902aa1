"""Local optimisation of a gain on a directed follower graph.

Two objectives, both measured exactly (no Theorem 1):

* :func:`tune_directed`: the network norm of the stacked system
  (:func:`~hinf_tracking.directed.norm.directed_network_norm`; on the sparse
  route its proven lower end);
* :func:`minimise_link_norm`: the largest per-link transfer norm
  (:func:`~hinf_tracking.directed.links.link_norms`), the string-stability
  measure of a platoon.

Both are minimised by Nelder–Mead over the entries of F (the norms are not
smooth where two peaks tie), under a bound on the largest mode spectral radius
(the H∞ norm does not see the leader's unexcited modes, so without the bound
the search slides them to the unit circle), and neither ever returns a gain
worse than its start.
"""

import time

import numpy as np

from .._validation import as_positive_float, as_positive_int, as_radius
from ..core.problem import as_gain, as_problem
from ..exceptions import InfeasibleError, ParameterError
from .links import largest_link_norm, link_norms
from .norm import directed_network_norm
from .stability import directed_stability

__all__ = ["tune_directed", "minimise_link_norm", "MAX_TUNED_ENTRIES", "MAX_TUNED_STATES"]

#: Nelder–Mead is used up to this many entries of F
MAX_TUNED_ENTRIES = 12
#: the designs tune the gain on networks up to this many states (every step is
#: an exact network norm: about 1 s at 300 states on this project's machine)
MAX_TUNED_STATES = 450


def _radius_bound(problem, F0, radius_max):
    if radius_max is None:
        return 1.0
    if isinstance(radius_max, str) and radius_max == "F0":
        rho = directed_stability(problem, F0).spectral_radius
        return 1.0 if rho >= 1.0 else max(rho, 0.0)
    return as_radius(radius_max, "radius_max")


def _largest_link(problem, F):
    return largest_link_norm(link_norms(problem, F))


def _search(problem, F0, cost, rho_max, maxiter, deadline, link_max=None):
    """Nelder–Mead on `cost` with the radius bound (and the link bound) as a
    barrier; best (value, F)."""
    from scipy.optimize import minimize

    shape = F0.shape
    best = [cost(F0), F0]

    def objective(f):
        if time.perf_counter() > deadline:
            return best[0] + 1.0
        F = f.reshape(shape)
        stab = directed_stability(problem, F)
        if stab.stable is not True or stab.spectral_radius > rho_max * (1 + 1e-12):
            return 1e300
        if link_max is not None and _largest_link(problem, F) > link_max:
            return 1e300
        value = cost(F)
        if value < best[0]:
            best[:] = [value, F.copy()]
        return value

    minimize(objective, F0.ravel(), method="Nelder-Mead",
             options={"maxiter": maxiter, "maxfev": 4 * maxiter, "xatol": 1e-10,
                      "fatol": 1e-12 * max(1.0, abs(best[0]))})
    return best


def _check(problem, F0, maxiter, time_limit):
    problem = as_problem(problem)
    F0 = as_gain(F0, problem, "F0")
    if F0.size > MAX_TUNED_ENTRIES:
        raise ParameterError(f"tuning on a directed graph runs Nelder-Mead, for gains of at "
                             f"most {MAX_TUNED_ENTRIES} entries; F has {F0.size}. Use "
                             "disk_synthesize for larger gains")
    maxiter = as_positive_int(maxiter, "maxiter")
    time_limit = as_positive_float(time_limit, "time_limit", allow_none=True)
    deadline = np.inf if time_limit is None else time.perf_counter() + time_limit
    if directed_stability(problem, F0).stable is not True:
        raise InfeasibleError("F0 does not stabilise the directed network (or its stability "
                              "cannot be decided); start from disk_synthesize(problem).F")
    return problem, F0, maxiter, deadline


def tune_directed(problem, F0, *, maxiter=200, time_limit=None, radius_max="F0",
                  link_max=None):
    """Minimise the exact network norm on a directed graph, from F0.

    Parameters
    ----------
    problem : TrackingProblem
    F0 : array_like, shape (n*m0, m_y)
        A stabilising start (e.g. ``disk_synthesize(problem).F``).
    maxiter : int, optional
        Nelder–Mead iterations (at most 4 maxiter evaluations).
    time_limit : float, optional
        Seconds; the best point so far is returned when spent.
    radius_max : "F0", float or None, optional
        Bound on the largest mode spectral radius ("F0": that of F0).
    link_max : float, optional
        Bound on the largest per-link transfer norm (string stability); F0 must
        meet it.

    Returns
    -------
    tuple
        ``(F, value)``: the best gain and its network norm (never above F0's).

    Raises
    ------
    InfeasibleError
        F0 is not stabilising.
    ParameterError
        F has more than :data:`MAX_TUNED_ENTRIES` entries.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.directed import platoon_adjacency, tune_directed
    >>> prob = ht.paper_example().replace(adjacency=platoon_adjacency(6),
    ...                                   require_undirected=False)
    >>> F0 = ht.PAPER_PRINTED["F"]
    >>> F, value = tune_directed(prob, F0, maxiter=30)
    >>> bool(value <= ht.directed_network_norm(prob, F0).lower)
    True
    """
    problem, F0, maxiter, deadline = _check(problem, F0, maxiter, time_limit)
    rho_max = _radius_bound(problem, F0, radius_max)
    if link_max is not None:
        link_max = as_positive_float(link_max, "link_max")
        if _largest_link(problem, F0) > link_max:
            raise InfeasibleError(f"F0's largest link norm exceeds link_max = {link_max:g}")

    def cost(F):
        return directed_network_norm(problem, F, certify=False).lower

    value, F = _search(problem, F0, cost, rho_max, maxiter, deadline, link_max)
    return F, float(value)


def minimise_link_norm(problem, F0, *, radius_max=0.999, maxiter=400, time_limit=None):
    """Minimise the largest per-link transfer norm (string stability), from F0.

    With an integrator in the leader every link has DC gain exactly 1
    (:mod:`hinf_tracking.directed.links`), and with the paper's double
    integrator the norm cannot reach 1 at a finite decay rate: the infimum 1
    is approached only as the slowest mode goes to the unit circle, hence the
    bound `radius_max` on the largest mode spectral radius.

    Parameters
    ----------
    problem : TrackingProblem
    F0 : array_like
        A stabilising start.
    radius_max : float, optional
        In (0, 1].
    maxiter : int, optional
    time_limit : float, optional

    Returns
    -------
    tuple
        ``(F, link_norm)``.

    Raises
    ------
    InfeasibleError
        F0 is not stabilising, or not within `radius_max`.
    """
    problem, F0, maxiter, deadline = _check(problem, F0, maxiter, time_limit)
    rho_max = as_radius(radius_max, "radius_max")
    if directed_stability(problem, F0).spectral_radius > rho_max:
        raise InfeasibleError(f"F0's largest mode spectral radius exceeds radius_max = "
                              f"{rho_max:g}")

    value, F = _search(problem, F0, lambda F: _largest_link(problem, F), rho_max, maxiter,
                       deadline)
    return F, float(value)
