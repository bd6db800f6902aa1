"""Theorem 1's mode family: the one owner of ``Â - (1-λ) F C̃``.

For an undirected follower graph D̆ = Q Λ Qᵀ with Q orthogonal, the change of
variables ρ̃ = (Qᵀ ⊗ I) ρ, ω̃ = (Qᵀ ⊗ I) ω turns the network error dynamics
(13) into N-1 independent systems

    ρ̃_i(k+1) = (Â - (1 - λ_i) F C̃) ρ̃_i(k) + B̂ω ω̃_i(k),   ẽ_i = C ρ̃_i,

and the network's H∞ norm is the largest mode norm.  :class:`ModeFamily`
holds one gain F and owns everything about this family (every other module
goes through it): the mode matrices, their realisations, the stability
decision (the rule of :mod:`hinf_tracking.lti.stability`), the exact norms,
the curve ``g(λ) = ‖Â - (1-λ)FC̃‖∞``, spectral radii and gradients in F.

Complex λ (directed follower graphs): the mode is realised as a *real* system
of order ``2 n m0`` with the same H∞ norm and stability
(:meth:`ModeFamily.realisation`); Theorem 1 does not hold there.
"""

import numbers

import numpy as np

from .._validation import (as_dt_value, as_flag, as_nonneg_float, as_progress, as_scalar,
                           as_stability_tol, as_tol, as_vector)
from ..core.problem import as_gain, as_problem
from .._progress import progress_iter
from .._threads import small_dense
from ..exceptions import InputTypeError
from ..lti.norms import RAW_PEAK_SHORTFALL, unstable_fpeak
from ..lti.stability import STABLE, pole_classes
from ._gradients import norm_gradient, radius_gradient
from ._norm_cache import NormCache
from ._realisation import real_realisation, signal_names, stable_mode_norm
from ._variation import (fixed_unstable_pole, local_lower_bound, pole_stays_outside,
                         second_order_sup, variation_bound, woodbury_gains)
from .grouping import unique_eigenvalues

# unique_eigenvalues is re-exported here, where the mode loops that use it live
__all__ = ["ModeFamily", "unique_eigenvalues", "PROGRESS_MIN_MODES"]

#: per-mode loops over more distinct modes than this show a tqdm progress bar
#: (when ``progress`` is None and stderr is a terminal)
PROGRESS_MIN_MODES = 2000


def _lams(lams, allow_empty=True):
    """λ's as a finite 1-D (real or complex) array: the one check of every method."""
    return as_vector(lams, "lams", allow_complex=True, allow_empty=allow_empty)


def _readonly(arr):
    arr = np.array(arr, dtype=float)
    arr.flags.writeable = False
    return arr


