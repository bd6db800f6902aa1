"""The H∞ norm of an LTI system, with MATLAB's semantics, through SLICOT AB13DD.

python-control's :func:`control.linfnorm` returns the L∞ norm, which is finite
for an unstable system without poles on the stability boundary.
:func:`hinfnorm` returns the H∞ norm: ``inf`` whenever the realisation is not
internally stable, and AB13DD's peak gain otherwise.

Stability
---------
The system is judged on the eigenvalues of its A matrix (so a hidden,
uncontrollable or unobservable unstable mode gives ``inf``, as internal
stability requires), by the package's one stability rule,
:mod:`hinf_tracking.lti.stability`: a pole is on the boundary only when the
boundary comes within the *rounding-level pseudospectrum* of A, after A is
split into its irreducible blocks and each block is balanced.  So a defective
or repeated pole far from the boundary (1/(s+1)², a delay z⁻³, an FIR
filter, 1/(z - 0.5)²) is stable; a pole 1e-12 inside the unit circle is
stable and gives its finite norm of about 1e12; a Jordan block, a double
integrator or a rotation *on* the boundary gives ``inf``; and the verdict does
not change under a diagonal similarity.

``stability_tol`` (a number) overrides the rule with a fixed band: inside when
``d_k > stability_tol`` (continuous time: ``stability_tol · max(1, |λ_k|)``),
outside when ``d_k < -stability_tol``, on the boundary otherwise.

How the reference tools decide (for comparison):

=====================================  ==========================================
tool                                   "unstable" when
=====================================  ==========================================
hinf_tracking (this module)            the rounding-level pseudospectrum of the
                                       balanced irreducible blocks meets the
                                       boundary, or a pole is outside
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

Input and scaling
-----------------
NaN or inf anywhere in A, B, C, D (or in a transfer function's
coefficients), or a NaN/inf/negative ``dt``, raises
:class:`~hinf_tracking.exceptions.NonFiniteError` (or ParameterError for
``dt``) before any SLICOT call: SLICOT can loop forever on NaN.

Before AB13DD the realisation is scaled by powers of two, which is exact:
continuous-time A and B are divided by ``α ≈ max|A|`` (a change of time unit,
``G(s) -> G(αs)``, which leaves the norm unchanged and multiplies ``fpeak`` by
α); B, C and D are divided so that their largest entries are about 1, and the
states are balanced by SLICOT TB01ID.  The norm is AB13DD's value times the
product of the I/O factors, so any finite norm up to the float range comes
back right.  A norm beyond the float range comes back as ``inf`` with a
:class:`NormOverflowWarning` (fpeak is then the finite peak frequency).

Timebase
--------
``dt=None`` (python-control's "unspecified timebase") is treated as
continuous time, as python-control's own :func:`control.linfnorm` and
:func:`control.system_norm` do (``isctime()`` is True for ``dt=None``); ``dt=0``
is continuous time; ``True`` or a positive float is discrete time.

Verification
------------
:func:`hinfnorm` then checks AB13DD's value by the level-set tests of
:mod:`hinf_tracking.lti.level_set` at its level (systems of at most
:data:`VERIFY_MAX_STATES` states, at most three eigenproblems): where σ_max is
found above it by more than ``2 tol``, that value and its frequency are
returned.  AB13DD was measured 3.5e-4 low on a 6-state discrete realisation
with cond(T) = 1e8 (5.9443380 where σ_max at 0.118525 rad is 5.94641331 with
60 digits; tests/test_level_set.py).  The loops over many small systems
(:func:`hinfnorm_abcd`, the mode norms) do not verify.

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

import math
import warnings

import numpy as np
import scipy.linalg as sla

from ._polish import POLISH_DISTANCE, polish_peak
from .._threads import small_dense
from .._validation import (as_dt_value, as_stability_tol, as_tol, check_finite,
                           is_discrete_dt)
from ..exceptions import (NormComputationError, NormOverflowWarning, NotLTIError, ParameterError,
                          SolverNotInstalledError)
from .level_set import balanced_states, level_set_bracket, sigma_max_function
from .stability import BOUNDARY, STABLE, UNSTABLE, is_stable, pole_classes

__all__ = ["hinfnorm", "is_stable", "pole_classes", "STABLE", "BOUNDARY", "UNSTABLE",
           "POLISH_DISTANCE", "RAW_PEAK_SHORTFALL", "AB13DD_MIN_TOL", "VERIFY_MAX_STATES"]


def _slycot(name):
    try:
        import slycot
    except ImportError as exc:  # pragma: no cover - slycot is a hard dependency
        raise SolverNotInstalledError(
            "hinfnorm needs slycot (SLICOT AB13DD); install it with "
            "'pip install slycot'") from exc
    return getattr(slycot, name)


def _check_stability_tol(stability_tol):
    """None or a finite number >= 0 (see ``_validation.as_stability_tol``)."""
    return as_stability_tol(stability_tol)


def unstable_fpeak(ev, classes, discrete, dt):
    """The frequency reported with an infinite norm (see the module docstring)."""
    on = classes == BOUNDARY
    if np.any(on):
        if discrete:
            return float(np.min(np.abs(np.angle(ev[on])))) / as_dt_value(dt)
        return float(np.min(np.abs(ev[on].imag)))
    return float("nan")


def _peak_search(A, B, C, D, discrete):
    """σ_max at and around the poles nearest the boundary: a fallback for the
    rare stable system within AB13DD's own boundary threshold."""
    import scipy.optimize as opt

    ev = np.linalg.eigvals(A)
    sigma = sigma_max_function(A, B, C, D, discrete)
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
    return best, where


