"""The H∞ norm of the network on a directed follower graph.

On a directed graph the network norm does not decouple (the largest mode norm
can be far below it: a platoon amplifies the error car after car), so the
stacked system (13) itself is measured:

* ``route="direct"``: AB13DD on the dense stacked system (exact; O((N n m0)³),
  about 3-6 s at 100 followers and 30 s at 200 on this project's machine);
* ``route="sparse"``: the sparse stacked matrix, one sparse LU per frequency;
  the peak of σ_max(T(e^{jω})) is searched on a grid refined around its local
  maxima (evaluation-based large-scale H∞ norms: [1]_, [2]_).  Every value is
  an evaluation at a real frequency, so the largest is a proven **lower** end.
  The **upper** end, on a network proven stable with at most `level_set_states`
  states, comes from level-set tests of the dense stacked system
  (:func:`hinf_tracking.lti.level_set.level_set_bracket`, [3]_): the level
  ``lower (1 + rtol)`` is tested, and σ_max at the candidate crossings raises
  the lower end until a level is clear (one eigenproblem of order 2Nn per
  level, usually one; 0.3 s at 100 followers, 8-11 s at 300).  Larger
  networks, or a level never found clear, get the disk certificate of
  :mod:`hinf_tracking.directed.disk` (a proof, but conservative).  The result
  is "exact" when the ends meet within `rtol`; otherwise an honest bracket.

* ``route="platoon"``: an equal-weight predecessor-following platoon (one
  Jordan block in D̆) by its Toeplitz structure, O(N) per frequency and a
  proven sweep of [0, π] (:mod:`hinf_tracking.directed.platoon`): exact to
  `rtol` up to 1,000 cars and beyond.

* ``route="periodic"``: a graph whose D̆ is unchanged by relabelling follower i
  as i + p (a directed ring pinned every p followers): the Bloch
  decomposition into N/p systems of p followers, each measured by AB13DD, and
  the norm is their largest (:mod:`hinf_tracking.directed.periodic`); exact.

"auto" takes the direct route up to :data:`MAX_DIRECT_STATES` states, then the
platoon or the periodic route when one applies; otherwise above
about 35 followers (105 states) the sparse route with its level-set test was
faster on the ring and random digraphs of ``benchmarks/bench_directed.py`` (at
100 followers 0.8-1.2 s against 5-6 s).  A platoon with equal weights is one
Jordan block of order N in D̆, and its level-set problem is too ill-conditioned
to judge (:mod:`hinf_tracking.lti.level_set`): the test is skipped when an
eigenvalue of D̆ is repeated more than :data:`LEVEL_SET_MULTIPLICITY` times,
so the sparse route leaves a bracket; "auto" then takes the direct route up to
:data:`DIRECT_FALLBACK_STATES` states.

Stability is decided first (:mod:`hinf_tracking.directed.stability`): an
unstable network has norm inf.

References
----------
.. [1] P. Benner and T. Mitchell, "Faster and more accurate computation of the
   H∞ norm via optimization", SIAM J. Sci. Comput. 40(5), 2018.
.. [2] N. Aliyev, P. Benner, E. Mengi, P. Schwerdtner and M. Voigt, "Large-scale
   computation of L∞-norms by a greedy subspace method", SIAM J. Matrix Anal.
   Appl. 38(4), 2017.
.. [3] N. A. Bruinsma and M. Steinbuch, "A fast algorithm to compute the
   H∞-norm of a transfer function matrix", Systems & Control Letters 14, 1990.
"""

import time
from dataclasses import dataclass

import numpy as np

from .._threads import single_threaded_blas
from .._validation import (as_dt_value, as_flag, as_fraction, as_nonneg_int,
                           as_positive_int, as_str_choice, as_tol)
from ..analysis.stacked import stacked_matrices, stacked_state_matrix
from ..core.problem import as_gain, as_problem
from ..lti.norms import hinfnorm_abcd
from ..lti.level_set import level_set_bracket
from ..exceptions import ParameterError
from ._sparse_transfer import SparseTransfer, peak_search, sigma_or_nan
from .periodic import PERIOD_MAX, cyclic_period, periodic_norm
from .platoon import platoon_norm, platoon_structure
from .stability import directed_stability

__all__ = ["DirectedNorm", "directed_network_norm", "MAX_DIRECT_STATES", "LEVEL_SET_STATES",
           "DIRECT_FALLBACK_STATES"]

