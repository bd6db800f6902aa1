"""Synthesis of the estimator gain F: Theorem 2, and a less conservative design.

Two LMI methods (see :mod:`hinf_tracking.lmi` for the LMIs themselves):

* ``method="theorem2"``: the paper's LMIs (16)-(17), F = P⁻¹V.
* ``method="spectrum"``: one extended bounded-real LMI per distinct eigenvalue
  λ_i of D̆, mode-dependent Lyapunov matrices, a common slack G and F = G⁻¹W.
  For more than ``max_modes`` distinct eigenvalues it switches to an affine
  Lyapunov matrix P(λ) = P0 + λP1 checked at λ_min and λ_max only, which is
  exact for the whole interval because the LMI is affine in λ.

Numerical honesty
-----------------
Minimising γ of Theorem 2 as one SDP is a trap on the paper's example: the
infimum is approached only as ‖P‖ → ∞, and cvxopt stalls (status "unknown").
So every design here works with

* a bound ``‖P‖₂ <= p_max`` (the same bound on ``P_i`` and ``‖G‖₂`` of the
  spectrum LMI in its scaled form), so every problem has a bounded feasible
  set; ``p_max`` is reported;
* strict inequalities imposed with a margin ``δ = 2e-9 max(1, p_max)`` and
  re-checked with numpy at ``1e-9 max(1, ‖P‖₂)``;
* γ minimised by a bisection over fast feasibility problems, each candidate
  certified before it is accepted (``route="sdp"`` solves the single SDP
  instead, for comparison).

Every candidate is certified (:mod:`hinf_tracking.certificates`) before it is
accepted; a point that fails is never returned: :class:`InfeasibleError` (or
its subclass :class:`CertificateError`) is raised instead.  The γ search lives
in :mod:`hinf_tracking.gamma_search`, the solver plumbing (options per problem,
cvxopt's global options never changed) in :mod:`hinf_tracking.solvers`, the
result types in :mod:`hinf_tracking.design`.

The spectrum route's warm start
-------------------------------
When γ is minimised with ``method="spectrum"``, the search by default first
runs Theorem 2's whole γ bisection and uses its optimum as the upper end of
its own search (Theorem 2's solution maps to a spectrum solution at the same
γ, see :mod:`hinf_tracking.lmi`): the spectrum design is then never worse than
Theorem 2, at the price of Theorem 2's solves.  ``warm_start=False`` skips it.
"""

import time

import numpy as np

from . import lmi
from ._validation import as_choice, as_gain, as_positive_float
from .certificates import HINT, certify_spectrum, certify_theorem2
from .design import Candidate, Design, design_from
from .exceptions import (InfeasibleError, NotDetectableError, ParameterError,
                         TheoremNotApplicableError)
from .gamma_search import GAMMA_CAP, bisect_gamma
from .solvers import CHECK_MARGIN, check_solver, margin, solve, value

__all__ = ["synthesize", "theorem2_certificate", "Design", "certify_theorem2",
           "certify_spectrum", "DEFAULT_P_MAX", "CHECK_MARGIN", "GAMMA_CAP"]

#: default bound on ‖P‖₂ (Theorem 2) and on ‖P_i‖₂, ‖G‖₂ (scaled spectrum LMI)
DEFAULT_P_MAX = 1e6
METHODS = ("theorem2", "spectrum")


# -- Theorem 2 ------------------------------------------------------------------
def _theorem2_problem(problem, gamma, eps, p_max, F=None):
    """PICOS problem for Theorem 2 at fixed γ (γ None: maximise μ = 1/γ²).

    With a given gain F, V = P F is not a variable (certificate of that F).
    """
    import picos as pc

    alg = lmi.picos_algebra()
    n, my = problem.order, problem.m_y
    delta = margin(p_max)
    pp = pc.Problem()
    P = pc.SymmetricVariable("P", n)
    V = pc.RealVariable("V", (n, my)) if F is None else P * pc.Constant(F)
    e = pc.RealVariable("eps") if eps is None else eps
    mu = pc.RealVariable("mu") if gamma is None else 1.0 / gamma**2
    m16, m17 = lmi.theorem2_lmis(alg, problem, P, V, e, mu,
                                 None if gamma is None or np.isinf(gamma) else gamma**2)
    pp.add_constraint(m16 << -delta * np.eye(m16.shape[0]))
    pp.add_constraint(m17 >> delta * np.eye(m17.shape[0]))
    pp.add_constraint(P >> delta * np.eye(n))
    pp.add_constraint(P << p_max * np.eye(n))
    if eps is None:
        pp.add_constraint(e >= delta)
    if gamma is None:
        pp.add_constraint(mu >= 0)
        pp.set_objective("max", mu)
    else:
        pp.set_objective("find")
    return pp, P, V, e, mu


