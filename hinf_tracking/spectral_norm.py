"""The exact network norm from part of the spectrum of D̆.

By Theorem 1 the network norm is ``max_i g(λ_i)`` with
``g(λ) = ‖Â - (1-λ)FC̃‖∞``, a function of one real variable.  Only the
eigenvalues near the places where g comes close to its maximum matter, so
:func:`network_norm` works on intervals of λ:

1. an enclosure ``[lo, hi]`` of the whole spectrum (all eigenvalues, or the
   rigorous enclosures of λ_min and λ_max of
   :class:`~hinf_tracking.spectrum.BreveSpectrum`), and g at λ_min and λ_max:
   the best value so far, ``best``, is always g at an actual eigenvalue;
2. branch and bound on ``[lo, hi]``: an interval ``[c - r, c + r]`` is
   **excluded** when the validated bound of
   :meth:`ModeFamily.variation_bound <hinf_tracking.family.ModeFamily.variation_bound>`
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
<hinf_tracking.family.ModeFamily.variation_gains>`, three norms) of the
nearest ancestor that has them while their distance δ keeps ``δ d <``
:data:`INHERIT_DD`; only g at its centre is new.
Otherwise (the matvec route of huge expander-like graphs) it is a certified
**bracket** ``[lower, upper]``: ``lower`` is g at an actual eigenvalue (a
Ritz value, less the validated variation over its residual bound), and
``upper`` is the supremum of g (the validated bound) over the windows that may
still hold eigenvalues.  Windows are refined until the relative width is at
most ``rtol`` (or the budget is spent); the width is always stated, and a
bracket is never reported as a single number.
"""

import bisect
import dataclasses
import heapq
import time

import numpy as np

from ._spectrum_sources import _source
from ._progress import progress_bar
from ._validation import (as_positive_float, as_positive_int, as_progress)
from .problem import as_problem, require_undirected
from .brackets import NormBracket
from .exceptions import InexactNormError, InputTypeError, ParameterError

__all__ = ["network_norm", "NetworkNorm", "spectrum_route",
           "KNOWN_BANDED_MAX", "KNOWN_DENSE_MAX"]

_LEAF = 16          # intervals with at most this many eigenvalues become windows
_SAFETY = 1e-9      # relative allowance in every comparison with `best`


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
        Mode norms computed (AB13DD calls for g and the variation bounds).
    seconds : float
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
                f"{self.seconds:.3g} s)")


def _variation_from(family, c, v, e):
    """Bound on ``|g(λ) - g(v)|`` over ``|λ - v| <= e`` from the variation gains
    ``(g, a, b, d)`` at c (:meth:`ModeFamily.variation_gains`), no new norm.

    With ``δ = v - c`` and ``|δ| d < 1``, the same Woodbury expansion as for
    the gains bounds the gains at v:
    ``a_v <= a / (1 - |δ| d)``, ``b_v <= b / (1 - |δ| d)``,
    ``d_v <= d / (1 - |δ| d)`` (e.g. ``C̃ H_v F = D_c + δ D_c (I - δ D_c)⁻¹ D_c``
    with ``D_c = C̃ H_c F``), and the bound ``e a_v b_v / (1 - e d_v)`` of
    :meth:`ModeFamily.variation_bound` is increasing in a_v, b_v, d_v.
    Inf when not proven.
    """
    g, a, b, d = family.variation_gains(c)
    allow = 1.0 + 1e-8                     # AB13DD's relative accuracy, as there
    a, b, d = a * allow, b * allow, d * allow
    delta = abs(v - c)
    if not (np.isfinite(g) and np.isfinite(a) and np.isfinite(b) and np.isfinite(d)) \
            or delta * d >= 1.0:
        return float("inf")
    f = 1.0 / (1.0 - delta * d)
    a_v, b_v, d_v = a * f, b * f, d * f
    if e * d_v * allow >= 1.0:
        return float("inf")
    return float(e * a_v * b_v * allow / (1.0 - e * d_v * allow))


#: without counts, an interval whose g(c) exceeds the lower end by Δ is
#: settled once its variation bound is a quarter of this share of Δ (splitting
#: it further cannot narrow the bracket below Δ unless eigenvalues are found)
BRACKET_SHARE = 0.1

