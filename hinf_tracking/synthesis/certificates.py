"""Certificates: every design is re-checked in numpy before it is returned.

A certificate is: the LMI matrices, rebuilt in numpy (:mod:`hinf_tracking.synthesis.lmi`)
from the returned variables, hold with a margin ``CHECK_MARGIN · max(1, ‖P‖₂)``;
every decoupled mode is stable by the stability rule of
:mod:`hinf_tracking.lti.norms`; and the exact per-mode H∞ norms (AB13DD, through
:class:`hinf_tracking.analysis.family.ModeFamily`) are at most the certified γ.  A point
that fails any of these raises :class:`CertificateError`.
"""

import numpy as np

from . import lmi
from .._constants import GAMMA_RTOL
from .._validation import (as_matrix, as_positive_float, as_vector)
from ..core.problem import as_gain, as_problem
from ..exceptions import CertificateError, DimensionError, InputTypeError
from ..analysis.family import ModeFamily
from .solvers import CHECK_MARGIN

#: relative tolerance of "λ lies in the range the LMIs cover" (:func:`mode_certificate`)
COVER_TOL = 1e-12

__all__ = ["mode_certificate", "certify_theorem2", "certify_spectrum", "HINT"]

#: what to try when no certified solution is found
HINT = ("raise gamma, try another eps (or eps=None to optimise it), raise p_max, "
        "and check that (C_tilde, A_hat) is detectable")


def lmi_slack(what, scale, *, negative=(), positive=(), definite=(), gamma=None,
              hint=HINT, status="certificate failed"):
    """The one numpy re-check of LMIs (internal API, used by the certificates, the
    constrained designs and switching): ``(max eig of negative, -min eig of
    positive)`` over `scale`, once every LMI holds at the margin
    ``m = CHECK_MARGIN · scale``.

    Every matrix in `negative` must have its largest eigenvalue below ``-m``, every
    one in `positive` its smallest above ``m``, and every one in `definite` (the
    Lyapunov matrices) its smallest above 0.  Returns the slack
    ``max(max eig(negative), -min eig(positive)) / scale`` (negative: certified);
    raises :class:`CertificateError` naming `what` otherwise.
    """
    need = CHECK_MARGIN * scale
    top = max((lmi.max_eig(M) for M in negative), default=-np.inf)
    low = min((lmi.min_eig(M) for M in positive), default=np.inf)
    lyap = min((lmi.min_eig(M) for M in definite), default=np.inf)
    if lyap <= 0 or top >= -need or low <= need:
        at = f" at gamma={gamma:.6g}" if gamma is not None else ""
        parts = ([f"max eig of the '< 0' LMIs {top:.3g}"] if negative else []) + \
                ([f"min eig of the '> 0' LMIs {low:.3g}"] if positive else []) + \
                ([f"min eig of the Lyapunov matrix {lyap:.3g}"] if definite else [])
        raise CertificateError(f"{what} fail the numpy re-check{at}: {', '.join(parts)}; "
                               f"required margin {need:.3g}", status=status, hint=hint)
    return max(top, -low) / scale


def mode_certificate(problem, F, gamma, covered=None):
    """The exact mode norms of F, or CertificateError if one is unstable or above γ.

    A mode norm may exceed γ by the relative ``GAMMA_RTOL`` (the exact norm's
    own tolerance) only for the modes an LMI covers: those whose λ lies in
    ``covered = (lo, hi)`` (None: every mode).  For the others the exact norm
    is the only proof, and it must not exceed γ.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> norms = ht.certificates.mode_certificate(ht.paper_example(),
    ...                                          ht.PAPER_PRINTED["F"], 1.0)
    >>> bool(norms.max() < 1.0)
    True

    Raises
    ------
    CertificateError
        A mode is not stable, or a mode norm exceeds γ.
    InputTypeError, DimensionError, NonFiniteError, ParameterError
        A bad argument (not a TrackingProblem, F of the wrong shape, γ <= 0).
    """
    problem = as_problem(problem)
    F = as_gain(F, problem)
    gamma = as_positive_float(gamma, "gamma")
    norms, _ = ModeFamily(problem, F).norms()
    if not np.all(np.isfinite(norms)):
        raise CertificateError("a decoupled mode is not Schur stable with this F",
                               status="mode check failed", hint=HINT)
    lam = np.real(np.asarray(problem.eigenvalues))
    inside = np.ones(lam.shape, bool) if covered is None else (
        (lam >= covered[0] - COVER_TOL * max(1.0, abs(covered[0])))
        & (lam <= covered[1] + COVER_TOL * max(1.0, abs(covered[1]))))
    limit = gamma * np.where(inside, 1 + GAMMA_RTOL, 1.0)
    if np.any(norms > limit):
        k = int(np.argmax(norms - limit))
        where = "" if inside[k] else " (a mode outside the λ's the LMIs cover)"
        raise CertificateError(
            f"the mode norm {norms[k]:.10g} at λ = {lam[k]:.6g} exceeds the certified "
            f"gamma {gamma:.10g}{where}", status="mode check failed", hint=HINT)
    return norms