def hinfnorm_abcd(A, B, C, D, dt, tol=1e-10, stability_tol=None, check_stability=True,
                  polish=True, verify=False):
    """H∞ norm and peak frequency of the realisation (A, B, C, D).

    ``dt`` is None or 0 for continuous time, True or a positive float for
    discrete time.  This is the matrix-level core of :func:`hinfnorm`; it
    skips building a StateSpace object, for loops over many small systems.
    With ``check_stability=False`` the caller vouches that A is stable by the
    package's rule (it has classified a whole batch of eigenvalues at once)
    and AB13DD is called directly.  ``polish=False`` skips the refinement of
    AB13DD's peak near the boundary (:data:`POLISH_DISTANCE`).  ``verify=True``
    checks AB13DD's value by the level-set test (:data:`VERIFY_MAX_STATES`;
    :func:`hinfnorm` does).

    Raises
    ------
    NonFiniteError
        NaN or inf in A, B, C or D (checked before any SLICOT call).
    ParameterError
        `dt` is NaN, infinite or negative.
    """
    arrays = []
    for name, X in (("A", A), ("B", B), ("C", C), ("D", D)):
        arrays.append(check_finite(np.asarray(X, dtype=float), name))
    discrete = is_discrete_dt(dt)
    with small_dense(arrays[0].shape[0]):   # one BLAS thread: see hinf_tracking._threads
        return _hinfnorm_abcd(*arrays, discrete, dt, tol, stability_tol, check_stability,
                              polish, verify)


def _exponent(x):
    """e with 2^e the power of two nearest ``x > 0`` (0 for 0): scaling by 2^e is exact."""
    if not x > 0:
        return 0
    mantissa, exponent = math.frexp(float(x))       # x = mantissa 2^exponent, [0.5, 1)
    return exponent - int(mantissa < 0.7071067811865476)


def _pow2(x):
    """The power of two nearest ``x > 0`` (1 for 0)."""
    return math.ldexp(1.0, _exponent(x))