#: the "auto" route is "direct" up to this many network states (module docstring)
MAX_DIRECT_STATES = 100
#: the sparse route closes its bracket by level-set tests up to this many states
LEVEL_SET_STATES = 1200
#: the level-set test is skipped when an eigenvalue of D̆ is repeated more often:
#: its Jordan block makes the test unreliable (module docstring; a platoon of 30
#: equal cars passed, one of 34 was unreliable at every width)
LEVEL_SET_MULTIPLICITY = 30
#: "auto" takes the direct route up to this many states when the level-set test
#: does not apply or leaves a bracket (module docstring)
DIRECT_FALLBACK_STATES = 450


@dataclass(frozen=True)
class DirectedNorm:
    """The network norm on a directed graph, exact or bracketed.

    Attributes
    ----------
    kind : {"exact", "bracket"}
    lower, upper : float
        The ends: on the direct and periodic routes AB13DD's value and that
        value times ``1 + 2 tol`` (its accuracy); proven ends within ``rtol``
        for "exact" on the sparse and platoon routes; ``upper`` is inf
        without a certificate.
    fpeak : float
        Frequency of the largest value found (rad per time unit).
    route : {"direct", "sparse", "platoon", "periodic"}
    seconds : float
    evaluations : int
        Frequency evaluations (sparse and platoon routes); Bloch systems
        (periodic route).
    upper_from : str
        What proves the upper end.
    stability : str
        How stability was decided.
    """

    kind: str
    lower: float
    upper: float
    fpeak: float
    route: str
    seconds: float
    evaluations: int
    upper_from: str
    stability: str

    @property
    def value(self):
        """The norm when exact; NaN for a bracket (never a bracket as one number)."""
        return self.lower if self.kind == "exact" else float("nan")

    @property
    def relative_width(self):
        """``(upper - lower) / upper`` (0 when exact)."""
        if self.kind == "exact":
            return 0.0
        return float((self.upper - self.lower) / self.upper) if np.isfinite(self.upper) \
            else float("inf")

    def summary(self):
        """One line: kind, ends, route, time."""
        ends = (f"{self.lower:.6g}" if self.kind == "exact"
                else f"[{self.lower:.6g}, {self.upper:.6g}]")
        return (f"directed network norm ({self.kind}) {ends} at {self.fpeak:.4g} rad; "
                f"route {self.route}, {self.seconds:.2f} s; upper end: {self.upper_from}; "
                f"stability: {self.stability}")


def _ab13dd_upper(value, tol):
    """The upper end of an AB13DD value (a lower end, accurate to `tol` relative)."""
    return float(value) * (1.0 + 2.0 * tol)


def _worst_pole_angle(poles, dt):
    """The frequency (rad per time unit) of the pole of largest modulus."""
    return abs(float(np.angle(poles[int(np.argmax(np.abs(poles)))]))) / as_dt_value(dt)


def _direct(problem, F, tol, t0):
    A, B, C, D = stacked_matrices(problem, F)
    value, fpeak = hinfnorm_abcd(A, B, C, D, problem.dt, tol)
    if not np.isfinite(value):         # unstable: the worst pole's angle, as on every route
        fpeak = _worst_pole_angle(np.linalg.eigvals(A), problem.dt)
    return DirectedNorm("exact", float(value), _ab13dd_upper(value, tol), float(fpeak),
                        "direct", time.perf_counter() - t0, 0, "AB13DD on the stacked system",
                        "the stability rule on the stacked state matrix")


def _unstable(problem, F, stab, t0, route):
    """The norm of an unstable network on `route`: inf, at the angle of its worst pole."""
    mode = problem.leader_A - (1.0 - stab.worst_lambda) * F @ problem.C_tilde
    return DirectedNorm("exact", float("inf"), float("inf"),
                        _worst_pole_angle(np.linalg.eigvals(mode), problem.dt), route,
                        time.perf_counter() - t0, 0, "unstable", stab.how)


def _level_set(problem, F, transfer, low, w, rtol):
    """The level-set bracket of the stacked system from the search's lower end,
    with σ_max from the sparse LU (:func:`hinf_tracking.lti.level_set_bracket`)."""
    dt = problem.dt
    step = as_dt_value(dt)
    A, B, C, D = stacked_matrices(problem, F)
    return level_set_bracket(A, B, C, D, dt, lower=low, fpeak=w / step, rtol=rtol,
                             sigma=lambda omega: sigma_or_nan(transfer, abs(omega) * step, True),
                             check_stability=False)


def _platoon_shape(problem):
    """``(λ, μ)`` when the platoon route applies (``D̆ = λI + μS``, C̃ one row,
    B̂ω one column), else None."""
    if problem.C_tilde.shape[0] != 1 or problem.B_hat_w.shape[1] != 1:
        return None
    return platoon_structure(problem.D_breve)


