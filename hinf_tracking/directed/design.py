"""Certified designs for directed follower graphs: the disk LMI.

``disk_synthesize`` solves the local LMI of :mod:`hinf_tracking.directed.disk`
with ``V = P F`` as a variable (Schur complement: linear in P, V, T and γ²),

    [[P, P A_c, V, P B̂ω], [·, P - CᵀC - r² C̃ᵀ T C̃, 0, 0], [·, 0, T, 0],
     [·, 0, 0, γ² I]] ≻ 0,   P A_c = P Â - (1 - c) V C̃,

for each candidate disk (c, r, Θ), sets ``F = P⁻¹V`` and re-certifies F in
numpy (:func:`~hinf_tracking.directed.certificate.certify_disk`, which also returns
the smallest γ the matrices prove).  The certified network bound is
``γ √cond(Θ)``, valid for *this* graph.  With ``string_stable=True`` the
largest per-link transfer norm (:mod:`hinf_tracking.directed.links`) is then
minimised from the disk design and γ re-certified for the new gain, over every
candidate disk; the link norm is measured (AB13DD), not certified below 1, and
only `link_tol` makes a bound on it a condition (with an integrator in the
leader, 1 is its infimum: the paper's leader gave 1.001-1.07 in a review).

The achieved norm of every returned gain is measured on the stacked network
(:func:`~hinf_tracking.directed.norm.directed_network_norm`) and is never above
the certified γ (a design whose measurement contradicts its certificate is
refused with :class:`CertificateError`).
"""

import time
from dataclasses import dataclass, field

import numpy as np

from .._validation import as_flag, as_positive_float, as_radius
from ..core.problem import as_problem
from ..exceptions import CertificateError, InfeasibleError
from ..lti.stability import is_detectable
from .certificate import (P_MAX_LADDER, certify_disk, disk_certificate, local_q,
                          local_variables, solve_local)
from .disk import candidate_disks
from .links import largest_link_norm, link_norms
from .norm import directed_network_norm
from .stability import directed_stability

__all__ = ["DirectedDesign", "disk_synthesize", "certified_design", "LINK_SLACK"]

#: relative slack on the smallest link norm found, for the string-stable tuning
LINK_SLACK = 1e-3


@dataclass(frozen=True)
class DirectedDesign:
    """A gain for a directed follower graph with a certified network bound.

    Attributes
    ----------
    problem : TrackingProblem
    F : ndarray
    gamma : float
        Proven bound on the network norm ``‖T_ωe‖∞`` (disk certificate, or the
        upper end of an exact network norm: AB13DD's value times ``1 + 2 tol``
        on the direct and periodic routes, the proven end on the sparse and
        platoon routes).
    achieved : DirectedNorm
        The measured network norm (exact, or a proven bracket).
    method : str
        "disk", "disk (string stable)", "tune" or "auto".
    status : str
    certificate : DiskCertificate or None
    links : list of dict
        :func:`~hinf_tracking.directed.links.link_norms` of F.
    solve_time : float
    details : dict
    """

    problem: object
    F: np.ndarray
    gamma: float
    achieved: object
    method: str
    status: str
    certificate: object
    links: list
    solve_time: float
    details: dict = field(default_factory=dict)

    @property
    def achieved_gamma(self):
        """The measured network norm (the lower end when only a bracket is known)."""
        return float(self.achieved.lower)

    @property
    def spectral_radius(self):
        """Largest spectral radius over the modes: the slowest decay rate of the error."""
        return float(directed_stability(self.problem, self.F).spectral_radius)

    @property
    def link_norm(self):
        """The largest per-link transfer norm (0 without follower links)."""
        return largest_link_norm(self.links)

    def summary(self):
        """A dict of the headline numbers (JSON-friendly)."""
        cert = self.certificate
        return {"method": self.method, "gamma": self.gamma,
                "achieved_gamma": self.achieved_gamma, "achieved_kind": self.achieved.kind,
                "achieved_upper": self.achieved.upper, "status": self.status,
                "F": self.F.ravel().tolist(), "link_norm": self.link_norm,
                "spectral_radius": self.spectral_radius,
                "disk": None if cert is None else {
                    "center": cert.disk.center, "radius": cert.disk.radius,
                    "cond_theta": cert.disk.cond, "theta": cert.disk.label,
                    "gamma_local": cert.gamma_local},
                "solve_time": self.solve_time}

    def __repr__(self):
        return (f"DirectedDesign(method={self.method!r}, gamma={self.gamma:.6g}, "
                f"achieved_gamma={self.achieved_gamma:.6g}, "
                f"F={np.array2string(self.F.ravel(), precision=5)})")


