"""Which route :func:`~hinf_tracking.spectral.spectral_norm.network_norm` takes, by predicted cost.

Private module: its only user is ``network_norm`` (``spectrum="auto"``).  The
routes to the network norm of a sparse undirected follower graph are

``"dense"``
    every eigenvalue of D̆ from LAPACK (``problem.eigenvalues``: one dense
    ``eigvalsh`` per follower component, the banded solver for components of
    RCM bandwidth at most
    :data:`~hinf_tracking.core.topology.BANDED_EIG_MAX_BANDWIDTH`), then the
    interval search over the known spectrum: exact;
``"banded"`` / ``"factor"``
    the spectrum oracle with LDLᵀ inertia counts
    (:class:`~hinf_tracking.spectral.spectrum.BreveSpectrum`);
``"matvec"``
    the oracle with matrix-vector products only: exact when g peaks at an
    end of the spectrum, a bracket when it peaks inside.

Each route gets a predicted cost in seconds *for this gain and graph*
(:func:`plan_routes`):

* a **pilot** first: estimates of λ_min and λ_max (a few Lanczos steps,
  ARPACK), g at :data:`PILOT_POINTS` points between them (those norms are
  cached in the family and reused by the search) and the measured time of
  one mode norm, ``t_mode``.  It says whether g peaks inside the spectrum;
* dense: ``Σ_c c_eig(n_c) n_c³`` (``c_banded n_c²`` for banded components)
  plus ``N t_mode`` (every distinct mode), with ``c_eig`` and ``c_banded``
  measured once per process by timing a small ``eigvalsh`` and
  ``eigvals_banded`` (:func:`machine_constants`; ``c_eig(n)`` falls slowly
  with n, :func:`eig_seconds`).  Admissible only when its largest component fits the
  memory budget of :func:`hinf_tracking.app.budget.dense_route_bytes`
  (within :data:`~hinf_tracking.app.budget.DEFAULT_MAX_MEMORY`);
* factor: ``flops`` of one factorisation (from the symbolic analysis, the
  numbers the oracle's admission test compares with ``flop_budget``) times
  ``c_flop`` (measured once per process on a small 2-D grid), times the
  factorisations the search needs (:data:`FACTOR_END_COUNTS`, or
  :data:`FACTOR_INTERIOR_COUNTS` when g peaks inside), plus the norms
  (:data:`FACTOR_END_NORMS`, or :data:`FACTOR_INTERIOR_NORMS`);
* matvec: :data:`MATVEC_END_NORMS` norms and :data:`MATVEC_PRODUCTS`
  products with D̆ (timed on D̆) when g peaks at an end; inf (cannot be
  exact) when it peaks inside, unless it is the only route.

The model is rough; what bounds the loss is the **deadline**: a sparse route
chosen while the dense one fits runs until :data:`DEADLINE_SHARE` times the
dense prediction, and the dense route follows when it was stopped or did not
end exact.  The dense prediction overestimates LAPACK's time on large
matrices (its constant is measured on a small one), so the total stays
within about twice the dense time.
"""

import dataclasses
import time

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .._threads import large_dense
from ..app.budget import DEFAULT_MAX_MEMORY, dense_route_bytes, format_size
from ..core.topology import BANDED_EIG_MAX_BANDWIDTH
from ._ldl_tail import dense_ldl

__all__ = ["RouteCost", "RoutePlan", "plan_routes", "machine_constants", "eig_seconds",
           "PILOT_POINTS", "EIG_PROBE", "DENSE_PROBES", "dense_tail_seconds", "EIG_EXPONENT",
           "DEADLINE_SHARE", "FACTOR_END_NORMS", "MATVEC_END_NORMS", "FACTOR_END_COUNTS",
           "FACTOR_INTERIOR_COUNTS", "FACTOR_INTERIOR_NORMS", "MATVEC_PRODUCTS"]

