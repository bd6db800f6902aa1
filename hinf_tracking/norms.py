"""The H∞ norm of an LTI system, with MATLAB's semantics, through SLICOT AB13DD.

python-control's :func:`control.linfnorm` returns the L∞ norm, which is finite
for an unstable system without poles on the stability boundary.
:func:`hinfnorm` returns the H∞ norm: ``inf`` whenever the realisation is not
internally stable, and AB13DD's peak gain otherwise.

The stability rule (one rule, used everywhere in the package)
-------------------------------------------------------------
The system is judged on the eigenvalues of its A matrix (so a hidden,
uncontrollable or unobservable unstable mode gives ``inf``, as internal
stability requires).  Each computed eigenvalue λ_k gets

* its distance to the boundary, ``d_k = 1 - |λ_k|`` (discrete time) or
  ``d_k = -Re λ_k`` (continuous time), positive inside;
* its own error bound, the one LAPACK's condition estimates give (LAPACK
  Users' Guide, §4.8): ``r_k = max(n eps ‖A‖_F κ_k, 1000 eps s_k)``, with
  ``κ_k = ‖x_k‖ ‖y_k‖ / |y_kᴴ x_k|`` the eigenvalue's condition number (right
  and left eigenvectors x_k, y_k) and the floor's scale ``s_k = 1`` in
  discrete time, ``max(1, |λ_k|)`` in continuous time.

Then the pole is **inside** when ``d_k > r_k``, **outside** when
``d_k < -r_k``, and **on the boundary** otherwise: the arithmetic cannot tell
which side it is on.  The system is stable only when every pole is inside;
then the norm is AB13DD's finite value, however close the poles are (a
pole at ``1 - 1e-12`` gives a norm of about ``1e12``).  A pole on the boundary
or outside gives ``inf``.  Defective or clustered eigenvalues on the boundary
(a Jordan block at z = 1, a double integrator) have huge κ_k, hence a large
r_k, and give ``inf``; a rotation on the unit circle has κ_k = 1 and
``|d_k| ~ eps``, below the floor, and gives ``inf`` too.

The floor ``1000 eps ≈ 2.2e-13`` is AB13DD's own resolution: closer than that,
the norm ``~1/d`` is not determined to three digits by double precision, and
AB13DD itself reports an infinite peak.

``stability_tol`` (a number) overrides the rule with a fixed band: inside when
``d_k > stability_tol`` (continuous time: ``stability_tol · max(1, |λ_k|)``),
outside when ``d_k < -stability_tol``, on the boundary otherwise.

How the reference tools decide (for comparison):

=====================================  ==========================================
tool                                   "unstable" when
=====================================  ==========================================
hinf_tracking (this module)            the boundary lies within the pole's own
                                       error bound ``r_k``, or the pole is outside
SLICOT AB13DD                          a pole within about ``1000 eps`` of the
                                       boundary (then the peak is infinite)
ControlSystems.jl ``hinfnorm``         the exact sign of ``d_k``, with a band of
                                       1e-10 (continuous) / 1e-8 (discrete) for
                                       poles on the boundary
python-control ``system_norm``         ``np.isclose`` to the boundary (relative
                                       1e-5, absolute 1e-8: about 1e-5 in
                                       discrete time)
hinf_tracking 0.1.0                    a fixed band ``d_k <= sqrt(eps) ≈ 1.5e-8``
=====================================  ==========================================

Timebase
--------
``dt=None`` (python-control's "unspecified timebase") is treated as
continuous time, as python-control's own :func:`control.linfnorm` and
:func:`control.system_norm` do (``isctime()`` is True for ``dt=None``); ``dt=0``
is continuous time; ``True`` or a positive float is discrete time.

Peak frequency
--------------
``fpeak`` is in rad per time unit: rad/sample for ``dt=True``, rad/s
otherwise (for discrete time AB13DD's θ ∈ [0, π] is divided by dt).  It is
``inf`` when the peak is only approached as ω → ∞ (continuous time), ``0``
for static gains.  When the norm is ``inf`` because of a pole on the
boundary, fpeak is that pole's frequency; when it is ``inf`` because of a
pole strictly outside, fpeak is ``nan`` (no peak frequency exists), as in
ControlSystems.jl.
"""

