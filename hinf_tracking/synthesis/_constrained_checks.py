"""The re-checks of the constrained LMI designs of :mod:`.lmi_design`.

With a decay-rate bound (``radius``) or a λ range (``lambda_range``) the
Theorem 2 and spectrum certificates add the disk LMIs and the direct checks
(spectral radii, and the exact norm curve on a grid of the range) described in
the module docstring of :mod:`hinf_tracking.synthesis.methods`.
"""

import numpy as np

from . import lmi
from .._constants import GAMMA_RTOL
from ..analysis.family import ModeFamily
from ..exceptions import CertificateError
from .certificates import HINT, certify_spectrum, lmi_slack, mode_certificate

#: points of the sanity grid of [a, b] in a ``lambda_range`` certificate
RANGE_GRID = 201


def range_lambda0(lambda_range):
    """The λ0 of a λ range: ``max(|a|, |b|)``, or None without a range.

    Parameters
    ----------
    lambda_range : (float, float) or None

    Returns
    -------
    float or None
    """
    return None if lambda_range is None else max(abs(lambda_range[0]),
                                                 abs(lambda_range[1]))


def _direct_checks(problem, F, gamma, radius, lambda_range):
    """The checks that use no LMI: spectral radii <= r, and on a lambda_range
    the exact norm curve (and radii) on a grid of [a, b].  Returns a dict."""
    fam = ModeFamily(problem, F)
    info = {}
    if radius is not None:
        rho = float(np.max(fam.spectral_radii()))
        if not rho <= radius:
            raise CertificateError(
                f"a mode's spectral radius {rho:.9g} exceeds radius={radius:.6g}",
                status="radius check failed", hint=HINT)
        info["certified_radius"] = rho
    if lambda_range is not None:
        a, b = lambda_range
        grid = np.linspace(a, b, RANGE_GRID) if b > a else np.array([a])
        norms, _ = fam.curve(grid)
        worst = float(np.max(norms))
        if not np.all(np.isfinite(norms)) or worst > gamma * (1 + GAMMA_RTOL):
            raise CertificateError(
                f"the exact norm curve on lambda_range=({a:.6g}, {b:.6g}) reaches "
                f"{worst:.6g} > gamma={gamma:.6g} (the LMIs say it cannot: numerical "
                "trouble)", status="range check failed", hint=HINT)
        info["range_grid_max_norm"] = worst
        if radius is not None:
            rho = float(np.max(fam.spectral_radii(grid)))
            if not rho <= radius:
                raise CertificateError(
                    f"on lambda_range a mode's spectral radius {rho:.9g} exceeds "
                    f"radius={radius:.6g}", status="radius check failed", hint=HINT)
            info["range_grid_max_radius"] = rho
    return info


def certify_theorem2_constrained(problem, P, V, eps, gamma, *, radius=None, eps_r=None,
                                 lambda_range=None):
    """Re-check Theorem 2 with a radius and/or a λ range; ``(F, margin, norms, info)``.

    (16)-(17) with ``λ0 = max(|a|, |b|)`` (the problem's λ0 without a range),
    the disk LMI with multiplier ``eps_r`` when `radius` is given (all at the
    margin ``CHECK_MARGIN · max(1, ‖P‖₂)``), the exact mode norms of the
    problem's graph, and the direct checks of the module docstring.

    Raises
    ------
    CertificateError
        Any check fails.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.synthesis.methods import certify_theorem2_constrained
    >>> prob = ht.paper_example()
    >>> d = ht.synthesize(prob, gamma=1.0, eps=0.25, radius=0.999)
    >>> F, m, norms, info = certify_theorem2_constrained(
    ...     prob, d.P, d.V, d.eps, 1.0, radius=0.999, eps_r=d.details["eps_radius"])
    >>> bool(m < 0 and info["certified_radius"] < 0.999)
    True
    """
    P = 0.5 * (np.asarray(P, float) + np.asarray(P, float).T)
    V = np.asarray(V, float)
    scale = max(1.0, float(np.linalg.norm(P, 2)))
    lam0 = range_lambda0(lambda_range)
    m16, m17 = lmi.theorem2_lmis(lmi.NUMPY, problem, P, V, float(eps), 1.0 / gamma**2,
                                 gamma**2, lam0=lam0)
    worst = lmi_slack("Theorem 2 LMIs", scale, negative=[m16], positive=[m17], definite=[P],
                      gamma=gamma)
    if radius is not None:
        if eps_r is None or not eps_r > 0:
            raise CertificateError(f"the disk LMI needs eps_r > 0, got {eps_r!r}",
                                   status="certificate failed", hint=HINT)
        worst = max(worst, lmi_slack(
            f"Theorem 2's disk LMI (radius={radius:.6g})", scale, negative=[
                lmi.theorem2_radius_lmi(lmi.NUMPY, problem, P, V, float(eps_r), radius, lam0)]))
    F = np.linalg.solve(P, V)
    # Theorem 2 with λ0 covers |λ| <= λ0 (every mode without a range)
    covered = None if lam0 is None else (-lam0, lam0)
    norms = mode_certificate(problem, F, gamma, covered=covered)
    info = _direct_checks(problem, F, gamma, radius, lambda_range)
    return F, worst / scale, norms, info


def certify_spectrum_constrained(problem, G, W, P_list, lams, gamma, *, radius=None,
                                 X_list=None, lambda_range=None):
    """Re-check the spectrum LMIs with a radius and/or a λ range.

    :func:`certify_spectrum` (bounded-real LMIs at `lams`, exact mode norms),
    then the disk LMIs with ``X_list`` at `lams` at the margin
    ``CHECK_MARGIN · max(1, ‖G‖₂, ‖X_i‖₂)``, then the direct checks of the
    module docstring.  With a `lambda_range`, `lams` are its ends and
    ``P_list``, ``X_list`` the affine matrices evaluated there.

    Returns
    -------
    F, margin, norms, info

    Raises
    ------
    CertificateError
        Any check fails.
    """
    F, lmi_margin, norms = certify_spectrum(problem, G, W, P_list, lams, gamma)
    if radius is not None:
        G = np.asarray(G, float)
        W = np.asarray(W, float)
        if X_list is None or len(X_list) != len(lams):
            raise CertificateError("the disk LMIs need one X per lambda",
                                   status="certificate failed", hint=HINT)
        scale = max([1.0, float(np.linalg.norm(G, 2))]
                    + [float(np.linalg.norm(X, 2)) for X in X_list])
        lmi_margin = max(lmi_margin, lmi_slack(
            f"spectrum disk LMIs (radius={radius:.6g})", scale, positive=[
                lmi.spectrum_radius_lmi(lmi.NUMPY, problem, G, W, X, float(lam), radius)
                for X, lam in zip(X_list, lams)]))
    info = _direct_checks(problem, F, gamma, radius, lambda_range)
    return F, lmi_margin, norms, info
