"""The exact network norm from part of the spectrum of D̆.

By Theorem 1 the network norm is ``max_i g(λ_i)`` with
``g(λ) = ‖Â - (1-λ)FC̃‖∞``, a function of one real variable.  Only the
eigenvalues near the places where g comes close to its maximum matter, so
:func:`network_norm` works on intervals of λ:

1. an enclosure ``[lo, hi]`` of the whole spectrum (all eigenvalues, or the
   rigorous enclosures of λ_min and λ_max of
   :class:`~hinf_tracking.spectral.spectrum.BreveSpectrum`), and g at λ_min and λ_max:
   the best value so far, ``best``, is always g at an actual eigenvalue;
2. branch and bound on ``[lo, hi]``: an interval ``[c - r, c + r]`` is
   **excluded** when the validated bound of
   :meth:`ModeFamily.variation_bound <hinf_tracking.analysis.family.ModeFamily.variation_bound>`
   proves ``g < best`` on all of it (``g(c) + r a b / (1 - r d) < best``;
   it also proves every mode on the interval stable), or when an exact count
   proves it holds no eigenvalue; otherwise it is split;
3. intervals that cannot be excluded and hold few eigenvalues become
   **windows**: their eigenvalues are found (dense: already known; banded or
   factorised: shift-invert Lanczos checked against Sylvester inertia counts;
   matvec: Lanczos), g is evaluated at each, ``best`` is updated and the
   search goes on until every interval is excluded or a window.

The result is **exact** when every window's eigenvalues are proven complete
(the dense route, or inertia counts) and located well enough that the
validated variation of g over their error bounds is at most
:data:`EXACT_RTOL` relative: then no eigenvalue of a non-excluded interval was
missed and the norm is ``max g`` over the eigenvalues found.  Without counts
(matvec route), an interval whose validated supremum is within
:data:`EXACT_RTOL` of the value proven at an eigenvalue is settled the same
way: whatever eigenvalues it holds move the norm by at most that.  This is
what makes the norm exact when g peaks at λ_max, where the intervals just
below it can never be emptied; they are refined until it holds (about 30
intervals per decade of distance to λ_max with the paper's leader: the
bound's rate ``a b`` is about 20 times the slope of g there, because a pole
moving along the circle changes G(e^{jω}) far more than its peak).

Each interval's variation bound uses the gains (:meth:`ModeFamily.variation_gains
<hinf_tracking.analysis.family.ModeFamily.variation_gains>`, three norms) of the
nearest ancestor that has them while their distance δ keeps ``δ d <``
:data:`INHERIT_DD`; only g at its centre is new.
Otherwise (the matvec route of huge expander-like graphs) it is a certified
**bracket** ``[lower, upper]``: ``lower`` is g at an actual eigenvalue (a
Ritz value, less the validated variation over its residual bound), and
``upper`` is the supremum of g (the validated bound) over the windows that may
still hold eigenvalues.  Windows are refined until the relative width is at
most ``rtol`` (or the budget is spent); the width is always stated, and a
bracket is never reported as a single number.

Which route (``spectrum="auto"``)
---------------------------------
Small graphs (at most :data:`KNOWN_DENSE_MAX` followers, dense input, or only
small components) take every eigenvalue.  On other sparse graphs the route is
the one of least *predicted* cost for this gain (private module ``_routes``):
a pilot evaluates g at a few points between estimates of λ_min and λ_max,
which tells an end peak from an interior one and gives the time of one
norm; the dense route (every eigenvalue of each component from LAPACK, with
a constant measured once per process, plus every mode), admissible only
when D̆ fits in memory, is weighed against the oracle's route (factorisation
flops from the symbolic analysis; matrix-vector products, which cannot be
exact for an interior peak).  A sparse route chosen while the dense one fits
runs until a deadline (a share of the dense prediction) and the dense route
follows when it overran it or ended with a bracket: the call is never much
more than twice the dense route's time.  ``NetworkNorm.routes`` gives each
route's predicted and actual seconds.

Windows without counts can raise the lower end after intervals were settled
against a lower one; those intervals are examined again (some are then
excluded, others split), and the intervals left open when the budget is spent
are bounded by their parents' validated sups, without new norms.
"""

import dataclasses
import time

import numpy as np

from ._interval_search import (BRACKET_SHARE, EXACT_RTOL, INF_SETTLE, INHERIT_DD,
                               MATVEC_WINDOW_COUNT, MATVEC_WINDOWS_MAX, IntervalSearch)