def certify_theorem2(problem, P, V, eps, gamma):
    """Re-check Theorem 2's LMIs in numpy; return ``(F, margin, mode_norms)``.

    Raises
    ------
    CertificateError
        An LMI fails its margin, P is not positive definite, a mode is not
        stable, or a mode norm exceeds γ.
    InputTypeError, DimensionError, NonFiniteError, ParameterError
        A bad argument: P not ``(n*m0, n*m0)``, V not ``(n*m0, m_y)``, NaN
        or inf entries, ε or γ not positive.
    """
    problem = as_problem(problem)
    n, my = problem.order, problem.m_y
    P = as_matrix(P, "P", shape=(n, n))
    P = 0.5 * (P + P.T)
    V = as_matrix(V, "V", shape=(n, my))
    eps = as_positive_float(eps, "eps")
    gamma = as_positive_float(gamma, "gamma")
    scale = max(1.0, float(np.linalg.norm(P, 2)))
    m16, m17 = lmi.theorem2_lmis(lmi.NUMPY, problem, P, V, float(eps), 1.0 / gamma**2,
                                 gamma**2)
    slack = lmi_slack("Theorem 2 LMIs", scale, negative=[m16], positive=[m17], definite=[P],
                      gamma=gamma)
    F = np.linalg.solve(P, V)        # P ≻ 0 was checked above, so P is invertible
    norms = mode_certificate(problem, F, gamma)
    return F, slack, norms


def certify_spectrum(problem, G, W, P_list, lams, gamma):
    """Re-check the spectrum LMIs in numpy; return ``(F, margin, mode_norms)``.

    Parameters
    ----------
    problem : TrackingProblem
    G : array_like, shape (n*m0, n*m0)
    W : array_like, shape (n*m0, m_y)
    P_list : sequence of array_like, each (n*m0, n*m0)
        One Lyapunov matrix per λ in `lams`.
    lams : array_like of float, 1-D
        The λ's the LMIs are imposed at (same length as `P_list`).
    gamma : float

    Raises
    ------
    CertificateError
        An LMI fails its margin, G is singular, a mode is not stable, or a
        mode norm exceeds γ.
    InputTypeError, DimensionError, NonFiniteError, ParameterError
        A bad argument (wrong shapes, NaN or inf, lengths that differ, γ <= 0).
    """
    problem = as_problem(problem)
    n, my = problem.order, problem.m_y
    G = as_matrix(G, "G", shape=(n, n))
    W = as_matrix(W, "W", shape=(n, my))
    if isinstance(P_list, (str, bytes, np.ndarray)) or not hasattr(P_list, "__iter__"):
        raise InputTypeError(f"P_list must be a list of (n*m0, n*m0) matrices, got "
                             f"{type(P_list).__name__}")
    P_list = [as_matrix(Pi, f"P_list[{k}]", shape=(n, n)) for k, Pi in enumerate(P_list)]
    lams = as_vector(lams, "lams")
    if len(P_list) != lams.size:
        raise DimensionError(f"P_list and lams must have the same length, got "
                             f"{len(P_list)} matrices and {lams.size} λ's")
    gamma = as_positive_float(gamma, "gamma")
    scale = max([1.0, float(np.linalg.norm(G, 2))]
                + [float(np.linalg.norm(Pi, 2)) for Pi in P_list])
    slack = lmi_slack("spectrum LMIs", scale, gamma=gamma, positive=[
        lmi.spectrum_lmi(lmi.NUMPY, problem, G, W, Pi, lam, gamma)
        for Pi, lam in zip(P_list, lams)])
    try:
        F = np.linalg.solve(G, W)
    except np.linalg.LinAlgError:
        raise CertificateError("the spectrum solution's G is singular, so F = G⁻¹W does "
                               "not exist", status="certificate failed", hint=HINT) from None
    # the LMI is affine in λ: it holds on the hull of `lams`, and only there
    norms = mode_certificate(problem, F, gamma, covered=(float(lams.min()), float(lams.max())))
    return F, slack, norms


