"""A certified global optimum of the network H∞ norm over small gains F.

Conventions: undirected follower graphs (Theorem 1), so the network norm of a
gain F is ``J(F) = max_i ‖T_i(F)‖∞`` over the distinct eigenvalues λ_i of D̆,
with ``T_i(F) = (Â - s_i F C̃, B̂ω, C, 0)``, ``s_i = 1 - λ_i`` (inf when a mode is
not stable, by the rule of :mod:`hinf_tracking.lti.stability`).  Boxes of gains
are ``{F : lo <= F <= hi}`` entrywise, with F of shape ``(order, m_y)``.  A
bracket ``[lower, upper]`` means: no gain of the search box has ``J < lower``,
and the returned gain has ``J = upper`` (an exact AB13DD norm).

The branch and bound and its bounds are implemented in :mod:`._bnb_search` and
:mod:`._bnb_bounds`; the arguments are stated in :func:`global_optimum`.
"""

import time
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .._threads import single_threaded_blas
from ..analysis.brackets import NormBracket
from ..analysis.family import unique_eigenvalues
from ..exceptions import InfeasibleError, ParameterError
from ._bnb_setup import (MAX_ENTRIES, as_seeds, check_arguments, filter_seeds, readonly,
                         run_search, too_many_entries)

__all__ = ["GlobalOptimum", "global_optimum"]


@dataclass(frozen=True, eq=False)
class GlobalOptimum(NormBracket):
    """The optimum of ``J(F) = max_i ‖T_i(F)‖∞`` over a box of gains, with a bracket.

    Attributes
    ----------
    lower : float
        Proven: no gain of `box` has a network norm below it.
    upper : float
        The exact network norm of `F` (inf when no stabilising gain was found).
    F : ndarray or None
        The gain attaining `upper` (read-only).
    kind : str
        "certified" when ``(upper - lower) / upper <= rtol``, else "bracket".
    boxes_explored : int
    elapsed : float
        Wall-clock seconds (the seeds' tuning included).
    box : tuple of ndarray
        ``(lo, hi)``, the search box.
    rtol : float
    details : mapping
        ``box_kind`` ("stabilising": the box holds every stabilising gain, so the
        optimum is global; "around the seed" or "given": within the box),
        ``status``, ``pruned`` (counts), ``evaluations``, ``seeds``.
    """

    lower: float
    upper: float
    F: np.ndarray = field(repr=False)
    kind: str
    boxes_explored: int
    elapsed: float
    box: tuple = field(repr=False)
    rtol: float = 0.01
    details: MappingProxyType = field(repr=False, default_factory=lambda: MappingProxyType({}))

    @property
    def gap(self):
        """``(upper - lower) / upper``: the criterion of "certified"."""
        if not np.isfinite(self.upper) or self.upper <= 0:
            return 0.0 if self.upper == self.lower else float("inf")
        return float((self.upper - self.lower) / self.upper)

    def summary(self):
        """One line: the bracket, its width, the kind and the work done."""
        where = ("every stabilising gain" if self.details.get("box_kind") == "stabilising"
                 else "the search box")
        return (f"global optimum {self.kind}: J* in [{self.lower:.6g}, {self.upper:.6g}] "
                f"(gap {100 * self.gap:.3g} %, rtol {100 * self.rtol:.3g} %) over {where}; "
                f"{self.boxes_explored} boxes in {self.elapsed:.1f} s "
                f"({self.details.get('status', '')})")


