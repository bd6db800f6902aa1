"""Argument checks, seeds and the search box of the gain branch and bound (private;
used by :mod:`.optimum` and :mod:`.network_bound`)."""

import time

import numpy as np

from .._validation import as_fraction, as_positive_float, as_positive_int
from ..core.problem import as_gain, as_problem, require_undirected
from ..exceptions import DimensionError, InputTypeError, ParameterError
from ._bnb_bounds import ModeData
from ._bnb_polynomial import stabilising_box
from ._bnb_search import Search

__all__ = []  # private module

#: default limit on the entries of F (the number of boxes grows exponentially with it)
MAX_ENTRIES = 6


def check_arguments(problem, what, rtol, time_limit, max_entries):
    """The checks shared by both entry points; returns the problem and the floats."""
    problem = require_undirected(as_problem(problem), what)
    rtol = as_fraction(rtol, "rtol", low_open=True)
    if rtol >= 1.0:
        raise ParameterError(f"rtol must be in (0, 1), got {rtol}")
    time_limit = as_positive_float(time_limit, "time_limit")
    max_entries = as_positive_int(max_entries, "max_entries")
    lo, hi = problem.lambda_extremes
    if not (-1.0 < lo and hi < 1.0):
        raise ParameterError(
            f"{what} needs every eigenvalue of D̆ in (-1, 1) (Assumption 2 with a "
            f"pinned follower in every component); got [{lo:.6g}, {hi:.6g}]")
    return problem, rtol, time_limit, max_entries


def too_many_entries(problem, max_entries):
    """The refusal message when F has more than `max_entries` entries, or None."""
    count = problem.order * problem.m_y
    if count <= max_entries:
        return None
    return (f"F has {count} entries (order {problem.order} x m_y {problem.m_y}) but the "
            f"branch and bound is limited to max_entries = {max_entries}: it bisects boxes "
            f"in {count} dimensions, and the number of boxes needed for a given bracket "
            "grows exponentially with the dimension")


def as_seeds(F0, problem):
    """F0 (one gain or a list of gains) as a list of (order, m_y) arrays."""
    if F0 is None:
        return []
    arr = np.asarray(F0, dtype=object) if isinstance(F0, (list, tuple)) else None
    if arr is not None and arr.ndim >= 1 and len(F0) and np.ndim(F0[0]) == 2:
        return [as_gain(F, problem, "F0[%d]" % k) for k, F in enumerate(F0)]
    return [as_gain(F0, problem, "F0")]


def filter_seeds(problem):
    """Cheap seeds: the single-mode H∞ filter gain L, as ``F = L / s`` at s_min, s_max, s_mid."""
    from .bounds import single_mode_lower_bound

    try:
        L = single_mode_lower_bound(problem).L
    except Exception:   # noqa: BLE001 - a seed is optional; the bound is not
        return []
    lo, hi = problem.lambda_extremes
    s_min, s_max = 1.0 - hi, 1.0 - lo
    return [np.array(L) / s for s in (s_min, s_max, 0.5 * (s_min + s_max))]


def as_box(box, problem):
    """A user box ``(lo, hi)`` as two float arrays of F's shape, lo <= hi."""
    if not isinstance(box, (tuple, list)) or len(box) != 2:
        raise InputTypeError(f"box must be a pair (lo, hi) of arrays shaped like F, got "
                             f"{type(box).__name__}")
    lo, hi = as_gain(box[0], problem, "box[0]"), as_gain(box[1], problem, "box[1]")
    if np.any(lo > hi):
        raise DimensionError("box must have lo <= hi in every entry")
    return lo, hi


def default_box(data, seeds):
    """``(lo, hi, kind)``: the stabilising box (m_y = 1), else a box around the best seed."""
    found = stabilising_box(data)
    if found is not None:
        return found[0], found[1], "stabilising"
    if not seeds:
        raise ParameterError("with m_y > 1 and no seed gain, pass box=(lo, hi) or F0")
    centre = seeds[0]
    half = np.maximum(1.0, 2.0 * np.abs(centre))
    return centre - half, centre + half, "around the seed"


def run_search(problem, lams, box, seeds, rtol, time_limit, max_boxes):
    """Run the branch and bound over modes `lams`; returns (search, status, box, kind, elapsed)."""
    t0 = time.perf_counter()
    data = ModeData(problem, lams)
    if box is None:
        lo, hi, kind = default_box(data, seeds)
    else:
        (lo, hi), kind = as_box(box, problem), "given"
    search = Search(problem, data, lo, hi, rtol, t0 + time_limit, max_boxes)
    for F in seeds:
        search.offer(F)
    status = search.run()
    return search, status, (lo, hi), kind, time.perf_counter() - t0


def readonly(arr):
    """A read-only float copy (None stays None)."""
    if arr is None:
        return None
    arr = np.array(arr, dtype=float)
    arr.setflags(write=False)
    return arr