class ModeFamily:
    """The modes ``Â - (1-λ) F C̃`` of one gain F, for every λ.

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like, shape (n*m0, m_y)
        Any estimator gain; no synthesis is involved.
    tol : float, optional
        AB13DD's relative accuracy for every norm of this family.
    stability_tol : float or None, optional
        None: the resolved stability rule of :mod:`hinf_tracking.lti.norms`; a
        number: its fixed-band override.
    polish : bool, optional
        Refine AB13DD's peak on lightly damped modes (default; see
        :data:`hinf_tracking.lti.norms.POLISH_DISTANCE`).  False gives AB13DD's
        raw value, up to ~3e-3 low there and ~4x cheaper: for optimisation
        loops whose result is re-evaluated with ``polish=True``.

    Attributes
    ----------
    problem, F, FC, tol, stability_tol, polish
        ``FC = F @ problem.C_tilde``; F and FC are read-only arrays.

    See Also
    --------
    hinf_tracking.mode_norms : The norms at the λ_i, as a function.
    hinf_tracking.NetworkClosedLoop : The stacked network error system and its norm.
    hinf_tracking.network_norm : The network norm from part of the spectrum of D̆.

    Notes
    -----
    Norms are cached per λ: asking again for a λ already computed (at any
    point of the spectrum, or on a curve) costs nothing.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> prob = ht.paper_example()
    >>> fam = ht.ModeFamily(prob, ht.PAPER_PRINTED["F"])
    >>> norms, fpeaks = fam.norms()          # one per eigenvalue of D̆
    >>> bool(abs(fam.g(prob.eigenvalues[-1]) - norms[-1]) < 1e-12)
    True
    """

    def __init__(self, problem, F, *, tol=1e-10, stability_tol=None, polish=True):
        self._problem = as_problem(problem)
        self._F = _readonly(as_gain(F, problem))
        self._FC = _readonly(self._F @ problem.C_tilde)
        self._tol = as_tol(tol)
        self._stability_tol = as_stability_tol(stability_tol)
        self._polish = as_flag(polish, "polish")
        self._norms = NormCache()        # exact norms and raw peaks, per λ
        self._gains = {}                 # variation gains per centre; the fixed-pole verdict
        self._distinct = None
        self._evaluations = 0

    # -- read-only state --------------------------------------------------
    problem = property(lambda self: self._problem, doc="The TrackingProblem.")
    F = property(lambda self: self._F, doc="The gain F (read-only).")
    FC = property(lambda self: self._FC, doc="``F @ C_tilde`` (read-only).")
    tol = property(lambda self: self._tol, doc="AB13DD's relative accuracy.")
    stability_tol = property(lambda self: self._stability_tol,
                             doc="None (resolved rule) or the fixed band.")
    polish = property(lambda self: self._polish,
                      doc="Whether AB13DD's peak is refined near the boundary.")
    evaluations = property(lambda self: self._evaluations,
                           doc="Number of AB13DD norm computations made so far.")

    def with_gain(self, F):
        """The same family for another gain (shares the distinct-λ bookkeeping)."""
        other = ModeFamily(self._problem, F, tol=self._tol,
                           stability_tol=self._stability_tol, polish=self._polish)
        other._distinct = self._distinct
        return other

    @property
    def sampling_period(self):
        """The problem's sampling period as a float (1.0 for ``dt=True``)."""
        return as_dt_value(self._problem.dt)

    # -- the λ's ------------------------------------------------------------
    @property
    def eigenvalues(self):
        """The λ_i of D̆, in the problem's order."""
        return self._problem.eigenvalues

    @property
    def distinct(self):
        """``(unique, inverse)``: the distinct λ's and the map back to the full list."""
        if self._distinct is None:
            self._distinct = unique_eigenvalues(self.eigenvalues)
        return self._distinct

    # -- matrices and systems ------------------------------------------------
    def matrix(self, lam):
        """``Â - (1 - λ) F C̃`` for one (real or complex) λ."""
        lam = as_scalar(lam, "lam", allow_complex=True)
        return self._problem.leader_A - (1.0 - lam) * self._FC

    def matrices(self, lams):
        """The stack of mode matrices, shape ``(len(lams), order, order)``."""
        lams = _lams(lams)
        base = self._problem.leader_A - self._FC
        return base[None, :, :] + lams[:, None, None] * self._FC[None, :, :]

    def realisation(self, lam):
        """``(A, B, C, D)`` of the mode at λ, real (realified for complex λ).

        A complex mode becomes ``[[Re A, -Im A], [Im A, Re A]]`` with B and C
        repeated block-diagonally: by a unitary change of state, input and
        output coordinates ``diag(G_λ(z), conj(G_λ(conj z)))``, with the same
        H∞ norm and stability as the complex mode.
        """
        return real_realisation(self.matrix(lam), self._problem.B_hat_w, self._problem.C)

    def system(self, lam, name=None):
        """The mode at λ as a discrete-time :class:`control.StateSpace` with named
        signals: inputs ``w[j]``, outputs ``e[j]``, states ``rho[j]`` (for a
        complex λ, ``w_re[j]``/``w_im[j]`` and so on, in the realified order)."""
        import control as ct

        if name is not None and not isinstance(name, str):
            raise InputTypeError(f"name must be a string or None, got "
                                 f"{type(name).__name__} {name!r}")
        A, B, C, D = self.realisation(lam)
        prob = self._problem
        inputs, outputs, states = signal_names(prob, A.shape[0] != prob.order)
        return ct.ss(A, B, C, D, prob.dt, inputs=inputs, outputs=outputs, states=states,
                     name=name)

    def systems(self):
        """Every mode, in the order of ``problem.eigenvalues``, named ``mode[i]``."""
        return [self.system(lam, name=f"mode[{i}]") for i, lam in enumerate(self.eigenvalues)]

    # -- stability ---------------------------------------------------------------
    def spectral_radii(self, lams=None):
        """Spectral radius of every mode at `lams` (default: every λ_i), batched."""
        lams = self.eigenvalues if lams is None else lams
        lams = _lams(lams)
        if lams.size == 0:
            return np.zeros(0)
        with small_dense(self._problem.order):
            return np.max(np.abs(np.linalg.eigvals(self.matrices(lams))), axis=1)

    def classify(self, lams):
        """Per-λ stability class (the worst pole's) and the eigenvalues, batched."""
        lams = _lams(lams)
        with small_dense(self._problem.order):
            ev, classes = pole_classes(self.matrices(lams), True, self._stability_tol)
        return np.max(classes, axis=-1), ev, classes

    def is_stabilising(self, lams=None):
        """Whether every mode at `lams` (default: every λ_i) is stable by the package's
        rule (:mod:`hinf_tracking.lti.stability`): the one "this gain is stabilising"
        predicate, used by the starts and by tune.

        Examples
        --------
        >>> import hinf_tracking as ht
        >>> fam = ht.ModeFamily(ht.paper_example(), ht.PAPER_PRINTED["F"])
        >>> fam.is_stabilising(), fam.with_gain(0 * ht.PAPER_PRINTED["F"]).is_stabilising()
        (True, False)
        """
        lams = self.distinct[0] if lams is None else lams     # equal λ's: one verdict
        return bool(np.all(self.classify(lams)[0] == STABLE))

    # -- norms -------------------------------------------------------------------------
    def _compute(self, lams, progress, raw=False):
        """(norm, fpeak) per λ: exact (hinfnorm_abcd), or AB13DD's raw peak."""
        worst, ev, classes = self.classify(lams)
        dt = self._problem.dt
        out = []
        with small_dense(self._problem.order):
            for k in progress_iter(range(lams.size), progress, total=lams.size, desc="mode norms",
                                   threshold=PROGRESS_MIN_MODES, unit="mode"):
                if worst[k] != STABLE:
                    out.append((float("inf"), unstable_fpeak(ev[k], classes[k], True, dt)))
                    continue
                self._evaluations += 1
                out.append(stable_mode_norm(self.realisation(lams[k]), dt, self._tol,
                                            self._polish, raw))
        return out

    def curve(self, lams, progress=False):
        """Exact ``(norms, fpeaks)`` of the modes at arbitrary λ's (cached per λ)."""
        return self._norms.curve(_lams(lams), as_progress(progress), self._compute)

    def g(self, lam):
        """``g(λ) = ‖Â - (1-λ)FC̃‖∞`` at one λ (inf when the mode is not stable)."""
        lam = as_scalar(lam, "lam", allow_complex=True)
        return float(self.curve([lam])[0][0])

    def norms(self, lams=None, progress=None, dedupe_rtol=1e-12):
        """Exact norm and peak frequency at every λ_i (or at `lams`).

        λ's equal within `dedupe_rtol` are computed once; the stability of all
        of them is decided in one batched call.
        """
        progress = as_progress(progress)
        dedupe_rtol = as_nonneg_float(dedupe_rtol, "dedupe_rtol")
        if lams is None and dedupe_rtol == 1e-12:
            unique, inverse = self.distinct
        else:
            lams = self.eigenvalues if lams is None else _lams(lams)
            unique, inverse = unique_eigenvalues(lams, dedupe_rtol)
        norms, fpeaks = self.curve(unique, progress)
        return norms[inverse], fpeaks[inverse]

    def worst_mode(self, progress=None):
        """The worst mode: its eigenvalue, its exact norm and its peak frequency.

        Every distinct mode gets AB13DD's raw peak (the realisation as it is, no
        balancing, no polish); only the modes whose raw value is within
        ``2 RAW_PEAK_SHORTFALL`` of the largest (those that can still be the
        maximum) are computed exactly (balanced, polished).  With
        ``polish=False`` every distinct mode is computed exactly.

        Parameters
        ----------
        progress : bool or None, optional
            Progress bar for the per-mode loop (None: on a terminal, for more
            than :data:`PROGRESS_MIN_MODES` distinct modes).

        Returns
        -------
        lam : float or complex
            The eigenvalue λ of D̆ whose mode has the largest norm (NaN when D̆
            has no eigenvalue).
        norm : float
            That mode's exact H∞ norm (inf when some mode is not stable): on an
            undirected follower graph, the network norm (Theorem 1).
        fpeak : float
            Its peak frequency, in rad per time unit.

        See Also
        --------
        network_norm : The same norm and peak frequency, without λ.

        Examples
        --------
        >>> import hinf_tracking as ht
        >>> prob = ht.paper_example()
        >>> fam = ht.ModeFamily(prob, ht.PAPER_PRINTED["F"])
        >>> lam, norm, fpeak = fam.worst_mode()
        >>> bool(lam in prob.eigenvalues), round(norm, 4), norm == fam.g(lam)
        (True, 0.4132, True)
        """
        progress = as_progress(progress)
        unique, _ = self.distinct
        if unique.size == 0:
            return float("nan"), 0.0, 0.0
        if not self._polish:
            norms, fpeaks = self.curve(unique, progress)
        else:
            norms, fpeaks = self._norms.raw_curve(unique, progress, self._compute)
            top = np.max(norms)
            cand = np.flatnonzero(norms * (1.0 + 2.0 * RAW_PEAK_SHORTFALL) >= top) \
                if np.isfinite(top) else np.flatnonzero(np.isinf(norms))
            norms[cand], fpeaks[cand] = self.curve(unique[cand], progress)
        k = int(np.argmax(norms))
        return unique[k], float(norms[k]), float(fpeaks[k])

    def network_norm(self, progress=None):
        """``(norm, fpeak)``: :meth:`worst_mode` without λ (the network norm, Theorem 1;
        0.0 when D̆ has no eigenvalue), in the return shape of :func:`hinf_tracking.hinfnorm`.

        Parameters
        ----------
        progress : bool or None, optional
            As in :meth:`worst_mode`.

        Returns
        -------
        norm : float
            The largest exact mode norm (inf when a mode is not Schur stable).
        fpeak : float
            Its peak frequency, in rad per time unit.

        Examples
        --------
        >>> import hinf_tracking as ht
        >>> fam = ht.ModeFamily(ht.paper_example(), ht.PAPER_PRINTED["F"])
        >>> fam.network_norm() == fam.worst_mode()[1:]
        True
        """
        _, norm, fpeak = self.worst_mode(progress)
        return norm, fpeak

    # -- a validated bound on the variation of g ----------------------------------------
    def variation_gains(self, c):
        """``(g(c), a, b, d)``: the gains that bound g on an interval around c.

        With ``A0 = Â - (1-c)FC̃`` and ``δ = λ - c``, the mode at λ is the
        feedback ``A0 + δ F C̃``, and (Woodbury)

            G_λ = C H B̂ω + δ (C H F) (I - δ C̃ H F)⁻¹ (C̃ H B̂ω),   H = (zI - A0)⁻¹.

        With ``a = ‖(A0, F, C)‖∞``, ``b = ‖(A0, B̂ω, C̃)‖∞`` and
        ``d = ‖(A0, F, C̃)‖∞`` (exact norms, AB13DD), for every ``|λ - c| <= r``
        with ``r d < 1``:

        * the mode at λ is stable (small gain: ``det(I - δ C̃ H F) ≠ 0`` on and
          outside the unit circle, so no eigenvalue crosses it as δ grows
          from 0), and
        * ``|g(λ) - g(c)| <= r a b / (1 - r d)``.

        All four are inf when the mode at c is not stable.  The three extra
        norms are each accurate to AB13DD's relative `tol`.

        Examples
        --------
        >>> import hinf_tracking as ht
        >>> fam = ht.ModeFamily(ht.paper_example(), ht.PAPER_PRINTED["F"])
        >>> g, a, b, d = fam.variation_gains(0.5)
        >>> bool(g == fam.g(0.5) and min(a, b, d) > 0)
        True
        """
        key = ("variation", float(c))
        if key not in self._gains:
            g = self.g(c)
            if not np.isfinite(g):
                self._gains[key] = (float("inf"),) * 4
            else:
                A0 = np.real(self.matrix(c))
                a, b, d = woodbury_gains(self._problem, A0, self._F, self._tol, self._polish)
                self._evaluations += 3
                self._gains[key] = (g, a, b, d)
        return self._gains[key]

    def unstable_throughout(self, lam, r):
        """Whether every mode with real ``|λ' - lam| <= r`` is proven not stable.

        Two sufficient tests:

        * a pole that no λ moves: an eigenvalue z of Â, not stable by the
          module's rule, that is uncontrollable through F or unobservable
          through C̃ (PBH: ``σ_min([zI - Â, F])`` or ``σ_min([zI - Â; C̃])`` at
          rounding level) is an eigenvalue of every mode;
        * a pole z of the mode at `lam` with ``|z| > 1``: on a circle of radius
          s around z that stays outside the unit circle and holds no other
          computed pole, ``σ_min(ζI - A) > r ‖F‖₂ ‖C̃‖₂`` is checked at 64
          points, with the 1-Lipschitz continuity of σ_min in ζ covering the
          arcs between them.  Then ``ζI - A - δFC̃`` is invertible on the circle
          for every ``|δ| <= r``, so the number of poles inside it cannot
          change: one stays outside the unit circle.

        False means "not proven".
        """
        if self._fixed_unstable():
            return True
        return pole_stays_outside(self.matrix(lam), self._F, self._problem.C_tilde, r)

    def _fixed_unstable(self):
        """A pole of Â, not stable, that no mode moves (PBH, cached)."""
        if "fixed_unstable" not in self._gains:
            prob = self._problem
            self._gains["fixed_unstable"] = fixed_unstable_pole(
                prob.leader_A, self._F, prob.C_tilde, self._stability_tol)
        return self._gains["fixed_unstable"]

    def variation_bound(self, c, r):
        """Bound on ``|g(λ) - g(c)|`` over ``|λ - c| <= r`` (inf when not proven).

        See :meth:`variation_gains`; a relative allowance ``1e-8`` covers the
        AB13DD accuracy of the three gains.
        """
        return variation_bound(self.variation_gains(c), r)

    def local_lower_bound(self, c, r, omega):
        """Validated lower bound on ``g(λ)`` over real ``|λ - c| <= r`` from the
        mode at c at one frequency `omega` (its peak): exact to second order
        in r with a third-order remainder, no norm
        (``_variation.local_lower_bound``); -inf when not proven."""
        return local_lower_bound(self._problem, np.real(self.matrix(c)), self._F,
                                 float(omega), float(r))

    def sup_bound(self, c, r, target=None):
        """Validated upper bound on ``g(λ)`` over real ``|λ - c| <= r``, second order in r.

        ``_variation.second_order_sup`` (2-3 norms more than :meth:`variation_gains`): a
        few times the true variation near resonances, where :meth:`variation_bound` is
        10-10⁴ times too large.  Stops once below `target`; inf when not proven."""
        gains = self.variation_gains(c)
        upper, used = second_order_sup(self._problem, np.real(self.matrix(c)), self._F,
                                       float(r), gains, self._tol, self._polish, target)
        self._evaluations += used
        return upper

    # -- gradients with respect to F ---------------------------------------------------
    def norm_gradient(self, lam, fpeak=None):
        """Gradient of ``g(λ)`` with respect to F (real λ), at the peak frequency.

        With ``R = (zI - A_λ)⁻¹`` at the peak ``z = e^{jθ}``, the top singular
        pair ``G(z) v = σ u`` and ``dA_λ = -(1-λ) dF C̃``:
        ``∂σ/∂F = -(1-λ) Re(C̃ R B̂ω v uᴴ C R)ᵀ``.
        """
        prob = self._problem
        lam = as_scalar(lam, "lam", allow_complex=True)
        if fpeak is None:
            fpeak = self.curve([lam])[1][0]
        elif isinstance(fpeak, (bool, np.bool_)) or not isinstance(fpeak, numbers.Real):
            raise InputTypeError(f"fpeak must be a real number (rad per time unit) or "
                                 f"None, got {type(fpeak).__name__} {fpeak!r}")
        theta = fpeak * self.sampling_period if np.isfinite(fpeak) else np.pi
        return norm_gradient(prob, self.matrix(lam), lam, theta)

    def radius_and_gradient(self, lams=None):
        """Largest spectral radius over the modes at `lams` and its gradient in F.

        For the eigenvalue z of largest modulus of mode k, with right and left
        eigenvectors x, y and ``dA = -(1-λ_k) dF C̃``:
        ``∂|z|/∂F = Re(c C̃ x yᴴ)ᵀ`` with ``c = -(1-λ_k) z̄ / (|z| yᴴ x)``.
        """
        lams = self.distinct[0] if lams is None else _lams(lams, allow_empty=False)
        radii = self.spectral_radii(lams)
        k = int(np.argmax(radii))
        grad = radius_gradient(self.matrix(lams[k]), lams[k], self._problem.C_tilde, self._F)
        return float(radii[k]), grad

    def __repr__(self):
        return (f"ModeFamily(order={self._problem.order}, "
                f"F={np.array2string(self._F.ravel(), precision=5)}, tol={self._tol:g})")
