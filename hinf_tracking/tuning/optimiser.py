"""Structured tuning: minimise the exact network H∞ norm over the gain F.

``tune`` minimises ``f(F) = max_i ‖T_i(F)‖∞``, the exact H∞ norm of the
network (Theorem 1), over the protocol's only free parameter F, starting from
any stabilising gain (typically an LMI design).  f is nonsmooth (a max of
norms, each a max over frequency), so the search is

1. BFGS with a weak Wolfe line search (:mod:`hinf_tracking.tuning.quasi_newton`,
   Lewis and Overton [2]_, the method of HIFOO) on f itself, with the analytic
   gradient of the worst mode's norm at its peak frequency; points outside
   ``ρ(F) <= radius_max`` count as +inf, so the line search keeps the
   iterates inside the decay-rate bound.  It makes most of the progress on
   gains with many entries (high-order leaders), and stops at a kink or when
   the decay-rate bound becomes active;
2. SQP (SLSQP) on the epigraph form ``min t  s.t. ‖T_i(F)‖∞ <= t`` for the
   modes near the largest, and ``ρ(F) <= radius_max``, with the same per-mode
   gradients and that of the spectral radius (the max of smooth functions
   made smooth, as in structured H∞ tuning [1]_): it moves along an active
   decay-rate bound, where BFGS cannot;
3. a Nelder-Mead polish from the best point found (derivative-free, robust at
   the kinks where the active mode or the peak frequency switches), for gains
   with at most :data:`POLISH_MAX_PARAMETERS` entries.

Every evaluation uses SLICOT AB13DD on every distinct mode; the best point ever
evaluated is returned, so the result is never worse than F0.  The exact norms
of the result are its certificate.  One run from one start (its objective and
stages) is :mod:`._tune_stages`; this module validates, runs the starts and
keeps the best.

Gradient of one mode's norm: with ``R = (zI - A_i)⁻¹`` at the peak
``z = e^{jθ}``, top singular pair ``G(z) v = σ u`` and
``dA_i = -(1-λ_i) dF C̃``,
``∂σ/∂F = -(1-λ_i) Re(C̃ R B̂ω v uᴴ C R)ᵀ``.

References
----------
.. [1] P. Apkarian and D. Noll, "Nonsmooth H∞ synthesis", IEEE Trans.
   Automatic Control 51(1), 71-86, 2006.
.. [2] A. S. Lewis and M. L. Overton, "Nonsmooth optimization via quasi-Newton
   methods", Mathematical Programming 141, 135-163, 2013.
"""

import numbers
import time

import numpy as np

from . import _tune_stages
from .._threads import single_threaded_blas
from .._validation import (as_flag, as_nonneg_int, as_positive_float, as_positive_int, as_radius,
                           as_tol)
from ..analysis.family import ModeFamily
from ..core.problem import as_gain, as_problem
from ..exceptions import (HinfTrackingError, InfeasibleError, InputTypeError,
                          NotDetectableError, ParameterError)
from ..spectral.spectral_norm import spectrum_route
from ._tune_stages import tune_one, worst_value
from .starts import observer_start, scalable_starts

__all__ = ["tune", "network_norm_and_gradient", "spectral_radius_and_gradient",
           "observer_start"]

# observer_start is defined with the other starting gains (tuning.starts) and
# listed here, where tune's multi-start uses it

# the constants of one run are defined in _tune_stages and re-exported here

#: relative decrease over 10 BFGS steps below which the BFGS stage stops
BFGS_FTOL = _tune_stages.BFGS_FTOL

#: relative margin below rmax at which the stabilisation stage stops
STABILISE_MARGIN = _tune_stages.STABILISE_MARGIN

#: fraction of `time_limit` that a multi-start spends screening every start
#: (an equal share each) before the best one continues with the rest
SCREEN_FRACTION = 0.4

#: the Nelder-Mead polish runs only for gains with at most this many entries
POLISH_MAX_PARAMETERS = _tune_stages.POLISH_MAX_PARAMETERS