from ._routes import RouteCost, plan_routes
from ._spectrum_sources import spectrum_source
from .._progress import progress_bar
from .._validation import (as_positive_float, as_positive_int, as_progress)
from ..core.problem import as_problem, require_undirected
from ..analysis.brackets import NormBracket
from ..exceptions import InexactNormError, InputTypeError, ParameterError

__all__ = ["network_norm", "NetworkNorm", "RouteCost", "spectrum_route", "auto_routes",
           "KNOWN_BANDED_MAX", "KNOWN_DENSE_MAX",
           # the search's tolerances (defined and described in _interval_search)
           "EXACT_RTOL", "BRACKET_SHARE", "INF_SETTLE", "INHERIT_DD", "MATVEC_WINDOW_COUNT",
           "MATVEC_WINDOWS_MAX"]


@dataclasses.dataclass(frozen=True, eq=False)
class NetworkNorm(NormBracket):
    """How the network norm was obtained, and what is proven.

    Attributes
    ----------
    kind : {"exact", "bracket"}
    lower, upper : float
        ``lower <= ‖T_ωe‖∞ <= upper``; equal when exact.
    fpeak : float
        Peak frequency of the worst mode found (rad per time unit).
    lam : float
        The eigenvalue whose mode attains `lower`.
    method : str
        Which routes were used (spectrum route, how windows were solved).
    excluded : tuple of (a, b)
        Intervals on which g is proven below `lower` (or that hold no eigenvalue).
    windows : tuple of (a, b, count, complete)
        Intervals whose eigenvalues were computed; ``count`` is the number
        found and ``complete`` whether it is proven to be all of them.
    eigenvalues_used : ndarray
        The eigenvalues at which g was evaluated.
    norm_evaluations : int
        Mode norms computed (AB13DD calls for g and the variation bounds),
        over every route run.
    seconds : float
        The whole call (prediction and every route run).
    route : str
        The route whose result this is: ``"dense"`` (every eigenvalue known),
        ``"banded"``, ``"factor"`` or ``"matvec"`` (the spectrum oracle).
    routes : tuple of RouteCost
        Every route considered, with its predicted and actual seconds
        (``spectrum="auto"`` on large sparse graphs predicts them; a route
        given by the caller has ``predicted`` nan).
    prediction_seconds : float
        Time spent predicting the routes' costs (0 when nothing was predicted).
    """

    kind: str
    lower: float
    upper: float
    fpeak: float
    lam: float
    method: str
    excluded: tuple
    windows: tuple
    eigenvalues_used: np.ndarray
    norm_evaluations: int
    seconds: float
    route: str = ""
    routes: tuple = ()
    prediction_seconds: float = 0.0

    @property
    def exact(self):
        """Whether `lower == upper` is proven."""
        return self.kind == "exact"

    @property
    def value(self):
        """The norm, only when exact (raises :class:`InexactNormError` otherwise)."""
        if not self.exact:
            raise InexactNormError(self._bracket_text(), self)
        return self.lower

    def _bracket_text(self):
        return (f"only a certified bracket of the network norm is available: "
                f"[{self.lower:.10g}, {self.upper:.10g}] (relative width "
                f"{self.relative_width:.2e}); {self.method}")

    def __repr__(self):
        if self.exact:
            head = f"NetworkNorm(exact {self.lower:.10g}"
        else:
            head = (f"NetworkNorm(bracket [{self.lower:.10g}, {self.upper:.10g}], "
                    f"relative width {self.relative_width:.2e}")
        return (f"{head}, at lambda={self.lam:.12g}, {len(self.eigenvalues_used)} "
                f"eigenvalues used, {len(self.excluded)} intervals excluded, "
                f"{len(self.windows)} windows, {self.norm_evaluations} norms, "
                f"{self.seconds:.3g} s{self._route_text()})")

    def _route_text(self):
        if not self.route:
            return ""
        tried = "; ".join(str(r) for r in self.routes)
        return f", {self.route} route" + (f" [{tried}]" if len(self.routes) > 1 else "")


#: graphs up to this many followers take every eigenvalue (dense LAPACK)
KNOWN_DENSE_MAX = 3000
#: sparse graphs up to this many followers whose D̆ is banded after reverse
#: Cuthill-McKee take every eigenvalue (LAPACK's banded solver is cheap there)
KNOWN_BANDED_MAX = 20000


