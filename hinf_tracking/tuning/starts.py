"""Scalable starting gains F for large leaders, without LMIs.

Every start here costs O(order³) per Riccati solve (plus one batched
eigenvalue call, or one AB13DD norm, per distinct λ_i for the choice of a
scale), so leaders of order 12-48 and beyond are cheap.  The modes are
``Â - s_i F C̃`` with the scale factors ``s_i = 1 - λ_i`` in
``[s_min, s_max] = [1 - λ_max, 1 - λ_min]``; a start has to work for all of
them at once.

* :func:`dare_start`: the Kalman (DARE) observer gain of (Â, C̃), scaled by the
  best of a few centres of ``[s_min, s_max]``.
* :func:`low_gain_start`: the modified-ARE (low-gain) gain of You & Xie [1]_
  (the Riccati design of [2]_), whose Lyapunov certificate guarantees
  ``Â - s K C̃`` Schur for every s in ``[1 - δ, 1 + δ]``; scaled so that the
  whole of ``[s_min, s_max]`` fits.  The admissible δ is limited by the
  Mahler measure of Â's unstable eigenvalues [3]_.
* :func:`hinf_filter_start`: the central H∞ filter gain of
  :mod:`hinf_tracking.synthesis.bounds` at a level slightly above γ_single, rescaled
  for the spectrum (blended with the dare gain where that alone has too little
  gain margin).
* :func:`scalable_starts`: all of the above that succeed (and stabilise every
  mode), optionally with random perturbations.

:func:`observer_start` is the Kalman gain of :func:`dare_start` with unit
covariances and a finer choice of the scale (no stability guarantee), the
default start of :func:`hinf_tracking.tune`.

:func:`rotation_leader` builds the test leaders: 2x2 rotations on the
diagonal, coupled block-lower-triangularly.

The common checks are in :mod:`._start_common`, the low-gain start in
:mod:`._low_gain` and the test leaders in :mod:`._rotation`; their public
names are re-exported here.

References
----------
.. [1] K. You and L. Xie, "Network topology and communication data rate for
   consensusability of discrete-time multi-agent systems", IEEE Trans.
   Automatic Control 56(10), 2262-2275, 2011.
.. [2] K. Hengster-Movric, K. You, F. L. Lewis and L. Xie, "Synchronization of
   discrete-time multi-agent systems on graphs using Riccati design",
   Automatica 49(2), 414-423, 2013.
.. [3] N. Elia, "Remote stabilization over fading channels", Systems & Control
   Letters 54(3), 237-249, 2005 (the MARE and the Mahler measure).
"""

import functools

import numpy as np

from .._threads import single_threaded_blas
from .._validation import as_nonneg_int, as_positive_float, as_radius, as_vector
from ..analysis.family import ModeFamily
from ..exceptions import InfeasibleError, NotDetectableError, ParameterError
from ..lti.riccati import kalman_gain
from ._low_gain import low_gain_start
from ._rotation import rotation_leader, rotation_problem
from ._start_common import covariance, require_start_problem, scale_interval

__all__ = ["dare_start", "low_gain_start", "hinf_filter_start", "scalable_starts",
           "rotation_leader", "rotation_problem", "scale_interval", "BLEND_LADDER"]

#: process-noise weights q (Q = qI) tried by :func:`dare_start`
DARE_Q_LADDER = (1.0, 1e-2, 1e-4, 1e-6, 1e-8)
#: modified-ARE iterations per margin tried by :func:`scalable_starts`
SCALABLE_MARE_ITER = 150
#: blend weights t of ``(1 - t) F_dare + t L / s_ref`` tried, largest first, when no
#: rescaled H∞ filter gain L / s_ref stabilises every mode (:func:`hinf_filter_start`)
BLEND_LADDER = tuple(0.5 ** k for k in range(1, 11))
#: number of scales, log-spaced over ``[1/s_max, 1/s_min]``, tried by observer_start
_OBSERVER_SCALES = 200


def _distinct_lams(problem):
    return np.real(ModeFamily(problem, np.zeros((problem.order, problem.m_y))).distinct[0])


def _centres(s_min, s_max):
    return {"s_min": s_min, "s_max": s_max, "geometric": float(np.sqrt(s_min * s_max)),
            "arithmetic": 0.5 * (s_min + s_max)}