def _theorem2_at(problem, gamma, eps, p_max, solver, options):
    pp, P, V, e, _ = _theorem2_problem(problem, gamma, eps, p_max)
    rec = solve(pp, solver, options, gamma)
    if not rec.ok:
        raise InfeasibleError(f"Theorem 2 LMIs have no solution at gamma={gamma:.6g}",
                              status=rec.status, hint=HINT)
    Pv, Vv = value(P), value(V)
    ev = float(e.value) if eps is None else eps
    F, lmi_margin, norms = certify_theorem2(problem, Pv, Vv, ev, gamma)
    return Candidate(F, gamma, rec.status, norms, lmi_margin, Pv, Vv, ev,
                     {"solve_seconds": rec.seconds})


def _theorem2_stabilisable(problem, eps, p_max, solver, options):
    """Raise InfeasibleError when Theorem 2 fails even at γ = ∞ (μ = 0).

    At μ = 0 the LMI only asks for one Lyapunov matrix for every mode
    Â - (1-λ)FC̃ with |λ| <= λ0.  When that fails no γ can succeed, and the
    γ search would only climb to its cap.
    """
    pp, *_ = _theorem2_problem(problem, np.inf, eps, p_max)
    rec = solve(pp, solver, options, np.inf)
    status = rec.status
    if not rec.ok:
        raise InfeasibleError(
            "Theorem 2's LMI is infeasible for every gamma (even at mu = 1/gamma^2 "
            f"= 0): no common Lyapunov matrix exists for all |lambda| <= lambda0 = "
            f"{problem.lambda0:.6g}", status=status,
            hint="lambda0 close to 1 asks for a gain margin the leader may not allow; "
                 "try eps=None, a larger p_max, method='spectrum' (which uses the "
                 "actual eigenvalues), a larger h or stronger pinning")


def _theorem2_sdp(problem, eps, p_max, solver, options):
    """The single-SDP route: maximise μ = 1/γ², then certify at that γ."""
    pp, P, V, e, mu = _theorem2_problem(problem, None, eps, p_max)
    rec = solve(pp, solver, options)
    if not rec.ok or mu.value is None or float(mu.value) <= 0:
        raise InfeasibleError("Theorem 2's gamma-minimising SDP has no usable solution",
                              status=rec.status, hint=HINT)
    gamma = 1.0 / np.sqrt(float(mu.value))
    Pv, Vv = value(P), value(V)
    ev = float(e.value) if eps is None else eps
    F, lmi_margin, norms = certify_theorem2(problem, Pv, Vv, ev, gamma)
    return Candidate(F, gamma, rec.status + " (single SDP)", norms, lmi_margin, Pv, Vv, ev,
                     {"solve_seconds": rec.seconds})


# -- spectrum design ---------------------------------------------------------------
def _spectrum_lams(problem, max_modes):
    from .family import unique_eigenvalues

    unique, _ = unique_eigenvalues(np.real(problem.eigenvalues), 1e-9)
    if unique.size <= max_modes:
        return unique, False
    lo, hi = problem.lambda_extremes
    return np.array([lo, hi]), True


def _spectrum_at(problem, gamma, p_max, max_modes, solver, options):
    import picos as pc

    alg = lmi.picos_algebra()
    n, my = problem.order, problem.m_y
    lams, affine = _spectrum_lams(problem, max_modes)
    delta = margin(p_max)
    bound = p_max
    pp = pc.Problem()
    G = pc.RealVariable("G", (n, n))
    W = pc.RealVariable("W", (n, my))
    if affine:
        P0, P1 = pc.SymmetricVariable("P0", n), pc.SymmetricVariable("P1", n)
        Ps = [P0 + float(lam) * P1 for lam in lams]
    else:
        Ps = [pc.SymmetricVariable(f"P{k}", n) for k in range(lams.size)]
    for Pi, lam in zip(Ps, lams):
        M = lmi.spectrum_lmi(alg, problem, G, W, Pi, float(lam), gamma)
        pp.add_constraint(M >> delta * np.eye(M.shape[0]))
        pp.add_constraint(Pi << bound * np.eye(n))
    pp.add_constraint(pc.block([[bound * np.eye(n), G], [G.T, bound * np.eye(n)]])
                      >> 0)
    pp.set_objective("find")
    rec = solve(pp, solver, options, gamma)
    if not rec.ok:
        raise InfeasibleError(f"spectrum LMIs have no solution at gamma={gamma:.6g}",
                              status=rec.status, hint=HINT)
    Gv, Wv = value(G), value(W)
    P_list = [np.atleast_2d(np.array(Pi.value, dtype=float)) for Pi in Ps]
    F, lmi_margin, norms = certify_spectrum(problem, Gv, Wv, P_list, lams, gamma)
    return Candidate(F, gamma, rec.status, norms, lmi_margin,
                     details={"G": Gv, "W": Wv, "P_i": P_list, "lambdas": lams,
                              "affine_in_lambda": affine, "solve_seconds": rec.seconds})