def _platoon(problem, F, shape, rtol, t0, stab):
    """The platoon route (:mod:`hinf_tracking.directed.platoon`) of a network not
    proven unstable (`stab`)."""
    try:
        low, upper, w, evaluations, steps = platoon_norm(problem, F, *shape, rtol=rtol)
    except OverflowError as exc:                 # the norm is beyond the float range
        return DirectedNorm("bracket", float(np.finfo(float).max), float("inf"), float("nan"),
                            "platoon", time.perf_counter() - t0, 0, f"none ({exc})", stab.how)
    kind = "exact" if upper <= low * (1 + rtol) else "bracket"
    source = (f"Toeplitz sweep of [0, pi] in {steps} arcs" if np.isfinite(upper)
              else f"none (the Toeplitz sweep stopped after {steps} arcs)" if steps
              else "none (sigma_max overflows in floating point; the lower end is "
                   "the first column's norm)")
    return DirectedNorm(kind, float(low), float(upper), float(w) / as_dt_value(problem.dt),
                        "platoon", time.perf_counter() - t0, evaluations, source, stab.how)


def _periodic(problem, F, p, tol, t0, stab):
    """The Bloch route (:mod:`hinf_tracking.directed.periodic`) of a network not
    proven unstable (`stab`)."""
    value, w, systems = periodic_norm(problem, F, p, tol)
    how = stab.how if stab.stable else ("the stability rule of hinf_tracking.lti.norms on "
                                        "every Bloch system")
    return DirectedNorm("exact", value, _ab13dd_upper(value, tol), w, "periodic",
                        time.perf_counter() - t0,
                        systems, f"AB13DD on {systems} Bloch systems of {p} followers "
                        f"(D_breve invariant under i -> i + {p})", how)


def _sparse(problem, F, rtol, t0, certify, level_set_states, fallback_states, stab):
    """The sparse route of a network not proven unstable (`stab`); None (for the
    direct route) when the level-set test does not apply and the network has at
    most `fallback_states` states."""
    from .certificate import disk_certificate

    states = problem.n_followers * problem.order
    level_set = bool(stab.stable) and states <= level_set_states \
        and stab.multiplicity <= LEVEL_SET_MULTIPLICITY
    if not level_set and states <= fallback_states:
        return None
    transfer = SparseTransfer(stacked_state_matrix(problem, F), problem.B_hat_w, problem.C,
                              problem.n_followers)
    low, w = peak_search(transfer, rtol)      # a lower end even if the network is unstable
    if np.isnan(low):                         # every evaluation broke down: claim nothing
        low, w = 0.0, 0.0
    upper, source = float("inf"), "none (no disk certificate for this gain)"
    if level_set and 0 < low < np.inf:
        bracket = _level_set(problem, F, transfer, low, w, rtol)
        if np.isfinite(bracket.fpeak):
            low, w = bracket.lower, bracket.fpeak * as_dt_value(problem.dt)
        if np.isfinite(bracket.upper):
            upper, source = bracket.upper, (
                f"level-set test at {bracket.upper:.10g} ({bracket.levels} eigenproblems "
                f"of order {2 * transfer.n})")
    cert = None
    if stab.stable is None or (certify and not np.isfinite(upper)):
        cert = disk_certificate(problem, F)
    if cert is not None and cert.gamma < upper:
        upper, source = max(cert.gamma, low), (
            f"disk certificate (Theta {cert.disk.label}, centre {cert.disk.center:.4g}, "
            f"radius {cert.disk.radius:.4g}, cond(Theta) {cert.disk.cond:.3g})")
    kind = "exact" if upper <= low * (1 + rtol) else "bracket"
    if stab.stable:
        how = stab.how
    elif cert is not None:
        how = "the disk certificate (a strict Lyapunov function)"
    else:
        how = ("undecided: a strongly connected component is too large for its "
               "eigenvalues and no disk certificate exists (the upper end is inf)")
    return DirectedNorm(kind, float(low), float(upper), float(w) / as_dt_value(problem.dt),
                        "sparse", time.perf_counter() - t0, transfer.evaluations, source, how)