def _scaled_kalman(problem, lams, covariances, scalings):
    """The Kalman gain of (Â, C̃), scaled, that is the most stable over the modes.

    For each ``(label, Q, R)`` of `covariances` the predictor gain K of
    ``Â - K C̃`` (:func:`kalman_gain`), and for each ``(label, scale)`` of
    `scalings` the gain ``F = scale(K)``; returns ``(radius, F, choice)`` of
    the first F with the smallest largest spectral radius over the modes at
    `lams` (``(inf, None, None)`` when there is none).  The one code path of
    :func:`dare_start` and :func:`observer_start`.
    """
    best = (np.inf, None, None)
    for q_label, Q, R in covariances:
        K, _ = kalman_gain(problem.leader_A, problem.C_tilde, Q, R)
        for s_label, scale in scalings:
            F = scale(K)
            radius = float(np.max(ModeFamily(problem, F).spectral_radii(lams)))
            if radius < best[0]:
                best = (radius, F, f"{q_label}, {s_label}")
    return best


@single_threaded_blas
def dare_start(problem, process_cov=None, noise_cov=None):
    """The Kalman/DARE observer gain of (Â, C̃), scaled for the spectrum.

    Solves ``X = ÂXÂᵀ - ÂXC̃ᵀ(C̃XC̃ᵀ + R)⁻¹C̃XÂᵀ + Q`` for the gain
    ``K = ÂXC̃ᵀ(C̃XC̃ᵀ + R)⁻¹`` (``Â - KC̃`` is Schur) and returns ``F = K / s``
    with s the centre of ``[s_min, s_max]`` (s_min, s_max, geometric or
    arithmetic mean) that gives the smallest largest spectral radius over the
    modes.  Without `process_cov`, ``Q = qI`` for q in :data:`DARE_Q_LADDER`
    (1 down to 1e-8: a smaller q gives a lower gain and a wider gain margin on
    marginally stable leaders; an order-48 rotation leader on a 20-follower
    graph with s_max/s_min = 40 needs q = 1e-8) and the best (q, s) is kept:
    five DAREs and twenty batched eigenvalue calls.

    Parameters
    ----------
    problem : TrackingProblem
        Undirected follower graph, (C̃, Â) detectable.
    process_cov, noise_cov : array_like, optional
        Q (order x order) and R (m_y x m_y), positive definite; default: the
        q ladder above, and R = I.

    Returns
    -------
    ndarray, shape (order, m_y)

    Raises
    ------
    NotDetectableError
        (C̃, Â) is not detectable.
    TheoremNotApplicableError
        A directed follower graph.
    InfeasibleError
        No candidate scale makes every mode Schur stable (the scaled Kalman
        gain has too small a gain margin for this spectrum).

    References
    ----------
    .. [1] B. D. O. Anderson and J. B. Moore, *Optimal Filtering*, 1979.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.tuning.starts import dare_start
    >>> prob = ht.paper_example()
    >>> F = dare_start(prob)
    >>> F.shape, bool(ht.ModeFamily(prob, F).spectral_radii().max() < 1)
    ((3, 1), True)
    """
    problem = require_start_problem(problem)
    R = covariance(noise_cov, problem.m_y, "noise_cov")
    qs = DARE_Q_LADDER if process_cov is None else (None,)
    lams = _distinct_lams(problem)
    s_min, s_max = scale_interval(problem)
    scalings = [(f"scale {name}", lambda K, s=s: K / s)
                for name, s in _centres(s_min, s_max).items()]
    covs = ((f"q={q}", q * np.eye(problem.order) if q is not None else
             covariance(process_cov, problem.order, "process_cov"), R) for q in qs)
    radius, F, choice = _scaled_kalman(problem, lams, covs, scalings)
    if F is None or not ModeFamily(problem, F).is_stabilising(lams):
        raise InfeasibleError(
            "the scaled Kalman gain does not stabilise every mode: expected a largest "
            f"spectral radius < 1, got {radius:.6g} at the best choice ({choice})",
            status="dare_start", hint="use low_gain_start, whose gain margin is designed")
    return np.array(F, dtype=float)


def observer_start(problem):
    """A stabilising-candidate gain without any LMI: a Kalman-type observer gain.

    Solves the filter Riccati equation of (Â, C̃) (unit covariances) for the
    gain K of ``Â - K C̃``, and returns ``F = c K`` with the scale c (searched
    on a log grid of 200 points between ``1/max(1-λ_i)``
    and ``1/min(1-λ_i)``) that minimises the largest spectral radius over the
    modes ``Â - (1-λ_i) c K C̃``.  Not guaranteed to stabilise every mode;
    :func:`hinf_tracking.tune` repairs that first.

    This is :func:`dare_start` with ``Q = R = I`` only (its first q) and a
    finer scale search, through the same code path; unlike it, it needs no
    undirected graph and raises no error for a gain that does not stabilise.
    Also importable from :mod:`hinf_tracking.tuning.optimiser`, whose
    multi-start uses it.

    Parameters
    ----------
    problem : TrackingProblem

    Returns
    -------
    ndarray, shape (order, m_y)

    Raises
    ------
    NotDetectableError
        (C̃, Â) is not detectable (no Riccati solution exists).

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> F = ht.tuning.observer_start(ht.paper_example())
    >>> F.shape
    (3, 1)
    """
    if not problem.is_detectable:
        raise NotDetectableError("(C_tilde, A_hat) must be detectable for an observer gain")
    lams = _distinct_lams(problem)
    s = 1.0 - lams
    scalings = [(f"c={c:.6g}", lambda K, c=c: c * K)
                for c in np.geomspace(1.0 / s.max(), 1.0 / s.min(), _OBSERVER_SCALES)]
    unit = [("unit covariances", np.eye(problem.order), np.eye(problem.m_y))]
    return _scaled_kalman(problem, lams, unit, scalings)[1]