def spectrum_route(problem):
    """The spectrum a large graph is walked through by size alone: None (every
    eigenvalue, exact and fast) or the problem's
    :class:`~hinf_tracking.spectral.spectrum.BreveSpectrum`.

    Dense input, graphs whose components are all small, and banded graphs of
    moderate size take every eigenvalue; other large sparse graphs use the
    oracle (inertia counts where a factorisation is affordable, matrix-vector
    products otherwise).  This is what callers use to tell a large graph
    from a small one; :func:`network_norm` with ``spectrum="auto"`` chooses
    its route by predicted cost for the gain at hand (:func:`auto_routes`).
    """
    problem = as_problem(problem)
    if not problem.is_sparse or problem.n_followers <= KNOWN_DENSE_MAX:
        return None
    spec = problem.spectrum
    if spec.route == "dense" or (spec.route == "banded"
                                 and problem.n_followers <= KNOWN_BANDED_MAX):
        return None
    return spec


def auto_routes(family):
    """The route plan of ``network_norm(family, "auto")``: None (every
    eigenvalue, no choice to make) or the ``RoutePlan`` of the private ``_routes``.

    Dense input, graphs of at most :data:`KNOWN_DENSE_MAX` followers and
    graphs whose components are all small take every eigenvalue (the dense
    route costs at most about a second there).  Other sparse graphs get a
    predicted cost per route for this gain (``_routes``): the dense route
    (when D̆'s components fit in memory), and the oracle's route.

    Raises
    ------
    InputTypeError
        `family` is not a ModeFamily.
    """
    from ..analysis.family import ModeFamily

    if not isinstance(family, ModeFamily):
        raise InputTypeError("family must be a hinf_tracking.ModeFamily, got "
                             f"{type(family).__name__}")
    problem = family.problem
    if not problem.is_sparse or problem.n_followers <= KNOWN_DENSE_MAX \
            or problem.spectrum.route == "dense":
        return None
    return plan_routes(family)


def network_norm(family, spectrum="auto", *, rtol=1e-6, max_intervals=20000, progress=None):
    """The network norm ``max_i g(λ_i)`` by interval exclusion (module docstring).

    Parameters
    ----------
    family : ModeFamily
        The gain and problem (undirected follower graph).
    spectrum : "auto", BreveSpectrum or None, optional
        The spectrum oracle for a large sparse D̆.  None: use every eigenvalue
        of ``problem.eigenvalues`` (the dense route; exact, and the exclusion
        only saves norm evaluations).  "auto": the route of least predicted
        cost for this gain (:func:`auto_routes`; the dense route follows a
        sparse one that overran its deadline or did not end exact, when D̆
        fits in memory).
    rtol : float, optional
        Largest relative width of a bracket (matvec route only).
    max_intervals : int, optional
        Budget of intervals examined; when spent, what is proven is returned
        (a bracket, with its width stated).
    progress : bool or None, optional
        A tqdm bar over the intervals (None: on a terminal only).

    Returns
    -------
    NetworkNorm
        ``route`` and ``routes`` say which route gave it, and each route's
        predicted and actual seconds.

    Raises
    ------
    ParameterError
        `rtol` or `max_intervals` out of range.

    See Also
    --------
    hinf_tracking.NetworkClosedLoop.hinfnorm : The same norm from a problem and a gain.
    hinf_tracking.ModeFamily : The mode family whose norm curve is searched.
    hinf_tracking.mode_norms : Every mode: the dense reference.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.spectral.spectral_norm import network_norm
    >>> prob = ht.paper_example()
    >>> fam = ht.ModeFamily(prob, ht.PAPER_PRINTED["F"])
    >>> res = network_norm(fam)
    >>> res.kind, bool(abs(res.value - fam.network_norm()[0]) < 1e-12), res.route
    ('exact', True, 'dense')
    """
    from ..analysis.family import ModeFamily
    from .spectrum import BreveSpectrum

    if not isinstance(family, ModeFamily):
        raise InputTypeError("family must be a hinf_tracking.ModeFamily, got "
                             f"{type(family).__name__}")
    if not (spectrum is None or isinstance(spectrum, (str, BreveSpectrum))):
        raise InputTypeError("spectrum must be 'auto', None or a BreveSpectrum, got "
                             f"{type(spectrum).__name__}")
    require_undirected(family.problem, "network_norm")
    rtol = as_positive_float(rtol, "rtol")
    max_intervals = as_positive_int(max_intervals, "max_intervals")
    progress = as_progress(progress)
    t0 = time.perf_counter()
    evals0 = family.evaluations
    plan = None
    if isinstance(spectrum, str):
        if spectrum != "auto":
            raise ParameterError(f"spectrum must be 'auto', None or a BreveSpectrum, got "
                                 f"{spectrum!r}")
        plan = auto_routes(family)
        spectrum = None
    if plan is None:
        search, seconds = _run_route(family, spectrum, rtol, max_intervals, progress, None)
        costs = [RouteCost(search.src.route, float("nan"), seconds)]
        notes, predicted_s = "", 0.0
    else:
        search, costs, notes = _run_plan(family, plan, rtol, max_intervals, progress)
        predicted_s = plan.seconds
    exact, lower, upper = search.bounds()
    result = NetworkNorm(
        kind="exact" if exact else "bracket", lower=lower, upper=upper,
        fpeak=search.best_f, lam=search.best_lam, method=_method(search) + notes,
        excluded=tuple(search.excluded), windows=tuple(search.windows),
        eigenvalues_used=np.array(sorted(search.used)),
        norm_evaluations=family.evaluations - evals0, seconds=time.perf_counter() - t0,
        route=search.src.route, routes=tuple(costs), prediction_seconds=predicted_s)
    if not exact and result.relative_width > rtol:
        result = dataclasses.replace(
            result, method=result.method + _why_inexact(search, max_intervals, upper))
    return result