def network_norm_and_gradient(problem, F, lams=None, tol=1e-10):
    """Exact ``max_i ‖T_i(F)‖∞`` and its subgradient with respect to F.

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like, shape (n*m0, m_y)
    lams : array_like, optional
        The λ's to maximise over (default: the distinct eigenvalues of D̆).
    tol : float, optional
        AB13DD's relative accuracy.

    Returns
    -------
    value : float
        inf when some mode is unstable (the gradient is then None).
    grad : ndarray or None
        Same shape as F (the gradient of the worst mode's norm).

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> val, grad = ht.tuning.network_norm_and_gradient(ht.paper_example(),
    ...                                                 ht.PAPER_PRINTED["F"])
    >>> round(val, 4), grad.shape
    (0.4132, (3, 1))
    """
    fam = ModeFamily(problem, np.reshape(F, (problem.order, problem.m_y)), tol=tol)
    lams = fam.distinct[0] if lams is None else np.atleast_1d(np.asarray(lams))
    value, lam, fpeak = worst_value(fam, lams)
    if not np.isfinite(value):
        return value, None
    return value, fam.norm_gradient(lam, fpeak)


def spectral_radius_and_gradient(problem, F, lams):
    """Largest spectral radius over the modes at `lams` and its gradient in F.

    See :meth:`hinf_tracking.analysis.family.ModeFamily.radius_and_gradient`.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> prob = ht.paper_example()
    >>> rho, grad = ht.tuning.spectral_radius_and_gradient(prob, ht.PAPER_PRINTED["F"],
    ...                                                    prob.eigenvalues)
    >>> bool(rho < 1), grad.shape
    (True, (3, 1))
    """
    F = np.reshape(np.asarray(F, dtype=float), (problem.order, problem.m_y))
    return ModeFamily(problem, F).radius_and_gradient(lams)