def _scaled(A, B, C, D, discrete):
    """Two realisations of G, the exponent of the norm's factor and the frequency's factor.

    The states are balanced by SLICOT TB01ID (a diagonal similarity; it makes
    ``|B_i|`` and ``|C_i|`` of each state comparable, so that ``max|B| max|C|``
    measures G and not the realisation's scaling).  Continuous time: A, B are
    divided by α ≈ max|A_balanced| (a change of time unit, frequencies x α).
    Then B, C, D are divided by powers of two (``np.ldexp``: exact, and no
    intermediate product that could overflow) so that the balanced ones have
    largest entries about 1.

    Returns ``(balanced, plain, e, alpha)``, the norm being ``2^e`` times that of
    the scaled G: AB13DD sees ``balanced``; the polish and the fallback search
    evaluate σ_max on ``plain``, which differs from the caller's realisation by
    powers of two only, so their values are σ_max in the caller's own
    coordinates, to the bit.
    """
    Ab, Bb, Cb = balanced_states(A, B, C)
    alpha = 1.0 if discrete else _pow2(np.abs(Ab).max())
    if alpha != 1.0:
        A, B, Ab, Bb = A / alpha, B / alpha, Ab / alpha, Bb / alpha
    eb, ec = _exponent(np.abs(Bb).max()), _exponent(np.abs(Cb).max())
    dmax = float(np.abs(D).max()) if D.size else 0.0
    ed = max(0, _exponent(math.ldexp(dmax, -eb - ec))) if dmax > 0 else 0
    if eb == ec == ed == 0:
        return (Ab, Bb, Cb, D), (A, B, C, D), 0, alpha
    D = np.ldexp(D, -eb - ec - ed)
    balanced = (Ab, np.ldexp(Bb, -eb), np.ldexp(Cb, -ec - ed), D)
    plain = (A, np.ldexp(B, -eb), np.ldexp(C, -ec - ed), D)
    return balanced, plain, eb + ec + ed, alpha


def _verified(A, B, C, D, discrete, gpeak, fpeak, tol):
    """AB13DD's peak, or the larger σ_max that level-set tests at its level find
    (:data:`VERIFY_MAX_STATES`): only a rise above ``(1 + 2 tol)`` counts."""
    if A.shape[0] > VERIFY_MAX_STATES or not np.isfinite(fpeak) or gpeak <= 0:
        return gpeak, fpeak
    res = level_set_bracket(A, B, C, D, True if discrete else 0, lower=gpeak, fpeak=fpeak,
                            rtol=max(10 * tol, AB13DD_MIN_TOL), max_levels=VERIFY_LEVELS,
                            check_stability=False)
    if res.lower > gpeak * (1 + 2 * max(tol, AB13DD_MIN_TOL)):
        return res.lower, res.fpeak
    return gpeak, fpeak


def _hinfnorm_abcd(A, B, C, D, discrete, dt, tol, stability_tol, check_stability, polish,
                   verify):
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
    balanced, (A, B, C, D), exponent, alpha = _scaled(A, B, C, D, discrete)
    gpeak, fpeak = _ab13dd(*balanced, discrete, tol)
    if not np.isfinite(gpeak):
        # stable by our rule but inside AB13DD's own boundary threshold
        gpeak, fpeak = _peak_search(A, B, C, D, discrete)
    elif polish and np.isfinite(fpeak):
        gpeak, fpeak = polish_peak(A, B, C, D, discrete, gpeak, fpeak)
    if verify:
        gpeak, fpeak = _verified(A, B, C, D, discrete, gpeak, fpeak, tol)
    return _unscaled(gpeak, fpeak, exponent, alpha if not discrete else 1.0 / as_dt_value(dt))


def raw_peak_abcd(A, B, C, D, dt, tol=1e-10):
    """AB13DD's peak on the realisation as given: no stability test, no scaling, no
    balancing, no polish (fallback search only where AB13DD reports inf).

    The caller vouches that (A, B, C, D) is finite and stable.  The value is
    low by at most :data:`RAW_PEAK_SHORTFALL` (measured), which is what
    :meth:`ModeFamily.network_norm` needs to pick the modes that can be the
    largest before computing those exactly.  fpeak is in rad/sample
    (discrete) or rad per time unit.
    """
    discrete = is_discrete_dt(dt)
    if D.size == 0:
        return 0.0, 0.0
    gpeak, fpeak = _ab13dd(A, B, C, D, discrete, tol)
    if not np.isfinite(gpeak):
        gpeak, fpeak = _peak_search(A, B, C, D, discrete)
    if discrete and np.isfinite(fpeak):
        fpeak = fpeak / as_dt_value(dt)
    return float(gpeak), float(fpeak)


#: AB13DD is never called with a tolerance below this: at 1e-12 (or 0) it was
#: measured to return a local peak, up to 1 % low, on 2 of 300 random MIMO systems
#: of orders 1-5 (none at 1e-10, where the same systems agree with a sweep)
AB13DD_MIN_TOL = 1e-10
#: :func:`hinfnorm` checks AB13DD's value by level-set tests up to this many
#: states, with at most VERIFY_LEVELS eigenproblems (module docstring)
VERIFY_MAX_STATES = 200
VERIFY_LEVELS = 3