#: without counts, at most this many humps of g are searched by Lanczos
#: windows after the interval search (each a filtered Lanczos run over D̆; they
#: can only raise the lower end); every window without counts asks for at most
#: MATVEC_WINDOW_COUNT eigenvalues (memory: that many vectors of length N)
MATVEC_WINDOWS_MAX = 16
MATVEC_WINDOW_COUNT = 64

#: without counts, an interval whose centre has an unstable mode is left in
#: the bracket (sup inf) once its ends' modes are unstable too, or once it is
#: this fraction of the enclosure (only the lower end can lose by this)
INF_SETTLE = 1e-4

#: a child interval keeps its parent's variation gains while their distance
#: ``δ`` satisfies ``δ d < INHERIT_DD`` (then the inherited bound is within
#: about ``3 δ d`` of what the child's own gains would give)
INHERIT_DD = 0.05


def _inherited_bound(family, source, c, r):
    """``(bound, source)``: the variation of g over ``|λ - c| <= r`` from the
    gains at `source` (:func:`_variation_from`, no new norm), and `source`;
    ``(inf, c)`` when there is no source or it is too far for the bound to be
    sharp (``δ d >= INHERIT_DD``), so that the caller computes c's own gains."""
    if not np.isfinite(source):
        return float("inf"), c
    d = family.variation_gains(source)[3]
    if not abs(c - source) * d < INHERIT_DD:
        return float("inf"), c
    return _variation_from(family, source, c, r), source


def _search_windows(intervals, lower):
    """The windows searched for eigenvalues on a route without counts, from
    the settled intervals ``(a, b, sup, g(c))`` whose sup exceeds the lower end.

    Each local maximum of g(c) along contiguous intervals is a hump of g;
    the stretch around it where the sup stays at least halfway from `lower`
    to the hump's g (and g keeps falling away from the top) becomes one
    window: an eigenvalue there raises the lower end the most.  At most
    :data:`MATVEC_WINDOWS_MAX` windows, highest hump first.
    """
    if not intervals:
        return []
    intervals = sorted(intervals)
    groups, cur = [], [intervals[0]]
    for iv in intervals[1:]:
        if iv[0] <= cur[-1][1]:
            cur.append(iv)
        else:
            groups.append(cur)
            cur = [iv]
    groups.append(cur)
    out = []
    for grp in groups:
        gs = np.array([x[3] for x in grp])
        sups = np.array([x[2] for x in grp])
        m = len(grp)
        for k in range(m):
            if (k > 0 and gs[k - 1] >= gs[k]) or (k + 1 < m and gs[k + 1] > gs[k]):
                continue                          # not a local maximum of g(c)
            level = lower + 0.5 * (gs[k] - lower) if np.isfinite(lower) else -np.inf
            i = j = k
            while i > 0 and sups[i - 1] >= level and gs[i - 1] <= gs[i]:
                i -= 1
            while j + 1 < m and sups[j + 1] >= level and gs[j + 1] <= gs[j]:
                j += 1
            out.append((gs[k], grp[i][0], grp[j][1]))
    out.sort(key=lambda t: -t[0])
    return [(a, b) for _, a, b in out[:MATVEC_WINDOWS_MAX]]


#: a value from eigenvalues known to within an error is called exact when the
#: validated variation of g over that error is at most this (relative)
EXACT_RTOL = 1e-9
#: graphs up to this many followers take every eigenvalue (dense LAPACK)
KNOWN_DENSE_MAX = 3000
#: sparse graphs up to this many followers whose D̆ is banded after reverse
#: Cuthill-McKee take every eigenvalue (LAPACK's banded solver is cheap there)
KNOWN_BANDED_MAX = 20000


def spectrum_route(problem):
    """The spectrum the network norm walks through: None (every eigenvalue,
    exact and fast) or the problem's :class:`~hinf_tracking.spectrum.BreveSpectrum`.

    Dense input, graphs whose components are all small, and banded graphs of
    moderate size take every eigenvalue; other large sparse graphs use the
    oracle (inertia counts where a factorisation is affordable, matrix-vector
    products otherwise).
    """
    problem = as_problem(problem)
    if not problem.is_sparse or problem.n_followers <= KNOWN_DENSE_MAX:
        return None
    spec = problem.spectrum
    if spec.route == "dense" or (spec.route == "banded"
                                 and problem.n_followers <= KNOWN_BANDED_MAX):
        return None
    return spec