@single_threaded_blas
def tune(problem, F0=None, *, starts=None, maxiter=200, tol=1e-10, polish=True,
         radius_max="F0", time_limit=None, n_random=0, seed=None):
    """Minimise the exact network H∞ norm over F, starting from F0.

    Parameters
    ----------
    problem : TrackingProblem
        On an undirected follower graph the objective uses Theorem 1.  On a
        directed one it is the stacked network's norm
        (:func:`hinf_tracking.directed.tune.tune_directed`, Nelder–Mead; F0 or
        `starts` must then be given, or the disk design is the start) and a
        :class:`~hinf_tracking.directed.design.DirectedDesign` is returned.
    F0 : array_like, shape (n*m0, m_y), optional
        Starting gain, e.g. ``synthesize(problem).F``.  If it does not
        stabilise every mode, the spectral radius is reduced first.  None (and
        no `starts`): a multi-start from the scalable Riccati starts.
    starts : "auto" or list of (name, F), optional
        Multi-start: tune from each start and return the best result, which
        is never worse than the best start (each run never worsens its own
        start).  "auto": :func:`hinf_tracking.tuning.starts.scalable_starts` plus
        :func:`observer_start` (and F0 when given).  The table of starts is in
        ``details["starts"]``.
    maxiter : int, optional
        Iterations of the SQP and Nelder-Mead stages; the BFGS stage takes at
        most ``10 * maxiter`` steps (one line search each) and stops earlier
        when 10 steps gain less than :data:`BFGS_FTOL` (relative).
    tol : float, optional
        AB13DD's relative accuracy.
    polish : bool, optional
        Run the Nelder-Mead stage after the SQP stage (gains with at most
        :data:`POLISH_MAX_PARAMETERS` entries).
    radius_max : "F0", float or None, optional
        Upper bound on the largest spectral radius over the modes, i.e. on
        the slowest decay rate of the tracking error.  The H∞ norm alone is
        blind to modes that the disturbance does not excite (on the paper's
        example the leader's integrators): without a bound the search drives
        them towards the unit circle, so that tracking takes forever while
        ‖T_ωe‖∞ barely improves.  "F0" (default) keeps the result at least as
        fast as F0 (only stability when F0 itself is not stabilising); a float
        sets the bound; None only requires stability.  With several starts,
        "F0" applies to each start.
    time_limit : float, optional
        Seconds for the whole tuning; when spent, the best point so far is
        returned (the status says so).  With several starts, a screening round
        gives each an equal share of :data:`SCREEN_FRACTION` of it, then the
        best screened result continues with the rest (listed in
        ``details["starts"]`` as "(continued)").
    n_random, seed : int, optional
        Random perturbations of the scalable starts (``starts="auto"``).

    Returns
    -------
    Design
        ``method="tune"``; ``gamma`` and ``achieved_gamma`` are the exact
        network norm of the returned F (its certificate is the exact norms),
        never larger than that of F0 or of the best start.  On large sparse
        graphs (the spectrum oracle's routes) only the modes that can be
        active are optimised (those of the windows of
        :meth:`NetworkClosedLoop.norm_report` at the start) and ``gamma`` is
        the final report's certified upper bound.

    Raises
    ------
    InfeasibleError
        F0 is not stabilising and no stabilising gain was found from it.

    See Also
    --------
    hinf_tracking.synthesize : Certified designs: Theorem 2, the spectrum LMIs, ``method="auto"``.
    hinf_tracking.single_mode_lower_bound : How far from optimal any gain can be.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> prob = ht.paper_example()
    >>> d = ht.tune(prob, ht.PAPER_PRINTED["F"], maxiter=20)
    >>> bool(d.achieved_gamma <= ht.NetworkClosedLoop(prob, ht.PAPER_PRINTED["F"]).hinfnorm()[0])
    True
    """
    problem = as_problem(problem)
    if not problem.is_undirected:
        return _tune_directed(problem, F0, starts, maxiter, radius_max, time_limit)
    maxiter = as_positive_int(maxiter, "maxiter")
    tol = as_tol(tol)
    polish = as_flag(polish, "polish")
    time_limit = as_positive_float(time_limit, "time_limit", allow_none=True)
    if not (radius_max is None or (isinstance(radius_max, str) and radius_max == "F0")):
        if isinstance(radius_max, (bool, str)) or not isinstance(radius_max, numbers.Real):
            raise InputTypeError(f"radius_max must be 'F0', None or a number in (0, 1], got "
                                 f"{radius_max!r}")
        radius_max = as_radius(radius_max, "radius_max")
    if starts is None and F0 is not None:
        return tune_one(problem, as_gain(F0, problem, "F0"), maxiter, tol, polish,
                        radius_max, None if time_limit is None
                        else time.perf_counter() + time_limit)
    t0 = time.perf_counter()
    pairs = start_list(problem, F0, starts, n_random, seed)
    deadline = None if time_limit is None else t0 + time_limit
    # with a budget and several starts: a screening round gives each start an
    # equal share of SCREEN_FRACTION of the budget, then the best continues
    screen = deadline is not None and len(pairs) > 1
    screen_end = None if deadline is None else \
        (t0 + SCREEN_FRACTION * time_limit if screen else deadline)
    large = spectrum_route(problem) is not None
    table, designs = [], []
    for k, (name, F) in enumerate(pairs):
        t1 = time.perf_counter()
        # share what is left of the (screening) budget among the starts still to
        # run; a start reached after the deadline is still evaluated (not tuned),
        # so the result is never worse than the best start
        share = None if deadline is None else t1 + max(screen_end - t1, 0.0) / (
            len(pairs) - k)
        try:
            d = tune_one(problem, F, maxiter, tol, polish, radius_max, share)
        except InfeasibleError as exc:
            start_norm = np.nan if large else ModeFamily(problem, F, tol=tol).network_norm()[0]
            table.append({"start": name, "start_norm": start_norm, "tuned_norm": np.inf,
                          "seconds": time.perf_counter() - t1, "status": str(exc)})
            continue
        d = d.replace(details={**d.details, "start": name})
        designs.append(d)
        # the run's own exact norm of its start (every distinct mode, small graphs)
        table.append({"start": name, "start_norm": np.nan if large else d.details["f0"],
                      "tuned_norm": d.achieved_gamma, "seconds": time.perf_counter() - t1,
                      "status": "ok"})
    if not designs:
        raise InfeasibleError("tune found no stabilising gain from any start",
                              status="; ".join(f"{r['start']}: {r['status']}" for r in table),
                              hint="give an LMI design as F0: synthesize(problem).F")
    best = min(designs, key=lambda d: d.gamma)
    if screen and deadline - time.perf_counter() > 0.5:
        # the best screened start continues with the rest of the budget, under
        # the decay-rate bound of its own start
        t1 = time.perf_counter()
        more = tune_one(problem, best.F, maxiter, tol, polish, best.details["radius_max"],
                        deadline)
        name = best.details["start"]
        table.append({"start": f"{name} (continued)", "start_norm": best.achieved_gamma,
                      "tuned_norm": more.achieved_gamma,
                      "seconds": time.perf_counter() - t1, "status": "ok"})
        if more.gamma < best.gamma:
            best = more.replace(
                details={**more.details, "F0": best.details["F0"], "f0": best.details["f0"],
                         "start": name},
                status=f"{name} screened to {best.achieved_gamma:.6g}, then " + more.status)
    return best.replace(details={**best.details, "starts": table},
                        solve_time=time.perf_counter() - t0,
                        status=f"best of {len(designs)} starts: " + best.status)


