"""The LMI designs of :func:`hinf_tracking.synthesize`: Theorem 2 and the spectrum LMIs.

What they solve, the margins and the re-checks are the module docstring of
:mod:`hinf_tracking.synthesis.methods`; the LMIs themselves are
:mod:`hinf_tracking.synthesis.lmi`, the re-checks with a radius or a λ range
:mod:`._constrained_checks`.  ``synthesize`` dispatches here
(``method="theorem2"`` or ``"spectrum"``) or to :mod:`hinf_tracking.tuning.auto`
(``"auto"``), which calls :func:`lmi_synthesize` for its LMI routes, so the two
never import each other.
"""

import time

import numpy as np

from . import lmi
from .._validation import as_flag, as_int_in_range, as_positive_float, as_radius, as_str_choice
from ..core.problem import as_gain, as_lambda_range, as_problem, require_undirected
from ..exceptions import InfeasibleError, NotDetectableError, ParameterError
from ._constrained_checks import (RANGE_GRID, certify_spectrum_constrained,
                                  certify_theorem2_constrained, range_lambda0)
from .certificates import HINT, certify_spectrum, certify_theorem2
from .design import Candidate, design_from
from .gamma_search import bisect_gamma
from .solvers import check_solver, deadline, margin, solve, value

# check_common, theorem2_stabilisable and spectrum_stabilisable are internal API
# (used by tradeoff), not in __all__
__all__ = ["lmi_synthesize", "theorem2_certificate", "certify_theorem2_constrained",
           "certify_spectrum_constrained", "DEFAULT_P_MAX", "METHODS", "RANGE_GRID"]

#: default bound on ‖P‖₂ (Theorem 2) and on ‖P_i‖₂, ‖G‖₂ (scaled spectrum LMI)
DEFAULT_P_MAX = 1e6
METHODS = ("theorem2", "spectrum")


def _constraint_text(radius, lambda_range):
    parts = []
    if radius is not None:
        parts.append(f"radius={radius:.6g}")
    if lambda_range is not None:
        parts.append(f"lambda_range=({lambda_range[0]:.6g}, {lambda_range[1]:.6g})")
    return "" if not parts else " (" + ", ".join(parts) + ")"


def _solve_at(pp, solver, options, gamma, what, radius, lambda_range):
    """Solve the LMIs `what` at γ: the solver record, or InfeasibleError naming the
    constraints when they have no solution."""
    rec = solve(pp, solver, options, gamma)
    if not rec.ok:
        raise InfeasibleError(f"{what}{_constraint_text(radius, lambda_range)} "
                              f"have no solution at gamma={gamma:.6g}",
                              status=rec.status, hint=HINT)
    return rec