@single_threaded_blas
def global_optimum(problem, *, rtol=0.01, time_limit=600.0, box=None, F0=None,
                   max_entries=MAX_ENTRIES, max_boxes=10**7, tune_time=60.0):
    """Branch and bound over the entries of F for the best network H∞ norm.

    Minimises ``J(F) = max_i ‖T_i(F)‖∞`` (Theorem 1's decoupled modes) over a
    box of gains and returns a bracket ``[lower, upper]`` of the optimum in
    the box with a gain attaining `upper`.

    *Upper ends* are exact network norms of gains: the seeds and the centres
    of boxes whose cheap frequency values leave room for an improvement.

    *Lower ends* (validated, for every gain of a box ``F_c ± δ``), the largest of:

    * frequency bounds: for real F, ``J(F) >= ‖T_i(F)(e^{jθ})‖`` for every i
      and θ (true for a stable mode; an unstable mode gives J = inf).  With
      ``X = (e^{jθ}I - Â + s_i F_c C̃)⁻¹`` and ``F = F_c + ΔF`` the perturbation
      is the LFT ``(e^{jθ}I - A_i(F))⁻¹ = X - s_i XΔF(I + s_i C̃XΔF)⁻¹C̃X``
      (Woodbury), so with the centre's top singular pair, ``‖T_i(F)(e^{jθ})‖``
      is at least ``σ_c - s_i max_box |Re(gΔFh)| - s_i² α κ ‖h‖/(1 - s_i κ)``
      when the small-gain condition ``s_i κ < 1`` holds, with κ bounding
      ``‖C̃XΔF‖`` over the box (details in :mod:`._bnb_bounds`).  It does not
      need the gains of the box to be stabilising.  For m_y = 1 also the
      ratio bound: ``det`` and ``u^H T_i(F) v det`` are affine in F
      (Sherman–Morrison), and ``Re ν - τ|p|`` is concave, so the smallest
      ratio over the box's vertices is a lower end; it needs no small-gain
      condition and settles boxes that reach a pole on the circle.
      Frequencies: a fixed ladder, dense near 0 and π, and the angles of the
      centre's poles.
    * instability proofs (the box gets ``lower = inf``): for m_y = 1 the
      characteristic polynomial ``det(zI - Â + s F C̃)`` is affine in F (matrix
      determinant lemma), so necessary Schur conditions (``p(1) >= 0``,
      ``(-1)^n p(-1) >= 0``, ``|a_n| <= 1``, ``|a_k| <= C(n, k)``) are checked
      exactly over the box, and the same conditions after one Schur–Cohn
      step, quadratic in F, with an exact second-order remainder (for n = 3
      the two sets are necessary and sufficient); and zero exclusion (the
      value set of the polynomial for m_y = 1, the resolvent's smallest
      singular value otherwise) on a circle around an outside pole of the
      centre, or on the unit circle, keeps a pole outside for every gain of
      the box.

    A box is discarded when its lower end reaches ``upper (1 - rtol)``; the
    result's `lower` is the smallest lower end of all leaves.

    Parameters
    ----------
    problem : TrackingProblem
        Undirected follower graph, eigenvalues of D̆ in (-1, 1).
    rtol : float, optional
        Target relative gap ``(upper - lower) / upper``, in (0, 1).
    time_limit : float, optional
        Seconds for the whole call (seeds included); at the limit the bracket
        reached is returned with ``kind="bracket"``.
    box : (lo, hi), optional
        The search box, arrays of F's shape.  Default for m_y = 1: the bounding
        box (linear programmes) of the polytope cut out by the necessary Schur
        conditions of every mode; it holds *every* stabilising gain, so the
        optimum is then global (``details["box_kind"] == "stabilising"``).
        Otherwise — m_y > 1, or programmes that are unbounded because
        ``(C̃, Â)`` is not observable and some entries of F leave the
        characteristic polynomial unchanged — ``F_seed ± max(1, 2|F_seed|)``
        around the best seed, and the optimum is certified *within the box* only.
    F0 : array_like or list of array_like, optional
        Seed gains (upper ends).  None: ``tune(problem, radius_max=None)`` within
        `tune_time` seconds and the single-mode H∞ filter gains.
    max_entries : int, optional
        Refuse gains with more entries than this (default 6).
    max_boxes : int, optional
        Stop after this many boxes (a bracket).
    tune_time : float, optional
        Seconds for the default seed's tuning.

    Returns
    -------
    GlobalOptimum

    Raises
    ------
    ParameterError
        F has more than `max_entries` entries; rtol outside (0, 1); a
        non-positive time; eigenvalues of D̆ outside (-1, 1).
    TheoremNotApplicableError
        A directed follower graph.
    InputTypeError, DimensionError
        A malformed problem, box or seed.
    InfeasibleError
        Every gain of the box is proven to leave a mode unstable.

    See Also
    --------
    hinf_tracking.synthesis.network_bound.network_lower_bound : The two-mode bound.
    hinf_tracking.synthesis.bounds.single_mode_lower_bound : γ_single.

    References
    ----------
    .. [1] G. Wen and V. Ugrinovskii, CDC 2013, Theorem 1 (the mode family).
    .. [2] K. Zhou, J. C. Doyle and K. Glover, *Robust and Optimal Control*,
       Prentice Hall, 1996 (LFTs and the small-gain theorem).
    .. [3] E. I. Jury, *Theory and Application of the z-Transform Method*, 1964.

    Examples
    --------
    >>> import numpy as np, hinf_tracking as ht
    >>> adj = np.array([[0, 0, 0], [1.0, 0, 1], [0, 1, 0]])
    >>> prob = ht.TrackingProblem([[0.9]], 1, [[0.5]], [[1.0]], adj, [[1.0]], [[1.0]], h=0.5)
    >>> opt = ht.synthesis.global_optimum(prob, F0=[[0.5]], time_limit=30)
    >>> opt.kind, bool(opt.lower <= opt.upper <= opt.lower / (1 - opt.rtol))
    ('certified', True)
    """
    problem, rtol, time_limit, max_entries = check_arguments(
        problem, "global_optimum", rtol, time_limit, max_entries)
    refusal = too_many_entries(problem, max_entries)
    if refusal:
        raise ParameterError(refusal)
    t0 = time.perf_counter()
    seeds = as_seeds(F0, problem)
    if F0 is None:
        seeds = _tuned_seed(problem, min(tune_time, 0.25 * time_limit)) + filter_seeds(problem)
    lams = unique_eigenvalues(np.real(problem.eigenvalues))[0]
    remaining = max(time_limit - (time.perf_counter() - t0), 1e-3)
    search, status, box, box_kind, _ = run_search(
        problem, lams, box, seeds, rtol, remaining, max_boxes)
    elapsed = time.perf_counter() - t0
    if not np.isfinite(search.upper) and np.isinf(search.lower):
        raise InfeasibleError("every gain of the search box is proven to leave a mode "
                              "unstable: no stabilising gain in the box")
    lower, upper = search.lower, search.upper
    gap = (upper - lower) / upper if np.isfinite(upper) and upper > 0 else np.inf
    details = {"box_kind": box_kind, "status": status, "pruned": dict(search.counts),
               "evaluations": search.evaluations, "seeds": len(seeds)}
    return GlobalOptimum(lower=float(lower), upper=float(upper), F=readonly(search.F),
                         kind="certified" if gap <= rtol else "bracket",
                         boxes_explored=search.boxes, elapsed=elapsed,
                         box=(readonly(box[0]), readonly(box[1])), rtol=rtol,
                         details=MappingProxyType(details))


def _tuned_seed(problem, seconds):
    """The default seed: the multi-start tune's gain (empty when it fails)."""
    from ..tuning.optimiser import tune

    try:
        return [np.array(tune(problem, radius_max=None, time_limit=seconds).F)]
    except Exception:   # noqa: BLE001 - a seed is optional; the bound does not need it
        return []