def _check_common(problem, gamma, eps, method, p_max, rtol):
    as_choice(method, "method", METHODS)
    gamma = as_positive_float(gamma, "gamma", allow_none=True)
    eps = as_positive_float(eps, "eps", allow_none=True)
    p_max = as_positive_float(p_max, "p_max")
    rtol = as_positive_float(rtol, "rtol")
    if not problem.is_undirected:
        raise TheoremNotApplicableError(
            f"method={method!r} relies on Theorem 1, which needs an undirected "
            "follower graph (symmetric D̆); this problem has directed follower links")
    if not problem.is_detectable:
        raise NotDetectableError(
            "(C_tilde, A_hat) must be detectable for any gain F to stabilise the "
            "modes (PBH test failed): change E or the leader's partition")
    return gamma, eps, p_max, rtol


def synthesize(problem, gamma=None, eps=None, method="theorem2", solver="cvxopt", *,
               p_max=DEFAULT_P_MAX, rtol=1e-3, route="bisection", max_modes=50,
               warm_start=True, time_limit=None, **solver_options):
    """Design the estimator gain F with a certificate.

    Parameters
    ----------
    problem : TrackingProblem
    gamma : float, optional
        The H∞ level.  Given: a feasibility problem at that level.  None:
        minimise γ.
    eps : float, optional
        Theorem 2's ε.  None: ε is a decision variable too.  Ignored by
        ``method="spectrum"``.
    method : {"theorem2", "spectrum"}
    solver : str, optional
        Any SDP solver PICOS knows and that is installed ("cvxopt" by default).
    p_max : float, optional
        Bound on ‖P‖₂ (see the module docstring).  Default 1e6.
    rtol : float, optional
        Relative accuracy of the γ bisection.
    route : {"bisection", "sdp"}, optional
        How Theorem 2's γ is minimised: bisection over feasibility problems
        (default), or the single SDP in μ = 1/γ² (for comparison).
    max_modes : int, optional
        ``method="spectrum"`` uses one Lyapunov matrix per distinct λ_i up to
        this many, and the affine-in-λ form above.
    warm_start : bool, optional
        ``method="spectrum"`` with γ minimised: start from Theorem 2's optimum
        (runs Theorem 2's whole γ search first; see the module docstring).
    time_limit : float, optional
        Seconds for the γ search; when spent, the best certified γ so far is
        returned (its status says so).
    **solver_options
        PICOS options for this problem only (e.g. ``rel_prim_fsb_tol=1e-8``).

    Returns
    -------
    Design

    Raises
    ------
    ParameterError
        gamma or eps <= 0, an unknown method, route, solver or option.
    NotDetectableError
        (C̃, Â) is not detectable.
    TheoremNotApplicableError
        A directed follower graph.
    SolverNotInstalledError
        PICOS or the requested solver is missing.
    InfeasibleError
        No certified solution (carries the solver status and a hint).

    References
    ----------
    .. [1] G. Wen and V. Ugrinovskii, CDC 2013, Theorem 2.
    .. [2] de Oliveira, Geromel and Bernussou, Int. J. Control 75(9), 2002.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> d = ht.synthesize(ht.paper_example(), gamma=1.0, eps=0.25)
    >>> d.achieved_gamma < d.gamma == 1.0
    True
    """
    gamma, eps, p_max, rtol = _check_common(problem, gamma, eps, method, p_max, rtol)
    as_choice(route, "route", ("bisection", "sdp"))
    if isinstance(max_modes, bool) or not isinstance(max_modes, (int, np.integer)) \
            or max_modes < 2:
        raise ParameterError(f"max_modes must be an integer >= 2, got {max_modes!r}")
    if not isinstance(warm_start, (bool, np.bool_)):
        raise ParameterError(f"warm_start must be True or False, got {warm_start!r}")
    time_limit = as_positive_float(time_limit, "time_limit", allow_none=True)
    check_solver(solver, solver_options)
    t0 = time.perf_counter()
    if method == "theorem2":
        def at(g):
            return _theorem2_at(problem, g, eps, p_max, solver, solver_options)
        if gamma is not None:
            cand, solves = at(gamma), 1
        elif route == "sdp":
            _theorem2_stabilisable(problem, eps, p_max, solver, solver_options)
            cand, solves = _theorem2_sdp(problem, eps, p_max, solver, solver_options), 1
        else:
            _theorem2_stabilisable(problem, eps, p_max, solver, solver_options)
            search = bisect_gamma(at, rtol, time_limit=time_limit)
            cand, solves = search.best, search.solves
    else:
        def at(g):
            return _spectrum_at(problem, g, p_max, max_modes, solver, solver_options)
        if gamma is not None:
            cand, solves = at(gamma), 1
        else:
            upper = _theorem2_upper(problem, eps, p_max, rtol, solver, solver_options,
                                    at) if warm_start else None
            search = bisect_gamma(at, rtol, upper=upper, time_limit=time_limit)
            cand, solves = search.best, search.solves
    return design_from(problem, cand, method, p_max=p_max,
                       solve_time=time.perf_counter() - t0, iterations=solves)


