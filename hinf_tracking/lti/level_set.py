"""The level-set test of the H∞ norm, and a bracket of the norm built on it.

A level γ above ``σ_max(D)`` is a singular value of ``G`` at a boundary point
(``z = e^{jθ}`` in discrete time, ``s = jω`` in continuous time) exactly when
that point is an eigenvalue of the symplectic pencil (discrete time)::

    [[Ā, B R⁻¹ Bᴴ], [0, I]] - z [[I, 0], [Cᴴ S C, Āᴴ]]

or of the Hamiltonian matrix ``[[Ā, B R⁻¹ Bᴴ], [-Cᴴ S C, -Āᴴ]]`` (continuous
time), with ``R = γ² I - Dᴴ D``, ``S = I + D R⁻¹ Dᴴ`` and
``Ā = A + B R⁻¹ Dᴴ C`` (Boyd & Balakrishnan; in discrete time the pencil of
Bruinsma & Steinbuch's algorithm, which AB13DD implements).  For a
stable system whose σ_max is below γ somewhere, ‖G‖∞ < γ exactly when no
eigenvalue lies on the boundary: σ_max is continuous, so a peak above γ
crosses γ.

The discrete pencil ``M - zL`` is turned into one standard eigenproblem by a
Cayley map ``s = (z - a)/(z + a)`` with ``a = ±1``: its eigenvalues s are those
of ``W = (M + aL)⁻¹ (M - aL)``, and the circle becomes the imaginary axis.  The
a with the better conditioned ``M + aL`` is taken (an eigenvalue of the pencil
near ``z = -a`` makes it ill-conditioned), or ``a = i`` when both are poor (a
peak at θ = 0 and a pole near θ = π).  On this machine a standard
eigenproblem of order 2n was 3× (n = 300) to 16× (n = 1,200) faster than the
QZ algorithm on the pencil.

**Which eigenvalues may be on the boundary** (the rule, stated once here).
The level is normalised to 1 (B, C, D divided by √γ, √γ, γ).  W is formed to
``ε_W = c eps cond(R) ‖W‖`` in continuous time and to
``c eps cond(R) (cond(M + aL) ‖W‖ + ‖(M + aL)⁻¹‖ (‖M‖ + ‖L‖))`` in discrete
time (the inverse is not backward stable for the pencil; a pencil error model without cond(M + aL)
dropped true crossings of systems with a pole near ``z = -a`` or with γ just
above ‖D‖, found by a review), so an eigenvalue s may have moved by its
first-order error ``κ(s) ε_W`` (κ from its unit left and right eigenvectors).
An eigenvalue is a *candidate* when it is within :data:`CANDIDATE_GAP` of the
boundary, or when its distance is within three times its error and the
ε_W-pseudospectrum of W reaches the boundary point nearest to it (σ_min of
``W - sI`` there, by inverse iteration; at most :data:`MAX_SUSPECTS` such
checks).  Candidates whose error discs overlap are not resolved from each
other and form one group (the pair z, 1/z̄ that the two crossings of a peak
become when γ is just above it; or crossings closer than rounding resolves);
the group locates crossings to the larger of the error of its mean (the norm
of its spectral projector, which stays moderate when the single eigenvalues
are ill-conditioned) and half its spread.  A resolved candidate farther from
the boundary than three times its error is off it; the others are
crossings, or cannot be excluded.

**Clear.**  σ_max is evaluated at every candidate left and between each two
neighbours (Bruinsma & Steinbuch's points).  A true crossing pair brackets an
arc on which σ_max > γ, and the midpoint of two neighbouring crossings lies in
it, so the level is *clear* when no group is left, or when every evaluation is
below γ and every candidate and group is placed to :data:`POSITION_SHARE` of the least
damping of A (the width of the sharpest peak G can have).  When a group
is placed worse, or two groups are not resolved from each other, the test is
*unreliable* (NormComputationError): :func:`level_set_bracket` then evaluates
the guesses anyway (they can still raise the lower end) and otherwise widens
the level, up to :data:`MAX_WIDTH`; beyond that it claims no upper end.  A
platoon of 100 cars with equal weights (one Jordan block of order 100 in D̆)
is unreliable at every width; a 6-state realisation with cond(T) = 1e8 is
unreliable where a band-only test had called a level clear that was below the
norm (tests/test_level_set.py).

This is the test AB13DD makes, with its evaluations and its error model made
explicit; it is first-order perturbation theory, not an interval-arithmetic
proof.

The algorithms: S. Boyd and V. Balakrishnan, "A regularity result for the
singular values of a transfer matrix and a quadratically convergent algorithm
for computing its L∞-norm", Systems & Control Letters 15, 1990; N. A. Bruinsma
and M. Steinbuch, "A fast algorithm to compute the H∞-norm of a transfer
function matrix", Systems & Control Letters 14, 1990.
"""