def _synthesis_sdp(problem, disk, p_max, solver):
    """(P, V, T, S) of the disk synthesis LMI with γ² minimised, or None."""
    import picos as pc

    from ..synthesis.solvers import margin, value

    n, my, mw = problem.order, problem.m_y, problem.m_w
    P = pc.SymmetricVariable("P", n)
    V = pc.RealVariable("V", (n, my))
    T, S, g = local_variables(problem, disk)
    K = pc.Constant
    PAc = P * K(problem.leader_A) - (1.0 - disk.center) * V * K(problem.C_tilde)
    PG = pc.block([[PAc, V, P * K(problem.B_hat_w)]])
    Q = local_q(problem, disk, P, T, S, g)
    pp = pc.Problem()
    pp.add_constraint(pc.block([[P, PG], [PG.T, Q]]) >> margin(p_max) * np.eye(2 * n + my + mw))
    if not solve_local(pp, P, T, S, g, p_max, solver):
        return None
    return [None if x is None else value(x) for x in (P, V, T, S)]


def _one_disk(problem, disk, p_max, solver):
    """The certificate of the gain designed on one disk, or None (the ‖P‖ bounds of
    :data:`~hinf_tracking.directed.certificate.P_MAX_LADDER` tried in turn)."""
    sol = next((x for x in (_synthesis_sdp(problem, disk, p_max * k, solver)
                            for k in P_MAX_LADDER) if x is not None), None)
    if sol is None:
        return None
    P, V, T, S = sol
    try:
        F = np.linalg.solve(0.5 * (P + P.T), V)
        return certify_disk(problem, F, disk, P, T, S)
    except (np.linalg.LinAlgError, CertificateError):
        return None