import numpy as np
import scipy.linalg as sla

from ._threads import small_dense
from ._validation import as_dt_value, as_stability_tol, as_tol, is_discrete_dt
from .exceptions import NormComputationError, NotLTIError, ParameterError, SolverNotInstalledError

__all__ = ["hinfnorm", "is_stable", "pole_classes", "STABLE", "BOUNDARY", "UNSTABLE",
           "RESOLUTION_FLOOR"]

EPS = float(np.finfo(float).eps)
#: the smallest distance to the boundary that the rule resolves (see the docstring)
RESOLUTION_FLOOR = 1000.0 * EPS
#: classes returned by :func:`pole_classes`, ordered by severity
STABLE, BOUNDARY, UNSTABLE = 0, 1, 2


def _ab13dd():
    try:
        from slycot import ab13dd
    except ImportError as exc:  # pragma: no cover - slycot is a hard dependency
        raise SolverNotInstalledError(
            "hinfnorm needs slycot (SLICOT AB13DD); install it with "
            "'pip install slycot'") from exc
    return ab13dd


def _check_stability_tol(stability_tol):
    """None or a finite number >= 0 (see ``_validation.as_stability_tol``)."""
    return as_stability_tol(stability_tol)


def _condition_numbers(X):
    """κ_k = ‖x_k‖ ‖y_k‖ / |y_kᴴ x_k| from the right eigenvectors (batched).

    The rows of X⁻¹ are the left eigenvectors scaled so that ``y_kᴴ x_k = 1``,
    so κ_k is the product of the column norm of X and the row norm of X⁻¹.
    A numerically singular X (a defective eigenvalue) gives κ = inf.
    """
    cols = np.linalg.norm(X, axis=-2)
    try:
        Xinv = np.linalg.inv(X)
    except np.linalg.LinAlgError:
        flat = X.reshape((-1,) + X.shape[-2:])
        Xinv = np.empty_like(flat)
        for k, Xk in enumerate(flat):
            try:
                Xinv[k] = np.linalg.inv(Xk)
            except np.linalg.LinAlgError:
                Xinv[k] = np.inf
        Xinv = Xinv.reshape(X.shape)
    with np.errstate(invalid="ignore", over="ignore"):
        kappa = cols * np.linalg.norm(Xinv, axis=-1)
    return np.where(np.isfinite(kappa), kappa, np.inf)


def pole_classes(A, discrete, stability_tol=None):
    """Classify the eigenvalues of A (or of a stack of matrices) by the rule above.

    Parameters
    ----------
    A : array_like, shape (..., n, n)
        One matrix or a stack; real or complex.
    discrete : bool
        Unit circle (True) or imaginary axis (False).
    stability_tol : float or None, optional
        None: the resolved rule of the module docstring; a number: the fixed
        band override.

    Returns
    -------
    eigenvalues : ndarray, shape (..., n)
    classes : ndarray of int, shape (..., n)
        :data:`STABLE` (strictly inside beyond the error bound),
        :data:`BOUNDARY` or :data:`UNSTABLE` (strictly outside).

    Examples
    --------
    >>> import numpy as np
    >>> from hinf_tracking.norms import pole_classes
    >>> pole_classes(np.diag([1 - 1e-9, 0.5]), discrete=True)[1].tolist()
    [0, 0]
    >>> pole_classes([[1.0, 1.0], [0.0, 1.0]], discrete=True)[1].tolist()  # Jordan block
    [1, 1]
    """
    tol = _check_stability_tol(stability_tol)
    A = np.asarray(A)
    n = A.shape[-1]
    if n == 0:
        empty = np.zeros(A.shape[:-1], dtype=complex)
        return empty, np.zeros(empty.shape, dtype=int)
    if tol is None:
        ev, X = np.linalg.eig(A)
    else:
        ev = np.linalg.eigvals(A)
    dist = 1.0 - np.abs(ev) if discrete else -ev.real
    scale = 1.0 if discrete else np.maximum(1.0, np.abs(ev))
    if tol is None:
        normA = np.linalg.norm(A, axis=(-2, -1))[..., None]
        with np.errstate(invalid="ignore", over="ignore"):
            bound = n * EPS * normA * _condition_numbers(X)
        bound = np.maximum(np.where(np.isnan(bound), np.inf, bound),
                           RESOLUTION_FLOOR * scale)
    else:
        bound = tol * scale
    classes = np.where(dist > bound, STABLE, np.where(dist < -bound, UNSTABLE, BOUNDARY))
    return ev, classes