def start_list(problem, F0, starts, n_random, seed):
    """Internal API: the (name, F) pairs of a multi-start (:func:`tune`'s `starts`,
    also used by ``synthesize(method="auto")``): `starts` "auto" or None means F0
    (when given), the scalable starts and the observer start, plus `n_random`
    perturbations."""
    if isinstance(starts, str) or starts is None:
        if starts not in (None, "auto"):
            raise ParameterError(f"starts must be 'auto' or a list of (name, F); got {starts!r}")
        out = [] if F0 is None else [("F0", as_gain(F0, problem, "F0"))]
        try:
            out.append(("observer", observer_start(problem)))
        except (InfeasibleError, NotDetectableError, np.linalg.LinAlgError, ValueError):
            pass
        out += list(scalable_starts(problem, n_random=as_nonneg_int(n_random, "n_random"),
                                    seed=seed))
        if not out:
            raise InfeasibleError("no scalable start stabilises every mode",
                                  hint="give an LMI design as F0")
        return out
    try:
        pairs = [(str(name), as_gain(F, problem, f"starts[{k}]"))
                 for k, (name, F) in enumerate(starts)]
    except (TypeError, ValueError) as exc:
        if isinstance(exc, HinfTrackingError):
            raise
        raise InputTypeError(f"starts must be 'auto' or a list of (name, F) pairs; got "
                             f"{type(starts).__name__}") from None
    if not pairs:
        raise ParameterError("starts must not be empty")
    return pairs


def _tune_directed(problem, F0, starts, maxiter, radius_max, time_limit):
    """tune() on a directed follower graph: the best of tune_directed from each start."""
    import time as _time

    from ..directed.design import certified_design, disk_synthesize
    from ..directed.tune import tune_directed

    t0 = _time.perf_counter()
    if isinstance(starts, str):
        starts = None
    pairs = list(starts or [])
    if F0 is not None:
        pairs.insert(0, ("F0", as_gain(F0, problem, "F0")))
    if not pairs:
        pairs = [("disk design", disk_synthesize(problem).F)]
    best = None
    for k, (name, F) in enumerate(pairs):
        share = None if time_limit is None else max(
            (time_limit - (_time.perf_counter() - t0)) / (len(pairs) - k), 0.1)
        F1, value = tune_directed(problem, F, maxiter=maxiter, time_limit=share,
                                  radius_max=radius_max)
        if best is None or value < best[1]:
            best = (F1, value, name)
    design = certified_design(problem, best[0], "tune", t0,
                              status=f"Nelder-Mead on the directed network norm from {best[2]}")
    return design