import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .._threads import small_dense
from .._validation import as_dt_value, as_positive_int, check_finite, is_discrete_dt
from ..exceptions import NormComputationError, ParameterError
from ._crossings import (CANDIDATE_GAP, MAX_SUSPECTS, POSITION_SHARE, Unreliable,
                         boundary_matrix, candidates, grouped)
from .stability import is_stable

__all__ = ["LevelSetBracket", "level_set_crossings", "level_set_bracket",
           "sigma_max_function", "balanced_states", "CANDIDATE_GAP", "POSITION_SHARE",
           "MAX_SUSPECTS", "MAX_WIDTH"]

#: an unreliable level is widened this many times, up to MAX_WIDTH (relative)
WIDEN = 100.0
MAX_WIDTH = 1e-2
#: poles whose frequencies start the bracket (:func:`_pole_frequencies`)
POLE_STARTS = 8


def sigma_max_function(A, B, C, D, dt):
    """``ω -> σ_max(G(e^{jω dt}))`` (discrete) or ``σ_max(G(jω))`` (continuous),
    ω in rad per time unit, by one dense LU solve: a lower bound of the norm.

    Examples
    --------
    >>> import numpy as np
    >>> from hinf_tracking.lti.level_set import sigma_max_function
    >>> sigma = sigma_max_function([[0.5]], [[1.0]], [[1.0]], [[0.0]], True)
    >>> round(sigma(0.0), 12)
    2.0
    """
    A, B, C, D = (np.asarray(X) for X in (A, B, C, D))
    discrete, step = is_discrete_dt(dt), (as_dt_value(dt) if is_discrete_dt(dt) else 1.0)
    eye = np.eye(A.shape[0])

    def sigma(w):
        z = np.exp(1j * w * step) if discrete else 1j * w
        return float(sla.svdvals(C @ np.linalg.solve(z * eye - A, B) + D)[0])

    return sigma


def balanced_states(A, B, C):
    """The states balanced by SLICOT TB01ID, a diagonal similarity (unchanged for
    complex data, or if it fails or overflows: balancing is an optimisation,
    never a requirement).

    Examples
    --------
    >>> import numpy as np
    >>> from hinf_tracking.lti.level_set import balanced_states
    >>> Ab, Bb, Cb = balanced_states(np.array([[0.5, 1e6], [0.0, 0.5]]),
    ...                              np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]))
    >>> bool(np.abs(Ab).max() < 1e6)
    True
    """
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    if not all(np.isrealobj(X) for X in (A, B, C)):
        return A, B, C                  # TB01ID is real: it would drop imaginary parts
    try:
        from slycot import tb01id

        out = tb01id(n, m, p, 0.0, A.copy(), B.copy(), C.copy(), job="A")[1:4]
    except Exception:                   # not installed, or failed: keep the realisation
        return A, B, C
    with np.errstate(over="ignore", invalid="ignore"):      # one pass over the outputs
        finite = np.isfinite(out[0].sum() + out[1].sum() + out[2].sum())
    return out if finite else (A, B, C)


def _least_damping(ev, discrete):
    """``min(1 - |λ|)`` (discrete) or ``min |Re λ|`` (continuous) over the poles
    `ev` (1 for a static system): the width of the sharpest peak G can have."""
    if ev.size == 0:
        return 1.0
    return float(np.min(np.abs(1.0 - np.abs(ev)) if discrete else np.abs(ev.real)))