def disk_synthesize(problem, *, string_stable=False, radius=0.999, link_tol=None,
                    disks=None, p_max=1e6, solver="cvxopt"):
    """Design F for any follower graph with a certified network H∞ bound.

    Parameters
    ----------
    problem : TrackingProblem
        Directed or undirected follower graph with a spanning tree rooted at
        the leader; (C̃, Â) detectable.
    string_stable : bool, optional
        Then minimise the largest per-link transfer norm
        (:func:`~hinf_tracking.directed.tune.minimise_link_norm`, measured
        exactly by AB13DD) from the disk design, with every mode's spectral
        radius at most `radius`, and (when the stacked system is small enough
        for AB13DD) the network norm under the link bound ``1 + link_tol`` (or
        the smallest link norm found plus :data:`LINK_SLACK`, relative); γ is
        then re-certified for the new gain.
    radius : float, optional
        The decay-rate bound of the string-stable design (default 0.999).
    link_tol : float, optional
        With `string_stable`: refuse (InfeasibleError) a largest link norm
        above ``1 + link_tol``.  With an integrator in the leader every link
        has DC gain exactly 1, so 1 is the infimum; with the paper's double
        integrator it is not attained at any finite decay rate.
    disks : list of SpectralDisk, optional
        The candidate disks (default
        :func:`~hinf_tracking.directed.disk.candidate_disks`).
    p_max : float, optional
        Bound on ‖P‖₂ in the SDPs.
    solver : str, optional
        A PICOS SDP solver.

    Returns
    -------
    DirectedDesign
        ``gamma`` is the smaller of the disk certificate's bound and, when the
        network norm is exact on any route, its upper end.

    Raises
    ------
    NotDetectableError
        (C̃, Â) is not detectable.
    InfeasibleError
        No candidate disk gives a certified gain; or `link_tol` is not met.
    CertificateError
        The measured network norm exceeds the certified γ (never expected: it
        would mean a wrong proof).

    References
    ----------
    .. [1] H. Zhang, F. L. Lewis and A. Das, "Optimal design for synchronization
       of cooperative systems: state feedback, observer and output feedback",
       IEEE Trans. Automatic Control 56(8), 2011.
    .. [2] K. Hengster-Movric, K. You, F. L. Lewis and L. Xie, "Synchronization of
       discrete-time multi-agent systems on graphs using Riccati design",
       Automatica 49(2), 2013.
    .. [3] P. Seiler, A. Pant and K. Hedrick, "Disturbance propagation in vehicle
       strings", IEEE Trans. Automatic Control 49(10), 2004.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.directed import platoon_adjacency
    >>> prob = ht.paper_example().replace(adjacency=platoon_adjacency(10),
    ...                                   require_undirected=False)
    >>> d = ht.disk_synthesize(prob)
    >>> bool(d.achieved_gamma <= d.gamma)
    True
    """
    from ..exceptions import NotDetectableError
    from ..synthesis.solvers import check_solver
    from .tune import MAX_TUNED_STATES, minimise_link_norm, tune_directed

    t0 = time.perf_counter()
    problem = as_problem(problem)
    string_stable = as_flag(string_stable, "string_stable")
    radius = as_radius(radius)
    link_tol = as_positive_float(link_tol, "link_tol", allow_none=True)
    p_max = as_positive_float(p_max, "p_max")
    check_solver(solver, {})
    if not is_detectable(problem.leader_A, problem.C_tilde):
        raise NotDetectableError("(C_tilde, A_hat) is not detectable: no gain F can "
                                 "stabilise the network")
    disks = candidate_disks(problem) if disks is None else list(disks)
    certs = [c for c in (_one_disk(problem, d, p_max, solver) for d in disks) if c]
    if not certs:
        raise InfeasibleError(
            "no candidate disk gives a certified gain: the spectrum of D̆ reaches too "
            "close to 1 for the local LMI (radii " +
            ", ".join(f"{d.radius:.4g} at centre {d.center:.4g}" for d in disks[:4]) + ")",
            hint="raise p_max, or pass other disks (spectral_disk with perron_theta or "
                 "depth_theta)")
    best = min(certs, key=lambda c: c.gamma)
    again = disk_certificate(problem, best.F, disks=disks, p_max=p_max, solver=solver)
    if again is not None and again.gamma < best.gamma:
        best = again
    if not string_stable:
        return certified_design(problem, best.F, "disk", t0, best,
                                f"certified by the disk LMI ({len(disks)} disks tried)")
    rho = max(radius, directed_stability(problem, best.F).spectral_radius)
    F, link = minimise_link_norm(problem, best.F, radius_max=rho)
    if link_tol is not None and link > 1.0 + link_tol:
        raise InfeasibleError(
            f"the smallest largest link norm found is {link:.6g}, above 1 + link_tol = "
            f"{1 + link_tol:.6g}", hint="raise link_tol, or radius (a slower decay)")
    link_max = 1.0 + link_tol if link_tol is not None else link * (1.0 + LINK_SLACK)
    if problem.n_followers * problem.order <= MAX_TUNED_STATES:
        F, _ = tune_directed(problem, F, radius_max=rho, link_max=link_max, maxiter=100)
    cert = disk_certificate(problem, F, disks=disks, p_max=p_max, solver=solver)
    return certified_design(problem, F, "disk (string stable)", t0, cert,
                            f"link norm {link:.6g} minimised from the disk design, then the "
                            f"network norm under link norm <= {link_max:.6g}")


def certified_design(problem, F, method, t0, cert=None, status=""):
    """A :class:`DirectedDesign` for F: measured, with the best proven γ.

    γ is the disk certificate's bound (`cert`, may be None) or the upper end of
    an exact network norm, whichever is smaller; a design with neither is refused.
    """
    achieved = directed_network_norm(problem, F)
    gamma = float(min(cert.gamma if cert is not None else np.inf,
                      achieved.upper if achieved.kind == "exact" else np.inf))
    if not np.isfinite(gamma):
        raise InfeasibleError("the gain has neither a disk certificate nor an exact "
                              "network norm", hint="use a smaller graph or disk_synthesize")
    if achieved.lower > gamma * (1 + 1e-6):
        raise CertificateError(
            f"the measured network norm {achieved.lower:.6g} exceeds the certified "
            f"gamma {gamma:.6g}", status="certificate contradicted")
    return DirectedDesign(problem, np.array(F, dtype=float), gamma, achieved, method,
                          status, cert, link_norms(problem, F), time.perf_counter() - t0)
