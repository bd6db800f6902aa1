"""The best-first branch and bound over the entries of F (private; used by
:mod:`.optimum` and :mod:`.network_bound`, whose docstrings state the argument).

A box is a centre ``F_c`` and half-widths δ (arrays of F's shape).  Its lower
bound is the largest of its parent's and of the validated frequency bounds of
:mod:`._bnb_bounds` (inf when an instability proof of :mod:`._bnb_bounds` or
:mod:`._bnb_polynomial` holds); boxes are taken
lowest bound first and bisected along the entry that costs the bound most.  A
box whose bound reaches ``upper (1 - rtol)`` is discarded, its bound kept: at
the end ``lower`` is the smallest bound of every leaf, so no gain of the search
box has a value below it.
"""

import heapq
import time

import numpy as np

from ..analysis.family import ModeFamily
from ._bnb_bounds import BASE_THETAS, circle_unstable, frequency_bounds, pole_thetas
from ._bnb_polynomial import jury_unstable, schur_cohn_unstable

__all__ = []  # private module

#: a box is not split below this relative half-width (its bound is then final)
MIN_HALF = 1e-13


def box_bound(data, centre, half, parent_lb, scale):
    """``(lb, split, centre_lb, radius)`` of one box.

    ``centre_lb`` is the largest centre value ``σ_max(T_i(F_c)(e^{jθ}))`` seen,
    a lower bound on the centre's value; ``radius`` its largest modal spectral
    radius.  ``split`` is the flat index of the entry to bisect.
    """
    if jury_unstable(data, centre, half) or schur_cohn_unstable(data, centre, half):
        return np.inf, 0, np.inf, np.inf
    mats = data.matrices(centre)
    ev = np.linalg.eigvals(mats)
    radius = float(np.max(np.abs(ev)))
    if radius > 1.0 and circle_unstable(data, mats, centre, half, ev):
        return np.inf, 0, np.inf, radius
    thetas = np.unique(np.concatenate([BASE_THETAS, pole_thetas(ev.ravel())]))
    lb, top, gains = frequency_bounds(data, mats, half, thetas)
    box_lb = max(float(np.max(lb)), parent_lb)
    if np.max(gains) > np.max(lb) and not np.isinf(radius) and radius <= 1.0:
        split = int(np.argmax(gains))
    else:
        split = int(np.argmax(half.ravel() / scale.ravel()))
    return box_lb, split, float(np.max(top)), radius


class Search:
    """One branch and bound run (state and loop).

    Parameters
    ----------
    problem : TrackingProblem
    data : ModeData
        The modes of the objective (every distinct λ, or the two extremes).
    lo, hi : ndarray
        The search box.
    rtol : float
    deadline : float
        ``time.perf_counter()`` value at which the search stops.
    max_boxes : int
    """

    def __init__(self, problem, data, lo, hi, rtol, deadline, max_boxes):
        self.problem, self.data = problem, data
        self.lo, self.hi = lo, hi
        self.scale = np.maximum(hi - lo, 1e-300)
        self.rtol, self.deadline, self.max_boxes = rtol, deadline, max_boxes
        self.upper, self.F = np.inf, None
        self.pruned_min = np.inf
        self.boxes = 0
        self.evaluations = 0
        self.counts = {"bound": 0, "unstable": 0, "final": 0}
        self.heap = []

    @property
    def tau(self):
        return self.upper * (1.0 - self.rtol)

    def value(self, F):
        """max over the data's modes of the exact norm (inf when one is not stable)."""
        self.evaluations += 1
        fam = ModeFamily(self.problem, F)
        return float(np.max(fam.curve(self.data.lams)[0]))

    def offer(self, F):
        """Evaluate a gain inside the box and keep it when it improves the upper end."""
        F = np.asarray(F, float)
        if np.all(F >= self.lo) and np.all(F <= self.hi):
            val = self.value(F)
            if val < self.upper:
                self.upper, self.F = val, F.copy()

    def push(self, centre, half, parent_lb):
        self.boxes += 1
        lb, split, centre_lb, radius = box_bound(self.data, centre, half, parent_lb, self.scale)
        if radius < 1.0 and centre_lb < self.upper:
            val = self.value(centre)
            if val < self.upper:
                self.upper, self.F = val, centre.copy()
        if lb >= self.tau:
            self.pruned_min = min(self.pruned_min, lb)
            self.counts["unstable" if np.isinf(lb) else "bound"] += 1
            return
        heapq.heappush(self.heap, (lb, self.boxes, centre, half, split))

    def run(self):
        """Search until certified, out of time or out of boxes; returns the status."""
        self.push(0.5 * (self.lo + self.hi), 0.5 * (self.hi - self.lo), 0.0)
        while self.heap:
            lb, _, centre, half, split = self.heap[0]
            if lb >= self.tau:
                return "certified"
            if time.perf_counter() > self.deadline:
                return "time limit"
            if self.boxes >= self.max_boxes:
                return "box limit"
            heapq.heappop(self.heap)
            flat = half.ravel()
            if flat[split] <= MIN_HALF * self.scale.ravel()[split]:
                if np.all(flat <= MIN_HALF * self.scale.ravel()):
                    self.pruned_min = min(self.pruned_min, lb)
                    self.counts["final"] += 1
                    continue
                split = int(np.argmax(flat / self.scale.ravel()))
            child = half.copy()
            child.ravel()[split] *= 0.5
            step = np.zeros_like(half)
            step.ravel()[split] = child.ravel()[split]
            self.push(centre - step, child, lb)
            self.push(centre + step, child, lb)
        return "certified"

    @property
    def lower(self):
        """The smallest bound of every leaf (capped at the upper end)."""
        heap_min = self.heap[0][0] if self.heap else np.inf
        return float(min(self.pruned_min, heap_min, self.upper))
