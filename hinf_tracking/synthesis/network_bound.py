"""A network-level lower bound on every gain's H∞ norm, tighter than γ_single.

Conventions as in :mod:`.optimum`: undirected follower graphs, modes
``T_i(F) = (Â - s_i F C̃, B̂ω, C, 0)`` with ``s_i = 1 - λ_i``, and
``J(F) = max_i ‖T_i(F)‖∞``.  Only the two extreme modes enter (both bounds,
the branch and bound and the Markov bound of :mod:`._markov_bound`):
``T_min`` at ``λ_min`` (the largest scaling ``s = 1 - λ_min``) and ``T_max`` at
``λ_max`` (the smallest).
"""

import time
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .._threads import single_threaded_blas
from ..analysis.brackets import NormBracket
from ..analysis.family import ModeFamily
from .bounds import markov_lower_bound, single_mode_lower_bound
from ._markov_bound import markov_network_bound
from ._bnb_setup import (MAX_ENTRIES, as_seeds, check_arguments, filter_seeds, readonly,
                         run_search, too_many_entries)

__all__ = ["NetworkLowerBound", "network_lower_bound"]


@dataclass(frozen=True, eq=False)
class NetworkLowerBound(NormBracket):
    """A proven lower bound on every gain's network norm, and a gain near it.

    Attributes
    ----------
    lower : float
        Proven: ``J(F) >= lower`` for every gain F.  The two-mode search's
        lower end counts only when its box holds every stabilising gain
        (``details["box_kind"] == "stabilising"``); otherwise `lower` is
        γ_single's and the box's bracket is in `two_mode`.
    upper : float
        The exact *network* norm J of `F` (all modes): the optimum of J lies
        in ``[lower, upper]``.
    F : ndarray or None
        The best gain of the two-mode search (read-only).
    gamma_single : float
        The proven lower end of γ_single (:func:`single_mode_lower_bound`).
    method : str
        Which proven end `lower` is: "two-mode branch and bound",
        "two-mode Markov" or "single-mode" (the branch and bound did not run,
        ``details["reason"]``, or did not beat the others).
    two_mode : tuple of float
        The two-mode search's own bracket ``(lower, upper)`` over its box.
    lams : tuple of float
        ``(λ_min, λ_max)``.
    boxes_explored : int
    elapsed : float
    details : mapping
        ``box_kind``, ``status``, ``box``, ``markov`` (the Markov bound) and
        ``markov_info`` (its certificate's numbers), and ``reason`` when the
        branch and bound did not run or its box is not the stabilising one.
    """

    lower: float
    upper: float
    F: np.ndarray = field(repr=False)
    gamma_single: float
    method: str
    two_mode: tuple
    lams: tuple
    boxes_explored: int
    elapsed: float
    details: MappingProxyType = field(repr=False, default_factory=lambda: MappingProxyType({}))

    def summary(self):
        """One line: the bound against γ_single."""
        ratio = self.lower / self.gamma_single if self.gamma_single > 0 else np.inf
        return (f"network lower bound {self.lower:.6g} ({self.method}; γ_single >= "
                f"{self.gamma_single:.6g}, {ratio:.3g}x); a gain reaches {self.upper:.6g}")


