"""The stacked network error system and its agreement with Theorem 1.

:class:`NetworkClosedLoop` is the paper's network error system,
:ref:`eq. (13) <eq-error-network>`,

    ρ(k+1) = [I ⊗ Â - (I - D̆) ⊗ (F C̃)] ρ(k) + (I ⊗ B̂ω) ω(k),
    e(k)   = (I ⊗ C) ρ(k),

with the states ρ_2, ..., ρ_N stacked agent by agent.  Its H∞ norm can be
computed directly (AB13DD on the whole system, O((N n m0)^3)) or through the
decoupled modes (one eigen-decomposition of D̆ plus N-1 tiny norms).  The two
agree exactly when D̆ is symmetric (Theorem 1); on a directed follower graph
only the direct computation is valid.
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._validation import (as_nonneg_float, as_progress, as_stability_tol, as_str_choice, as_tol)
from ..core.problem import as_gain, as_problem, require_undirected
from .family import ModeFamily
from .stacked import stacked_matrices, stacked_state_matrix
from ..lti.norms import hinfnorm_abcd, unstable_fpeak
from ..lti.stability import STABLE

__all__ = ["NetworkClosedLoop", "Agreement"]


@dataclass(frozen=True)
class Agreement:
    """Per-mode norms against the direct network norm.

    Attributes
    ----------
    eigenvalues : ndarray
        λ_i of D̆, in the order of the modes.
    mode_norms, mode_fpeaks : ndarray
        Exact H∞ norm and peak frequency of each decoupled mode.
    max_mode_norm : float
    network_norm, network_fpeak : float
        AB13DD on the stacked Kronecker system.
    relative_gap : float
        ``|network_norm - max_mode_norm| / network_norm`` (0 when both are
        inf, inf when only one is).
    theorem1_applies : bool
        Whether D̆ is symmetric, so that the two must agree.
    """

    eigenvalues: np.ndarray
    mode_norms: np.ndarray
    mode_fpeaks: np.ndarray
    max_mode_norm: float
    network_norm: float
    network_fpeak: float
    relative_gap: float
    theorem1_applies: bool

    def agree(self, rtol=1e-6):
        """Whether the two views agree to `rtol` (a number >= 0)."""
        return self.relative_gap <= as_nonneg_float(rtol, "rtol")


def relative_gap(a, b):
    """``|a - b| / max(|a|, |b|)``, 0 for two infinities, inf for one."""
    if np.isinf(a) and np.isinf(b):
        return 0.0
    if np.isinf(a) or np.isinf(b):
        return float("inf")
    scale = max(abs(a), abs(b))
    return 0.0 if scale == 0 else abs(a - b) / scale


class NetworkClosedLoop:
    """The network error dynamics for a given estimator gain F.

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like, shape (n*m0, m_y)
    stability_tol : float or None, optional
        Override of the stability rule of :mod:`hinf_tracking.lti.norms`, used by
        both views (None: the resolved rule).

    Attributes
    ----------
    problem : TrackingProblem
    F : ndarray
    theorem1_applies : bool
        True when the follower graph is undirected (D̆ symmetric).
    family : ModeFamily
        The decoupled modes of this gain (AB13DD tolerance 1e-10).

    Notes
    -----
    The dense Kronecker system is only built when :attr:`system` (or the
    direct norm) is asked for; :attr:`A_sparse` gives the sparse state matrix.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> prob = ht.paper_example()
    >>> net = ht.NetworkClosedLoop(prob, ht.PAPER_PRINTED["F"])
    >>> net.system.nstates
    12
    >>> bool(net.agreement().agree(1e-6))
    True
    """

    def __init__(self, problem, F, stability_tol=None):
        self.problem = as_problem(problem)
        self.F = as_gain(F, problem)
        self.stability_tol = as_stability_tol(stability_tol)
        self.theorem1_applies = bool(problem.is_undirected)
        self._families = {}
        self._reports = {}

    def family_at(self, tol=1e-10):
        """The :class:`ModeFamily` of this gain with AB13DD tolerance `tol` (cached)."""
        tol = as_tol(tol)
        if tol not in self._families:
            self._families[tol] = ModeFamily(self.problem, self.F, tol=tol,
                                             stability_tol=self.stability_tol)
        return self._families[tol]

    @property
    def family(self):
        """The :class:`ModeFamily` of this gain (AB13DD tolerance 1e-10)."""
        return self.family_at()

    @cached_property
    def A_sparse(self):
        """The network state matrix as a sparse CSR matrix."""
        return stacked_state_matrix(self.problem, self.F)

    def _dense_matrices(self):
        return stacked_matrices(self.problem, self.F)

    @cached_property
    def system(self):
        """The stacked system of eq. (13) as a :class:`control.StateSpace`.

        Named signals, with i the follower's node index (1..N-1): inputs
        ``w[i,j]``, outputs ``e[i,j]``, states ``rho[i,j]``, so that
        :func:`control.interconnect` can connect it by name.
        """
        import control as ct

        prob = self.problem
        nodes = range(1, prob.N)
        names = [[f"{s}[{i},{j}]" for i in nodes for j in range(k)]
                 for s, k in (("w", prob.m_w), ("e", prob.p), ("rho", prob.order))]
        return ct.ss(*self._dense_matrices(), prob.dt, inputs=names[0], outputs=names[1],
                     states=names[2], name="network")

    @cached_property
    def modes(self):
        """The decoupled mode systems (see :func:`hinf_tracking.decoupled_modes`)."""
        return self.family.systems()

    def mode_norms(self, tol=1e-10, progress=None):
        """Exact norm and peak frequency of every mode (cached per `tol`).

        Parameters
        ----------
        tol : float, optional
            AB13DD's relative accuracy, in ``[0, 1)``.
        progress : bool or None, optional
            Progress bar for the per-mode loop (see
            :func:`hinf_tracking.mode_norms`).
        """
        progress = as_progress(progress)
        return self.family_at(tol).norms(progress=progress)

    def _direct(self, tol):
        """AB13DD on the stacked system.

        On an undirected follower graph the stacked A is unitarily similar to
        the block-diagonal modes (``Q ⊗ I``, Q orthogonal), and pseudospectra
        are unitarily invariant: the stability rule is applied to the modes,
        where its certificates are sharp, and not to the 3(N-1) states at once.
        """
        tol = as_tol(tol)
        matrices = self._dense_matrices()
        if not (self.theorem1_applies and self.stability_tol is None):
            return hinfnorm_abcd(*matrices, self.problem.dt, tol, self.stability_tol)
        worst, ev, classes = self.family.classify(self.family.distinct[0])
        if np.any(worst != STABLE):
            k = int(np.argmax(worst))
            return float("inf"), unstable_fpeak(ev[k], classes[k], True, self.problem.dt)
        return hinfnorm_abcd(*matrices, self.problem.dt, tol, check_stability=False)

    def _directed(self, tol):
        """The directed route: exact, or InexactNormError carrying the bracket."""
        from ..directed.norm import directed_network_norm
        from ..exceptions import InexactNormError

        res = directed_network_norm(self.problem, self.F, tol=tol)
        if res.kind != "exact":
            raise InexactNormError(
                f"the directed network norm is only known to the bracket "
                f"[{res.lower:.6g}, {res.upper:.6g}] (route {res.route}); the bracket is in "
                "the exception's .result", result=res)
        return res.value, res.fpeak

    def hinfnorm(self, method="auto", tol=1e-10, progress=None):
        """H∞ norm of the network, ``‖T_ωe‖∞``.

        Parameters
        ----------
        method : {"auto", "spectral", "modes", "direct"}
            "spectral" uses Theorem 1 with interval exclusion over the spectrum
            of D̆ (:mod:`hinf_tracking.spectral.spectral_norm`: only the eigenvalues
            where g can be largest are computed, which makes graphs of 10⁶
            followers affordable); "modes" evaluates every distinct mode;
            "direct" runs AB13DD on the stacked system; "auto" is "spectral" on
            an undirected follower graph and, on a directed one,
            :func:`hinf_tracking.directed.norm.directed_network_norm` (AB13DD on
            the stacked system when it is small, the sparse route beyond).
        tol : float
            AB13DD's relative accuracy.
        progress : bool or None
            Progress bar for the per-mode loop (see :func:`mode_norms`).

        Returns
        -------
        norm, fpeak : float

        Raises
        ------
        TheoremNotApplicableError
            ``method="modes"`` or ``"spectral"`` on a directed follower graph.
        InexactNormError
            ``"spectral"`` could only certify a bracket (its ``.result`` is the
            :class:`~hinf_tracking.spectral.spectral_norm.NetworkNorm`; on a
            directed graph the
            :class:`~hinf_tracking.directed.norm.DirectedNorm`); a bracket is
            never returned as a single number.
        ParameterError
            An unknown `method`, or `tol` outside ``[0, 1)``.
        InputTypeError
            `method` is not a string, `progress` not None/True/False.

        See Also
        --------
        hinf_tracking.mode_norms : Every mode's norm (the "modes" route).
        hinf_tracking.network_norm : The "spectral" route, with how it was certified.
        hinf_tracking.NetworkClosedLoop.norm_report : What the "spectral" route did.
        hinf_tracking.NetworkClosedLoop.agreement : The largest mode norm against the direct norm.
        """
        as_str_choice(method, "method", ("auto", "spectral", "modes", "direct"))
        tol = as_tol(tol)
        progress = as_progress(progress)
        if method == "auto" and not self.theorem1_applies and self.stability_tol is None:
            return self._directed(tol)
        if method == "auto":
            method = "spectral" if self.theorem1_applies else "direct"
        if method == "direct":
            return self._direct(tol)
        if method == "spectral":
            report = self.norm_report(tol, progress=progress)
            return report.value, report.fpeak
        require_undirected(self.problem, "NetworkClosedLoop.hinfnorm(method='modes')",
                           hint="the largest mode norm is not the network norm; use "
                                "method='direct' (or 'auto')")
        return self.family_at(tol).network_norm(progress)

    def norm_report(self, tol=1e-10, rtol=1e-6, progress=None):
        """How the network norm is obtained from part of the spectrum (cached).

        Parameters
        ----------
        tol : float, optional
            AB13DD's relative accuracy.
        rtol : float, optional
            Largest relative width of a bracket, where only a bracket can be
            had (matrix-vector-only graphs with an interior maximum).
        progress : bool or None, optional
            Progress bar over the intervals.

        Returns
        -------
        hinf_tracking.spectral.spectral_norm.NetworkNorm
            ``kind`` "exact" or "bracket", the bounds, the intervals excluded,
            the windows and the eigenvalues used.

        Raises
        ------
        TheoremNotApplicableError
            A directed follower graph.

        Examples
        --------
        >>> import hinf_tracking as ht
        >>> rep = ht.NetworkClosedLoop(ht.paper_example(), ht.PAPER_PRINTED["F"]).norm_report()
        >>> rep.kind, round(rep.value, 4)
        ('exact', 0.4132)
        """
        from ..spectral.spectral_norm import network_norm

        tol = as_tol(tol)
        require_undirected(self.problem, "NetworkClosedLoop.norm_report",
                           hint="use hinfnorm(method='direct')")
        key = (tol, float(rtol))
        if key not in self._reports:
            self._reports[key] = network_norm(self.family_at(tol), rtol=rtol,
                                              progress=progress)
        return self._reports[key]

    def agreement(self, tol=1e-10):
        """Compare the per-mode norms with the direct network norm.

        Parameters
        ----------
        tol : float, optional
            AB13DD's relative accuracy for both views, in ``[0, 1)``.

        Returns
        -------
        Agreement
        """
        norms, fpeaks = self.mode_norms(tol)
        net, fnet = self._direct(tol)
        mx = float(np.max(norms))
        return Agreement(eigenvalues=np.asarray(self.problem.eigenvalues),
                         mode_norms=norms, mode_fpeaks=fpeaks, max_mode_norm=mx,
                         network_norm=net, network_fpeak=fnet,
                         relative_gap=relative_gap(net, mx),
                         theorem1_applies=self.theorem1_applies)

    def __repr__(self):
        return f"NetworkClosedLoop({self.problem!r}, F={self.F.ravel().tolist()})"