@single_threaded_blas
def hinf_filter_start(problem, *, radius=0.98, gamma_factor=1.05,
                      radius_ladder=(0.98, 0.9, 0.7)):
    """The central H∞ filter gain of :mod:`.bounds`, rescaled for the spectrum.

    Computes γ_single at a decay rate r (Riccati route), the central gain L
    at ``gamma_factor * γ_single`` and at twice that level (so that
    ``Â - LC̃`` has spectral radius < r and a norm close to the single-mode
    optimum), and returns ``F = L / s_ref`` with s_ref among s_min, s_max,
    their geometric and arithmetic means and the mean of the s_i; the
    combination (r, level, s_ref) with the smallest exact network norm wins.
    The mode with ``s_i = s_ref`` is then the filter itself; a smaller r or a
    higher level gives the other modes more gain margin.  When no combination
    stabilises every mode (wide spectra: orders 24-48 of the rotation leaders
    on 20 followers), the gain margin is restored by blending the gains of the
    first radius with the dare gain (weights :data:`BLEND_LADDER`).

    Parameters
    ----------
    problem : TrackingProblem
    radius : float, optional
        Decay rate in (0, 1] when `radius_ladder` is None; 1 gives the plain
        H∞ filter, whose modes may sit at the unit circle (see :mod:`.bounds`).
    gamma_factor : float, optional
        Level above γ_single (> 1).
    radius_ladder : sequence of float or None, optional
        Decay rates tried (default 0.98, 0.9, 0.7); None: only `radius`.

    Returns
    -------
    ndarray, shape (order, m_y)

    Raises
    ------
    InfeasibleError
        No candidate s_ref makes every mode stable, or no filter gain exists.
    NotDetectableError, TheoremNotApplicableError, ParameterError
        As for :func:`dare_start`; gamma_factor <= 1.

    References
    ----------
    .. [1] M. Green and D. J. N. Limebeer, *Linear Robust Control*, 1995, Ch. 11.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.tuning.starts import hinf_filter_start
    >>> prob = ht.paper_example()
    >>> F = hinf_filter_start(prob)
    >>> bool(ht.ModeFamily(prob, F).network_norm()[0] < 1)
    True
    """
    from ..synthesis.bounds import hinf_filter_gain, single_mode_lower_bound

    problem = require_start_problem(problem)
    gamma_factor = as_positive_float(gamma_factor, "gamma_factor")
    if gamma_factor <= 1.0:
        raise ParameterError(f"gamma_factor must be > 1, got {gamma_factor}")
    radius = as_radius(radius, "radius")
    if radius_ladder is not None:
        radius_ladder = [as_radius(r, f"radius_ladder[{k}]")
                         for k, r in enumerate(as_vector(radius_ladder, "radius_ladder"))]
    s_min, s_max = scale_interval(problem)
    cands = _centres(s_min, s_max)
    cands["mean"] = float(np.mean(1.0 - np.real(problem.eigenvalues)))
    radii = (radius,) if radius_ladder is None else tuple(radius_ladder)
    best, best_norm, tried, gains = None, np.inf, [], []
    for r in radii:
        try:
            bound = single_mode_lower_bound(problem, radius=r, rtol=1e-3)
        except (InfeasibleError, NotDetectableError) as exc:
            tried.append(f"radius {r:g}: {exc}")
            continue
        for gf in (gamma_factor, 2.0 * gamma_factor):
            try:
                L = hinf_filter_gain(problem, gf * bound.value, radius=r)
            except InfeasibleError as exc:
                tried.append(f"radius {r:g}, level {gf:g} gamma_single: {exc}")
                continue
            fam = ModeFamily(problem, L)
            gains.append((f"radius {r:g}, level {gf:g}", r, L))
            for s in cands.values():
                norm = fam.with_gain(L / s).network_norm()[0]
                tried.append(f"radius {r:g}, level {gf:g}, s_ref {s:.4g}: {norm:.4g}")
                if norm < best_norm:
                    best, best_norm = L / s, norm
    if best is None and gains:
        # the gain margin restored: blended towards the dare gain (orders 24-48)
        best, best_norm, more = _restore_margin(problem, [g for g in gains
                                                          if g[1] == gains[0][1]], cands)
        tried += more
    if best is None:
        raise InfeasibleError(
            "the rescaled H∞ filter gain does not stabilise every mode for any radius, "
            "level and s_ref tried, nor blended with the dare gain: expected a finite "
            "network norm, got inf",
            status="; ".join(tried[-3:]), hint="use low_gain_start")
    return np.array(best, dtype=float)


