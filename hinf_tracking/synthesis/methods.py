"""Synthesis of the estimator gain F: Theorem 2, and a less conservative design.

Two LMI methods (see :mod:`hinf_tracking.synthesis.lmi` for the LMIs themselves):

* ``method="theorem2"``: the paper's LMIs :ref:`(16)-(17) <eq-lmi-16>`, F = P⁻¹V.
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

Every candidate is certified (:mod:`hinf_tracking.synthesis.certificates`) before it is
accepted; a point that fails is never returned: :class:`InfeasibleError` (or
its subclass :class:`CertificateError`) is raised instead.  The γ search lives
in :mod:`hinf_tracking.synthesis.gamma_search`, the solver plumbing (options per problem,
cvxopt's global options never changed) in :mod:`hinf_tracking.synthesis.solvers`, the
result types in :mod:`hinf_tracking.synthesis.design`.

Decay rate (``radius=r``)
-------------------------
The H∞ bound does not see the modes that ω does not excite (on the paper's
example the leader's integrators), and the unconstrained optimum puts them
next to the unit circle: tracking then takes thousands of steps.
``radius=r`` (0 < r <= 1) adds, beside the bounded-real LMIs, a disk
(D-stability) LMI that proves every mode's spectral radius is below r; the
two share only the variables that define F, so the H∞ bound keeps its
meaning for the *unscaled* system (proofs in :mod:`hinf_tracking.synthesis.lmi`):

* ``method="spectrum"``: one disk LMI per eigenvalue (or affine in λ at the
  ends, like the bounded-real LMIs), each with its own Lyapunov matrix X_i
  and the common G, W;
* ``method="theorem2"``: the disk LMI for every ``|λ| <= λ0`` by the same
  S-procedure as (16), with Theorem 2's P (F = P⁻¹V forbids a separate
  Lyapunov matrix: the LMI would be bilinear) and its own multiplier ε_r.

The numpy re-check verifies the disk LMIs at the margin *and* the radius
directly (``ModeFamily.spectral_radii() <= r``).  When γ is minimised the
disk LMIs are first solved alone at γ = ∞: if they fail, no γ can succeed and
:class:`InfeasibleError` is raised at once.  At r = 1 the disk LMIs are
implied by the bounded-real ones, so the certified γ is the unconstrained
one (up to the bisection tolerance).

Robust to the graph (``lambda_range=(a, b)``)
---------------------------------------------
A gain certified for *every* undirected graph whose D̆ spectrum lies in
[a, b] (-1 < a <= b < 1; a graph's interval is
:attr:`TrackingProblem.spectral_interval`).  The mode matrix and the
bounded-real LMI are affine in λ, so ``method="spectrum"`` imposes the LMI
with ``P(λ) = P0 + λP1`` (and ``X(λ) = X0 + λX1`` for the radius) at λ = a
and λ = b only: at any λ = (1-t)a + tb the LMI matrix is the convex
combination ``(1-t)M(a) + tM(b) ≻ 0``.  ``method="theorem2"`` uses
``λ0 = max(|a|, |b|)``, which covers [-λ0, λ0] ⊇ [a, b].  The problem's own graph
must lie in [a, b] (its modes are certified too).  The re-check: the LMIs at
both ends in numpy (the proof), and the exact norm curve ``g(λ)``
(``ModeFamily.curve``) on a grid of :data:`RANGE_GRID` points of [a, b] below
γ, with the spectral radii below r, as a sanity check.

The spectrum route's warm start
-------------------------------
When γ is minimised with ``method="spectrum"``, the search by default first
runs Theorem 2's whole γ bisection and uses its optimum as the upper end of
its own search (Theorem 2's solution maps to a spectrum solution at the same
γ, see :mod:`hinf_tracking.synthesis.lmi`): the spectrum design is then never worse than
Theorem 2, at the price of Theorem 2's solves.  ``warm_start=False`` skips it.
With ``radius`` or ``lambda_range`` the warm start is Theorem 2 with the same
constraints, still a valid upper end: Theorem 2's (P, V) maps to
``G = P_i = X_i = P``, ``W = V`` (``P0 = P, P1 = 0`` in the affine form), and
its disk LMI for all ``|λ| <= λ0`` gives ``r²P - A_λᵀPA_λ ≻ 0``, which is each
spectrum disk LMI after the Schur complement.

The disk LMIs are Chilali and Gahinet's D-stability regions (IEEE Trans.
Automatic Control 41(3), 1996), written in the slack form of de Oliveira,
Geromel and Bernussou for the spectrum design (references in
:func:`synthesize` and :mod:`hinf_tracking.synthesis.lmi`).
"""