def network_norm(family, spectrum="auto", *, rtol=1e-6, max_intervals=20000, progress=None):
    """The network norm ``max_i g(λ_i)`` by interval exclusion (module docstring).

    Parameters
    ----------
    family : ModeFamily
        The gain and problem (undirected follower graph).
    spectrum : "auto", BreveSpectrum or None, optional
        The spectrum oracle for a large sparse D̆.  None: use every eigenvalue
        of ``problem.eigenvalues`` (the dense route; exact, and the exclusion
        only saves norm evaluations).  "auto": :func:`spectrum_route`.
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

    Raises
    ------
    ParameterError
        `rtol` or `max_intervals` out of range.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.spectral_norm import network_norm
    >>> prob = ht.paper_example()
    >>> fam = ht.ModeFamily(prob, ht.PAPER_PRINTED["F"])
    >>> res = network_norm(fam)
    >>> res.kind, bool(abs(res.value - fam.network_norm()[0]) < 1e-12)
    ('exact', True)
    """
    from .family import ModeFamily
    from .spectrum import BreveSpectrum

    if not isinstance(family, ModeFamily):
        raise InputTypeError(f"family must be a hinf_tracking.ModeFamily, got {type(family).__name__}")
    if not (spectrum is None or isinstance(spectrum, (str, BreveSpectrum))):
        raise InputTypeError("spectrum must be 'auto', None or a BreveSpectrum, got "
                             f"{type(spectrum).__name__}")
    require_undirected(family.problem, "network_norm")
    rtol = as_positive_float(rtol, "rtol")
    max_intervals = as_positive_int(max_intervals, "max_intervals")
    progress = as_progress(progress)
    t0 = time.perf_counter()
    evals0 = family.evaluations
    if isinstance(spectrum, str):
        if spectrum != "auto":
            raise ParameterError(f"spectrum must be 'auto', None or a BreveSpectrum, got "
                                 f"{spectrum!r}")
        spectrum = spectrum_route(family.problem)
    src = _source(family.problem, spectrum)
    lo, hi, lam_lo, lam_hi, err_lo, err_hi = src.enclosure()
    used = {}                      # eigenvalue -> (g, fpeak)

    pending = []                   # (value, error, g, centre): upper bounds to settle
    unproven_inf = []              # inexact points whose mode is unstable (not proven)

    gain_points = []               # sorted points whose variation gains are known

    def var_at(v, e, c):
        """Validated bound on |g(λ) - g(v)| over |λ - v| <= e: from the gains
        already computed at a nearby point (the window's centre c, or the
        nearest point with known gains) when that is finite (no new norm),
        else from the gains at v (three norms)."""
        near = [] if c is None else [c]
        k = bisect.bisect_left(gain_points, v)
        near += gain_points[max(0, k - 1):k + 1]
        best_bound = np.inf
        for p in near:
            best_bound = min(best_bound, _variation_from(family, p, v, e))
        if np.isfinite(best_bound):
            return best_bound
        bisect.insort(gain_points, float(v))
        return family.variation_bound(v, e)

    def at_eigs(values, errors, track_high=True, centre=None):
        """g at computed eigenvalues: (point value, validated lower bound, λ, fpeak)
        of the best one; `errors` bound the distance to the true eigenvalues;
        `centre` is the centre of the window they were found in (whose
        variation gains are known)."""
        values = np.asarray(values, float)
        errors = np.asarray(errors, float)
        if values.size == 0:
            return -np.inf, -np.inf, np.nan, np.nan
        norms, fpeaks = family.curve(values)
        for v, n_, f_ in zip(values, norms, fpeaks):
            used[float(v)] = (float(n_), float(f_))
        norms = norms.copy()
        for j in np.flatnonzero(~np.isfinite(norms)):
            # an unstable mode at a point known only to within its error
            # counts only when the modes are proven unstable on all of it;
            # otherwise it leaves inf in the bracket (never `best`)
            if errors[j] > 0 and not family.unstable_throughout(values[j], errors[j]):
                norms[j] = -np.inf
                unproven_inf.append(float(values[j]))
        if not np.any(np.isfinite(norms) | (norms == np.inf)):
            return -np.inf, -np.inf, np.nan, np.nan
        k = int(np.argmax(norms))
        low = -np.inf
        for j in np.argsort(-norms, kind="stable"):
            # the best validated lower bound of the batch (lower bounds never
            # exceed their point values, so the loop stops early)
            if not norms[j] > max(low, best_low):
                break
            if errors[j] > 0 and np.isfinite(norms[j]):
                # not exactly an eigenvalue: the validated variation over its error
                low = max(low, float(norms[j] - var_at(values[j], errors[j], centre)))
            else:
                low = max(low, float(norms[j]))
        if track_high:
            for v, e, n_ in zip(values, errors, norms):
                if e > 0 and np.isfinite(n_):
                    pending.append((float(v), float(e), float(n_), centre))
        return float(norms[k]), low, float(values[k]), float(fpeaks[k])

    def settle_highs():
        """g + validated variation at the inexact eigenvalues; the gains at
        the eigenvalue itself are computed only when the cheaper bound from
        its window's centre does not keep it within EXACT_RTOL of `best`."""
        out = []
        for v, e, n_, c in pending:
            high = n_ + var_at(v, e, c)
            if high > best * (1 + EXACT_RTOL) and c is not None:
                high = min(high, n_ + family.variation_bound(v, e))
            out.append(high)
        return out

    best_low = -np.inf
    # with counts, the ends' own windows (which always remain) give their
    # eigenvalues' final error bounds; without, the enclosures' errors stand
    best, best_low, best_lam, best_f = at_eigs(np.array([lam_lo, lam_hi]),
                                               np.array([err_lo, err_hi]),
                                               track_high=not src.can_count)

    def improve(vals, errs, centre):
        nonlocal best, best_low, best_lam, best_f
        point, low, lam, fp = at_eigs(vals, errs, centre=centre)
        best_low = max(best_low, low)
        if point > best:
            best, best_lam, best_f = point, lam, fp

    excluded, windows, settled, within, to_search = [], [], [], [], []
    proven_complete = True
    # (−(sup bound of g), a, b, the point whose variation gains bound it):
    # most promising first
    heap = [(-np.inf, lo, hi, np.nan)]
    examined = 0
    # None: a bar on the matvec route only (the factor route is quick), on a terminal
    bar = progress_bar(False if progress is None and src.route != "matvec" else progress,
                       desc="network norm: intervals", unit="interval")
    cost = {"count": [0.0, 1], "sup": [0.0, 1]}    # [seconds, calls] of each test

    def timed_count(a, b):
        t_c = time.perf_counter()
        out = src.count(a, b)
        cost["count"][0] += time.perf_counter() - t_c
        cost["count"][1] += 1
        return out

    while heap and best < np.inf:                  # best = inf: an unstable mode
        if examined >= max_intervals:
            break
        _, a, b, parent = heapq.heappop(heap)
        examined += 1
        bar.update()
        # the cheaper of the two exclusion tests first: a count (one
        # factorisation per new end point) or the sup bound (four norms);
        # their costs are measured as the search goes
        count_first = cost["count"][0] * cost["sup"][1] <= cost["sup"][0] * cost["count"][1]
        counted = False
        if count_first:
            count, counted = timed_count(a, b), True
            if count == 0:
                excluded.append((a, b))
                continue
        c, r = 0.5 * (a + b), 0.5 * (b - a)
        t_sup = time.perf_counter()
        g_c = family.g(c)
        # the variation from the gains of the point that bounded the parent
        # (one norm, g(c)); the interval's own gains (three more) only when
        # the parent's are too far from c to give a sharp bound (INHERIT_DD)
        var, source = _inherited_bound(family, parent, c, r)
        if not np.isfinite(var):
            var, source = family.variation_bound(c, r), c
            bisect.insort(gain_points, c)
        cost["sup"][0] += time.perf_counter() - t_sup
        cost["sup"][1] += 1
        sup = g_c + var                            # validated sup of g on [a, b]
        if np.isfinite(sup) and sup * (1 + _SAFETY) < best_low:
            excluded.append((a, b))
            continue
        if not src.can_count and np.isfinite(sup) \
                and sup <= best_low * (1 + EXACT_RTOL):
            # no counts (matvec): g stays within EXACT_RTOL of a value proven
            # at an eigenvalue, so whatever eigenvalues lie here cannot move
            # the norm by more than that (the same rule as for eigenvalues
            # known to within an error)
            within.append((a, b, sup))
            continue
        if not counted:
            count = timed_count(a, b)
            if count == 0:
                excluded.append((a, b))
                continue
        if count is None and not np.isfinite(g_c) and (
                b - a <= INF_SETTLE * (hi - lo)
                or not (np.isfinite(family.g(a)) or np.isfinite(family.g(b)))):
            # no counts, and the mode at c is not stable: nothing can prove this
            # interval free of eigenvalues, so it keeps the upper end at inf;
            # it is split only while one of its ends has a stable mode, so
            # that its stable parts are searched
            proven_complete = False
            settled.append((a, b, np.inf))
            continue
        if (count is not None and count <= _LEAF) or b - a <= 1e-14 * max(1.0, abs(c)):
            vals, errs, complete = src.window(
                a, b, max_count=None if src.can_count else MATVEC_WINDOW_COUNT)
            windows.append((a, b, int(vals.size), bool(complete)))
            improve(vals, errs, c)
            if not complete:
                proven_complete = False
                settled.append((a, b, sup))
            continue
        if count is None and np.isfinite(var) and var <= 0.25 * max(
                rtol * g_c, BRACKET_SHARE * (g_c - best_low)) and (
                g_c > best_low * (1 + EXACT_RTOL) or var <= 0.25 * EXACT_RTOL * g_c):
            # no counts (matvec) and splitting cannot sharpen the bracket
            # further (its width is at least g(c) - lower, which only an
            # eigenvalue found here can shrink): keep it in the bracket, after
            # looking for eigenvalues where g exceeds what is known
            proven_complete = False
            settled.append((a, b, sup))
            if sup > best_low * (1 + rtol):
                to_search.append((a, b, sup, g_c))
            continue
        key = -sup if np.isfinite(sup) else -np.inf
        heapq.heappush(heap, (key, a, c, source))
        heapq.heappush(heap, (key, c, b, source))
    bar.close()
    searched = _search_windows(to_search, best_low)
    for a, b in searched:
        # no counts: Lanczos looks for eigenvalues where g exceeds what is
        # known (it can only raise the lower end; the settled sups stand)
        vals, errs, _ = src.window(a, b, max_count=MATVEC_WINDOW_COUNT)
        windows.append((a, b, int(vals.size), False))
        improve(vals, errs, None)
    # what remains unproven: intervals left on the heap, settled intervals and
    # the eigenvalues known only to within an error
    # eigenvalues found only to within an error make the value a bracket unless
    # that error moves g by at most EXACT_RTOL (validated variation bound)
    highs = settle_highs() + [np.inf] * len(unproven_inf)
    resolved = not highs or max(highs) <= best * (1 + EXACT_RTOL)
    exact = best == np.inf or (proven_complete and not heap and resolved)
    if exact:
        lower = upper = best
    else:
        leftover = [family.g(0.5 * (a + b)) + family.variation_bound(0.5 * (a + b),
                                                                      0.5 * (b - a))
                    for _, a, b, _ in heap]
        lower = best_low
        upper = max([best] + highs + [s_ for _, _, s_ in settled + within] + leftover)
    how_windows = "eigenvalues known" if src.route == "dense" else (
        "shift-invert Lanczos checked by inertia counts" if src.can_count
        else "Lanczos without counts (matvec only)")
    method = (f"interval exclusion on [{lo:.12g}, {hi:.12g}] ({src.route} spectrum route, "
              f"windows: {how_windows})")
    result = NetworkNorm(
        kind="exact" if exact else "bracket", lower=lower, upper=upper,
        fpeak=best_f, lam=best_lam, method=method, excluded=tuple(excluded),
        windows=tuple(windows), eigenvalues_used=np.array(sorted(used)),
        norm_evaluations=family.evaluations - evals0, seconds=time.perf_counter() - t0)
    if not exact and result.relative_width > rtol:
        if examined >= max_intervals and heap:
            method += f"; budget of {max_intervals} intervals spent before rtol={rtol:g}"
        else:
            method += (f"; relative width above rtol={rtol:g}: eigenvalues not proven "
                       "complete or not located well enough")
        if not np.isfinite(upper) and not src.can_count:
            method += ("; the enclosure holds λ's whose modes are not stable and no count "
                       "can prove them free of eigenvalues (the matvec route's bound for "
                       "λ_min is loose unless the follower graph is bipartite)")
        if len(searched) >= MATVEC_WINDOWS_MAX:
            method += (f"; {MATVEC_WINDOWS_MAX} humps searched by Lanczos windows "
                       "(the limit)")
        result = dataclasses.replace(result, method=method)
    return result