#: points of the pilot's look at g (ends included)
PILOT_POINTS = 33
#: a sparse route chosen while the dense one fits stops at this share of the
#: dense route's predicted seconds
DEADLINE_SHARE = 0.75
#: norms the interval search needs when g peaks at an end: with counts
#: (measured 50-350) and without (measured 1,000-1,200)
FACTOR_END_NORMS = 300
MATVEC_END_NORMS = 1200
#: factorisations of the factor route when g peaks at an end (measured 12-31)
FACTOR_END_COUNTS = 20
#: when it peaks inside: counts and shift-invert windows (measured 10-30 on
#: meshes of 10⁴-10⁵ followers, after the first window at the top of g and
#: with the second-order bound, and 11-13 on Erdős–Rényi graphs of 3,050 and
#: 10⁴ followers; they no longer grow with the hump)
FACTOR_INTERIOR_COUNTS = 25
#: and the norms then (measured 760-1,300)
FACTOR_INTERIOR_NORMS = 1500
#: products with D̆ of the matvec route (extremes and end windows)
MATVEC_PRODUCTS = 4000

#: size of the dense eigvalsh timed once per process
EIG_PROBE = 400
#: sizes of the dense LDLᵀ (a factor's dense tail) timed once per process
DENSE_PROBES = (400, 1200)
#: LAPACK's time per n³ falls as n grows (BLAS 3 takes a larger share): as
#: ``(EIG_PROBE / n) ** EIG_EXPONENT`` (measured 0.4-0.5 from 800 to 4,000)
EIG_EXPONENT = 0.4

_CONSTANTS = {}


def eig_seconds(n, const):
    """Predicted seconds of dense ``eigvalsh`` of order n (array) from the probe's constant."""
    n = np.maximum(np.asarray(n, dtype=float), 1.0)
    return const["eig"] * n ** 3 * np.minimum(1.0, EIG_PROBE / n) ** EIG_EXPONENT


@dataclasses.dataclass(frozen=True)
class RouteCost:
    """One route that ``network_norm`` considered.

    Attributes
    ----------
    route : str
        ``"dense"``, ``"banded"``, ``"factor"`` or ``"matvec"``.
    predicted : float
        Predicted seconds (inf: not admissible, or cannot give an exact
        answer for this gain; nan: not predicted, e.g. a route forced by the
        caller).
    actual : float
        Seconds spent on it (nan: not run).
    note : str
        How the prediction was made, or why the route is not admissible.
    """

    route: str
    predicted: float
    actual: float = float("nan")
    note: str = ""

    def __str__(self):
        pred = "—" if np.isnan(self.predicted) else f"{self.predicted:.3g} s"
        act = "not run" if np.isnan(self.actual) else f"{self.actual:.3g} s"
        return f"{self.route}: predicted {pred}, actual {act}"


@dataclasses.dataclass(frozen=True)
class RoutePlan:
    """The routes to try, in order, and their predicted costs.

    Attributes
    ----------
    order : tuple of str
        The first route, then the dense route when it is the fallback.
    costs : dict
        ``{route: RouteCost}`` of every route considered.
    deadline : float or None
        Seconds the first route may take before the fallback (None: no
        fallback).
    interior : bool or None
        Whether the pilot saw g peak inside the spectrum (None: no pilot).
    seconds : float
        Time of the prediction (pilot and measurements included).
    spectra : dict
        ``{route: BreveSpectrum or None}``: the oracle each sparse route uses
        (the dense route: None).
    """

    order: tuple
    costs: dict
    deadline: object
    interior: object
    seconds: float
    spectra: dict = dataclasses.field(default_factory=dict)