def level_set_crossings(A, B, C, D, gamma, dt):
    """The candidate boundary crossings of the level γ, sorted (module docstring).

    Discrete time: the angles θ/dt in ``(-π/dt, π/dt]``; continuous time: ω.
    The states are balanced first (:func:`balanced_states`).  One dense
    eigenproblem of order 2n with left and right eigenvectors.  A candidate is
    an eigenvalue within :data:`CANDIDATE_GAP` of the boundary, or one that
    rounding could have moved onto it (its distance is below three times
    ``κ_k ε_W``, κ_k its condition number and ε_W the error of the matrix) and
    whose ε_W-pseudospectrum reaches the boundary point nearest to it.  An
    empty result means γ is not a singular value on the boundary.

    Parameters
    ----------
    A, B, C, D : array_like
    gamma : float
        The level, above σ_max(D).
    dt : None, 0, True or float

    Raises
    ------
    NormComputationError
        γ² I - DᴴD is not positive definite; or the test is unreliable: a
        candidate's position is known worse than :data:`POSITION_SHARE` of the
        least damping of A, or more than :data:`MAX_SUSPECTS` eigenvalues would need the
        pseudospectrum check.

    Examples
    --------
    >>> from hinf_tracking.lti.level_set import level_set_crossings
    >>> w = level_set_crossings([[0.5]], [[1.0]], [[1.0]], [[0.0]], 1.5, True)
    >>> w.round(4).tolist()      # |1/(e^{jθ} - 0.5)| = 1.5 where cos θ = 29/36
    [-0.6342, 0.6342]
    >>> level_set_crossings([[0.5]], [[1.0]], [[1.0]], [[0.0]], 2.5, True).size
    0
    """
    A, B, C, D = (check_finite(np.asarray(X), name) for X, name in
                  ((A, "A"), (B, "B"), (C, "C"), (D, "D")))
    discrete = is_discrete_dt(dt)
    with small_dense(A.shape[0]):
        A, B, C = balanced_states(A, B, C)
        limit = POSITION_SHARE * _least_damping(np.linalg.eigvals(A), discrete)
        return _crossings_at(A, B, C, D, float(gamma), discrete, limit) / \
            (as_dt_value(dt) if discrete else 1.0)


def _crossings_at(A, B, C, D, gamma, discrete, limit):
    """:func:`level_set_crossings` on a balanced realisation, in rad/sample.

    The level is normalised to 1 (``B/√γ, C/√γ, D/γ``: the same crossings),
    so that ``B R⁻¹ Bᴴ`` and ``Cᴴ S C`` have the same scale: a review found
    the test unreliable on a quarter of the systems whose B or C was scaled
    by 1e±6, where cond(M + L) reached 6.6e10."""
    root = np.sqrt(gamma)
    W, error, a = boundary_matrix(A, B / root, C / root, D / gamma, 1.0, discrete)
    return grouped(candidates(W, error, a), error, limit)


def _probe_points(w, discrete, period, real):
    """The candidates and the midpoints between neighbours (wrapping around the
    circle in discrete time), folded to ω >= 0 for a real system."""
    if w.size == 0:
        return w
    points = [w, (w[1:] + w[:-1]) / 2]
    if discrete:
        points.append([(w[-1] + w[0] + period) / 2])
    pts = np.concatenate(points)
    if discrete:
        pts = np.angle(np.exp(2j * np.pi * pts / period)) * period / (2 * np.pi)
    return np.unique(np.abs(pts) if real else pts)


@dataclass(frozen=True)
class LevelSetBracket:
    """The H∞ norm of a stable system bracketed by level-set tests.

    Attributes
    ----------
    lower : float
        The largest σ_max evaluated, σ_max(D) or the caller's `lower`,
        whichever is largest: a lower end (the caller's one is taken on trust).
    upper : float
        The last level found clear, ``lower * (1 + rtol)`` or less above the
        lower end; inf when no level was found clear.
    fpeak : float
        The frequency of `lower` (rad per time unit): inf (continuous) or NaN
        (discrete) when `lower` is σ_max(D), NaN when it is the caller's
        `lower` given without `fpeak`.
    levels, evaluations : int
        Eigenproblems solved and σ_max evaluated.
    seconds : float
    """

    lower: float
    upper: float
    fpeak: float
    levels: int
    evaluations: int
    seconds: float

    @property
    def relative_width(self):
        """``(upper - lower) / upper``; inf without an upper end."""
        if not np.isfinite(self.upper):
            return float("inf")
        return float((self.upper - self.lower) / self.upper) if self.upper > 0 else 0.0


