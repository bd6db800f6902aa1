"""Structured tuning: minimise the exact network H∞ norm over the gain F.

``tune`` minimises ``f(F) = max_i ‖T_i(F)‖∞``, the exact H∞ norm of the
network (Theorem 1), over the protocol's only free parameter F, starting from
any stabilising gain (typically an LMI design).  f is nonsmooth (a max of
norms, each a max over frequency), so the search is

1. SQP (SLSQP) on the epigraph form ``min t  s.t. ‖T_i(F)‖∞ <= t`` for the
   modes near the largest, and ``ρ(F) <= radius_max``, with the analytic
   gradient of each mode's norm at its peak frequency and of the spectral
   radius (the max of smooth functions made smooth, as in structured H∞
   tuning [1]_), then
2. a Nelder-Mead polish from the best point found (derivative-free, robust at
   the kinks where the active mode or the peak frequency switches).

Every evaluation uses SLICOT AB13DD on every distinct mode; the best point ever
evaluated is returned, so the result is never worse than F0.  The exact norms
of the result are its certificate.

Gradient of one mode's norm: with ``R = (zI - A_i)⁻¹`` at the peak
``z = e^{jθ}``, top singular pair ``G(z) v = σ u`` and
``dA_i = -(1-λ_i) dF C̃``,
``∂σ/∂F = -(1-λ_i) Re(C̃ R B̂ω v uᴴ C R)ᵀ``.

References
----------
.. [1] P. Apkarian and D. Noll, "Nonsmooth H∞ synthesis", IEEE Trans.
   Automatic Control 51(1), 71-86, 2006.
"""

import time

import numpy as np
import scipy.optimize as opt

from ._validation import as_gain, as_positive_int
from .exceptions import InfeasibleError, ParameterError, TheoremNotApplicableError
from .modes import _norms_for, mode_norms, mode_spectral_radii, unique_eigenvalues
from .synthesis import Design
from .norms import STABILITY_TOL

__all__ = ["tune", "network_norm_and_gradient", "spectral_radius_and_gradient",
           "observer_start"]


def _dt(problem):
    return 1.0 if problem.dt is True else float(problem.dt)


def network_norm_and_gradient(problem, F, lams=None, tol=1e-10):
    """Exact ``max_i ‖T_i(F)‖∞`` and its subgradient with respect to F.

    Returns
    -------
    value : float
        inf when some mode is unstable (the gradient is then None).
    grad : ndarray or None
        Same shape as F.
    """
    F = np.asarray(F, dtype=float).reshape(problem.order, problem.m_y)
    if lams is None:
        lams, _ = unique_eigenvalues(problem.eigenvalues)
    FC = F @ problem.C_tilde
    norms, fpeaks = _norms_for(problem, FC, lams, tol, progress=False)
    k = int(np.argmax(norms))
    value = float(norms[k])
    if not np.isfinite(value):
        return value, None
    return value, _mode_norm_gradient(problem, FC, lams[k], fpeaks[k])


def _mode_norm_gradient(problem, FC, lam, fpeak):
    """Gradient of one mode's H∞ norm w.r.t. F at its peak frequency."""
    A = problem.leader_A - (1.0 - lam) * FC
    theta = fpeak * _dt(problem) if np.isfinite(fpeak) else np.pi
    z = np.exp(1j * theta)
    R = np.linalg.inv(z * np.eye(problem.order) - A)
    Gz = problem.C @ R @ problem.B_hat_w
    U, _, Vh = np.linalg.svd(Gz)
    u, v = U[:, :1], Vh[:1, :].conj().T
    X = problem.C_tilde @ R @ problem.B_hat_w @ v @ u.conj().T @ problem.C @ R
    return -(1.0 - lam) * np.real(X).T


def _sqp_stage(problem, x0, lams, tol, rmax, maxiter, record, active_max=40):
    """Epigraph SQP: minimise t subject to ‖T_i(F)‖ <= t and ρ(F) <= rmax.

    The nonsmooth max over modes becomes one smooth constraint per mode (the
    modes within a factor 0.5 of the largest at the start, at most
    `active_max` of them), which SLSQP handles with the per-mode gradients.
    """
    shape = (problem.order, problem.m_y)
    FC0 = x0.reshape(shape) @ problem.C_tilde
    norms0, _ = _norms_for(problem, FC0, lams, tol, progress=False)
    order = np.argsort(norms0)[::-1]
    active = lams[order[: max(1, min(active_max, int(np.sum(norms0 >= 0.5 * norms0.max()))))]]
    cache = {}

    def modes_at(z):
        key = z[:-1].tobytes()
        if key not in cache:
            F = z[:-1].reshape(shape)
            FC = F @ problem.C_tilde
            norms, fpeaks = _norms_for(problem, FC, active, tol, progress=False)
            cache.clear()
            cache[key] = (F, FC, norms, fpeaks)
            record(z[:-1])
        return cache[key]

    def norm_cons(z):
        _, _, norms, _ = modes_at(z)
        return z[-1] - np.where(np.isfinite(norms), norms, 1e6)

    def norm_jac(z):
        _, FC, norms, fpeaks = modes_at(z)
        jac = np.zeros((active.size, z.size))
        for i, (lam, nrm, fp) in enumerate(zip(active, norms, fpeaks)):
            if np.isfinite(nrm):
                jac[i, :-1] = -_mode_norm_gradient(problem, FC, lam, fp).ravel()
            jac[i, -1] = 1.0
        return jac

    def rad_cons(z):
        return np.array([rmax - _spectral_radius(problem, z[:-1].reshape(shape), lams)])

    def rad_jac(z):
        g = spectral_radius_and_gradient(problem, z[:-1], lams)[1]
        return np.concatenate([-g.ravel(), [0.0]])[None, :]

    t0 = float(np.max(norms0))
    z0 = np.concatenate([x0, [t0]])
    with np.errstate(all="ignore"):
        res = opt.minimize(lambda z: z[-1], z0, jac=lambda z: np.eye(z.size)[-1],
                           method="SLSQP",
                           constraints=[{"type": "ineq", "fun": norm_cons, "jac": norm_jac},
                                        {"type": "ineq", "fun": rad_cons, "jac": rad_jac}],
                           options={"maxiter": maxiter, "ftol": 1e-10})
    return res