def machine_constants(factor=False):
    """Seconds per unit of work, measured once per process.

    Returns
    -------
    dict
        ``"eig"``: per n³ of a dense ``eigvalsh`` (timed at n =
        :data:`EIG_PROBE`; see :func:`eig_seconds` for larger n);
        ``"banded"``: per n² of ``eigvals_banded`` of small bandwidth (timed
        at n = 500); ``"flop"`` (with `factor`): per ``Σ c_k²`` of one
        CHOLMOD LDLᵀ factorisation (timed on a 60 x 60 grid);
        ``"dense_flop"`` and ``"dense_col"`` (with `factor`): per n³/3 and
        per column of the dense tail's LDLᵀ (timed at the two sizes
        :data:`DENSE_PROBES`; :func:`dense_tail_seconds`).
    """
    rng = np.random.default_rng(0)
    if "eig" not in _CONSTANTS:
        n = EIG_PROBE
        x = rng.standard_normal((n, n))
        x = x + x.T
        _CONSTANTS["eig"] = _best_time(lambda: sla.eigvalsh(x, check_finite=False)) / n ** 3
        band = rng.standard_normal((4, 500))
        _CONSTANTS["banded"] = _best_time(
            lambda: sla.eigvals_banded(band, lower=True, check_finite=False)) / 500 ** 2
    if factor and "flop" not in _CONSTANTS:
        from ._ldl import Ldl

        side = 60
        path = sp.diags([-np.ones(side - 1), 2 * np.ones(side), -np.ones(side - 1)], [-1, 0, 1])
        eye = sp.identity(side)
        M = (sp.kron(path, eye) + sp.kron(eye, path) + sp.identity(side ** 2)).tocsc()
        ldl = Ldl(M)
        shifts = iter(np.linspace(0.1, 0.2, 10))
        seconds = _best_time(lambda: ldl.factor(next(shifts)))
        _CONSTANTS["flop"] = seconds / (ldl.flops or float(side ** 4))
        # the dense tail: seconds = c_col n + c_dense n³/3 (the recursion's
        # base case costs per column, the GEMMs per flop), from two sizes
        sec = []
        for n in DENSE_PROBES:
            x = rng.standard_normal((n, n))
            x = x + x.T + 2 * n * np.eye(n)
            d = np.empty(n)
            with large_dense():
                sec.append(_best_time(lambda: dense_ldl(np.asfortranarray(x), d), repeat=2))
        (n1, n2), (s1, s2) = DENSE_PROBES, sec
        c_dense = max((s2 - s1 * n2 / n1) / ((n2 ** 3 - n1 ** 2 * n2) / 3.0), 0.0)
        _CONSTANTS["dense_flop"] = c_dense
        _CONSTANTS["dense_col"] = max(s1 - c_dense * n1 ** 3 / 3.0, 0.0) / n1
    return dict(_CONSTANTS)


def dense_tail_seconds(flops, const):
    """Predicted seconds of the dense LDLᵀ of a tail of `flops` (about n³/3)."""
    n = (3.0 * flops) ** (1.0 / 3.0)
    return const["dense_col"] * n + const["dense_flop"] * flops


def _best_time(fn, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _banded(blk):
    """Whether LAPACK's banded solver takes this block's eigenvalues on the dense route."""
    return blk.bandwidth is not None and blk.bandwidth <= BANDED_EIG_MAX_BANDWIDTH


def _dense_fits(spec):
    """``(fits, note)``: whether every component's D̆ block fits the memory budget
    (:func:`~hinf_tracking.app.budget.dense_route_bytes` of its size; a banded
    block, four arrays of its band)."""
    need, largest = 0, 0
    for blk in spec.blocks:
        if blk.route == "dense":
            continue                          # components of at most dense_max rows
        size = int(blk.size)
        largest = max(largest, size)
        need = max(need, 32 * (int(blk.bandwidth) + 1) * size if _banded(blk)
                   else dense_route_bytes(size + 1))
    if need > DEFAULT_MAX_MEMORY:
        return False, (f"not admissible: the largest component ({largest} followers) "
                       f"needs about {format_size(need)}, above "
                       f"{format_size(DEFAULT_MAX_MEMORY)}")
    return True, f"largest component {largest} followers, about {format_size(need)}"


def _pilot(family):
    """``(interior, t_mode)`` from g at PILOT_POINTS points."""
    D = family.problem.D_breve
    ends = []
    for which in ("SA", "LA"):
        try:
            ends.append(float(spla.eigsh(D, k=1, which=which, tol=1e-4, maxiter=2000,
                                         return_eigenvectors=False)[0]))
        except spla.ArpackNoConvergence as exc:     # pragma: no cover
            ends.append(float(exc.eigenvalues[0]) if len(exc.eigenvalues) else np.nan)
    lo, hi = ends
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):   # pragma: no cover
        return True, np.nan
    grid = np.linspace(lo, hi, PILOT_POINTS)
    t0 = time.perf_counter()
    evals0 = family.evaluations
    g = family.curve(grid)[0]
    used = family.evaluations - evals0
    t_mode = (time.perf_counter() - t0) / used if used else np.nan
    if not np.any(np.isfinite(g)):
        return True, t_mode
    end = max(g[0], g[-1])
    k = int(np.argmax(np.where(np.isfinite(g), g, -np.inf)))
    # an unstable mode inside the spectrum also needs counts (or every eigenvalue)
    interior = bool(not np.all(np.isfinite(g)) or (0 < k < g.size - 1 and g[k] > end))
    return interior, t_mode