def _pole_frequencies(ev, discrete, dt, real=True):
    """The frequencies of the :data:`POLE_STARTS` least damped poles (discrete: the
    poles nearest the circle; continuous: smallest ``|Re λ| / |λ|``), where
    resonant peaks are: the starts of Bruinsma & Steinbuch's algorithm."""
    if ev.size == 0:
        return []
    fold = np.abs if real else (lambda x: x)
    if discrete:
        order = np.argsort(1.0 - np.abs(ev))[:POLE_STARTS]
        return list(fold(np.angle(ev[order])) / as_dt_value(dt))
    with np.errstate(all="ignore"):
        damping = np.where(ev == 0, 0.0, np.abs(ev.real) / np.abs(ev))
    order = np.argsort(damping)[:POLE_STARTS]
    return list(fold(ev[order].imag)) + list(np.abs(ev[order]))


def _starts(sigma, ev, A, D, lower, fpeak, discrete, dt):
    """The first lower end: the given one, σ_max(D) (the limit at ω = ∞, and a
    lower end in discrete time too, by the maximum principle outside the disc),
    and σ_max at ω = 0, π/dt (discrete), at the least damped poles and at
    `fpeak`.  Returns ``(lower, fpeak, evaluations, evaluated)``: `evaluated`
    is False when no evaluation gave a finite value (then no level can be
    cleared: the test needs a point where σ_max is below the level)."""
    best, where = (-1.0, float("nan")) if lower is None else \
        (float(lower), float("nan") if fpeak is None else float(fpeak))
    d = float(sla.svdvals(D)[0]) if D.size else 0.0
    if d > best:
        best, where = d, (float("inf") if not discrete else float("nan"))
    real = all(np.isrealobj(X) for X in (A, D))
    points = [0.0] + ([np.pi / as_dt_value(dt)] if discrete else [])
    points += _pole_frequencies(ev, discrete, dt, real) + ([] if fpeak is None else [fpeak])
    values = np.array([sigma(float(w)) for w in points], dtype=float)
    finite = np.isfinite(values)
    if not np.any(finite):
        return best, where, len(points), False
    k = int(np.argmax(np.where(finite, values, -np.inf)))
    if values[k] > best:
        best, where = float(values[k]), float(points[k])
    return best, where, len(points), True