def _theorem2_upper(problem, eps, p_max, rtol, solver, options, spectrum_at):
    """The spectrum search's warm start: Theorem 2's optimum (see module docstring).

    Theorem 2's optimum is a valid upper end (lmi module docstring), so the
    spectrum design is never worse than Theorem 2.  When Theorem 2 has no
    solution at all, the spectrum search starts on its own (None).
    """
    try:
        t2 = synthesize(problem, None, eps, "theorem2", solver, p_max=p_max, rtol=rtol,
                        **options)
    except InfeasibleError:
        return None
    try:
        return spectrum_at(t2.gamma)
    except InfeasibleError:
        return Candidate(t2.F, t2.gamma, "Theorem 2 solution (spectrum LMI at its gamma "
                         "not solved numerically)", t2.mode_norms, t2.lmi_margin)


def theorem2_certificate(problem, F, gamma, eps=None, solver="cvxopt", *,
                         p_max=DEFAULT_P_MAX, **solver_options):
    """Search a Theorem 2 certificate for a *given* gain F.

    With V = P F, LMIs (16)-(17) are linear in (P, ε): this asks whether some
    P ≻ 0 (and ε) proves ``‖T_ωe‖∞ < γ`` for this F, as the paper's Theorem 2
    would.  Useful to check a published gain, e.g. the paper's printed F.

    Returns
    -------
    Design
        ``method="theorem2"`` with the P, V = PF and ε found.

    Raises
    ------
    InfeasibleError
        No such P (the gain may still achieve a smaller norm: Theorem 2 is
        only sufficient).

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> d = ht.theorem2_certificate(ht.paper_example(), ht.PAPER_PRINTED["F"], 1.0, 0.25)
    >>> d.gamma
    1.0
    """
    gamma, eps, p_max, _ = _check_common(problem, gamma, eps, "theorem2", p_max, 1e-3)
    if gamma is None:
        raise ParameterError("gamma must be given to certify a gain")
    F = as_gain(F, problem)
    check_solver(solver, solver_options)
    t0 = time.perf_counter()
    pp, P, _, e, _ = _theorem2_problem(problem, gamma, eps, p_max, F=F)
    rec = solve(pp, solver, solver_options, gamma)
    if not rec.ok:
        raise InfeasibleError(f"no Theorem 2 certificate for this F at gamma={gamma:.6g}",
                              status=rec.status, hint="raise gamma or p_max, or let eps vary")
    Pv = value(P)
    ev = float(e.value) if eps is None else eps
    Vv = Pv @ F
    _, lmi_margin, norms = certify_theorem2(problem, Pv, Vv, ev, gamma)
    cand = Candidate(F, gamma, rec.status + " (given F)", norms, lmi_margin, Pv, Vv, ev)
    return design_from(problem, cand, "theorem2", p_max=p_max,
                       solve_time=time.perf_counter() - t0)
