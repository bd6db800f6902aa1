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

A certificate is: the LMI matrices, rebuilt in numpy from the returned
variables, hold with that margin; every decoupled mode is Schur stable; and the
exact per-mode H∞ norms (AB13DD) are below the certified γ.  A point that
fails any of these is never returned: :class:`InfeasibleError` (or its subclass
:class:`CertificateError`) is raised instead.

Solver options are passed per problem; cvxopt's global ``solvers.options``
(which PICOS clears and rewrites on every solve) is saved and restored around
each solve, so callers' settings are never changed.
"""

import contextlib
import time

import numpy as np

from . import lmi
from ._validation import as_choice, as_positive_float
from .exceptions import (CertificateError, InfeasibleError, NotDetectableError,
                         ParameterError, SolverNotInstalledError,
                         TheoremNotApplicableError)
from .modes import mode_norms

__all__ = ["synthesize", "Design", "certify_theorem2", "certify_spectrum",
           "theorem2_certificate",
           "DEFAULT_P_MAX", "CHECK_MARGIN"]

#: default bound on ‖P‖₂ (Theorem 2) and on ‖P_i‖₂, ‖G‖₂ (scaled spectrum LMI)
DEFAULT_P_MAX = 1e6
#: relative margin of the numpy re-check: λ_max(LMI) < -CHECK_MARGIN max(1, ‖P‖)
CHECK_MARGIN = 1e-9
METHODS = ("theorem2", "spectrum")
#: the γ search gives up above this level
GAMMA_CAP = 1e8
_HINT = ("raise gamma, try another eps (or eps=None to optimise it), raise p_max, "
         "and check that (C_tilde, A_hat) is detectable")


class Design:
    """A certified estimator gain.

    Attributes
    ----------
    F : ndarray, shape (n*m0, m_y)
    gamma : float
        The certified bound: every mode (hence the network, Theorem 1) has
        ``‖T‖∞ < gamma``.
    method : str
        "theorem2", "spectrum" or "tune".
    status : str
        The solver's status of the accepted solve, and how γ was found.
    mode_norms : ndarray
        Exact H∞ norm of every decoupled mode with this F.
    achieved_gamma : float
        ``max(mode_norms)``, the network's actual H∞ norm.
    P, V, eps : ndarray, ndarray, float or None
        Theorem 2's variables (None for other methods).
    p_norm, p_cond : float or None
        ``‖P‖₂`` and its condition number (largest over the P_i for spectrum).
    p_max : float or None
        The bound on the Lyapunov variables that was imposed.
    lmi_margin : float or None
        Largest eigenvalue of the strict LMI(s), normalised so that a
        certified design has ``lmi_margin < 0`` (``-λ_min`` for ≻ 0 LMIs).
    solve_time : float
        Wall-clock seconds spent in the design.
    iterations : int
        Number of feasibility solves.
    details : dict
        Method-specific data (G, W, P_i, the bisection history...).
    """

    def __init__(self, problem, F, gamma, method, status, norms, *, P=None, V=None,
                 eps=None, p_max=None, lmi_margin=None, solve_time=0.0, iterations=0,
                 details=None):
        self.problem = problem
        self.F = np.asarray(F, dtype=float)
        self.gamma = float(gamma)
        self.method = method
        self.status = status
        self.mode_norms = np.asarray(norms, dtype=float)
        self.achieved_gamma = float(np.max(self.mode_norms))
        self.P = P
        self.V = V
        self.eps = None if eps is None else float(eps)
        self.p_max = p_max
        self.lmi_margin = lmi_margin
        self.solve_time = float(solve_time)
        self.iterations = int(iterations)
        self.details = dict(details or {})
        mats = [P] if P is not None else list(self.details.get("P_i", []))
        if mats:
            self.p_norm = max(float(np.linalg.norm(M, 2)) for M in mats)
            self.p_cond = max(float(np.linalg.cond(M)) for M in mats)
        else:
            self.p_norm = self.p_cond = None

    @property
    def spectral_radius(self):
        """Largest spectral radius over the modes: the slowest decay rate of the
        tracking error (the H∞ norm does not see modes that ω does not excite)."""
        from .family import ModeFamily

        return float(np.max(ModeFamily(self.problem, self.F).spectral_radii()))

    def summary(self):
        """A dict of the headline numbers (JSON-friendly)."""
        return {"method": self.method, "gamma": self.gamma,
                "achieved_gamma": self.achieved_gamma, "status": self.status,
                "F": self.F.ravel().tolist(), "eps": self.eps, "p_norm": self.p_norm,
                "p_cond": self.p_cond, "p_max": self.p_max,
                "lmi_margin": self.lmi_margin, "solve_time": self.solve_time,
                "iterations": self.iterations,
                "spectral_radius": self.spectral_radius,
                "mode_norms": self.mode_norms.tolist()}

    def __repr__(self):
        return (f"Design(method={self.method!r}, gamma={self.gamma:.6g}, "
                f"achieved_gamma={self.achieved_gamma:.6g}, "
                f"F={np.array2string(self.F.ravel(), precision=5)}, "
                f"status={self.status!r})")


# -- solver plumbing ----------------------------------------------------------
@contextlib.contextmanager
def _cvxopt_options_preserved():
    """Restore cvxopt.solvers.options after PICOS has rewritten them."""
    try:
        import cvxopt.solvers as cvs
    except ImportError:
        yield
        return
    saved = dict(cvs.options)
    try:
        yield
    finally:
        cvs.options.clear()
        cvs.options.update(saved)


def _check_solver(solver, options):
    try:
        import picos
    except ImportError as exc:
        raise SolverNotInstalledError(
            "synthesize needs PICOS; install it with 'pip install picos'") from exc
    if not isinstance(solver, str):
        raise ParameterError(f"solver must be a solver name string, got {solver!r}")
    from picos.solvers import all_solvers

    known = set(all_solvers())
    if solver not in known:
        raise ParameterError(
            f"solver must be one of PICOS's solvers ({', '.join(sorted(known))}); "
            f"got {solver!r}")
    if solver not in picos.available_solvers():
        raise SolverNotInstalledError(
            f"solver {solver!r} is known to PICOS but not installed here; installed: "
            f"{', '.join(picos.available_solvers()) or 'none'}")
    reserved = {"solver", "verbosity"}
    bad = reserved & set(options)
    if bad:
        raise ParameterError(f"solver options may not set {sorted(bad)}: they are fixed")
    try:
        picos.Options(**options)
    except Exception as exc:
        raise ParameterError(f"unknown or invalid solver option: {exc}") from None


def _solve(pproblem, solver, options):
    """Solve a PICOS problem; return (ok, status text)."""
    import picos

    with _cvxopt_options_preserved():
        try:
            sol = pproblem.solve(solver=solver, verbosity=0, **options)
        except picos.SolutionFailure as exc:
            return False, f"no solution ({exc})"
        except (ArithmeticError, ValueError, ZeroDivisionError) as exc:
            # cvxopt's conelp can raise 'math domain error' on these LMIs
            return False, f"solver error: {type(exc).__name__}: {exc}"
    status = f"{sol.claimedStatus}/{sol.problemStatus}"
    ok = sol.claimedStatus in ("optimal", "feasible") or sol.problemStatus == "feasible"
    return ok, status


def _value(x):
    return np.atleast_2d(np.array(x.value, dtype=float))


def _margins(p_max):
    return 2.0 * CHECK_MARGIN * max(1.0, p_max)


# -- certificates ---------------------------------------------------------------
def _mode_certificate(problem, F, gamma):
    norms, _ = mode_norms(problem, F)
    if not np.all(np.isfinite(norms)):
        raise CertificateError("a decoupled mode is not Schur stable with this F",
                               status="mode check failed", hint=_HINT)
    if np.max(norms) > gamma * (1 + 1e-9):
        raise CertificateError(
            f"the largest mode norm {np.max(norms):.6g} exceeds the certified "
            f"gamma {gamma:.6g}", status="mode check failed", hint=_HINT)
    return norms


def certify_theorem2(problem, P, V, eps, gamma):
    """Re-check Theorem 2's LMIs in numpy; return ``(F, margin, mode_norms)``.

    Raises
    ------
    CertificateError
        An LMI fails its margin, P is not positive definite, a mode is not
        stable, or a mode norm exceeds γ.
    """
    P = 0.5 * (np.asarray(P, float) + np.asarray(P, float).T)
    V = np.asarray(V, float)
    scale = max(1.0, float(np.linalg.norm(P, 2)))
    m16, m17 = lmi.theorem2_lmis(lmi.NUMPY, problem, P, V, float(eps), 1.0 / gamma**2,
                                 gamma**2)
    top = lmi.max_eig(m16)
    low17 = lmi.min_eig(m17)
    if lmi.min_eig(P) <= 0 or top >= -CHECK_MARGIN * scale \
            or low17 <= CHECK_MARGIN * scale:
        raise CertificateError(
            f"Theorem 2 LMIs fail the numpy re-check at gamma={gamma:.6g}: "
            f"max eig (16) = {top:.3g}, min eig (17) = {low17:.3g}, "
            f"required margin {CHECK_MARGIN * scale:.3g}",
            status="certificate failed", hint=_HINT)
    F = np.linalg.solve(P, V)
    norms = _mode_certificate(problem, F, gamma)
    return F, max(top, -low17) / scale, norms


def certify_spectrum(problem, G, W, P_list, lams, gamma):
    """Re-check the spectrum LMIs in numpy; return ``(F, margin, mode_norms)``."""
    G = np.asarray(G, float)
    W = np.asarray(W, float)
    scale = max([1.0, float(np.linalg.norm(G, 2))]
                + [float(np.linalg.norm(Pi, 2)) for Pi in P_list])
    low = min(lmi.min_eig(lmi.spectrum_lmi(lmi.NUMPY, problem, G, W, Pi, lam, gamma))
              for Pi, lam in zip(P_list, lams))
    if low <= CHECK_MARGIN * scale:
        raise CertificateError(
            f"spectrum LMIs fail the numpy re-check at gamma={gamma:.6g}: min eig "
            f"{low:.3g}, required margin {CHECK_MARGIN * scale:.3g}",
            status="certificate failed", hint=_HINT)
    F = np.linalg.solve(G, W)
    norms = _mode_certificate(problem, F, gamma)
    return F, -low / scale, norms


# -- Theorem 2 ------------------------------------------------------------------
def _theorem2_problem(problem, gamma, eps, p_max, F=None):
    """PICOS problem for Theorem 2 at fixed γ (γ None: maximise μ = 1/γ²).

    With a given gain F, V = P F is not a variable (certificate of that F).
    """
    import picos as pc

    alg = lmi.picos_algebra()
    n, my = problem.order, problem.m_y
    delta = _margins(p_max)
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
    ok, status = _solve(pp, solver, options)
    if not ok:
        raise InfeasibleError(f"Theorem 2 LMIs have no solution at gamma={gamma:.6g}",
                              status=status, hint=_HINT)
    Pv, Vv = _value(P), _value(V)
    ev = float(e.value) if eps is None else eps
    F, margin, norms = certify_theorem2(problem, Pv, Vv, ev, gamma)
    return dict(F=F, gamma=gamma, status=status, norms=norms, P=Pv, V=Vv, eps=ev,
                lmi_margin=margin)


def _theorem2_stabilisable(problem, eps, p_max, solver, options):
    """Raise InfeasibleError when Theorem 2 fails even at γ = ∞ (μ = 0).

    At μ = 0 the LMI only asks for one Lyapunov matrix for every mode
    Â - (1-λ)FC̃ with |λ| <= λ0.  When that fails no γ can succeed, and the
    γ search would only climb to its cap.
    """
    pp, *_ = _theorem2_problem(problem, np.inf, eps, p_max)
    ok, status = _solve(pp, solver, options)
    if not ok:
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
    ok, status = _solve(pp, solver, options)
    if not ok or mu.value is None or float(mu.value) <= 0:
        raise InfeasibleError("Theorem 2's gamma-minimising SDP has no usable solution",
                              status=status, hint=_HINT)
    gamma = 1.0 / np.sqrt(float(mu.value))
    Pv, Vv = _value(P), _value(V)
    ev = float(e.value) if eps is None else eps
    F, margin, norms = certify_theorem2(problem, Pv, Vv, ev, gamma)
    return dict(F=F, gamma=gamma, status=status + " (single SDP)", norms=norms, P=Pv,
                V=Vv, eps=ev, lmi_margin=margin)


# -- spectrum design ---------------------------------------------------------------
def _spectrum_lams(problem, max_modes):
    from .modes import unique_eigenvalues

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
    delta = _margins(p_max)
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
    ok, status = _solve(pp, solver, options)
    if not ok:
        raise InfeasibleError(f"spectrum LMIs have no solution at gamma={gamma:.6g}",
                              status=status, hint=_HINT)
    Gv, Wv = _value(G), _value(W)
    P_list = [np.atleast_2d(np.array(Pi.value, dtype=float)) for Pi in Ps]
    F, margin, norms = certify_spectrum(problem, Gv, Wv, P_list, lams, gamma)
    return dict(F=F, gamma=gamma, status=status, norms=norms, lmi_margin=margin,
                details={"G": Gv, "W": Wv, "P_i": P_list, "lambdas": lams,
                         "affine_in_lambda": affine})


# -- γ search -------------------------------------------------------------------------
def _bisect(feasible_at, rtol, start=1.0, upper=None, max_solves=80):
    """Smallest certified γ: geometric bracketing, then bisection in log γ.

    ``feasible_at(γ)`` returns a result dict or raises InfeasibleError.
    ``upper``, if given, is an already-certified result used as the upper end.
    """
    history = []
    solves = 0

    def probe(g):
        nonlocal solves
        solves += 1
        try:
            res = feasible_at(g)
        except InfeasibleError as exc:
            history.append((g, False, exc.status))
            return None
        history.append((g, True, res["status"]))
        return res

    best, lo = upper, None
    hi = None if upper is None else upper["gamma"]
    if hi is None:
        g = start
        while solves < max_solves:
            res = probe(g)
            if res is not None:
                best, hi = res, g
                break
            lo, g = g, g * 8.0
            if g > GAMMA_CAP:
                break
        if hi is None:
            raise InfeasibleError(f"no certified gamma up to {GAMMA_CAP:g}",
                                  status=history[-1][2] if history else "", hint=_HINT)
    if lo is None:
        g = hi / 4.0
        while solves < max_solves and g > 1e-12:
            res = probe(g)
            if res is None:
                lo = g
                break
            best, hi = res, g
            g /= 4.0
        if lo is None:
            lo = 0.0
    while hi > 0 and lo > 0 and hi / lo - 1.0 > rtol and solves < max_solves:
        mid = np.sqrt(lo * hi)
        res = probe(mid)
        if res is None:
            lo = mid
        else:
            best, hi = res, mid
    best = dict(best)
    best["status"] = (f"{best['status']}; bisection: certified gamma {hi:.6g}, "
                      f"infeasible or uncertified at {lo:.6g}")
    best["iterations"] = solves
    best.setdefault("details", {})
    best["details"] = dict(best["details"], bisection=history, gamma_lower=lo)
    return best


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
               **solver_options):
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
    if isinstance(max_modes, bool) or not isinstance(max_modes, int) or max_modes < 2:
        raise ParameterError(f"max_modes must be an integer >= 2, got {max_modes!r}")
    _check_solver(solver, solver_options)
    t0 = time.perf_counter()
    if method == "theorem2":
        def at(g):
            return _theorem2_at(problem, g, eps, p_max, solver, solver_options)
        if gamma is not None:
            res = dict(at(gamma), iterations=1)
        elif route == "sdp":
            _theorem2_stabilisable(problem, eps, p_max, solver, solver_options)
            res = dict(_theorem2_sdp(problem, eps, p_max, solver, solver_options),
                       iterations=1)
        else:
            _theorem2_stabilisable(problem, eps, p_max, solver, solver_options)
            res = _bisect(at, rtol)
    else:
        def at(g):
            return _spectrum_at(problem, g, p_max, max_modes, solver, solver_options)
        if gamma is not None:
            res = dict(at(gamma), iterations=1)
        else:
            # Theorem 2's optimum is a valid upper end (lmi module docstring):
            # start there, so the spectrum design is never worse than Theorem 2.
            # When Theorem 2 has no solution at all, search on our own.
            try:
                t2 = synthesize(problem, None, eps, "theorem2", solver, p_max=p_max,
                                rtol=rtol, **solver_options)
            except InfeasibleError:
                upper = None
            else:
                try:
                    upper = at(t2.gamma)
                except InfeasibleError:
                    upper = dict(F=t2.F, gamma=t2.gamma, norms=t2.mode_norms,
                                 lmi_margin=t2.lmi_margin,
                                 status="Theorem 2 solution (spectrum LMI at its "
                                        "gamma not solved numerically)")
            res = _bisect(at, rtol, upper=upper)
    details = res.get("details", {})
    return Design(problem, res["F"], res["gamma"], method, res["status"], res["norms"],
                  P=res.get("P"), V=res.get("V"), eps=res.get("eps"), p_max=p_max,
                  lmi_margin=res.get("lmi_margin"),
                  solve_time=time.perf_counter() - t0,
                  iterations=res.get("iterations", 1), details=details)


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
    from ._validation import as_gain

    gamma, eps, p_max, _ = _check_common(problem, gamma, eps, "theorem2", p_max, 1e-3)
    if gamma is None:
        raise ParameterError("gamma must be given to certify a gain")
    F = as_gain(F, problem)
    _check_solver(solver, solver_options)
    t0 = time.perf_counter()
    pp, P, _, e, _ = _theorem2_problem(problem, gamma, eps, p_max, F=F)
    ok, status = _solve(pp, solver, solver_options)
    if not ok:
        raise InfeasibleError(f"no Theorem 2 certificate for this F at gamma={gamma:.6g}",
                              status=status, hint="raise gamma or p_max, or let eps vary")
    Pv = _value(P)
    ev = float(e.value) if eps is None else eps
    Vv = Pv @ F
    _, margin, norms = certify_theorem2(problem, Pv, Vv, ev, gamma)
    return Design(problem, F, gamma, "theorem2", status + " (given F)", norms, P=Pv, V=Vv,
                  eps=ev, p_max=p_max, lmi_margin=margin,
                  solve_time=time.perf_counter() - t0, iterations=1)