@single_threaded_blas
def network_lower_bound(problem, *, rtol=0.01, time_limit=60.0, box=None, F0=None,
                        max_entries=MAX_ENTRIES, max_boxes=10**7, solver="cvxopt"):
    """A lower bound on ``min_F max_i ‖T_i(F)‖∞`` from the two extreme modes.

    The argument.  For every gain F,

        J(F) = max_i ‖T_i(F)‖∞ >= J₂(F) := max(‖T_min(F)‖∞, ‖T_max(F)‖∞),

    because λ_min and λ_max are eigenvalues of D̆.  Hence any number below
    ``inf_F J₂(F)`` is below every gain's network norm.  ``inf J₂`` is bracketed
    by the branch and bound of :func:`~hinf_tracking.synthesis.optimum.global_optimum`
    run on these two modes only (its lower end is proven for every gain of
    the search box; for m_y = 1 the default box holds every gain that
    stabilises the two modes, hence every gain with a finite J, when its
    linear programmes are bounded).  Only that box's lower end is used: with
    any other box (m_y > 1, an unobservable ``(C̃, Â)`` whose characteristic
    polynomial leaves entries of F free, or a given `box`) the bound is
    γ_single's and the two-mode bracket is reported for the box.  Each single
    mode is an output-injection problem in ``L = s F``, so
    ``J₂ >= J(F) >= γ_single`` too.

    For gains of any size, the two-mode Markov bound: with d the first j with
    ``C̃ Â^j B̂ω ≠ 0``, the first d + 1 Markov parameters of every mode do not
    depend on F and the next is ``C Â^{d+1} B̂ω - s_i (C F) C̃ Â^d B̂ω``; the
    block Toeplitz matrix of these d + 2 parameters is a compression of the
    mode's impulse-response operator, so its largest singular value is below
    the mode's H∞ norm.  With ``C F`` relaxed to any matrix X, ``min_X`` of the
    larger of the two extreme modes' values is a convex problem (an SDP, PICOS
    `solver`); a point of its dual, re-checked in numpy (exactly positive
    semidefinite factors; the residual of the dual equality paid for with a
    bound on X), proves a lower end for every gain
    (``details["markov_info"]``).  It sees that one F serves two scalings
    even where the branch and bound cannot run.

    The returned bound is the largest proven end of the three
    (`method` says which): the branch and bound's (only when its box holds
    every stabilising gain), the Markov bound's and γ_single's.

    Parameters
    ----------
    problem : TrackingProblem
        Undirected follower graph, eigenvalues of D̆ in (-1, 1).
    rtol : float, optional
        Target relative gap of the two-mode search, in (0, 1).
    time_limit : float, optional
        Seconds for the two-mode search (its bracket at the limit is used).
    box : (lo, hi), optional
        Search box (default as in ``global_optimum``).
    F0 : array_like or list of array_like, optional
        Seed gains; default the single-mode H∞ filter gains ``L / s``.
    max_entries : int, optional
        Above this many entries of F: the single-mode fallback.
    max_boxes : int, optional
    solver : str, optional
        PICOS SDP solver of the Markov bound.

    Returns
    -------
    NetworkLowerBound

    Raises
    ------
    ParameterError, TheoremNotApplicableError, InputTypeError, DimensionError
        As for ``global_optimum`` (too many entries is not an error here).

    References
    ----------
    .. [1] G. Wen and V. Ugrinovskii, CDC 2013, Theorem 1.

    Examples
    --------
    >>> import numpy as np, hinf_tracking as ht
    >>> adj = np.array([[0, 0, 0], [1.0, 0, 1], [0, 1, 0]])
    >>> prob = ht.TrackingProblem([[0.9]], 1, [[0.5]], [[1.0]], adj, [[1.0]], [[1.0]], h=0.5)
    >>> nb = ht.synthesis.network_lower_bound(prob, time_limit=20)
    >>> bool(nb.gamma_single <= nb.lower <= nb.upper)
    True
    """
    problem, rtol, time_limit, max_entries = check_arguments(
        problem, "network_lower_bound", rtol, time_limit, max_entries)
    single = _single_lower(problem)
    lams = tuple(float(x) for x in problem.lambda_extremes)
    t0 = time.perf_counter()
    markov, markov_info = markov_network_bound(problem, 1.0 - np.array(lams), solver)
    markov_s = time.perf_counter() - t0
    floor, floor_method = max((single, "single-mode"), (markov, "two-mode Markov"))
    refusal = too_many_entries(problem, max_entries)
    if refusal:
        return NetworkLowerBound(
            lower=floor, upper=float("inf"), F=None, gamma_single=single,
            method=floor_method, two_mode=(floor, float("inf")), lams=lams,
            boxes_explored=0, elapsed=markov_s,
            details=MappingProxyType({"reason": refusal, "markov": markov,
                                      "markov_info": markov_info}))
    seeds = as_seeds(F0, problem) if F0 is not None else filter_seeds(problem)
    modes = np.unique(np.array(lams))
    search, status, box, box_kind, elapsed = run_search(
        problem, modes, box, seeds, rtol, time_limit, max_boxes)
    upper = (float(ModeFamily(problem, search.F).network_norm()[0])
             if search.F is not None else float("inf"))
    details = {"box_kind": box_kind, "status": status,
               "box": (readonly(box[0]), readonly(box[1])), "markov": markov,
               "markov_info": markov_info}
    # the two-mode lower end holds for every gain only when the box holds every
    # stabilising gain; otherwise it is the box's, and the bound is the floor's
    every_gain = box_kind == "stabilising"
    if not every_gain:
        details["reason"] = (f"the search box ({box_kind}) need not hold every stabilising "
                             "gain: the two-mode bracket is the box's only")
    two_mode_lower = float(min(search.lower, upper)) if every_gain else -np.inf
    lower, method = max((two_mode_lower, "two-mode branch and bound"), (floor, floor_method))
    return NetworkLowerBound(
        lower=float(lower), upper=upper, F=readonly(search.F), gamma_single=single,
        method=method, two_mode=(float(search.lower), float(search.upper)), lams=lams,
        boxes_explored=search.boxes, elapsed=elapsed + markov_s,
        details=MappingProxyType(details))


def _single_lower(problem):
    """γ_single's proven lower end (the Markov bound when the Riccati route fails)."""
    try:
        return float(single_mode_lower_bound(problem).lower)
    except Exception:   # noqa: BLE001 - the Markov bound needs no solve
        return float(markov_lower_bound(problem))
