"""How far from optimal a design is, attached to the design.

:func:`with_optimality` runs the branch and bound of
:mod:`hinf_tracking.synthesis.optimum` (few gain entries) or the network lower
bound of :mod:`hinf_tracking.synthesis.network_bound` (more) and returns the
design with the result in its ``details``, where
:meth:`~hinf_tracking.synthesis.design.Design.summary` (``optimum_bracket``,
``best_lower_bound``) and the CLI's design table find it.
"""

from .._validation import as_positive_float
from ..exceptions import InputTypeError
from ._bnb_setup import MAX_ENTRIES
from .design import Design
from .network_bound import network_lower_bound
from .optimum import global_optimum

__all__ = ["with_optimality"]


def with_optimality(design, time_limit=60.0, rtol=0.01):
    """`design` with how far from optimal it is, computed (a new Design).

    With at most ``MAX_ENTRIES`` (6) entries of F: the optimum bracket of
    :func:`~hinf_tracking.synthesis.optimum.global_optimum`, seeded with the
    design's own gain (``details["optimum"]``).  With more: the network lower
    bound of :func:`~hinf_tracking.synthesis.network_bound.network_lower_bound`
    (``details["network_bound"]``; γ_single when nothing tighter is proven).

    Parameters
    ----------
    design : Design
        A design on an undirected follower graph.
    time_limit : float, optional
        Seconds for the search.
    rtol : float, optional
        Target relative width of the bracket.

    Returns
    -------
    Design

    Raises
    ------
    InputTypeError
        `design` is not a Design.

    Examples
    --------
    >>> import numpy as np, hinf_tracking as ht
    >>> from hinf_tracking.synthesis.optimality import with_optimality
    >>> prob = ht.TrackingProblem([[0.9, 0.0], [0.3, 0.8]], 1, [[0.5]], [[1.0]],
    ...                           [[0, 0, 0], [1, 0, 1], [0, 1, 0]], [[1.0]], np.eye(2), h=0.5)
    >>> d = with_optimality(ht.tune(prob, [[0.1], [0.5]], maxiter=10), time_limit=3.0,
    ...                     rtol=0.05)
    >>> lo, hi = d.summary()["optimum_bracket"]
    >>> bool(lo <= hi <= d.achieved_gamma * (1 + 1e-9))
    True
    """
    if not isinstance(design, Design):
        raise InputTypeError(f"design must be a hinf_tracking.Design, got "
                             f"{type(design).__name__}")
    time_limit = as_positive_float(time_limit, "time_limit")
    if design.F.size <= MAX_ENTRIES:
        opt = global_optimum(design.problem, rtol=rtol, time_limit=time_limit, F0=design.F,
                             tune_time=min(30.0, 0.3 * time_limit))
        entry = {"optimum": {"lower": opt.lower, "upper": opt.upper, "kind": opt.kind,
                             "gap": opt.gap, "seconds": opt.elapsed,
                             "box": opt.details.get("box_kind", "")}}
    else:
        nb = network_lower_bound(design.problem, rtol=rtol, time_limit=time_limit,
                                 F0=design.F)
        entry = {"network_bound": {"lower": nb.lower, "method": nb.method,
                                   "seconds": nb.elapsed}}
    return design.replace(details={**design.details, **entry})
