"""The H∞ norm of an LTI system, with MATLAB's semantics, through SLICOT AB13DD.

python-control's :func:`control.linfnorm` returns the L∞ norm, which is finite
for an unstable system without poles on the stability boundary.
:func:`hinfnorm` returns the H∞ norm: ``inf`` whenever the realisation is not
internally stable, and AB13DD's peak gain otherwise.

Stability boundary
------------------
The system is judged on the eigenvalues of its A matrix (so a hidden,
uncontrollable or unobservable unstable mode gives ``inf``, as internal
stability requires).  An eigenvalue counts as unstable when it lies on or
outside the boundary up to ``stability_tol`` (default ``sqrt(eps) ≈ 1.5e-8``):

* discrete time: ``|z| >= 1 - stability_tol``;
* continuous time: ``Re(s) >= -stability_tol * max(1, |s|)``.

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

from .exceptions import NormComputationError, NotLTIError, ParameterError, SolverNotInstalledError

__all__ = ["hinfnorm", "STABILITY_TOL", "is_stable"]

#: default tolerance of the stability boundary test
STABILITY_TOL = float(np.sqrt(np.finfo(float).eps))


def _ab13dd():
    try:
        from slycot import ab13dd
    except ImportError as exc:  # pragma: no cover - slycot is a hard dependency
        raise SolverNotInstalledError(
            "hinfnorm needs slycot (SLICOT AB13DD); install it with "
            "'pip install slycot'") from exc
    return ab13dd


def _dt_value(dt):
    return 1.0 if dt is True else float(dt)


def _inside(ev, discrete, stability_tol):
    """The boundary test of the module docstring, on eigenvalues."""
    if discrete:
        return bool(np.all(np.abs(ev) < 1.0 - stability_tol))
    return bool(np.all(ev.real < -stability_tol * np.maximum(1.0, np.abs(ev))))


def is_stable(A, discrete, stability_tol=STABILITY_TOL):
    """Whether every eigenvalue of `A` is strictly inside the stability region."""
    A = np.asarray(A, dtype=float)
    return A.size == 0 or _inside(np.linalg.eigvals(A), discrete, stability_tol)


def _unstable_fpeak(ev, discrete, dt, stability_tol):
    """Frequency reported with an infinite norm (see module docstring)."""
    if discrete:
        on = np.abs(np.abs(ev) - 1.0) <= stability_tol
        if np.any(on):
            return float(np.min(np.abs(np.angle(ev[on])))) / _dt_value(dt)
    else:
        on = np.abs(ev.real) <= stability_tol * np.maximum(1.0, np.abs(ev))
        if np.any(on):
            return float(np.min(np.abs(ev[on].imag)))
    return float("nan")


def hinfnorm_abcd(A, B, C, D, dt, tol=1e-10, stability_tol=STABILITY_TOL,
                  check_stability=True):
    """H∞ norm and peak frequency of the realisation (A, B, C, D).

    ``dt`` is None or 0 for continuous time, True or a positive float for
    discrete time.  This is the matrix-level core of :func:`hinfnorm`; it
    skips building a StateSpace object, for loops over many small systems.
    With ``check_stability=False`` the caller vouches that A is stable (it has
    checked a whole batch of eigenvalues at once) and AB13DD is called directly.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    C = np.asarray(C, dtype=float)
    D = np.asarray(D, dtype=float)
    discrete = not (dt is None or dt is False or dt == 0)
    n = A.shape[0]
    p, m = D.shape
    if n and check_stability:
        ev = np.linalg.eigvals(A)
        if not _inside(ev, discrete, stability_tol):
            return float("inf"), _unstable_fpeak(ev, discrete, dt, stability_tol)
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
            f"SLICOT AB13DD failed on a stable system of order {n} with tol={tol}: "
            f"{exc}. A larger tol may help") from exc
    if discrete and np.isfinite(fpeak):
        fpeak = fpeak / _dt_value(dt)
    return float(gpeak), float(fpeak)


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


def hinfnorm(sys, tol=1e-10, stability_tol=STABILITY_TOL):
    """H∞ norm of a linear time-invariant system.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction, or a list of them
        Continuous or discrete time, SISO or MIMO; static gains and systems
        without states are allowed.
    tol : float, optional
        Relative accuracy passed to SLICOT AB13DD, ``0 <= tol < 1``.
    stability_tol : float, optional
        Tolerance of the stability boundary test (see the module docstring).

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

    Examples
    --------
    >>> import control as ct, hinf_tracking as ht
    >>> ht.hinfnorm(ct.ss(0.8, 1, 1, 0, True))     # 1/(z - 0.8): peak 5 at z = 1
    (5.000000000000001, 0.0)
    >>> ht.hinfnorm(ct.ss(1.2, 1, 1, 0, True))[0]  # unstable
    inf
    """
    if isinstance(tol, bool) or not isinstance(tol, (int, float, np.floating)) \
            or not 0 <= tol < 1:
        raise ParameterError(f"tol must be a number in [0, 1), got {tol!r}")
    if isinstance(stability_tol, bool) or not isinstance(
            stability_tol, (int, float, np.floating)) or not stability_tol >= 0:
        raise ParameterError(f"stability_tol must be a number >= 0, got {stability_tol!r}")
    if isinstance(sys, (list, tuple)):
        results = [hinfnorm(s, tol, stability_tol) for s in sys]
        return np.array(results, dtype=float).reshape(len(results), 2)
    ss = _as_statespace(sys)
    # dt=None (python-control's "unspecified timebase") is treated as
    # continuous time, dt=0 too; True or a positive float is discrete time.
    dt = ss.dt if (ss.dt is True or (ss.dt not in (None, False) and ss.dt > 0)) else None
    return hinfnorm_abcd(ss.A, ss.B, ss.C, ss.D, dt, tol, stability_tol)