@single_threaded_blas
def directed_network_norm(problem, F, *, route="auto", rtol=1e-6, tol=1e-10,
                          max_direct_states=MAX_DIRECT_STATES, certify=True,
                          level_set_states=LEVEL_SET_STATES):
    """The H∞ norm of the stacked network (13) on any follower graph.

    Parameters
    ----------
    problem : TrackingProblem
        Directed or undirected follower graph (for an undirected one,
        :meth:`NetworkClosedLoop.hinfnorm` is faster: Theorem 1).
    F : array_like, shape (n*m0, m_y)
    route : {"auto", "direct", "sparse", "platoon", "periodic"}, optional
        "platoon": the Toeplitz route of :mod:`hinf_tracking.directed.platoon`
        (an equal-weight predecessor-following platoon, C̃ with one row and B̂ω
        with one column; ParameterError otherwise).  "periodic": the Bloch
        route of :mod:`hinf_tracking.directed.periodic` (D̆ invariant under a
        rotation of the labels; exact, AB13DD on each Bloch system;
        ParameterError otherwise).  "auto": "direct" up to
        `max_direct_states` network states, else "platoon" or "periodic"
        when it applies, else "sparse", and "direct" again on at most
        :data:`DIRECT_FALLBACK_STATES` states when the level-set test does not
        apply or leaves a bracket (module docstring).
    rtol : float, optional
        In (0, 1]: relative accuracy of the sparse and platoon routes' peak
        refinement, and the width under which their brackets count as exact.
    tol : float, optional
        AB13DD's relative accuracy (direct and periodic routes, whose upper end
        is the value times ``1 + 2 tol``).
    max_direct_states : int, optional
    certify : bool, optional
        Sparse route: compute the disk certificate for the upper end when the
        level-set test gives none (False: the upper end is then inf unless
        stability needs the certificate).
    level_set_states : int, optional
        Sparse route: close the bracket by level-set tests up to this many
        network states (0: never; module docstring).

    Returns
    -------
    DirectedNorm
        On the sparse route, when stability cannot be decided (a strongly
        connected component above
        :data:`~hinf_tracking.directed.stability.DENSE_BLOCK_MAX` and no disk
        certificate), a bracket with an infinite upper end: the evaluations
        are lower ends of the norm whether or not the network is stable.

    Raises
    ------
    ParameterError, InputTypeError
        A bad argument.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.directed import platoon_adjacency
    >>> prob = ht.paper_example().replace(adjacency=platoon_adjacency(10),
    ...                                   require_undirected=False)
    >>> res = ht.directed_network_norm(prob, ht.PAPER_PRINTED["F"])
    >>> res.kind, res.route, round(res.value, 3)
    ('exact', 'direct', 0.89)
    """
    problem = as_problem(problem)
    F = as_gain(F, problem)
    as_str_choice(route, "route", ("auto", "direct", "sparse", "platoon", "periodic"))
    rtol = as_fraction(rtol, "rtol", low_open=True)     # a width: 0 can never be met
    tol = as_tol(tol)
    certify = as_flag(certify, "certify")
    max_direct_states = as_positive_int(max_direct_states, "max_direct_states")
    level_set_states = as_nonneg_int(level_set_states, "level_set_states")
    t0 = time.perf_counter()
    states = problem.n_followers * problem.order
    if route == "direct" or (route == "auto" and states <= max_direct_states):
        return _direct(problem, F, tol, t0)
    shape = _platoon_shape(problem) if route in ("auto", "platoon") else None
    period = cyclic_period(problem.D_breve) \
        if shape is None and route in ("auto", "periodic") else None
    if route == "periodic" and period is None:
        raise ParameterError("route='periodic' needs D_breve unchanged by relabelling "
                             f"follower i as i + p (mod N) for some p <= {PERIOD_MAX} "
                             "dividing N; got another graph (use route='auto' or 'sparse')")
    if route == "platoon" and shape is None:
        raise ParameterError("route='platoon' needs D_breve = lam I + mu S (an equal-weight "
                             "predecessor-following platoon), C_tilde with one row and "
                             "B_hat_w with one column; got another graph or shape "
                             "(use route='auto' or 'sparse')")
    taken = "platoon" if shape is not None else "periodic" if period is not None else "sparse"
    stab = directed_stability(problem, F)             # every route below needs it
    if stab.stable is False:
        return _unstable(problem, F, stab, t0, taken)
    if taken == "platoon":
        return _platoon(problem, F, shape, rtol, t0, stab)
    if taken == "periodic":
        return _periodic(problem, F, period, tol, t0, stab)
    fallback = DIRECT_FALLBACK_STATES if route == "auto" else 0
    res = _sparse(problem, F, rtol, t0, certify, level_set_states, fallback, stab)
    if res is None or (res.kind == "bracket" and states <= fallback):
        return _direct(problem, F, tol, t0)
    return res