def _spectral_radius(problem, F, lams):
    return float(np.max(mode_spectral_radii(problem, F @ problem.C_tilde, lams)))


def spectral_radius_and_gradient(problem, F, lams):
    """Largest spectral radius over the modes and its gradient with respect to F.

    For the eigenvalue z of largest modulus of mode k, with right and left
    eigenvectors x, y and ``dA = -(1-λ_k) dF C̃``:
    ``d|z| = Re(z̄ yᴴ dA x / (|z| yᴴ x))``, so
    ``∂|z|/∂F = Re(c C̃ x yᴴ)ᵀ`` with ``c = -(1-λ_k) z̄ / (|z| yᴴ x)``.
    """
    import scipy.linalg as sla

    F = np.asarray(F, dtype=float).reshape(problem.order, problem.m_y)
    FC = F @ problem.C_tilde
    radii = mode_spectral_radii(problem, FC, lams)
    k = int(np.argmax(radii))
    lam = lams[k]
    A = problem.leader_A - (1.0 - lam) * FC
    w, vl, vr = sla.eig(A, left=True, right=True)
    j = int(np.argmax(np.abs(w)))
    z, x, y = w[j], vr[:, j:j + 1], vl[:, j:j + 1]
    denom = (y.conj().T @ x).item()
    if abs(z) == 0 or abs(denom) < 1e-14:
        return float(radii[k]), np.zeros_like(F)
    c = -(1.0 - lam) * np.conj(z) / (abs(z) * denom)
    grad = np.real(c * (problem.C_tilde @ x @ y.conj().T)).T
    return float(radii[k]), grad


def observer_start(problem):
    """A stabilising-candidate gain without any LMI: a Kalman-type observer gain.

    Solves the filter Riccati equation of (Â, C̃) (unit covariances) for the
    gain K of ``Â - K C̃``, and returns ``F = c K`` with the scale c (searched
    on a log grid between ``1/max(1-λ_i)`` and ``1/min(1-λ_i)``) that minimises
    the largest spectral radius over the modes ``Â - (1-λ_i) c K C̃``.  Not
    guaranteed to stabilise every mode; :func:`tune` repairs that first.

    Raises
    ------
    NotDetectableError
        (C̃, Â) is not detectable (no Riccati solution exists).
    """
    import scipy.linalg as sla

    from .exceptions import NotDetectableError

    if not problem.is_detectable:
        raise NotDetectableError("(C_tilde, A_hat) must be detectable for an observer gain")
    A, C = problem.leader_A, problem.C_tilde
    X = sla.solve_discrete_are(A.T, C.T, np.eye(problem.order), np.eye(problem.m_y))
    K = A @ X @ C.T @ np.linalg.inv(C @ X @ C.T + np.eye(problem.m_y))
    lams, _ = unique_eigenvalues(np.real(problem.eigenvalues))
    s = 1.0 - lams
    scales = np.geomspace(1.0 / s.max(), 1.0 / s.min(), 200)
    radii = [np.max(mode_spectral_radii(problem, c * K @ C, lams)) for c in scales]
    return scales[int(np.argmin(radii))] * K