def is_stable(A, discrete, stability_tol=None):
    """Whether every eigenvalue of `A` is strictly inside, by the module's rule.

    Examples
    --------
    >>> from hinf_tracking.norms import is_stable
    >>> is_stable([[1 - 1e-10]], discrete=True), is_stable([[0.0]], discrete=False)
    (True, False)
    """
    A = np.asarray(A, dtype=float if not np.iscomplexobj(A) else complex)
    if A.size == 0:
        return True
    return bool(np.all(pole_classes(A, discrete, stability_tol)[1] == STABLE))


def unstable_fpeak(ev, classes, discrete, dt):
    """The frequency reported with an infinite norm (see the module docstring)."""
    on = classes == BOUNDARY
    if np.any(on):
        if discrete:
            return float(np.min(np.abs(np.angle(ev[on])))) / as_dt_value(dt)
        return float(np.min(np.abs(ev[on].imag)))
    return float("nan")


def _sigma_max(A, B, C, D, discrete):
    """ω -> σ_max(G(e^{jω})) (discrete) or σ_max(G(jω)): a lower bound of the norm."""
    eye = np.eye(A.shape[0])

    def sigma(w):
        z = np.exp(1j * w) if discrete else 1j * w
        return float(sla.svdvals(C @ np.linalg.solve(z * eye - A, B) + D)[0])

    return sigma


def _peak_search(A, B, C, D, discrete, dt):
    """σ_max at and around the poles nearest the boundary: a fallback for the
    rare stable system within AB13DD's own boundary threshold."""
    import scipy.optimize as opt

    ev = np.linalg.eigvals(A)
    sigma = _sigma_max(A, B, C, D, discrete)
    best, where = -1.0, 0.0
    dist = 1.0 - np.abs(ev) if discrete else -ev.real
    for k in np.argsort(dist)[:4]:
        w0 = float(abs(np.angle(ev[k]) if discrete else ev[k].imag))
        half = max(50.0 * abs(dist[k]), 1e-15)
        res = opt.minimize_scalar(lambda w: -sigma(w), bounds=(w0 - half, w0 + half),
                                  method="bounded", options={"xatol": 1e-3 * half})
        for w in (w0, float(res.x)):
            s = sigma(w)
            if s > best:
                best, where = s, abs(w)
    return best, (where / as_dt_value(dt) if discrete else where)