def _ab13dd(A, B, C, D, discrete, tol):
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    jobd = "D" if np.any(D) else "Z"
    try:
        gpeak, fpeak = _slycot("ab13dd")("D" if discrete else "C", "I", "S", jobd, n, m, p,
                                         A, np.eye(n), B, C, D, max(tol, AB13DD_MIN_TOL))
    except Exception as exc:
        raise NormComputationError(
            f"SLICOT AB13DD did not converge on a stable system of order {n} "
            f"(tol={tol}): {exc}") from exc
    return float(gpeak), float(fpeak)


def _unscaled(gpeak, fpeak, exponent, frequency_factor):
    """The norm ``gpeak 2^exponent`` and fpeak in the caller's units; inf with a
    :class:`NormOverflowWarning` past the float range."""
    try:
        norm = math.ldexp(gpeak, exponent) if np.isfinite(gpeak) else gpeak
    except OverflowError:
        norm = float("inf")
    if np.isinf(norm) and np.isfinite(gpeak):
        warnings.warn(f"the H-infinity norm is finite but beyond the float range "
                      f"({gpeak:.6g} x 2^{exponent}); returning inf",
                      NormOverflowWarning, stacklevel=4)
    if np.isfinite(fpeak):
        fpeak = fpeak * frequency_factor
    return float(norm), float(fpeak)


#: how far AB13DD's raw peak was measured below σ_max's own peak, at worst
#: (unbalanced realisations, 1 - ρ in [1e-5, 3e-5]; balanced, the shortfall
#: measured on the same modes was at most 1.5e-8): a mode whose raw value is
#: more than twice this below another's cannot be the largest
RAW_PEAK_SHORTFALL = 3.1e-3


def _as_statespace(sys):
    import control as ct

    if isinstance(sys, ct.StateSpace):
        return sys
    if isinstance(sys, ct.TransferFunction):
        for i, row in enumerate(sys.num):
            for j, num in enumerate(row):
                check_finite(np.asarray(num, dtype=float), f"the numerator [{i}][{j}]")
                check_finite(np.asarray(sys.den[i][j], dtype=float),
                             f"the denominator [{i}][{j}]")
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
        Relative accuracy passed to SLICOT AB13DD, ``0 <= tol < 1``; values
        below :data:`AB13DD_MIN_TOL` (1e-10) are raised to it (below it AB13DD
        was measured to return a local peak).
    stability_tol : float or None, optional
        None (default): the stability rule of :mod:`hinf_tracking.lti.stability`
        (the rounding-level pseudospectrum).  A number: a fixed boundary band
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
    NonFiniteError
        NaN or inf in the system's matrices or coefficients (before any SLICOT
        call, which could otherwise loop forever).
    InputTypeError
        `tol` or `stability_tol` is not a number (a str, a bool, None for `tol`).
    ParameterError
        `tol` outside ``[0, 1)``, a negative `stability_tol`, or a NaN,
        infinite or negative ``dt``.
    NormComputationError
        AB13DD did not converge.

    Warns
    -----
    NormOverflowWarning
        The norm is finite but beyond the float range; ``inf`` is returned.

    See Also
    --------
    control.linfnorm : the L∞ norm, finite for unstable systems.
    hinf_tracking.is_stable : the stability verdict that makes the norm ``inf``.
    hinf_tracking.lti.stability.stability_report : how the stability verdict was reached.
    hinf_tracking.mode_norms : the norms of Theorem 1's mode systems, batched.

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
    >>> ht.hinfnorm(ct.tf(1, [1, 2, 1]))[0]     # 1/(s+1)^2: a defective pole far inside
    1.0
    """
    check_tol(tol)
    _check_stability_tol(stability_tol)
    if isinstance(sys, (list, tuple)):
        results = [hinfnorm(s, tol, stability_tol) for s in sys]
        return np.array(results, dtype=float).reshape(len(results), 2)
    ss = _as_statespace(sys)
    dt = ss.dt if is_discrete_dt(ss.dt) else None
    return hinfnorm_abcd(ss.A, ss.B, ss.C, ss.D, dt, tol, stability_tol, verify=True)