def _restore_margin(problem, gains, cands):
    """The filter gains blended with the dare gain, whose margin covers the spectrum.

    The central H∞ filter gain L is nearly the best one for the mode it is
    rescaled for, but has little gain margin: at orders 24-48 of the rotation
    leaders on a 20-follower graph (s_max / s_min = 40) ``L / s_ref`` leaves
    7-18 of the 19 modes unstable for every s_ref.  For each gain and s_ref,
    ``F = (1 - t) F_dare + t L / s_ref`` with the largest t of
    :data:`BLEND_LADDER` that makes every mode Schur (one batched eigenvalue
    call per t); the F with the smallest exact network norm is returned as
    ``(F, norm, tried)`` (``(None, inf, tried)`` if none, or no dare gain).
    Measured at order 24 on that graph: 19.6 (t = 1/8, level 2.1 γ_single,
    geometric s_ref) against 77.8 for the dare gain itself.
    """
    try:
        F_dare = dare_start(problem)
    except InfeasibleError as exc:
        return None, np.inf, [f"dare blend: {exc}"]
    lams = _distinct_lams(problem)
    family = ModeFamily(problem, F_dare)
    best, best_norm, tried = None, np.inf, []
    for label, _, L in gains:
        for s in cands.values():
            for t in BLEND_LADDER:
                F = (1.0 - t) * F_dare + t * (L / s)
                fam = family.with_gain(F)
                if float(np.max(fam.spectral_radii(lams))) < 1.0:
                    norm = float(fam.network_norm()[0])
                    tried.append(f"{label}, s_ref {s:.4g}, dare blend t={t:g}: {norm:.4g}")
                    if norm < best_norm:
                        best, best_norm = F, norm
                    break
    return best, best_norm, tried


@single_threaded_blas
def scalable_starts(problem, n_random=0, seed=None):
    """Every scalable start that succeeds, as ``[(name, F), ...]``.

    Names: ``"dare"`` (:func:`dare_start`), ``"low_gain"``
    (:func:`low_gain_start`), ``"hinf_filter"`` (:func:`hinf_filter_start`);
    a start that raises :class:`InfeasibleError` or does not make every mode
    Schur stable is left out.  ``n_random`` more entries ``"random[k]"`` are
    multiplicative perturbations ``F ∘ (1 + 0.1 N(0, 1))`` of the successful
    starts in turn, kept only when they stabilise every mode.

    Parameters
    ----------
    problem : TrackingProblem
    n_random : int, optional
    seed : int or None, optional
        Seed of :func:`numpy.random.default_rng` for the perturbations.

    Returns
    -------
    list of (str, ndarray)

    Raises
    ------
    NotDetectableError, TheoremNotApplicableError
        As for :func:`dare_start` (no start can exist).

    References
    ----------
    .. [1] K. You and L. Xie, IEEE TAC 56(10), 2011.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.tuning.starts import scalable_starts
    >>> [name for name, _ in scalable_starts(ht.paper_example(), n_random=1, seed=0)]
    ['dare', 'low_gain', 'hinf_filter', 'random[0]']
    """
    problem = require_start_problem(problem)
    n_random = as_nonneg_int(n_random, "n_random")
    if seed is not None:
        seed = as_nonneg_int(seed, "seed")
    lams = _distinct_lams(problem)
    out = []
    low_gain = functools.partial(low_gain_start, max_iter=SCALABLE_MARE_ITER)
    for name, fn in (("dare", dare_start), ("low_gain", low_gain),
                     ("hinf_filter", hinf_filter_start)):
        try:
            F = fn(problem)
        except InfeasibleError:
            continue
        family = ModeFamily(problem, F)
        if family.is_stabilising(lams) and np.isfinite(family.network_norm()[0]):
            out.append((name, F))
    if out and n_random:
        rng = np.random.default_rng(seed)
        base = [F for _, F in out]
        k = tries = 0
        while k < n_random and tries < 20 * n_random:
            F = base[tries % len(base)] * (1.0 + 0.1 * rng.standard_normal(base[0].shape))
            tries += 1
            if ModeFamily(problem, F).is_stabilising(lams):
                out.append((f"random[{k}]", F))
                k += 1
    return out