def hinfnorm_abcd(A, B, C, D, dt, tol=1e-10, stability_tol=None, check_stability=True,
                  polish=True):
    """H∞ norm and peak frequency of the realisation (A, B, C, D).

    ``dt`` is None or 0 for continuous time, True or a positive float for
    discrete time.  This is the matrix-level core of :func:`hinfnorm`; it
    skips building a StateSpace object, for loops over many small systems.
    With ``check_stability=False`` the caller vouches that A is stable by the
    module's rule (it has classified a whole batch of eigenvalues at once)
    and AB13DD is called directly.  ``polish=False`` skips the refinement of
    AB13DD's peak near the boundary (:data:`POLISH_DISTANCE`).
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    C = np.asarray(C, dtype=float)
    D = np.asarray(D, dtype=float)
    with small_dense(A.shape[0]):       # one BLAS thread: see hinf_tracking._threads
        return _hinfnorm_abcd(A, B, C, D, dt, tol, stability_tol, check_stability, polish)


def _hinfnorm_abcd(A, B, C, D, dt, tol, stability_tol, check_stability, polish):
    discrete = is_discrete_dt(dt)
    n = A.shape[0]
    p, m = D.shape
    if n and check_stability:
        ev, classes = pole_classes(A, discrete, stability_tol)
        if np.any(classes != STABLE):
            return float("inf"), unstable_fpeak(ev, classes, discrete, dt)
    if p == 0 or m == 0:
        return 0.0, 0.0
    if n == 0 or not np.any(B) or not np.any(C):
        return float(sla.svdvals(D)[0]), 0.0
    jobd = "D" if np.any(D) else "Z"
    try:
        gpeak, fpeak = _ab13dd()("D" if discrete else "C", "I", "S", jobd, n, m, p,
                                 A, np.eye(n), B, C, D, tol)
    except Exception as exc:
        raise NormComputationError(
            f"SLICOT AB13DD did not converge on a stable system of order {n} "
            f"(tol={tol}): {exc}") from exc
    if not np.isfinite(gpeak):
        # stable by our rule but inside AB13DD's own boundary threshold
        return _peak_search(A, B, C, D, discrete, dt)
    if polish and np.isfinite(fpeak):
        gpeak, fpeak = _polish(A, B, C, D, discrete, float(gpeak), float(fpeak))
    if discrete and np.isfinite(fpeak):
        fpeak = fpeak / as_dt_value(dt)
    return float(gpeak), float(fpeak)


#: poles closer than this to the boundary get AB13DD's peak polished (measured
#: on the paper's leader and printed F: AB13DD's peak was up to 3.1e-3 below
#: σ_max's local maximum for 1 - ρ in [1e-5, 3e-5] and up to 4.3e-6 in
#: [1e-4, 1e-3]; beyond 1e-3 at most 4.4e-9, within the 1e-8 allowed for it)
POLISH_DISTANCE = 1e-3
#: frequencies per window on each level of the polish's grid refinement
POLISH_GRID = 33
#: the polish refines each window's grid step down to this fraction of its width
POLISH_XTOL = 1e-6


def _sigma_grid(A, B, C, D, discrete):
    """Vectorised ``ω -> σ_max(G)`` for the polish's grids: the same LU solves
    as :func:`_sigma_max`, stacked over the frequencies.

    The Schur form ``(zI - T)⁻¹`` and the modal form ``C V diag(1/(z - λ_k)) V⁻¹ B``
    were tried and rejected: on the paper's leader with poles 1e-6 to 1e-8
    inside the circle they were off by 1e-7 to 1e-4 relative, where the
    plain LU solve agreed with a 40-digit evaluation to about 1e-11.
    """
    n, m = B.shape
    eye = np.eye(n)
    Bc = B.astype(complex)
    vector = min(D.shape) == 1

    def sigma(w):
        z = np.exp(1j * w) if discrete else 1j * w
        X = np.linalg.solve(z[:, None, None] * eye - A, np.broadcast_to(Bc, (w.size, n, m)))
        G = C @ X + D
        if vector:
            return np.sqrt(np.sum(np.abs(G) ** 2, axis=(1, 2)))
        return np.linalg.svd(G, compute_uv=False)[:, 0]

    return sigma


def _polish(A, B, C, D, discrete, gpeak, fpeak):
    """Refine AB13DD's peak for lightly damped systems (poles within
    :data:`POLISH_DISTANCE` of the boundary).

    There AB13DD (tol 1e-10) was measured to return a peak up to 1e-3 too low
    (a mode with 1 - ρ = 1.1e-5: 7.9215 where σ_max reaches 7.9317), and to
    vary by that much between matrices equal to 1e-16.  Every evaluation of
    σ_max(G(e^{jω})) is a true lower bound of the norm, so the larger of AB13DD's
    value and a local maximisation around its peak and around the frequencies of
    the poles nearest the boundary is returned.

    Each window (half-width 20 times the pole's distance to the boundary; the
    same around AB13DD's peak; windows that coincide are merged) gets a grid
    of :data:`POLISH_GRID` frequencies, all windows at once, refined around
    each window's best point until the grid step is :data:`POLISH_XTOL` of
    the window's width; a parabola through the best point and its neighbours
    gives the last frequency.  The value is σ_max there (:func:`_sigma_grid`).
    """
    ev = np.linalg.eigvals(A)
    dist = 1.0 - np.abs(ev) if discrete else -ev.real
    near = np.flatnonzero(dist < POLISH_DISTANCE)
    if near.size == 0:
        return gpeak, fpeak
    top = np.pi if discrete else np.inf
    order = near[np.argsort(dist[near])][:2]
    wins = [(float(abs(np.angle(ev[k])) if discrete else abs(ev[k].imag)),
             max(20.0 * float(dist[k]), 1e-12)) for k in order]
    if np.isfinite(fpeak) and all(abs(fpeak - w0) > 0.25 * half for w0, half in wins):
        wins.append((float(fpeak), wins[0][1]))
    merged = []
    for w0, half in wins:
        if all(abs(w0 - w1) > 0.25 * min(half, h1) for w1, h1 in merged):
            merged.append((w0, half))
    lo0 = np.array([max(0.0, w0 - half) for w0, half in merged])
    hi0 = np.array([min(top, w0 + half) for w0, half in merged])
    keep = hi0 > lo0
    lo0, hi0 = lo0[keep], hi0[keep]
    if lo0.size == 0:
        return gpeak, fpeak
    sigma = _sigma_grid(A, B, C, D, discrete)
    t = np.linspace(0.0, 1.0, POLISH_GRID)
    lo, hi = lo0.copy(), hi0.copy()
    rows = np.arange(lo.size)
    best_g, best_w = gpeak, fpeak
    while True:
        grid = lo[:, None] + (hi - lo)[:, None] * t[None, :]
        try:
            vals = sigma(grid.ravel()).reshape(grid.shape)
        except np.linalg.LinAlgError:       # a grid point exactly on a pole
            break
        vals[~np.isfinite(vals)] = -np.inf
        k = np.argmax(vals, axis=1)
        top_k = int(np.argmax(vals[rows, k]))
        if vals[top_k, k[top_k]] > best_g:
            best_g, best_w = float(vals[top_k, k[top_k]]), float(grid[top_k, k[top_k]])
        step = (hi - lo) / (POLISH_GRID - 1)
        if np.all(step <= POLISH_XTOL * (hi0 - lo0)):
            break
        where = grid[rows, k]
        lo, hi = np.maximum(lo0, where - step), np.minimum(hi0, where + step)
    # the vertex of the parabola through the best grid point and its neighbours
    inner = (k > 0) & (k < POLISH_GRID - 1)
    if np.any(inner):
        r = rows[inner]
        y0, y1, y2 = vals[r, k[inner] - 1], vals[r, k[inner]], vals[r, k[inner] + 1]
        curv = y0 - 2.0 * y1 + y2
        ok = np.isfinite(curv) & (curv < 0)
        if np.any(ok):
            shift = 0.5 * (y0[ok] - y2[ok]) / curv[ok]
            w = grid[r[ok], k[inner][ok]] + np.clip(shift, -1.0, 1.0) * step[r[ok]]
            v = sigma(w)
            j = int(np.argmax(v))
            if v[j] > best_g:
                best_g, best_w = float(v[j]), float(w[j])
    return best_g, best_w


def _as_statespace(sys):
    import control as ct

    if isinstance(sys, ct.StateSpace):
        return sys
    if isinstance(sys, ct.TransferFunction):
        try:
            return ct.tf2ss(sys)
        except ValueError as exc:       # improper transfer functions
            raise ParameterError(
                f"hinfnorm needs a proper transfer function (one with a state-space "
                f"realisation); python-control could not realise it: {exc}") from None
    raise NotLTIError(
        "hinfnorm expects a python-control LTI system (StateSpace or "
        f"TransferFunction), or a list of them; got {type(sys).__name__}")


def check_tol(tol, name="tol"):
    """AB13DD's relative accuracy, a number in [0, 1) (see ``_validation.as_tol``)."""
    return as_tol(tol, name)


def hinfnorm(sys, tol=1e-10, stability_tol=None):
    """H∞ norm of a linear time-invariant system.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction, or a list of them
        Continuous or discrete time, SISO or MIMO; static gains and systems
        without states are allowed.  ``dt=None`` counts as continuous time
        (as in python-control).
    tol : float, optional
        Relative accuracy passed to SLICOT AB13DD, ``0 <= tol < 1``.
    stability_tol : float or None, optional
        None (default): the stability rule of the module docstring, decided
        from each pole's own error bound.  A number: a fixed boundary band
        (explicit override).

    Returns
    -------
    norm : float
        ``sup_ω σ_max(G(e^{jω}))`` (or ``G(jω)``) when the system is internally
        stable, ``inf`` otherwise.
    fpeak : float
        Frequency of the peak, in rad per time unit (rad/sample when
        ``dt=True``); see the module docstring for the unstable cases.

    For a list (or tuple) of k systems, one float array of shape (k, 2) whose
    row i is ``(norm, fpeak)`` of system i (``res[:, 0]`` are the norms).

    Raises
    ------
    NotLTIError
        `sys` is not a StateSpace or TransferFunction.
    InputTypeError
        `tol` or `stability_tol` is not a number (a str, a bool, None for `tol`).
    ParameterError
        `tol` outside ``[0, 1)`` or a negative `stability_tol`.
    NormComputationError
        AB13DD did not converge.

    See Also
    --------
    control.linfnorm : the L∞ norm, finite for unstable systems.

    References
    ----------
    .. [1] N. A. Bruinsma and M. Steinbuch, "A fast algorithm to compute the
       H∞-norm of a transfer function matrix", Systems & Control Letters 14,
       287-293, 1990 (the algorithm of SLICOT AB13DD).
    .. [2] E. Anderson et al., LAPACK Users' Guide, 3rd ed., SIAM, 1999, §4.8
       (error bounds for the nonsymmetric eigenproblem).

    Examples
    --------
    >>> import control as ct, hinf_tracking as ht
    >>> ht.hinfnorm(ct.ss(0.8, 1, 1, 0, True))     # 1/(z - 0.8): peak 5 at z = 1
    (5.000000000000001, 0.0)
    >>> ht.hinfnorm(ct.ss(1.2, 1, 1, 0, True))[0]  # unstable
    inf
    >>> norm, _ = ht.hinfnorm(ct.ss(1 - 1e-9, 1, 1, 0, True))  # stable, 1e-9 inside
    >>> round(norm * 1e-9, 6)                                  # 1/(1 - a) = 1e9
    1.0
    """
    check_tol(tol)
    _check_stability_tol(stability_tol)
    if isinstance(sys, (list, tuple)):
        results = [hinfnorm(s, tol, stability_tol) for s in sys]
        return np.array(results, dtype=float).reshape(len(results), 2)
    ss = _as_statespace(sys)
    dt = ss.dt if is_discrete_dt(ss.dt) else None
    return hinfnorm_abcd(ss.A, ss.B, ss.C, ss.D, dt, tol, stability_tol)