def _run_route(family, spectrum, rtol, max_intervals, progress, deadline):
    """``(search, seconds)``: the interval search over `spectrum` (None: every eigenvalue)."""
    t0 = time.perf_counter()
    src = spectrum_source(family.problem, spectrum)
    search = IntervalSearch(family, src, rtol)
    # None: a bar on the matvec route only (the factor route is quick), on a terminal
    bar = progress_bar(False if progress is None and src.route != "matvec" else progress,
                       desc="network norm: intervals", unit="interval")
    search.run(max_intervals, bar, deadline=deadline)
    return search, time.perf_counter() - t0


def _run_plan(family, plan, rtol, max_intervals, progress):
    """``(search, costs, notes)``: the plan's routes in order until one ends exact.

    The first route runs until ``plan.deadline`` seconds when a fallback
    follows; the last one run gives the result.
    """
    costs = dict(plan.costs)
    notes = (f"; route by predicted cost ({'interior' if plan.interior else 'end'} "
             f"peak of g in the pilot)" if plan.interior is not None else "")
    search = None
    for k, route in enumerate(plan.order):
        last = k == len(plan.order) - 1
        deadline = None if last or plan.deadline is None \
            else time.perf_counter() + plan.deadline
        spectrum = None if route == "dense" else plan.spectra.get(route, family.problem.spectrum)
        search, seconds = _run_route(family, spectrum, rtol, max_intervals, progress, deadline)
        costs[route] = dataclasses.replace(costs[route], actual=seconds)
        if last:
            break
        if search.timed_out:
            notes += (f"; the {route} route stopped at its deadline of "
                      f"{plan.deadline:.3g} s, then the {plan.order[k + 1]} route")
        elif search.bounds()[0]:
            break
        else:
            notes += (f"; the {route} route ended with a bracket, then the "
                      f"{plan.order[k + 1]} route")
    return search, list(costs.values()), notes


def _method(search):
    """How the norm was obtained (``NetworkNorm.method``)."""
    src = search.src
    how_windows = "eigenvalues known" if src.route == "dense" else (
        "shift-invert Lanczos checked by inertia counts" if src.can_count
        else "Lanczos without counts (matvec only)")
    return (f"interval exclusion on [{search.lo:.12g}, {search.hi:.12g}] ({src.route} "
            f"spectrum route, windows: {how_windows})")


def _why_inexact(search, max_intervals, upper):
    """Why a bracket is wider than rtol, to append to ``NetworkNorm.method``."""
    rtol, out = search.rtol, ""
    if search.examined >= max_intervals and search.heap:
        out += f"; budget of {max_intervals} intervals spent before rtol={rtol:g}"
    else:
        out += (f"; relative width above rtol={rtol:g}: eigenvalues not proven "
                "complete or not located well enough")
    if not search.src.can_count and not np.isfinite(upper):
        out += ("; the enclosure holds λ's whose modes are not stable and no count "
                "can prove them free of eigenvalues (the matvec route bounds λ_min "
                "by ρ(|M|), which can lie below it on graphs far from bipartite)")
    if len(search.searched) >= MATVEC_WINDOWS_MAX:
        out += (f"; {MATVEC_WINDOWS_MAX} humps searched by Lanczos windows "
                "(the limit)")
    return out
