"""The interval search behind :func:`~hinf_tracking.spectral.spectral_norm.network_norm`.

One :class:`IntervalSearch` per call: it holds the state of the branch and
bound over λ that the module docstring of
:mod:`hinf_tracking.spectral.spectral_norm` describes (the best value proven
at an eigenvalue, the heap of open intervals, the excluded and settled ones,
the windows) and each step is a method.  Private: its only user is
``network_norm``.
"""

import bisect
import contextlib
import heapq
import time

import numpy as np

from ..exceptions import ParameterError
from ._humps import MATVEC_WINDOW_COUNT, MATVEC_WINDOWS_MAX, search_windows

__all__ = ["IntervalSearch", "EXACT_RTOL", "BRACKET_SHARE", "MATVEC_WINDOWS_MAX",
           "MATVEC_WINDOW_COUNT", "INF_SETTLE", "INHERIT_DD", "COUNT_SKIP", "SPLIT_MIN_SHARE",
           "SEED_POINTS", "SEED_EIGS", "SEED_TRIES"]

_LEAF = 16          # intervals with at most this many eigenvalues become windows
#: an interval expected (from the counts known so far) to hold more than this many
#: eigenvalues is split without a count of its own
COUNT_SKIP = 2 * _LEAF
#: and one narrower than this share of the enclosure is counted, not split
SPLIT_MIN_SHARE = 1e-7
_SAFETY = 1e-9      # relative allowance in every comparison with `best`
#: a value from eigenvalues known to within an error is exact when g's validated
#: variation over that error is at most this (relative)
EXACT_RTOL = 1e-9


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

#: without counts, an interval whose centre has an unstable mode is left in
#: the bracket (sup inf) once its ends' modes are unstable too, or once it is
#: this fraction of the enclosure (only the lower end can lose by this)
INF_SETTLE = 1e-4

#: the first window (:meth:`IntervalSearch.seed_top`): g on SEED_POINTS points of
#: the enclosure, about SEED_EIGS eigenvalues around its top, the width set in
#: at most SEED_TRIES counts
SEED_POINTS = 65
SEED_EIGS = 12
SEED_TRIES = 6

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