def _dense_cost(problem, spec, const, t_mode):
    """Predicted seconds of the dense route: eigenvalues per component, then every mode."""
    sizes = np.array([len(c) for c in problem.components], dtype=float)
    eig = float(np.sum(eig_seconds(sizes, const)))
    for blk in spec.blocks:
        if blk.route == "dense":
            continue
        eig -= float(eig_seconds(blk.size, const))
        if _banded(blk):
            eig += const["banded"] * float(blk.size) ** 2
        else:
            eig += float(eig_seconds(blk.size, const))
    norms = problem.n_followers * t_mode
    return max(eig, 0.0) + norms, (f"eigenvalues {max(eig, 0.0):.3g} s + "
                                   f"{problem.n_followers} modes x {t_mode:.2g} s")


def _sparse_cost(problem, spec, const, t_mode, interior):
    """Predicted seconds of the oracle's route (``spec.route``)."""
    if spec.route == "matvec":
        if interior:
            return np.inf, ("no counts: g peaks inside the spectrum (or a mode is not "
                            "stable there), so only a bracket can be had")
        x = np.ones(spec.n)
        D = problem.D_breve
        t_mv = _best_time(lambda: D @ x)
        return (MATVEC_END_NORMS * t_mode + MATVEC_PRODUCTS * t_mv,
                f"{MATVEC_END_NORMS} modes x {t_mode:.2g} s + {MATVEC_PRODUCTS} products "
                f"x {t_mv:.2g} s")
    n_norms = FACTOR_INTERIOR_NORMS if interior else FACTOR_END_NORMS
    counts = FACTOR_INTERIOR_COUNTS if interior else FACTOR_END_COUNTS
    flops, per = 0.0, 0.0
    for blk in spec.blocks:
        if blk.route == "dense":
            continue
        work = blk.flops if blk.flops is not None else (
            float(blk.envelope or blk.size) * float(blk.bandwidth or 1))
        tail = blk.tail_flops or 0.0
        flops += work
        per += (work - tail) * const["flop"] + dense_tail_seconds(tail, const)
    return (n_norms * t_mode + counts * per,
            f"{counts:.0f} factorisations x {per:.2g} s ({flops:.3g} flops) + "
            f"{n_norms:.0f} modes x {t_mode:.2g} s")


def plan_routes(family):
    """The routes of ``network_norm(family, "auto")`` and their predicted costs.

    Parameters
    ----------
    family : ModeFamily
        On a sparse undirected problem whose oracle is not all dense.

    Returns
    -------
    RoutePlan
    """
    t0 = time.perf_counter()
    problem = family.problem
    spec = problem.spectrum
    spectra = {"dense": None, spec.route: spec}
    alt = spec.on_factor_route()
    if alt is not None:
        spectra["factor"] = alt
    fits, why = _dense_fits(spec)
    if not fits:
        costs = {"dense": RouteCost("dense", np.inf, note=why)}
        route, note = spec.route, "the only admissible route"
        if alt is not None and _pilot(family)[0]:
            route, note = "factor", ("g peaks inside the spectrum: the matvec block(s) "
                                     "factorised all the same")
        costs[route] = RouteCost(route, np.nan, note=note)
        return RoutePlan((route,), costs, None, None, time.perf_counter() - t0, spectra)
    interior, t_mode = _pilot(family)
    if not np.isfinite(t_mode):
        t_mode = 3e-4                  # pragma: no cover  (no stable mode in the pilot)
    const = machine_constants(factor=spec.route != "matvec" or alt is not None)
    dense, dense_note = _dense_cost(problem, spec, const, t_mode)
    sparse, sparse_note = _sparse_cost(problem, spec, const, t_mode, interior)
    costs = {"dense": RouteCost("dense", dense, note=f"{why}; {dense_note}"),
             spec.route: RouteCost(spec.route, sparse, note=sparse_note)}
    if alt is not None:
        predicted, note = _sparse_cost(problem, alt, const, t_mode, interior)
        costs["factor"] = RouteCost("factor", predicted,
                                    note=note + "; the matvec block(s) factorised all the same")
    first = min(costs, key=lambda r: costs[r].predicted)     # a tie: dense (first)
    if first == "dense":
        order, deadline = ("dense",), None
    else:
        order, deadline = (first, "dense"), DEADLINE_SHARE * dense
    return RoutePlan(order, costs, deadline, interior, time.perf_counter() - t0, spectra)