def level_set_bracket(A, B, C, D, dt, *, lower=None, fpeak=None, sigma=None, rtol=1e-6,
                      max_levels=10, check_stability=True):
    """Bracket ‖G‖∞ of a stable system by level-set tests (module docstring).

    From the lower end, test the level ``γ = lower (1 + rtol)``: when it is
    clear, γ is the upper end; otherwise σ_max at the candidate crossings and
    between them raises the lower end (quadratic convergence, [1]_), and the
    test is repeated, at most `max_levels` times.  Each test is one dense
    eigenproblem of order 2n, so this is for up to a few thousand states.

    Parameters
    ----------
    A, B, C, D : array_like
        The realisation.
    dt : None, 0, True or float
        The timebase (python-control's convention).
    lower, fpeak : float, optional
        A known lower end and its frequency (for instance from a frequency
        search), taken as the start.
    sigma : callable, optional
        ``ω -> σ_max(G)`` at ω in rad per time unit; by default a dense LU
        solve (:func:`sigma_max_function`).  Give a sparse one for a large
        sparse A.  It must return σ_max to rounding (not a lower estimate such
        as a Ritz value: a clear level proves the norm below it only because
        σ_max is below it at an evaluated point), or NaN, which stops the
        bracket with no upper end.
    rtol : float, optional
        The relative width of the bracket, in (0, 1).
    max_levels : int, optional
    check_stability : bool, optional
        Decide stability by the package's rule first (an unstable system gets
        ``lower = upper = inf``).  False: the caller vouches that A is stable.

    Returns
    -------
    LevelSetBracket

    Raises
    ------
    ParameterError
        `rtol` outside (0, 1).
    NonFiniteError
        NaN or inf in A, B, C or D.

    References
    ----------
    .. [1] S. Boyd and V. Balakrishnan, Systems & Control Letters 15, 1990.

    Examples
    --------
    >>> from hinf_tracking.lti.level_set import level_set_bracket
    >>> res = level_set_bracket([[0.5]], [[1.0]], [[1.0]], [[0.0]], True)
    >>> round(res.lower, 9), res.upper <= res.lower * (1 + 1e-6)
    (2.0, True)
    """
    t0 = time.perf_counter()
    A, B, C, D = (check_finite(np.asarray(X), name) for X, name in
                  ((A, "A"), (B, "B"), (C, "C"), (D, "D")))
    if not 0 < rtol < 1:
        raise ParameterError(f"rtol must be in (0, 1), got {rtol!r}")
    max_levels = as_positive_int(max_levels, "max_levels")
    discrete = is_discrete_dt(dt)
    if check_stability and not is_stable(A, discrete):
        return LevelSetBracket(float("inf"), float("inf"), float("nan"), 0, 0,
                               time.perf_counter() - t0)
    sigma = sigma or sigma_max_function(A, B, C, D, dt)
    ev = np.linalg.eigvals(A) if A.size else np.zeros(0, complex)     # once per bracket
    low, where, evaluations, evaluated = _starts(sigma, ev, A, D, lower, fpeak, discrete, dt)
    if not evaluated or low <= 0.0:                 # nothing evaluated, or G = 0
        upper = 0.0 if evaluated and not (np.any(B) and np.any(C)) else float("inf")
        return LevelSetBracket(max(low, 0.0), upper, where, 0, evaluations,
                               time.perf_counter() - t0)
    with small_dense(A.shape[0]):
        low, upper, where, levels, more = _iterate(A, B, C, D, dt, sigma, low, where, rtol,
                                                   max_levels, ev)
    return LevelSetBracket(low, upper, where, levels, evaluations + more,
                           time.perf_counter() - t0)


def _iterate(A, B, C, D, dt, sigma, low, where, rtol, max_levels, ev):
    """The levels of :func:`level_set_bracket`: ``(lower, upper, fpeak, levels,
    evaluations)``.  A level whose test is unreliable is widened
    :data:`WIDEN` times (the crossings of a level farther above the peak are
    farther off the boundary), up to :data:`MAX_WIDTH`."""
    discrete = is_discrete_dt(dt)
    real = all(np.isrealobj(X) for X in (A, B, C, D))
    step = as_dt_value(dt) if discrete else 1.0
    period = 2 * np.pi / step if discrete else None
    Ab, Bb, Cb = balanced_states(A, B, C)
    limit = POSITION_SHARE * _least_damping(ev, discrete)
    upper, levels, evaluations, width = float("inf"), 0, 0, rtol
    while levels < max_levels:
        gamma = low * (1.0 + width)
        levels += 1
        try:
            crossings, sure, widen = _crossings_at(Ab, Bb, Cb, D, gamma, discrete,
                                                   limit) / step, True, True
        except Unreliable as exc:                  # evaluate its guesses all the same
            crossings, sure, widen = exc.guesses / step, False, exc.widen
        except NormComputationError:
            break
        pts = _probe_points(crossings, discrete, period, real)
        vals = np.array([sigma(w) for w in pts], dtype=float)
        evaluations += pts.size
        if not np.all(np.isfinite(vals)):           # a broken evaluation: claim nothing
            break
        raised = bool(pts.size and vals.max() > low)
        if raised:
            k = int(np.argmax(vals))
            low, where = float(vals[k]), float(pts[k])
        if sure and (not pts.size or vals.max() < gamma):
            upper = gamma
            break
        if not sure and not widen:                  # ill-conditioned at any level
            break
        if not sure and not raised:                 # no progress here: a wider level
            width *= WIDEN
            if width > max(MAX_WIDTH, rtol):
                break
    return low, upper, where, levels, evaluations