class IntervalSearch:
    """The branch and bound over λ of one network-norm call.

    Parameters
    ----------
    family : ModeFamily
    src : spectrum source
        ``enclosure()``, ``count(a, b)``, ``window(a, b, max_count)``,
        ``can_count`` and ``route`` (``_spectrum_sources``).
    rtol : float
        Largest relative width of a bracket (no counts only).

    After :meth:`run`, ``best`` (g at an eigenvalue, with ``best_lam`` and
    ``best_f``) and ``best_low`` (its validated lower bound) are what is
    proven from below; ``heap``, ``settled``, ``revisit``, ``within`` and the
    inexact eigenvalues are what is left above it (:meth:`bounds`).
    """

    #: look again at the intervals settled below a lower end that the windows
    #: raised (:meth:`run`); False only to measure what that changes
    revisit_settled = True

    def __init__(self, family, src, rtol):
        self.family, self.src, self.rtol = family, src, rtol
        self.lo, self.hi, lam_lo, lam_hi, err_lo, err_hi = src.enclosure()
        self.used = {}                 # eigenvalue -> (g, fpeak)
        self.pending = []              # (value, error, g, centre): upper bounds to settle
        self.unproven_inf = []         # inexact points whose mode is unstable (not proven)
        self.gain_points = []          # sorted points whose variation gains are known
        self.excluded, self.windows, self.settled, self.within = [], [], [], []
        self.to_search, self.searched = [], []
        self.revisit = []              # (a, b, sup, source, lower end then): see run
        self.proven_complete = True
        self.timed_out = False
        self.examined = 0
        self.cost = {"count": [0.0, 1], "sup": [0.0, 1]}   # [seconds, calls] of each test
        self.best_low = -np.inf
        # with counts, the ends' own windows (which always remain) give their
        # eigenvalues' final error bounds; without, the enclosures' errors stand
        self.best, self.best_low, self.best_lam, self.best_f = self.at_eigs(
            np.array([lam_lo, lam_hi]), np.array([err_lo, err_hi]),
            track_high=not src.can_count)
        # (−(sup bound of g), a, b, the point whose variation gains bound it):
        # most promising first
        self.heap = [(-np.inf, self.lo, self.hi, np.nan)]

    # -- g at eigenvalues ----------------------------------------------------------------
    def var_at(self, v, e, c):
        """Validated bound on |g(λ) - g(v)| over |λ - v| <= e: from the gains
        already computed at a nearby point (the window's centre c, or the
        nearest point with known gains) when that is finite (no new norm),
        else from the gains at v (three norms)."""
        near = [] if c is None else [c]
        k = bisect.bisect_left(self.gain_points, v)
        near += self.gain_points[max(0, k - 1):k + 1]
        best_bound = np.inf
        for p in near:
            best_bound = min(best_bound, _variation_from(self.family, p, v, e))
        if np.isfinite(best_bound):
            return best_bound
        bisect.insort(self.gain_points, float(v))
        return self.family.variation_bound(v, e)

    def _evaluate(self, values, errors):
        """g at `values` (recorded in ``used``); an unstable mode at a point known
        only to within its error counts only when the modes are proven unstable
        on all of it, otherwise it leaves inf in the bracket (never `best`)."""
        norms, fpeaks = self.family.curve(values)
        for v, n_, f_ in zip(values, norms, fpeaks):
            self.used[float(v)] = (float(n_), float(f_))
        norms = norms.copy()
        for j in np.flatnonzero(~np.isfinite(norms)):
            if errors[j] > 0 and not self.family.unstable_throughout(values[j], errors[j]):
                norms[j] = -np.inf
                self.unproven_inf.append(float(values[j]))
        return norms, fpeaks

    def at_eigs(self, values, errors, track_high=True, centre=None):
        """g at computed eigenvalues: (point value, validated lower bound, λ, fpeak)
        of the best one; `errors` bound the distance to the true eigenvalues;
        `centre` is the centre of the window they were found in (whose
        variation gains are known)."""
        values = np.asarray(values, float)
        errors = np.asarray(errors, float)
        if values.size == 0:
            return -np.inf, -np.inf, np.nan, np.nan
        norms, fpeaks = self._evaluate(values, errors)
        if not np.any(np.isfinite(norms) | (norms == np.inf)):
            return -np.inf, -np.inf, np.nan, np.nan
        k = int(np.argmax(norms))
        low = -np.inf
        for j in np.argsort(-norms, kind="stable"):
            # the best validated lower bound of the batch (lower bounds never
            # exceed their point values, so the loop stops early)
            if not norms[j] > max(low, self.best_low):
                break
            if errors[j] > 0 and np.isfinite(norms[j]):
                # not exactly an eigenvalue: the validated variation over its error,
                # or the second-order bound at its peak frequency (sharper at a top)
                low = max(low, float(norms[j] - self.var_at(values[j], errors[j], centre)),
                          self.family.local_lower_bound(values[j], errors[j], fpeaks[j]))
            else:
                low = max(low, float(norms[j]))
        if track_high:
            for v, e, n_ in zip(values, errors, norms):
                if e > 0 and np.isfinite(n_):
                    self.pending.append((float(v), float(e), float(n_), centre))
        return float(norms[k]), low, float(values[k]), float(fpeaks[k])

    def improve(self, vals, errs, centre, track_high=True):
        """Take the eigenvalues of a window into ``best`` and ``best_low``
        (and, with `track_high`, their upper bounds into ``pending``)."""
        point, low, lam, fp = self.at_eigs(vals, errs, track_high=track_high, centre=centre)
        self.best_low = max(self.best_low, low)
        if point > self.best:
            self.best, self.best_lam, self.best_f = point, lam, fp

    def settle_highs(self):
        """g + validated variation at the inexact eigenvalues; the gains at
        the eigenvalue itself are computed only when the cheaper bound from
        its window's centre does not keep it within EXACT_RTOL of `best`."""
        out = []
        for v, e, n_, c in self.pending:
            high = n_ + self.var_at(v, e, c)
            if high > self.best * (1 + EXACT_RTOL) and c is not None:
                high = min(high, n_ + self.family.variation_bound(v, e))
            if high > self.best * (1 + EXACT_RTOL):        # second order (a few norms)
                high = min(high, self.family.sup_bound(v, e, target=self.best))
            out.append(high)
        return out

    # -- one interval ----------------------------------------------------------------------
    @contextlib.contextmanager
    def _timed(self, kind, calls=1):
        """Add the seconds of the block (and `calls` calls) to ``cost[kind]``."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.cost[kind][0] += time.perf_counter() - t0
            self.cost[kind][1] += calls

    def _per_call(self, kind):
        """Mean seconds of one test of `kind` (``"count"`` or ``"sup"``) so far."""
        seconds, calls = self.cost[kind]
        return seconds / calls

    def _count(self, a, b):
        with self._timed("count"):
            return self.src.count(a, b)

    def _sup(self, a, b, parent):
        """``(g(c), variation, source)`` over [a, b]: the variation from the gains
        of the point that bounded the parent (one norm, g(c)); the interval's own
        gains (three more) only when the parent's are too far from c to give a
        sharp bound (INHERIT_DD)."""
        with self._timed("sup"):
            c, r = 0.5 * (a + b), 0.5 * (b - a)
            g_c = self.family.g(c)
            var, source = _inherited_bound(self.family, parent, c, r)
            if not np.isfinite(var):
                var, source = self.family.variation_bound(c, r), c
                bisect.insort(self.gain_points, c)
        return g_c, var, source

    def _tight_sup(self, a, b):
        """``ModeFamily.sup_bound`` over [a, b], timed with the sup tests."""
        with self._timed("sup", calls=0):
            return self.family.sup_bound(0.5 * (a + b), 0.5 * (b - a),
                                         target=self.best_low / (1 + _SAFETY))

    def examine(self, a, b, parent):
        """Exclude, settle, open a window on, or split the interval [a, b]."""
        # the cheaper of the two exclusion tests first: a count (one
        # factorisation per new end point) or the sup bound (one to eight norms);
        # their costs are measured as the search goes
        count = None
        counted = self._per_call("count") <= self._per_call("sup")
        if counted:
            count = self._count(a, b)
            if count == 0:
                self.excluded.append((a, b))
                return
        g_c, var, source = self._sup(a, b, parent)
        sup = g_c + var                            # validated sup of g on [a, b]
        tight = not sup * (1 + _SAFETY) < self.best_low \
            and g_c < self.best_low * (1 + EXACT_RTOL)
        if tight:
            # the first-order bound does not exclude the interval, though g(c) is below
            # what is proven: the second-order one may (10-10⁴ times sharper near a resonance)
            sup = min(sup, self._tight_sup(a, b))
            var = sup - g_c
        if np.isfinite(sup) and sup * (1 + _SAFETY) < self.best_low:
            self.excluded.append((a, b))
            return
        if not self.src.can_count and np.isfinite(sup) \
                and sup <= self.best_low * (1 + EXACT_RTOL):
            # no counts (matvec): g stays within EXACT_RTOL of a value proven
            # at an eigenvalue, so whatever eigenvalues lie here cannot move
            # the norm by more than that (the same rule as for eigenvalues
            # known to within an error)
            self.within.append((a, b, sup))
            return
        if not counted and self.src.can_count and b - a > 1e-14 * max(1.0, abs(a)) \
                and self._split_first(a, b, g_c, var):
            self._split(a, b, sup, source)
            return
        if not counted:
            count = self._count(a, b)
            if count == 0:
                self.excluded.append((a, b))
                return
        if count is None and not tight and g_c >= self.best_low and np.isfinite(var) \
                and var > 0.25 * max(self.rtol * g_c, BRACKET_SHARE * (g_c - self.best_low)):
            # no counts, above the lower end: the second-order bound, before any split
            sup = min(sup, self._tight_sup(a, b))
            var = sup - g_c
        if not self._settle(a, b, count, g_c, var, sup, source):
            self._split(a, b, sup, source)

    def _split_first(self, a, b, g_c, var):
        """Whether to split [a, b] without counting it (with counts).

        When a count would only say "split" (the counts known so far say it
        holds more than :data:`COUNT_SKIP` eigenvalues), or when g(c) is
        below the lower end and splitting is expected to exclude it for less
        than a count costs: the variation bound shrinks about linearly with
        the radius, so about ``var / (lower - g(c))`` children, each one sup
        test, do it (costs as measured so far).
        """
        if not self.src.estimate(a, b) <= COUNT_SKIP:
            return True
        if b - a <= SPLIT_MIN_SHARE * (self.hi - self.lo):
            return False           # the bound has a floor (AB13DD's accuracy): count
        # the exclusion test is sup (1 + _SAFETY) < lower: within that margin
        # of the lower end no split can exclude anything, only a count
        gap = self.best_low / (1 + _SAFETY) - g_c
        if not (gap > 0 and np.isfinite(var)):
            return False
        return 2.0 * max(var / gap, 1.0) * self._per_call("sup") < self._per_call("count")

    def _split(self, a, b, sup, source):
        """Both halves of [a, b] onto the heap, keyed by the parent's sup."""
        c = 0.5 * (a + b)
        key = -sup if np.isfinite(sup) else -np.inf
        heapq.heappush(self.heap, (key, a, c, source))
        heapq.heappush(self.heap, (key, c, b, source))

    def _settle(self, a, b, count, g_c, var, sup, source):
        """Whether [a, b] is done without a split: an interval that no count can
        empty, a window, or (no counts) one that splitting cannot sharpen
        (kept in ``revisit`` with the point whose gains bound it)."""
        c = 0.5 * (a + b)
        family, best_low = self.family, self.best_low
        if count is None and not np.isfinite(g_c) and (
                b - a <= INF_SETTLE * (self.hi - self.lo)
                or not (np.isfinite(family.g(a)) or np.isfinite(family.g(b)))):
            # no counts, and the mode at c is not stable: nothing can prove this
            # interval free of eigenvalues, so it keeps the upper end at inf;
            # it is split only while one of its ends has a stable mode, so
            # that its stable parts are searched
            self.proven_complete = False
            self.settled.append((a, b, np.inf))
            return True
        if (count is not None and count <= _LEAF) or b - a <= 1e-14 * max(1.0, abs(c)):
            vals, errs, complete = self.src.window(
                a, b, max_count=None if self.src.can_count else MATVEC_WINDOW_COUNT)
            self.windows.append((a, b, int(vals.size), bool(complete)))
            self.improve(vals, errs, c)
            if not complete:
                self.proven_complete = False
                self.settled.append((a, b, sup))
            return True
        if count is None and np.isfinite(var) and var <= 0.25 * max(
                self.rtol * g_c, BRACKET_SHARE * (g_c - best_low)) and (
                g_c > best_low * (1 + EXACT_RTOL) or var <= 0.25 * EXACT_RTOL * g_c):
            # no counts (matvec) and splitting cannot sharpen the bracket
            # further (its width is at least g(c) - lower, which only an
            # eigenvalue found here can shrink): keep it in the bracket, after
            # looking for eigenvalues where g exceeds what is known
            self.revisit.append((a, b, sup, source, best_low))
            if sup > best_low * (1 + self.rtol):
                self.to_search.append((a, b, sup, g_c))
            return True
        return False

    # -- the whole search ---------------------------------------------------------------
    def seed_top(self):
        """Raise the lower end first with the eigenvalues nearest the top of g.

        g on :data:`SEED_POINTS` points of the enclosure; when it peaks inside,
        one window around the top point (about :data:`SEED_EIGS` eigenvalues:
        with counts, a width whose count is within 4x of that, else no seed;
        without, the width of that many eigenvalues spread evenly).
        Best-first by sup, the search would otherwise count and split the
        whole hump before its first window;
        with the lower end near the top, the second-order bound excludes most
        of the hump without counts.  Only the lower end can change.
        """
        grid = np.linspace(self.lo, self.hi, SEED_POINTS)
        g = self.family.curve(grid)[0]
        g = np.where(np.isfinite(g), g, -np.inf)
        k = int(np.argmax(g))
        if k in (0, grid.size - 1) or not g[k] > self.best:
            return
        c = grid[k]
        # the enclosure holds all N eigenvalues: start from their mean spacing,
        # then scale the width by the ratio of wanted to counted eigenvalues;
        # the window opens only at a width whose count was in range
        half = 0.5 * SEED_EIGS * (self.hi - self.lo) / max(self.family.problem.n_followers, 1)
        if self.src.can_count:
            for _ in range(SEED_TRIES):
                n = self._count(c - half, c + half)
                if SEED_EIGS // 4 <= n <= 4 * SEED_EIGS:
                    break
                half *= float(np.clip(SEED_EIGS / max(n, 1), 0.125, 8.0))
            else:
                return
        max_count = None if self.src.can_count else MATVEC_WINDOW_COUNT
        try:
            vals, errs, complete = self.src.window(c - half, c + half, max_count=max_count)
        except ParameterError:             # too many eigenvalues for one window: no seed
            return
        self.windows.append((c - half, c + half, int(vals.size), bool(complete)))
        # the partition's own windows hold these eigenvalues too: only the
        # lower end is taken from here (nothing is left to settle)
        self.improve(vals, errs, None, track_high=False)

    def run(self, max_intervals, bar, deadline=None):
        """Examine intervals, most promising first, until none is open, the
        budget is spent or ``time.perf_counter()`` passes `deadline` (then
        ``timed_out`` is True); then search the humps of g by Lanczos windows
        (no counts: they can only raise the lower end).

        When the lower end has risen past the one an interval in ``revisit``
        was settled under (settled because splitting could not sharpen the
        bracket *relative to the lower end then*; each entry ``(a, b, sup,
        source, lower end then)``), it is examined again: some are now
        excluded or within EXACT_RTOL of it, others must be split, and their
        humps searched, until no entry is stale or
        :data:`MATVEC_WINDOWS_MAX` windows have been searched.
        """
        self.timed_out = False
        self.seed_top()
        while True:
            self._examine_open(max_intervals, bar, deadline)
            if self.timed_out:
                break
            fresh = [w for w in search_windows(self.to_search, self.best_low)
                     if w not in self.searched][:MATVEC_WINDOWS_MAX - len(self.searched)]
            self.to_search = []
            for a, b in fresh:
                self.searched.append((a, b))
                vals, errs, _ = self.src.window(a, b, max_count=MATVEC_WINDOW_COUNT)
                self.windows.append((a, b, int(vals.size), False))
                self.improve(vals, errs, None)
            stale = [iv for iv in self.revisit if iv[4] < self.best_low]
            if not (self.revisit_settled and stale) or self.examined >= max_intervals:
                break
            for a, b, sup, source, _ in stale:
                heapq.heappush(self.heap, (-sup, a, b, source))
            self.revisit = [iv for iv in self.revisit if not iv[4] < self.best_low]
        bar.close()

    def _examine_open(self, max_intervals, bar, deadline):
        """The branch and bound over the heap (see :meth:`run`)."""
        while self.heap and self.best < np.inf:       # best = inf: an unstable mode
            if self.examined >= max_intervals:
                break
            if deadline is not None and time.perf_counter() > deadline:
                self.timed_out = True
                break
            _, a, b, parent = heapq.heappop(self.heap)
            self.examined += 1
            bar.update()
            self.examine(a, b, parent)

    def bounds(self):
        """``(exact, lower, upper)`` from what is proven.

        What remains unproven: intervals left on the heap (each bounded by
        its parent's validated sup, which holds on the child), settled
        intervals and the eigenvalues known only to within an error (with
        counts); the latter make the value a bracket unless that error moves
        g by at most EXACT_RTOL (validated variation bound).
        """
        best = self.best
        # without counts every window stays in the partition, settled under its sup
        highs = (self.settle_highs() if self.src.can_count else []) + [np.inf] * len(
            self.unproven_inf)
        resolved = not highs or max(highs) <= best * (1 + EXACT_RTOL)
        exact = best == np.inf or (self.proven_complete and not self.heap and not self.revisit
                                   and resolved)
        if exact:
            return True, best, best
        # an interval left open holds its parent's validated sup (its heap
        # key; inf for the unexamined enclosure): no gains are recomputed
        # when the budget or the deadline is spent
        leftover = [-key for key, _, _, _ in self.heap]
        upper = max([best] + highs + [s_ for _, _, s_ in self.settled + self.within]
                    + [iv[2] for iv in self.revisit] + leftover)
        return False, self.best_low, upper