from ..core.problem import as_problem
from .certificates import certify_spectrum, certify_theorem2
from .design import Design
from .gamma_search import GAMMA_CAP
from .lmi_design import (DEFAULT_P_MAX, RANGE_GRID, certify_spectrum_constrained,
                         certify_theorem2_constrained, lmi_synthesize, theorem2_certificate)
from .solvers import CHECK_MARGIN

__all__ = ["synthesize", "theorem2_certificate", "Design", "certify_theorem2",
           "certify_spectrum", "certify_theorem2_constrained",
           "certify_spectrum_constrained", "DEFAULT_P_MAX", "CHECK_MARGIN", "GAMMA_CAP",
           "RANGE_GRID"]


def synthesize(problem, gamma=None, eps=None, method="theorem2", solver="cvxopt", *,
               p_max=DEFAULT_P_MAX, rtol=1e-3, route="bisection", max_modes=50,
               warm_start=True, time_limit=None, radius=None, lambda_range=None,
               balance=False, string_stable=False, **solver_options):
    """Design the estimator gain F with a certificate.

    Parameters
    ----------
    problem : TrackingProblem
    gamma : float, optional
        The H∞ level.  Given: a feasibility problem at that level.  None:
        minimise γ.
    eps : float, optional
        Theorem 2's ε.  None: ε is a decision variable too.  Ignored by
        ``method="spectrum"``.  (With a `radius`, the disk LMI's own
        multiplier ε_r is always a decision variable.)
    method : {"theorem2", "spectrum", "disk", "auto"}
        "auto": the affordable routes at this leader order within
        `time_limit` (default 60 s), LMI gains and Riccati starts tuned, the
        best certified design returned (:func:`hinf_tracking.tuning.auto.design_auto`;
        `gamma`, `eps`, the LMI options and constraints are then not used).
        On a directed follower graph "auto" runs the directed routes
        (:func:`hinf_tracking.directed.auto.directed_auto`).  "disk": the
        Θ-weighted disk design of :mod:`hinf_tracking.directed.design`, for
        any follower graph (uses `solver`, `p_max` and `string_stable` only).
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
        returned (its status says so).  A solve still running at the limit is
        stopped (run in a child process, :func:`hinf_tracking.synthesis.solvers.deadline`),
        so the call returns or raises within about `time_limit` seconds.
    balance : bool, optional
        Solve the LMIs for the leader balanced by a diagonal similarity and
        certify the mapped solution in the original coordinates
        (:mod:`hinf_tracking.synthesis.scaling`); unconstrained designs only.
    radius : float, optional
        0 < r <= 1: every mode's spectral radius is certified below r (the
        tracking error decays at least like r^k), by disk LMIs beside the
        bounded-real ones (module docstring).  None: stability only.
    lambda_range : (float, float), optional
        (a, b) with -1 < a <= b < 1 covering ``problem.spectral_interval``:
        the gain is certified for every undirected graph whose D̆ spectrum
        lies in [a, b] (same leader, sensing, output and h-scaled weights).
        With ``method="spectrum"`` it replaces the per-eigenvalue LMIs by the
        affine-in-λ form at a and b (`max_modes` is then not used).
    string_stable : bool, optional
        ``method="disk"``: minimise the per-link transfer norm too
        (:func:`hinf_tracking.directed.design.disk_synthesize`).
    **solver_options
        PICOS options for this problem only (e.g. ``rel_prim_fsb_tol=1e-8``).

    Returns
    -------
    Design or DirectedDesign
        A :class:`~hinf_tracking.directed.design.DirectedDesign` for
        ``method="disk"``, and for "auto" on a directed follower graph.
        With `radius` or `lambda_range`, ``details`` also holds ``radius``,
        ``lambda_range``, ``certified_radius`` (the largest mode spectral
        radius), ``range_grid_max_norm`` (the exact norm curve's maximum on
        the grid of [a, b]), the disk LMIs' ``X_i`` (spectrum) or
        ``eps_radius`` (Theorem 2).

    Raises
    ------
    ParameterError
        gamma or eps <= 0, an unknown method, route, solver or option,
        ``max_modes < 2``, a radius outside (0, 1], a lambda_range outside
        (-1, 1), with a > b, or that does not cover the problem's own spectrum.
    InputTypeError
        `problem` is not a TrackingProblem; `method`, `route` or `solver` is
        not a string; `max_modes` is not an integer, `warm_start` not a bool;
        a `radius` that is not a real number or a `lambda_range` that is not
        a pair of real numbers.
    NotDetectableError
        (C̃, Â) is not detectable.
    TheoremNotApplicableError
        "theorem2" or "spectrum" on a directed follower graph.
    SolverNotInstalledError
        PICOS or the requested solver is missing.
    InfeasibleError
        No certified solution (carries the solver status and a hint); with a
        radius that the LMIs cannot reach at any γ, at once (module docstring).

    See Also
    --------
    hinf_tracking.tune : Minimise the exact network norm over F from a start.
    hinf_tracking.single_mode_lower_bound : A γ that no gain can beat (``Design.lower_bound``).
    hinf_tracking.theorem2_certificate : Theorem 2's LMIs for a given F.
    hinf_tracking.tradeoff : Certified and achieved γ against the decay radius.

    References
    ----------
    .. [1] G. Wen and V. Ugrinovskii, CDC 2013, Theorem 2.
    .. [2] de Oliveira, Geromel and Bernussou, Int. J. Control 75(9), 2002.
    .. [3] Chilali and Gahinet, IEEE Trans. Automatic Control 41(3), 1996.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> d = ht.synthesize(ht.paper_example(), gamma=1.0, eps=0.25)
    >>> d.achieved_gamma < d.gamma == 1.0
    True

    Every mode's spectral radius below 0.95 (the error decays at least like
    0.95^k; the unconstrained optimum leaves a mode at 0.9987):

    >>> d = ht.synthesize(ht.paper_example(), gamma=1.0, method="spectrum", radius=0.95)
    >>> bool(d.spectral_radius < 0.95 and d.achieved_gamma < 1.0)
    True
    """
    if isinstance(method, str) and method == "disk":
        from ..directed.design import disk_synthesize

        return disk_synthesize(problem, string_stable=string_stable, p_max=p_max,
                               solver=solver)
    if isinstance(method, str) and method == "auto" and not as_problem(problem).is_undirected:
        from ..directed.auto import directed_auto

        return directed_auto(problem, 60.0 if time_limit is None else time_limit, solver)
    if isinstance(method, str) and method == "auto":
        from ..tuning.auto import design_auto

        return design_auto(problem, 60.0 if time_limit is None else time_limit, solver,
                           radius=radius)
    return lmi_synthesize(problem, gamma, eps, method, solver, p_max=p_max, rtol=rtol,
                          route=route, max_modes=max_modes, warm_start=warm_start,
                          time_limit=time_limit, radius=radius, lambda_range=lambda_range,
                          balance=balance, **solver_options)