def tune(problem, F0=None, *, maxiter=200, tol=1e-10, polish=True, radius_max="F0"):
    """Minimise the exact network H∞ norm over F, starting from F0.

    Parameters
    ----------
    problem : TrackingProblem
        With an undirected follower graph (the objective uses Theorem 1).
    F0 : array_like, shape (n*m0, m_y), optional
        Starting gain, e.g. ``synthesize(problem).F``.  If it does not
        stabilise every mode, the spectral radius is reduced first.  None:
        start from :func:`observer_start` (no LMI needed).
    maxiter : int, optional
        Iterations of each stage.
    tol : float, optional
        AB13DD's relative accuracy.
    polish : bool, optional
        Run the Nelder-Mead stage after the SQP stage.
    radius_max : "F0", float or None, optional
        Upper bound on the largest spectral radius over the modes, i.e. on
        the slowest decay rate of the tracking error.  The H∞ norm alone is
        blind to modes that the disturbance does not excite (on the paper's
        example the leader's integrators): without a bound the search drives
        them towards the unit circle, so that tracking takes forever while
        ‖T_ωe‖∞ barely improves.  "F0" (default) keeps the result at least as
        fast as F0 (only stability when F0 itself is not stabilising); a float
        sets the bound; None only requires stability.

    Returns
    -------
    Design
        ``method="tune"``; ``gamma`` and ``achieved_gamma`` are the exact
        network norm of the returned F, never larger than that of F0.

    Raises
    ------
    TheoremNotApplicableError
        A directed follower graph.
    InfeasibleError
        F0 is not stabilising and no stabilising gain was found from it.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> prob = ht.paper_example()
    >>> d = ht.tune(prob, ht.PAPER_PRINTED["F"], maxiter=20)
    >>> bool(d.achieved_gamma <= ht.NetworkClosedLoop(prob, ht.PAPER_PRINTED["F"]).hinfnorm()[0])
    True
    """
    if not problem.is_undirected:
        raise TheoremNotApplicableError(
            "tune minimises the largest mode norm, which is the network norm only on "
            "an undirected follower graph (Theorem 1)")
    if F0 is None:
        F0 = observer_start(problem)
    F0 = as_gain(F0, problem, "F0")
    maxiter = as_positive_int(maxiter, "maxiter")
    t0 = time.perf_counter()
    lams, _ = unique_eigenvalues(problem.eigenvalues)
    shape = F0.shape
    best = {"f": np.inf, "x": F0.ravel().copy()}
    evals = [0]
    rho0 = _spectral_radius(problem, F0, lams)
    if radius_max == "F0":
        rmax = rho0 if rho0 < 1.0 else 1.0
    elif radius_max is None:
        rmax = 1.0
    else:
        rmax = float(radius_max)
        if not 0 < rmax <= 1:
            raise ParameterError(f"radius_max must be in (0, 1], 'F0' or None; got "
                                 f"{radius_max!r}")

    def f_only(x):
        # the exact network norm inside the decay-rate bound, inf outside; one
        # batched eigenvalue call serves both the bound and the stability check
        evals[0] += 1
        FC = x.reshape(shape) @ problem.C_tilde
        radii = mode_spectral_radii(problem, FC, lams)
        if np.max(radii) > rmax:
            return np.inf
        val = float(np.max(_norms_for(problem, FC, lams, tol, False, radius=radii)[0]))
        if val < best["f"]:
            best.update(f=val, x=x.copy())
        return val

    f0, _ = network_norm_and_gradient(problem, F0, lams, tol)
    f_only(F0.ravel())
    x = F0.ravel()
    stages = []
    if not np.isfinite(f0):
        res = opt.minimize(lambda y: _spectral_radius(problem, y.reshape(shape), lams),
                           x, method="Nelder-Mead",
                           options={"maxiter": 50 * maxiter, "xatol": 1e-10,
                                    "fatol": 1e-12})
        stages.append(f"stabilise: spectral radius {res.fun:.6g}")
        rmax = 1.0 if radius_max == "F0" else rmax
        if res.fun >= min(rmax, 1.0 - STABILITY_TOL):
            raise InfeasibleError("F0 does not stabilise the modes and no stabilising "
                                  "gain was found from it", status=stages[-1],
                                  hint="start from an LMI design: synthesize(problem).F")
        x = res.x
        f_only(x)
    res = _sqp_stage(problem, best["x"], lams, tol, rmax, maxiter, f_only)
    stages.append(f"SQP: {res.nit} iterations")
    if polish:
        scale = np.maximum(np.abs(best["x"]), 1e-3)
        simplex = np.vstack([best["x"]] + [best["x"] + 0.05 * scale[i] * np.eye(x.size)[i]
                                           for i in range(x.size)])
        res = opt.minimize(f_only, best["x"], method="Nelder-Mead",
                           options={"maxiter": maxiter * x.size, "xatol": 1e-9,
                                    "fatol": 1e-12, "initial_simplex": simplex})
        stages.append(f"Nelder-Mead: {res.nit} iterations")
    F = best["x"].reshape(shape)
    norms, _ = mode_norms(problem, F, tol=tol, progress=False)
    gamma = float(np.max(norms))
    status = (f"tuned from {f0:.6g} to {gamma:.6g} in {evals[0]} evaluations, "
              f"spectral radius <= {rmax:.6g} ("
              + "; ".join(stages) + ")")
    return Design(problem, F, gamma, "tune", status, norms,
                  solve_time=time.perf_counter() - t0, iterations=evals[0],
                  details={"F0": F0, "f0": f0, "radius_max": rmax,
                           "spectral_radius": _spectral_radius(problem, F, lams)})