# -- Theorem 2 ------------------------------------------------------------------
def _theorem2_problem(problem, gamma, eps, p_max, F=None, radius=None, lam0=None):
    """PICOS problem for Theorem 2 at fixed γ (γ None: maximise μ = 1/γ²).

    With a given gain F, V = P F is not a variable (certificate of that F).
    With `radius`, the disk LMI (own multiplier ε_r) is added; `lam0`
    replaces the problem's λ0.  Returns ``(pp, P, V, eps, mu, eps_r)``.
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
                                 None if gamma is None or np.isinf(gamma) else gamma**2,
                                 lam0=lam0)
    pp.add_constraint(m16 << -delta * np.eye(m16.shape[0]))
    pp.add_constraint(m17 >> delta * np.eye(m17.shape[0]))
    pp.add_constraint(P >> delta * np.eye(n))
    pp.add_constraint(P << p_max * np.eye(n))
    if eps is None:
        pp.add_constraint(e >= delta)
    er = None
    if radius is not None:
        er = pc.RealVariable("eps_r")
        mr = lmi.theorem2_radius_lmi(alg, problem, P, V, er, radius, lam0)
        pp.add_constraint(mr << -delta * np.eye(mr.shape[0]))
        pp.add_constraint(er >= delta)
    if gamma is None:
        pp.add_constraint(mu >= 0)
        pp.set_objective("max", mu)
    else:
        pp.set_objective("find")
    return pp, P, V, e, mu, er


def _theorem2_candidate(problem, P, V, e, er, eps, gamma, status, seconds, radius,
                        lambda_range):
    """Certify a Theorem 2 solution; the unconstrained route is unchanged."""
    Pv, Vv = value(P), value(V)
    ev = float(e.value) if eps is None else eps
    details = {"solve_seconds": seconds}
    if radius is None and lambda_range is None:
        F, lmi_margin, norms = certify_theorem2(problem, Pv, Vv, ev, gamma)
    else:
        erv = None if er is None else float(er.value)
        F, lmi_margin, norms, info = certify_theorem2_constrained(
            problem, Pv, Vv, ev, gamma, radius=radius, eps_r=erv,
            lambda_range=lambda_range)
        details.update(info, radius=radius, lambda_range=lambda_range, eps_radius=erv,
                       lambda0_used=(problem.lambda0 if lambda_range is None
                                     else range_lambda0(lambda_range)))
    return Candidate(F, gamma, status, norms, lmi_margin, Pv, Vv, ev, details)


def _theorem2_at(problem, gamma, eps, p_max, solver, options, radius=None,
                 lambda_range=None):
    pp, P, V, e, _, er = _theorem2_problem(problem, gamma, eps, p_max, radius=radius,
                                           lam0=range_lambda0(lambda_range))
    rec = _solve_at(pp, solver, options, gamma, "Theorem 2 LMIs", radius, lambda_range)
    return _theorem2_candidate(problem, P, V, e, er, eps, gamma, rec.status, rec.seconds,
                               radius, lambda_range)


def theorem2_stabilisable(problem, eps, p_max, solver, options, radius=None,
                          lambda_range=None):
    """Raise InfeasibleError when Theorem 2 fails even at γ = ∞ (μ = 0).

    At μ = 0 the LMI only asks for one Lyapunov matrix for every mode
    Â - (1-λ)FC̃ with ``|λ| <= λ0`` (and, with a radius, the disk LMI).  When that
    fails no γ can succeed, and the γ search would only climb to its cap.
    """
    lam0 = range_lambda0(lambda_range)
    pp, *_ = _theorem2_problem(problem, np.inf, eps, p_max, radius=radius, lam0=lam0)
    rec = solve(pp, solver, options, np.inf)
    status = rec.status
    if not rec.ok and status.startswith("time limit"):
        raise InfeasibleError(
            "Theorem 2's stabilisability solve (mu = 1/gamma^2 = 0) did not finish "
            f"within the time limit ({rec.seconds:.1f} s); nothing was decided",
            status=status, hint="raise time_limit, or use tune / method='auto'")
    if not rec.ok:
        lam0 = problem.lambda0 if lam0 is None else lam0
        extra = "" if radius is None else (
            f" that also proves every mode's spectral radius < radius = {radius:.6g}")
        raise InfeasibleError(
            "Theorem 2's LMI is infeasible for every gamma (even at mu = 1/gamma^2 "
            f"= 0): no common Lyapunov matrix{extra} exists for all |lambda| <= "
            f"lambda0 = {lam0:.6g}", status=status,
            hint="lambda0 close to 1 asks for a gain margin the leader may not allow; "
                 "try eps=None, a larger p_max, method='spectrum' (which uses the "
                 "actual eigenvalues), a larger h or stronger pinning"
                 + ("" if radius is None else ", or a larger radius"))


def _theorem2_sdp(problem, eps, p_max, solver, options, radius=None, lambda_range=None):
    """The single-SDP route: maximise μ = 1/γ², then certify at that γ."""
    pp, P, V, e, mu, er = _theorem2_problem(problem, None, eps, p_max, radius=radius,
                                            lam0=range_lambda0(lambda_range))
    rec = solve(pp, solver, options)
    if not rec.ok or mu.value is None or float(mu.value) <= 0:
        raise InfeasibleError("Theorem 2's gamma-minimising SDP has no usable solution",
                              status=rec.status, hint=HINT)
    gamma = 1.0 / np.sqrt(float(mu.value))
    return _theorem2_candidate(problem, P, V, e, er, eps, gamma,
                               rec.status + " (single SDP)", rec.seconds, radius,
                               lambda_range)


# -- spectrum design ---------------------------------------------------------------
def _spectrum_lams(problem, max_modes, lambda_range=None):
    from ..analysis.family import unique_eigenvalues

    if lambda_range is not None:
        a, b = lambda_range
        return (np.array([a]), False) if a == b else (np.array([a, b]), True)
    from ..spectral.spectral_norm import spectrum_route

    if spectrum_route(problem) is None:          # every eigenvalue is affordable
        unique, _ = unique_eigenvalues(np.real(problem.eigenvalues), 1e-9)
        if unique.size <= max_modes:
            return unique, False
    # the affine-in-λ form needs only the ends of the spectrum
    lo, hi = problem.lambda_extremes
    return np.array([lo, hi]), True


def _symmetric_family(pc, name, n, lams, affine):
    """One symmetric n x n matrix per λ: ``name0 + λ name1`` when `affine` (the LMIs
    are affine in λ), else the variables ``name0, name1, ...``, one per λ."""
    if affine:
        V0, V1 = pc.SymmetricVariable(f"{name}0", n), pc.SymmetricVariable(f"{name}1", n)
        return [V0 + float(lam) * V1 for lam in lams]
    return [pc.SymmetricVariable(f"{name}{k}", n) for k in range(lams.size)]


def _spectrum_problem(problem, gamma, p_max, lams, affine, radius):
    """PICOS problem of the spectrum design at γ (``inf``: stability only).

    Returns ``(pp, G, W, Ps, Xs)``; Xs is empty without a radius.
    """
    import picos as pc

    alg = lmi.picos_algebra()
    n, my = problem.order, problem.m_y
    delta = margin(p_max)
    bound = p_max
    pp = pc.Problem()
    G = pc.RealVariable("G", (n, n))
    W = pc.RealVariable("W", (n, my))
    Ps = _symmetric_family(pc, "P", n, lams, affine)
    for Pi, lam in zip(Ps, lams):
        M = lmi.spectrum_lmi(alg, problem, G, W, Pi, float(lam), gamma)
        pp.add_constraint(M >> delta * np.eye(M.shape[0]))
        pp.add_constraint(Pi << bound * np.eye(n))
    pp.add_constraint(pc.block([[bound * np.eye(n), G], [G.T, bound * np.eye(n)]])
                      >> 0)
    Xs = []
    if radius is not None:
        Xs = _symmetric_family(pc, "X", n, lams, affine)
        for X, lam in zip(Xs, lams):
            M = lmi.spectrum_radius_lmi(alg, problem, G, W, X, float(lam), radius)
            pp.add_constraint(M >> delta * np.eye(M.shape[0]))
            pp.add_constraint(X << bound * np.eye(n))
    pp.set_objective("find")
    return pp, G, W, Ps, Xs


def _spectrum_at(problem, gamma, p_max, max_modes, solver, options, radius=None,
                 lambda_range=None):
    lams, affine = _spectrum_lams(problem, max_modes, lambda_range)
    pp, G, W, Ps, Xs = _spectrum_problem(problem, gamma, p_max, lams, affine, radius)
    rec = _solve_at(pp, solver, options, gamma, "spectrum LMIs", radius, lambda_range)
    Gv, Wv = value(G), value(W)
    P_list = [value(Pi) for Pi in Ps]
    details = {"G": Gv, "W": Wv, "P_i": P_list, "lambdas": lams,
               "affine_in_lambda": affine, "solve_seconds": rec.seconds}
    if radius is None and lambda_range is None:
        F, lmi_margin, norms = certify_spectrum(problem, Gv, Wv, P_list, lams, gamma)
    else:
        X_list = [value(X) for X in Xs]
        F, lmi_margin, norms, info = certify_spectrum_constrained(
            problem, Gv, Wv, P_list, lams, gamma, radius=radius,
            X_list=X_list or None, lambda_range=lambda_range)
        details.update(info, X_i=X_list, radius=radius, lambda_range=lambda_range)
    return Candidate(F, gamma, rec.status, norms, lmi_margin, details=details)


def spectrum_stabilisable(problem, p_max, max_modes, solver, options, radius,
                          lambda_range):
    """Raise InfeasibleError when the spectrum LMIs (with a radius or a λ range)
    fail even at γ = ∞: then they fail at every γ (a finite γ only adds the
    positive term CᵀC/γ² to what the LMI must dominate)."""
    lams, affine = _spectrum_lams(problem, max_modes, lambda_range)
    pp, *_ = _spectrum_problem(problem, np.inf, p_max, lams, affine, radius)
    rec = solve(pp, solver, options, np.inf)
    if not rec.ok:
        what = []
        if radius is not None:
            what.append(f"every mode's spectral radius < radius = {radius:.6g}")
        if lambda_range is not None:
            what.append(f"stability for every lambda in [{lambda_range[0]:.6g}, "
                        f"{lambda_range[1]:.6g}]")
        raise InfeasibleError(
            "the spectrum LMIs are infeasible for every gamma (even at gamma = inf): "
            "no gain F is found that proves " + " and ".join(what), status=rec.status,
            hint="a larger radius (the leader's dynamics and the spread of 1 - lambda "
                 "bound how fast every mode can decay), a narrower lambda_range, or "
                 "a larger p_max")


def check_common(problem, gamma, eps, method, p_max, rtol, *, what=None):
    """The checks shared by :func:`synthesize` and :func:`theorem2_certificate`.

    `what` names the caller in the undirected-graph message (default
    ``synthesize(method=...)``).
    """
    problem = as_problem(problem)
    as_str_choice(method, "method", METHODS)
    gamma = as_positive_float(gamma, "gamma", allow_none=True)
    eps = as_positive_float(eps, "eps", allow_none=True)
    p_max = as_positive_float(p_max, "p_max")
    rtol = as_positive_float(rtol, "rtol")
    require_undirected(problem, f"synthesize(method={method!r})" if what is None else what,
                       hint="for a directed graph use method='disk' or method='auto' "
                            "(hinf_tracking.directed)")
    if not problem.is_detectable:
        raise NotDetectableError(
            "(C_tilde, A_hat) must be detectable for any gain F to stabilise the "
            "modes (PBH test failed): change E or the leader's partition")
    return gamma, eps, p_max, rtol


def lmi_synthesize(problem, gamma=None, eps=None, method="theorem2", solver="cvxopt", *,
               p_max=DEFAULT_P_MAX, rtol=1e-3, route="bisection", max_modes=50,
               warm_start=True, time_limit=None, radius=None, lambda_range=None,
               balance=False, **solver_options):
    """The LMI builder behind :func:`hinf_tracking.synthesize` for ``method="theorem2"``
    and ``"spectrum"`` (same parameters; ``"auto"`` is not one of its methods).

    :func:`hinf_tracking.tuning.auto.design_auto` calls this, not ``synthesize``, so that
    the dispatcher and the automatic route do not import each other.
    """
    gamma, eps, p_max, rtol = check_common(problem, gamma, eps, method, p_max, rtol)
    as_str_choice(route, "route", ("bisection", "sdp"))
    max_modes = as_int_in_range(max_modes, "max_modes", 2, np.inf)
    warm_start = as_flag(warm_start, "warm_start")
    time_limit = as_positive_float(time_limit, "time_limit", allow_none=True)
    radius = as_radius(radius, allow_none=True)
    lambda_range = as_lambda_range(problem, lambda_range)
    extra = dict(radius=radius, lambda_range=lambda_range)
    constrained = radius is not None or lambda_range is not None
    if as_flag(balance, "balance"):
        if constrained:
            raise ParameterError("balance=True is available for the unconstrained designs "
                                 "only (radius and lambda_range must be None)")
        from .scaling import balanced_synthesize

        return balanced_synthesize(problem, lambda scaled, factor: lmi_synthesize(
            scaled, gamma, eps, method, solver, p_max=p_max * factor, rtol=rtol, route=route,
            max_modes=max_modes, warm_start=warm_start, time_limit=time_limit,
            **solver_options), method)
    check_solver(solver, solver_options)
    t0 = time.perf_counter()
    # a solve still running at the time limit is stopped (solvers.deadline)
    with deadline(time_limit):
        cand, solves = _route(problem, gamma, eps, method, solver, solver_options, p_max,
                              rtol, route, max_modes, warm_start, time_limit, extra,
                              constrained)
    return design_from(problem, cand, method, p_max=p_max,
                       solve_time=time.perf_counter() - t0, iterations=solves)


def _route(problem, gamma, eps, method, solver, solver_options, p_max, rtol, route,
           max_modes, warm_start, time_limit, extra, constrained):
    """The γ search (or one feasibility solve) of one method: ``(candidate, solves)``."""
    if method == "theorem2":
        def at(g):
            return _theorem2_at(problem, g, eps, p_max, solver, solver_options, **extra)
    else:
        def at(g):
            return _spectrum_at(problem, g, p_max, max_modes, solver, solver_options,
                                **extra)
    if gamma is not None:
        return at(gamma), 1
    upper = None
    if method == "theorem2":
        theorem2_stabilisable(problem, eps, p_max, solver, solver_options, **extra)
        if route == "sdp":
            return _theorem2_sdp(problem, eps, p_max, solver, solver_options, **extra), 1
    else:
        if constrained:
            spectrum_stabilisable(problem, p_max, max_modes, solver, solver_options, **extra)
        if warm_start:
            upper = _theorem2_upper(problem, eps, p_max, rtol, solver, solver_options, at,
                                    **extra)
    search = bisect_gamma(at, rtol, upper=upper, time_limit=time_limit)
    return search.best, search.solves


def _theorem2_upper(problem, eps, p_max, rtol, solver, options, spectrum_at, radius=None,
                    lambda_range=None):
    """The spectrum search's warm start: Theorem 2's optimum (see module docstring).

    Theorem 2's optimum is a valid upper end (lmi module docstring), so the
    spectrum design is never worse than Theorem 2.  When Theorem 2 has no
    solution at all, the spectrum search starts on its own (None).  With a
    radius or a λ range, Theorem 2 is solved with the same constraints.
    """
    try:
        t2 = lmi_synthesize(problem, None, eps, "theorem2", solver, p_max=p_max, rtol=rtol,
                        radius=radius, lambda_range=lambda_range, **options)
    except InfeasibleError:
        return None
    try:
        return spectrum_at(t2.gamma)
    except InfeasibleError:
        details = {k: t2.details[k] for k in ("radius", "lambda_range", "certified_radius",
                                              "range_grid_max_norm") if k in t2.details}
        return Candidate(t2.F, t2.gamma, "Theorem 2 solution (spectrum LMI at its gamma "
                         "not solved numerically)", t2.mode_norms, t2.lmi_margin,
                         details=details)


def theorem2_certificate(problem, F, gamma, eps=None, solver="cvxopt", *,
                         p_max=DEFAULT_P_MAX, **solver_options):
    """Search a Theorem 2 certificate for a *given* gain F.

    With V = P F, LMIs :ref:`(16)-(17) <eq-lmi-16>` are linear in (P, ε): this asks whether some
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

    See Also
    --------
    hinf_tracking.synthesize : Solve LMIs (16)-(17) for F.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> d = ht.theorem2_certificate(ht.paper_example(), ht.PAPER_PRINTED["F"], 1.0, 0.25)
    >>> d.gamma
    1.0
    """
    gamma, eps, p_max, _ = check_common(problem, gamma, eps, "theorem2", p_max, 1e-3,
                                         what="theorem2_certificate")
    if gamma is None:
        raise ParameterError("gamma must be given to certify a gain")
    F = as_gain(F, problem)
    check_solver(solver, solver_options)
    t0 = time.perf_counter()
    pp, P, _, e, _, _ = _theorem2_problem(problem, gamma, eps, p_max, F=F)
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
